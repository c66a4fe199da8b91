"""Mutation testing of one physics/decision module with mutmut, on a scratch copy of the tree.

    python benchmarks/mutation.py guidance          # one module (see MODULES)
    python benchmarks/mutation.py guidance --max-children 1 --tests tests/test_guidance.py
    python benchmarks/mutation.py --list
    python benchmarks/mutation.py jsbsim_plant --sample 200 --seed 1   # a random sample, with its interval

mutmut 3 copies the tree into ``mutants/`` and reads its configuration from ``[tool.mutmut]`` in
pyproject.toml. To measure one module with only the tests that guard it, this script copies the
committed files (``git ls-files``, as of HEAD; uncommitted edits of tracked files are copied too
and flagged) into ``.mutation/<module>/``, rewrites the ``[tool.mutmut]``
section there (``do_not_mutate`` = every other file of the package, ``tests_dir`` = the module's
tests), runs ``nice -n 19 mutmut run`` in that copy and prints the score: killed (timeouts
included) / the mutants checked (a mutant no test reaches counts as not killed; ``--mutants``
narrows the run to some functions, e.g. of the JSBSim plant), with the surviving mutants
listed (``mutmut show NAME`` in that directory shows a diff).

Not part of CI: a module takes minutes to hours on two cores. Record the commit and the load
(``/proc/loadavg``) with every score in docs/testing.md.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# not `python -m mutmut`: the trampolines import mutmut.__main__, which must not be __main__
MUTMUT = [sys.executable, "-c", "from mutmut.__main__ import cli; cli()"]
# `mutmut run` without its wall-clock timeout ((estimate + 1) × 15 s of wall time), which on a
# shared machine at nice 19 kills mutants that only wait for a CPU and counts them as killed;
# its CPU-time limit (RLIMIT_CPU, 30 × (estimate + 1) s of CPU) still stops a mutant that loops
MUTMUT_RUN = [sys.executable, "-c",
              "import mutmut.__main__ as m; m.timeout_checker = lambda mutants: (lambda: None); m.cli()"]  # fmt: skip

PA = "tests/test_physics_assertions.py::"
#: module key -> (source file, the fast tests that guard it; pytest node ids are fine). Only fast
#: tests: mutmut runs every test that reaches the mutated function, once per mutant.
MODULES: dict[str, tuple[str, list[str]]] = {
    "wind": (
        "harness/environment/wind.py",
        ["tests/test_vehicle_wind.py", "tests/test_guidance.py", PA + "test_law_steps_downhill_on_the_projected_power"],
    ),
    "guidance": (
        "harness/guidance/first_order.py",
        ["tests/test_guidance.py", PA + "test_law_steps_downhill_on_the_projected_power", PA + "test_dead_band_both_edges",
         PA + "test_runner_steps_are_downhill_with_eta", "tests/test_flight_ledger.py"],
    ),
    "pointmass_model": (
        "harness/plants/pointmass/model.py",
        ["tests/test_pointmass.py", "tests/test_pointmass_laws.py",
         "tests/test_energy_budget.py::test_pointmass_identity_residual_is_round_off_for_every_strategy",
         "tests/test_energy_budget.py::test_pointmass_terms_match_the_state",
         "tests/test_energy_budget.py::test_constant_wind_does_no_work_on_the_pointmass",
         "tests/test_energy_budget.py::test_budget_rows_do_not_feed_back_into_the_state"],
    ),  # fmt: skip
    "pointmass_kernel": ("harness/plants/pointmass/kernel.py", ["tests/test_pointmass_kernel.py"]),
    "loop": (
        "harness/flight/loop.py",
        ["tests/test_flight_ledger.py", "tests/test_guidance.py", PA + "test_runner_steps_are_downhill_with_eta",
         PA + "test_energy_corrected_power_is_the_budget",
         "tests/test_sensing.py::test_ideal_sensors_in_still_air_give_exactly_the_perfect_measurement_results",
         "tests/test_sensing.py::test_gps_latency_and_pitot_lag_on_an_accelerating_flight",
         "tests/test_sensing.py::test_the_law_adjusts_from_the_measured_heading",
         "tests/test_sensing.py::test_ideal_sensors_in_a_gradient_field_give_the_law_estimates_not_the_truth",
         "tests/test_sensing.py::test_the_loop_gives_the_law_the_measurements_and_ticks_the_sensors_once_a_period"],
    ),  # fmt: skip
    "summary": ("harness/report/summary.py", ["tests/test_summary.py"]),
    "jsbsim_plant": (
        "harness/plants/jsbsim/plant.py",
        ["tests/test_jsbsim_plant.py", "tests/test_jsbsim_health.py", "tests/test_jsbsim_modes.py",
         "tests/test_jsbsim_guided.py", "tests/test_plant_contract.py", "tests/test_real_air_plants.py",
         "tests/test_physics_assertions.py", "tests/test_energy_budget.py"],
    ),  # fmt: skip
}

#: tests left out of a module's selection: a test that imports the mutated package in a fresh
#: subprocess cannot run under mutmut's stats pass (the child has no mutmut configuration)
DESELECT: dict[str, list[str]] = {
    "jsbsim_plant": [
        "tests/test_jsbsim_plant.py::test_a_flight_does_not_depend_on_the_flights_flown_before_it_in_the_process"
    ],
}

SECTION = re.compile(r"^\[tool\.mutmut\]\n(?:(?!^\[).*\n?)*", re.MULTILINE)


def _toml_list(items: list[str]) -> str:
    return "[" + ", ".join(json.dumps(i) for i in items) + "]"


def prepare(key: str, tests: list[str]) -> Path:
    """A scratch copy of the committed tree with [tool.mutmut] narrowed to one module."""
    source, _ = MODULES[key]
    work = ROOT / ".mutation" / key
    if work.exists():
        shutil.rmtree(work)
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, check=True, capture_output=True, text=True).stdout.split()
    for f in files:
        if (ROOT / f).is_file():
            (work / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, work / f)
    others = sorted(f for f in files if f.startswith("harness/") and f.endswith(".py") and f != source)
    section = (
        "[tool.mutmut]\n"
        'paths_to_mutate = ["harness/"]\n'
        f"do_not_mutate = {_toml_list(others)}\n"
        'also_copy = ["aircraft/", "experiments/", "benchmarks/"]\n'
        f"tests_dir = {_toml_list(tests)}\n"
    )
    if DESELECT.get(key):
        section += f"pytest_add_cli_args = {_toml_list([a for t in DESELECT[key] for a in ('--deselect', t)])}\n"
    pyproject = (work / "pyproject.toml").read_text()
    pyproject = SECTION.sub("", pyproject).rstrip("\n") + "\n\n" + section
    (work / "pyproject.toml").write_text(pyproject)
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True, text=True)
    (work / "commit.txt").write_text(head.stdout.strip() + ("+uncommitted" if dirty.stdout.strip() else "") + "\n")
    return work


def score(work: Path) -> dict[str, object]:
    """Counts by mutmut status and the names of the survivors."""
    out = subprocess.run(
        [*MUTMUT, "results", "--all", "true"], cwd=work, capture_output=True, text=True
    ).stdout
    status: dict[str, list[str]] = {}
    for line in out.splitlines():
        if ":" in line:
            name, st = line.rsplit(":", 1)
            status.setdefault(st.strip(), []).append(name.strip())
    counts = {k: len(v) for k, v in status.items()}
    # a mutant no test reaches is not killed; mutants left out (--mutants) or not reached yet
    # (a stopped run) are not in the score
    tested = sum(counts.values()) - counts.get("skipped", 0) - counts.get("not checked", 0)
    killed = counts.get("killed", 0) + counts.get("timeout", 0)
    return {
        "counts": counts,
        "tested": tested,
        "killed": killed,
        "score_pct": round(100.0 * killed / tested, 1) if tested else None,
        "survived": status.get("survived", []),
        "no_tests": status.get("no tests", []),
        "timeout": status.get("timeout", []),
    }


def sample_mutants(work: Path, env: dict[str, str], n: int, seed: int) -> list[str]:
    """Names of n mutants drawn uniformly (without replacement, seeded) from all that mutmut makes
    of the module: it generates them with a run that selects none, then lists them."""
    subprocess.run([*MUTMUT_RUN, "run", "no-mutant-has-this-name"], cwd=work, env=env,
                   check=False, capture_output=True)  # fmt: skip
    out = subprocess.run([*MUTMUT, "results", "--all", "true"], cwd=work, env=env,
                         capture_output=True, text=True).stdout  # fmt: skip
    names = sorted(line.rsplit(":", 1)[0].strip() for line in out.splitlines() if "__mutmut_" in line)
    if n > len(names):
        raise SystemExit(f"--sample {n}: the module has only {len(names)} mutants")
    return sorted(random.Random(seed).sample(names, n))


def sample_interval(res: dict[str, object], n: int, seed: int) -> dict[str, object]:
    """The sample's score (:func:`score`'s killed / tested) with its 95 % Wilson interval for the
    whole module's score."""
    from scipy.stats import binomtest  # noqa: PLC0415

    killed, tested = int(res["killed"]), int(res["tested"])  # type: ignore[call-overload]
    ci = binomtest(killed, tested).proportion_ci(0.95, method="wilson") if tested else None
    return {"n": n, "seed": seed, "tested": tested, "killed": killed,
            "ci95_pct": [round(100 * ci.low, 1), round(100 * ci.high, 1)] if ci else None}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("module", nargs="?", choices=sorted(MODULES))
    ap.add_argument("--tests", nargs="*", help="test files (default: the module's own list)")
    ap.add_argument("--max-children", type=int, default=1, help="parallel mutants (default 1: shared cores)")
    ap.add_argument("--mutants", nargs="*", default=[], metavar="GLOB",
                    help="only these mutants (mutmut names, fnmatch globs), e.g. "
                         "'harness.plants.jsbsim.plant.xǁJSBSimPlantǁ_check__mutmut_*'")  # fmt: skip
    ap.add_argument("--sample", type=int, default=0, metavar="N",
                    help="a uniform random sample of N of the module's mutants (see --seed), scored with "
                         "its 95 %% Wilson interval: for modules whose every mutant takes hours")
    ap.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    ap.add_argument("--list", action="store_true", help="list the modules and their tests")
    ap.add_argument("--report-only", action="store_true", help="print the score of a finished run")
    a = ap.parse_args(argv)
    if a.list or not a.module:
        for k, (src, tests) in MODULES.items():
            print(f"{k:18s} {src:40s} {' '.join(tests)}")
        return 0
    tests = a.tests or MODULES[a.module][1]
    work = ROOT / ".mutation" / a.module
    if not a.report_only:
        work = prepare(a.module, tests)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # import the mutants, not the tree
        env["NUMBA_CACHE_DIR"] = str(work / ".numba-cache")
        if a.sample:
            a.mutants = sample_mutants(work, env, a.sample, a.seed)
        subprocess.run(
            ["nice", "-n", "19", *MUTMUT_RUN, "run", "--max-children", str(a.max_children), *a.mutants],
            cwd=work,
            env=env,
            check=False,
        )
    res = score(work)
    if a.sample:
        res["sample"] = sample_interval(res, a.sample, a.seed)
    commit_file = work / "commit.txt"  # the commit the copy was taken from (the measured code and tests)
    commit = commit_file.read_text().strip() if commit_file.is_file() else "unknown"
    load = Path("/proc/loadavg").read_text().split()[:3] if Path("/proc/loadavg").is_file() else []
    res = {"module": a.module, "source": MODULES[a.module][0], "tests": tests, "mutants": a.mutants or "all",
           "commit": commit, "loadavg_at_end": load, **res}  # fmt: skip
    (work / "score.json").write_text(json.dumps(res, indent=1))
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
