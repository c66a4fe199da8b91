"""Study throughput: flights per second on a 288-flight slice of Fig. RB1 per model and variant,
a bare ``fdm.run()`` baseline in the same run, and the extrapolated full-study wall time.

The JSBSim slice is the paper's study (experiments/paper-benefit-vs-frequency.yaml: 500 s flights,
dt = 10 s, 50 steps per update) at one sweep point (amplitude 0.25, wavenumber 2e-3 rad/m):
4 strategies x 72 headings = 288 flights, flown through the runner
(:func:`harness.study.runner.run_flights`) as ``harness run`` flies them. For JSBSim the same
run times a bare loop (a trimmed executor of the same aircraft, nothing but ``fdm.run()``)
before and after the slice (min of the two), so the harness's share of a step is a ratio
measured under the same load: harness steps/CPU-s over bare steps/CPU-s; and, the figure to
trust, the same ratio measured in turn: rounds of 4 flights through the runner in this process,
each followed by a bare loop of as many steps, one ratio per round. Startup (load, trim,
start in wind) is timed on its own as a fraction of a flight's CPU cost. The point-mass model
flies the whole study (seconds; ``--pointmass-slice`` for the slice). The full study is
26 x 3 x 288 = 22 464 flights per model variant; its wall time is extrapolated from the
slice's wall rate at the given worker count (and, for ``--cores N``, from the CPU cost per
flight for N cores).

Absolute numbers are only meaningful on an idle machine: the load average is printed at the
start and end, with a warning when the machine is busy. Re-measure on an idle machine before
writing a figure down.

    python benchmarks/bench_study.py [--models pointmass jsbsim] [--variants ideal propeller]
        [--workers 1 2] [--headings-step 5] [--dt 0.008333] [--cores 100]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from _load import load_note  # noqa: E402

from harness.config import expand_flights, load_experiment  # noqa: E402
from harness.study.runner import run_flights  # noqa: E402

RB1 = HERE.parent / "experiments" / "paper-benefit-vs-frequency.yaml"
FULL_FLIGHTS = 26 * 3 * 4 * 72


def slice_experiment(model: str, variant: str, headings_step: float, dt_s: float | None):
    """The RB1 experiment at one sweep point on ``model`` (``variant``), as a validated Experiment."""
    base = load_experiment(RB1).model_dump(mode="json")
    base["models"] = [model]
    base["sweep"] = {}
    base["wind"]["amplitude"] = 0.25
    base["wind"]["wavenumber_rad_per_m"] = 2.0e-3
    base["evaluation"]["initial_headings_deg"] = {"start": 0, "stop": 360, "step": headings_step}
    if model == "jsbsim":
        base["jsbsim"]["variants"] = [variant]
        if dt_s:
            base["jsbsim"]["dt_s"] = dt_s
    from harness.config.schema import Experiment

    return Experiment.model_validate(base)


def fly_slice(exp, workers: int) -> tuple[float, float, int]:
    """(wall s, CPU s of this process and its children, flights) of one run of the slice."""
    import resource

    flights = expand_flights(exp)

    def cpu() -> float:
        a = resource.getrusage(resource.RUSAGE_SELF)
        b = resource.getrusage(resource.RUSAGE_CHILDREN)
        return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime

    c0, w0 = cpu(), time.perf_counter()
    out = run_flights(exp, flights, workers=workers)
    wall, cpu_s = time.perf_counter() - w0, cpu() - c0
    failed = int((out["status"] != "ok").sum())
    if failed:
        print(f"    note: {failed} of {len(out)} flights failed")
    return wall, cpu_s, len(out)


def bare_loop(variant: str, dt_s: float, steps: int) -> float:
    """CPU seconds per step of a bare fdm.run() loop on a trimmed executor of the aircraft."""
    from harness.environment.wind import SinusoidalWind
    from harness.plants.contract import InitialConditions
    from harness.plants.jsbsim.plant import JSBSimPlant

    p = JSBSimPlant(1, SinusoidalWind(amplitude_x=0.25, amplitude_y=0.25, wavenumber_rad_per_m=2e-3),
                    variant=variant, dt_s=dt_s)  # fmt: skip
    p.reset(InitialConditions.broadcast(1, x_east_m=0.0, y_north_m=0.0, altitude_m=0.0, airspeed_mps=21.6,
                                        heading_rad=0.0))  # fmt: skip
    run = p.fdm().run
    c0 = time.process_time()
    for _ in range(steps):
        run()
    per = (time.process_time() - c0) / steps
    p.close()
    return per


def step_ratio(exp, variant: str, dt_s: float, start_s: float, rounds: int = 10, per_round: int = 4) -> list[float]:
    """Bare steps/CPU-s over harness steps/CPU-s, measured in turn: each round flies
    ``per_round`` flights of the slice (spread over its strategies and headings) through the
    runner in this process, then times a bare loop of as many steps; one ratio per round (drift of
    the machine's speed falls on both halves of a round alike)."""
    flights = expand_flights(exp)
    frames = round(exp.final_time_s / dt_s)
    picks = [flights.iloc[[(k * len(flights)) // per_round + r for k in range(per_round)]] for r in range(rounds)]
    ratios = []
    for sub in picks:
        c0 = time.process_time()
        run_flights(exp, sub.reset_index(drop=True), workers=1)
        harness_step = ((time.process_time() - c0) / per_round - start_s) / frames
        ratios.append(bare_loop(variant, dt_s, per_round * frames) / harness_step)
    return ratios


def startup_cost(variant: str, dt_s: float, n: int = 8) -> float:
    """CPU seconds of one JSBSimPlant start (load, still-air trim, start in wind), min of n
    (the trim cache is cleared first, so every start trims)."""
    from harness.environment.wind import SinusoidalWind
    from harness.plants.contract import InitialConditions
    from harness.plants.jsbsim import plant as jp

    best = math.inf
    p = jp.JSBSimPlant(1, SinusoidalWind(), variant=variant, dt_s=dt_s)
    for k in range(n):
        jp.TRIMS.clear()
        ic = InitialConditions.broadcast(1, x_east_m=0.0, y_north_m=0.0, altitude_m=0.0, airspeed_mps=21.6,
                                         heading_rad=math.radians(5 * k))  # fmt: skip
        c0 = time.process_time()
        p.reset(ic)
        best = min(best, time.process_time() - c0)
    p.close()
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="+", default=["pointmass", "jsbsim"], choices=["pointmass", "jsbsim"])
    ap.add_argument("--variants", nargs="+", default=["ideal"], choices=["ideal", "propeller"])
    ap.add_argument("--workers", nargs="+", type=int, default=[1, 2], help="worker counts to fly the slice with")
    ap.add_argument("--headings-step", type=float, default=5.0, help="deg (5: 72 headings, 288 flights)")
    ap.add_argument("--dt", type=float, default=None, help="JSBSim dt, s (default: the experiment's, 1/120)")
    ap.add_argument("--pointmass-slice", action="store_true", help="fly the point-mass slice, not the whole study")
    ap.add_argument("--cores", type=int, default=100, help="cluster size for the CPU-bound extrapolation")
    a = ap.parse_args()
    print(load_note())
    measured: dict[str, float] = {}  # CPU s per point-mass flight-step / per JSBSim step of a variant
    for model in a.models:
        for variant in (a.variants if model == "jsbsim" else ["paper"]):
            # point-mass: the whole study (seconds; a 288-flight batch would not fill the SIMD lanes
            # and per-update work the way the study does), JSBSim: the slice
            exp = load_experiment(RB1) if model == "pointmass" and not a.pointmass_slice else slice_experiment(
                model, variant, a.headings_step, a.dt)  # fmt: skip
            n = len(expand_flights(exp))
            label = f"{model} ({variant})"
            print(f"\n{label}: {'full study' if n == FULL_FLIGHTS else 'slice'} of {n} flights of {exp.final_time_s:g} s")
            dt = exp.jsbsim.dt_s
            frames = exp.final_time_s / dt
            if model == "jsbsim":
                bare = [bare_loop(variant, dt, 20_000)]
            rates: dict[int, tuple[float, float]] = {}
            for w in a.workers:
                fly_slice(exp, w) if model == "pointmass" else None  # warm (numba cache, imports)
                wall, cpu, flown = fly_slice(exp, w)
                rates[w] = (flown / wall, cpu / flown)
                print(f"  {w} worker(s): {flown / wall:9.2f} flights/s wall, {cpu / flown * 1e3:9.2f} CPU-ms/flight,"
                      f" full study ({FULL_FLIGHTS} flights) {FULL_FLIGHTS / (flown / wall) / 60:7.1f} min wall")  # fmt: skip
            if len(rates) > 1:
                w0, w1 = min(rates), max(rates)
                print(f"  scale-out {w1} vs {w0} worker(s): {rates[w1][0] / rates[w0][0]:.2f}x")
            cpu_flight = min(r[1] for r in rates.values())
            print(f"  CPU-bound on {a.cores} cores: full study {FULL_FLIGHTS * cpu_flight / a.cores / 60:.1f} min")
            if model == "jsbsim":
                bare.append(bare_loop(variant, dt, 20_000))
                b = min(bare)
                start = startup_cost(variant, dt)
                harness_step = (cpu_flight - start) / frames
                measured[variant] = harness_step
                print(f"  bare fdm.run(): {b * 1e6:.2f} CPU-us/step; harness flight {harness_step * 1e6:.2f} "
                      f"CPU-us/step without its start: {b / harness_step:.3f} of the bare step rate")  # fmt: skip
                print(f"  startup (load, trim, start in wind): {start * 1e3:.1f} CPU-ms = "
                      f"{start / cpu_flight:.1%} of a flight")  # fmt: skip
                r = sorted(step_ratio(exp, variant, dt, start))
                print(f"  harness / bare step rate, in turn ({len(r)} rounds of 4 flights and a bare loop of as many "
                      f"steps): median {r[len(r) // 2]:.3f}, range {r[0]:.3f}-{r[-1]:.3f}")  # fmt: skip
            else:
                steps = exp.evaluation.updates * exp.evaluation.steps_per_update
                measured["pointmass"] = cpu_flight / steps
                print(f"  {cpu_flight / steps * 1e9:.0f} CPU-ns per flight-step end to end (runner, without"
                      " the run's summary, figures and report)")  # fmt: skip
    if "pointmass" in measured:
        from harness.study.plan import JSBSIM_FRAME_COST

        for v in (k for k in measured if k != "pointmass"):
            print(f"\ncost model: a JSBSim {v} frame = {measured[v] / measured['pointmass']:.0f} point-mass "
                  f"flight-steps (harness.study.plan.JSBSIM_FRAME_COST: {JSBSIM_FRAME_COST.get(v)})")  # fmt: skip
    print("\n" + load_note(final=True))


if __name__ == "__main__":
    main()
