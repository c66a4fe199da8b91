"""Turns an experiment's flight table into results: plans tasks, flies them, collects rows.

A *task* is a picklable unit of work: a set of flights of one model that fly together. Point-mass
flights are batched across every sweep point that shares the structural settings (those that
cannot vary within one integration: update interval, steps, atmosphere, gains, ...); swept wind
and guidance numbers become per-flight arrays. JSBSim flights are split into chunks of a few
flights, one executor each.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from harness.atmosphere import isa_density
from harness.guidance import FirstOrderGuidance, GuidanceSettings
from harness.loop import LoopSettings, fly_guided
from harness.plant import InitialConditions
from harness.vehicle import Normalization, load_vehicle
from harness.wind import ConstantWind, SinusoidalWind, WindField

#: Fields that may differ between the flights of one point-mass batch (per-flight arrays).
BATCHABLE_FIELDS: frozenset[str] = frozenset(
    {
        "wind.mean_speed_mps",
        "wind.speed_mps",
        "wind.direction_deg",
        "wind.amplitude",
        "wind.amplitude_x",
        "wind.amplitude_y",
        "wind.wavenumber_rad_per_m",
        "guidance.step_fraction",
        "guidance.dead_band",
        "guidance.max_airspeed_step_mps",
        "guidance.max_heading_step_deg",
        "guidance.min_airspeed_mps",
        "guidance.max_airspeed_mps",
        "guidance.min_heading_deg",
        "guidance.max_heading_deg",
        "guidance.q2d_guard",
        "guidance.reference_airspeed_mps",
    }
)

#: Result columns every task adds to the flight table.
RESULT_COLUMNS: tuple[str, ...] = (
    "mean_power_w",
    "energy_corrected_mean_power_w",
    "shaft_mean_power_w",
    "altitude_change_m",
    "airspeed_change_mps",
    "flown_s",
    "status",
    "reason",
)

JSBSIM_CHUNK = 8


@dataclass(frozen=True)
class Task:
    """Flights that fly together. ``experiment`` is the base experiment as a plain dict,
    ``points`` the sweep point (dotted path -> value) of each flight."""

    model: str
    variant: str
    flight_ids: tuple[int, ...]
    points: tuple[dict, ...]
    strategies: tuple[str, ...]
    headings_deg: tuple[float, ...]
    experiment: dict

    @property
    def n(self) -> int:
        return len(self.flight_ids)


def _get(d: dict, path: str):
    for k in path.split("."):
        d = d[k]
    return d


def _set(d: dict, path: str, value) -> None:
    keys = path.split(".")
    for k in keys[:-1]:
        d = d[k]
    d[keys[-1]] = value


def _resolve(experiment: dict, point: dict) -> dict:
    out = copy.deepcopy(experiment)
    for k, v in point.items():
        _set(out, k, v)
    return out


def _structural_key(experiment: dict, point: dict) -> str:
    r = _resolve(experiment, point)
    for f in BATCHABLE_FIELDS:
        try:
            _set(r, f, None)
        except (KeyError, TypeError):
            pass
    return repr(r)


def plan_tasks(experiment, flights: pd.DataFrame, *, jsbsim_chunk: int = JSBSIM_CHUNK) -> list[Task]:
    """Split the flight table into tasks (deterministic: depends only on the table)."""
    base = experiment.model_dump(mode="json")
    points = experiment.sweep_points()
    tasks: list[Task] = []
    for (model, variant), grp in flights.groupby(["model", "variant"], sort=False):
        if model == "pointmass":
            keys = {sp: _structural_key(base, points[sp]) for sp in grp["sweep_point"].unique()}
            batches: dict[str, list[int]] = {}
            for sp, key in keys.items():
                batches.setdefault(key, []).append(sp)
            groups = [grp[grp["sweep_point"].isin(sps)] for sps in batches.values()]
        else:
            groups = [g.iloc[i : i + jsbsim_chunk] for _, g in grp.groupby("sweep_point", sort=False)
                      for i in range(0, len(g), jsbsim_chunk)]  # fmt: skip
        for g in groups:
            tasks.append(
                Task(
                    model=str(model),
                    variant=str(variant),
                    flight_ids=tuple(int(i) for i in g["flight_id"]),
                    points=tuple(points[int(sp)] for sp in g["sweep_point"]),
                    strategies=tuple(str(s) for s in g["strategy"]),
                    headings_deg=tuple(float(h) for h in g["initial_heading_deg"]),
                    experiment=base,
                )
            )
    return tasks


def _column(resolved: list[dict], path: str, default=None) -> np.ndarray:
    vals = []
    for r in resolved:
        try:
            v = _get(r, path)
        except KeyError:
            v = default
        vals.append(default if v is None else v)
    return np.asarray(vals, dtype=float)


def _uniform(arr: np.ndarray):
    """A scalar when every flight has the same value (keeps the cheap scalar paths)."""
    return float(arr[0]) if np.all(arr == arr[0]) else arr


def build_wind(resolved: list[dict]) -> WindField:
    """The wind field of a batch (per-flight parameter arrays where they differ)."""
    kind = resolved[0]["wind"]["type"]
    if any(r["wind"]["type"] != kind for r in resolved):
        raise ValueError("a batch mixes wind types")
    if kind == "constant":
        speed, direction = _column(resolved, "wind.speed_mps"), _column(resolved, "wind.direction_deg")
        if np.all(speed == speed[0]) and np.all(direction == direction[0]):
            return ConstantWind(float(speed[0]), float(direction[0]))
        return SinusoidalWind(
            mean_speed_mps=speed, direction_deg=_uniform(direction), amplitude_x=0.0, amplitude_y=0.0,
            wavenumber_rad_per_m=0.0,
        )  # fmt: skip
    if kind == "sinusoidal":
        amp = _column(resolved, "wind.amplitude")
        ax = np.array([a if (r["wind"].get("amplitude_x") is None) else r["wind"]["amplitude_x"]
                       for a, r in zip(amp, resolved, strict=True)], float)  # fmt: skip
        ay = np.array([a if (r["wind"].get("amplitude_y") is None) else r["wind"]["amplitude_y"]
                       for a, r in zip(amp, resolved, strict=True)], float)  # fmt: skip
        return SinusoidalWind(
            mean_speed_mps=_uniform(_column(resolved, "wind.mean_speed_mps")),
            direction_deg=_uniform(_column(resolved, "wind.direction_deg")),
            amplitude_x=_uniform(ax),
            amplitude_y=_uniform(ay),
            wavenumber_rad_per_m=_uniform(_column(resolved, "wind.wavenumber_rad_per_m")),
        )
    raise ValueError(f"unknown wind type {kind!r}")


def _guidance_settings(resolved: list[dict]) -> GuidanceSettings:
    g0 = resolved[0]["guidance"]

    def col(name, default=None, scale=1.0):
        return _uniform(_column(resolved, f"guidance.{name}", default) * scale)

    return GuidanceSettings(
        update_interval_s=float(g0["update_interval_s"]),
        step_fraction=col("step_fraction"),
        dead_band=col("dead_band"),
        max_airspeed_step_mps=col("max_airspeed_step_mps"),
        max_heading_step_rad=col("max_heading_step_deg", scale=math.pi / 180),
        min_airspeed_mps=col("min_airspeed_mps"),
        max_airspeed_mps=col("max_airspeed_mps"),
        min_heading_rad=col("min_heading_deg", -math.inf, math.pi / 180),
        max_heading_rad=col("max_heading_deg", math.inf, math.pi / 180),
        gradient=str(g0["gradient"]),
        numerical_step=float(g0["numerical_step"]),
        q2d_guard=col("q2d_guard"),
    )


def _make_plant(task: Task, resolved: dict, wind: WindField, vehicle, rho: float):
    ev = resolved["evaluation"]
    if task.model == "pointmass":
        from harness.pointmass import PointMassPlant

        pm = resolved["pointmass"]
        gains = pm["tracking_gains_per_s"]
        return PointMassPlant(
            task.n,
            wind,
            vehicle,
            rho,
            resolved["guidance"]["update_interval_s"] / ev["steps_per_update"],
            characteristic_speed_mps=pm["characteristic_speed_mps"],
            tracking_gains_per_s=(gains["airspeed"], gains["heading"], gains["flight_path"]),
            gravity_mps2=pm["gravity_mps2"],
        )
    if task.model == "jsbsim":
        from harness.jsbsim_plant import JSBSimPlant

        js = resolved["jsbsim"]
        return JSBSimPlant(
            task.n,
            wind,
            vehicle,
            variant=task.variant,
            dt_s=js["dt_s"],
            properties=js.get("properties") or {},
        )
    raise ValueError(f"unknown model {task.model!r}")


@dataclass
class TaskResult:
    """Per-flight rows of a task, and its optional time history (with ``flight_id``)."""

    rows: pd.DataFrame
    history: pd.DataFrame | None
    updates: pd.DataFrame


def execute_task(task: Task) -> TaskResult:
    """Fly one task; never raises for a flight's failure (it becomes a failed row)."""
    resolved = [_resolve(task.experiment, p) for p in task.points]
    r0 = resolved[0]
    vehicle = load_vehicle(r0.get("vehicle", {}).get("file") if isinstance(r0.get("vehicle"), dict) else None)
    rho = isa_density(r0["atmosphere"]["altitude_m"])
    g = r0["pointmass"]["gravity_mps2"]
    norm = Normalization.for_vehicle(vehicle, rho, r0["pointmass"]["characteristic_speed_mps"], g)
    v_star = vehicle.endurance_speed_mps(rho, g)
    wind = build_wind(resolved)
    ev = r0["evaluation"]
    start = np.array([p for p in (r["evaluation"]["start_position_m"] for r in resolved)], float)
    v_ref = _column(resolved, "guidance.reference_airspeed_mps", v_star)
    ic = InitialConditions(
        x_east_m=start[:, 0],
        y_north_m=start[:, 1],
        altitude_m=np.full(task.n, float(r0["atmosphere"]["altitude_m"])),
        airspeed_mps=v_ref.copy(),
        heading_rad=np.radians(np.asarray(task.headings_deg, float)),
    )
    hist = r0.get("history") or {}
    settings = LoopSettings(
        update_interval_s=float(r0["guidance"]["update_interval_s"]),
        updates=int(ev["updates"]),
        adjust_from=str(r0["guidance"]["adjust_from"]),
        altitude_band_m=float(ev["altitude_band_m"]),
        history_interval_s=(1.0 / float(hist["rate_hz"])) if hist.get("enabled") else None,
        gravity_mps2=g,
    )
    law = FirstOrderGuidance(vehicle, norm, _guidance_settings(resolved))
    ids = np.asarray(task.flight_ids)
    try:
        plant = _make_plant(task, r0, wind, vehicle, rho)
        try:
            res = fly_guided(
                plant, wind, law, np.asarray(task.strategies), ic, v_ref, vehicle.mass_kg, settings
            )
        finally:
            plant.close()
    except Exception as exc:  # a plant that cannot even start fails its flights, not the sweep
        msg = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
        rows = pd.DataFrame({"flight_id": ids})
        for c in RESULT_COLUMNS:
            rows[c] = np.nan
        rows["status"], rows["reason"] = "failed", msg
        return TaskResult(rows, None, pd.DataFrame())
    rows = res.to_frame().drop(columns=["strategy", "initial_heading_deg"])
    rows.insert(0, "flight_id", ids)
    history = None
    if res.history is not None:
        history = res.history.copy()
        history.insert(0, "flight_id", ids[history.pop("flight").to_numpy()])
    upd = res.updates.copy()
    upd.insert(0, "flight_id", ids[upd.pop("flight").to_numpy()])
    return TaskResult(rows[["flight_id", *RESULT_COLUMNS]], history, upd)


def run_tasks_serial(tasks: Iterable[Task]) -> Iterable[tuple[Task, TaskResult]]:
    for t in tasks:
        yield t, execute_task(t)


def run_flights(
    experiment,
    flights: pd.DataFrame,
    *,
    out_dir=None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int, int, int], None] | None = None,
) -> pd.DataFrame:
    """Fly every flight of ``flights`` (from :func:`harness.experiment.expand_flights`) and
    return the table with :data:`RESULT_COLUMNS` added, in flight_id order. Time histories
    (when the experiment asks for them) are written under ``out_dir/history/``."""
    from pathlib import Path

    tasks = plan_tasks(experiment, flights)
    total = len(flights)
    done = failed = 0
    parts: list[pd.DataFrame] = []
    if progress:
        progress(0, total, 0)
    for task, result in run_tasks_serial(tasks):
        parts.append(result.rows)
        if out_dir is not None and result.history is not None:
            hdir = Path(out_dir) / "history"
            hdir.mkdir(parents=True, exist_ok=True)
            result.history.to_parquet(hdir / f"part-{task.flight_ids[0]:06d}.parquet", index=False)
        done += task.n
        failed += int((result.rows["status"] != "ok").sum())
        if progress:
            progress(done, total, failed)
    res = (
        pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=["flight_id", *RESULT_COLUMNS])
    )
    out = flights.merge(res, on="flight_id", how="left", validate="one_to_one")
    return out.sort_values("flight_id").reset_index(drop=True)
