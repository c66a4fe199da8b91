"""Reading a run directory for the report (the one place to switch to harness.study.rundir)."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from harness.config import Experiment, ExperimentError, load_experiment
from harness.errors import HarnessError
from harness.names import JSBSIM, POINTMASS

#: Columns a flight table must have to be reported.
FLIGHT_COLUMNS = frozenset(
    {"flight_id", "model", "variant", "sweep_point", "strategy", "initial_heading_deg", "status"}
)


class ReportError(HarnessError):
    """The directory is not a run directory, or a requested flight does not exist."""


@dataclass
class RunData:
    """Everything the report reads from a run directory (powers in W, times in s)."""

    root: Path
    experiment: Experiment
    flights: pd.DataFrame
    #: the guidance log, or a function that reads it (read on first use: the study report of a
    #: point-mass run never needs its million rows)
    updates_source: pd.DataFrame | Callable[[], pd.DataFrame]
    history: pd.DataFrame | None
    manifest: dict[str, Any] = field(default_factory=dict)
    budget: pd.DataFrame | None = None  # per-flight energy budget (W), with evaluation.energy_budget

    @property
    def updates(self) -> pd.DataFrame:
        """The guidance log (one row per flight and update), sorted by flight_id and update."""
        if callable(self.updates_source):
            self.updates_source = self.updates_source()
        return self.updates_source

    @property
    def sweep_paths(self) -> list[str]:
        return self.experiment.sweep_paths()

    @property
    def model_variants(self) -> list[tuple[str, str]]:
        fl = self.flights  # numpy arrays: iterating Arrow-backed string columns is ~10x slower
        return list(dict.fromkeys(zip(fl["model"].to_numpy(), fl["variant"].to_numpy(), strict=True)))

    @property
    def sixdof_variants(self) -> list[str]:
        return [v for m, v in self.model_variants if m == JSBSIM]

    @property
    def has_pointmass(self) -> bool:
        return any(m == POINTMASS for m, _ in self.model_variants)


def _read_experiment(root: Path) -> Experiment:
    try:
        return load_experiment(root / "experiment.yaml")
    except ExperimentError as e:
        raise ReportError(f"{root}: not a readable run directory: {e}") from None


def _read_flights(root: Path) -> pd.DataFrame:
    try:
        flights = pd.read_parquet(root / "flights.parquet")
    except Exception as e:  # noqa: BLE001 - any unreadable parquet
        raise ReportError(f"{root}/flights.parquet: unreadable ({type(e).__name__}: {e})") from None
    if not FLIGHT_COLUMNS <= set(flights.columns):
        raise ReportError(
            f"{root}/flights.parquet: not a flight table (missing {sorted(FLIGHT_COLUMNS - set(flights))})"
        )
    flights["reason"] = flights.get("reason", pd.Series("", index=flights.index)).fillna("").astype(str)
    return flights


def _read_manifest(root: Path) -> dict[str, Any]:
    if not (root / "manifest.json").is_file():
        return {}
    try:
        manifest = json.loads((root / "manifest.json").read_text())
    except ValueError:
        return {}
    return manifest if isinstance(manifest, dict) else {}


def load_run(run_dir: str | Path) -> RunData:
    """Read a run directory; :class:`ReportError` (one line) if it is not one."""
    from harness.study.rundir import load_budget, load_history, load_updates  # noqa: PLC0415

    root = Path(run_dir)
    if not root.is_dir():
        raise ReportError(f"{root}: not a run directory (no such directory)")
    missing = [n for n in ("experiment.yaml", "flights.parquet") if not (root / n).is_file()]
    if missing:
        raise ReportError(
            f"{root}: not a run directory (no {' or '.join(missing)}; make one with harness run FILE.yaml)"
        )
    exp = _read_experiment(root)
    flights = _read_flights(root)
    history = load_history(root) if exp.history.enabled else pd.DataFrame()
    budget = load_budget(root)
    return RunData(root, exp, flights, lambda: load_updates(root), history if len(history) else None, _read_manifest(root),
                   budget if len(budget) else None)  # fmt: skip
