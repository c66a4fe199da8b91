"""The runner: flies the tasks of an experiment's plan and collects their rows.

:func:`run_flights` plans the flight table (:mod:`harness.study.plan`), hands the tasks to an
executor (serial, process pool or Dask: :mod:`harness.study.executors`), saves every finished
task in the run directory at once (:mod:`harness.study.rundir`) and returns the flight table
with the result columns. :func:`execute_task` flies one task: typed batch -> plant + law + loop.
"""

from __future__ import annotations

import contextlib
import inspect
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from types import FrameType

import numpy as np
import pandas as pd

from harness.config import Experiment
from harness.config.schema import EXECUTION_SECTIONS
from harness.errors import TransientError
from harness.flight.loop import fly_guided
from harness.study.executors import RunnerError, open_executor
from harness.study.plan import (
    POINTMASS_CHUNK,
    RESULT_COLUMNS,
    FlightBatch,
    Task,
    TaskResult,
    expected_cost,
    plan_tasks,
    schedule_order,
    split_tasks,
)
from harness.study.rundir import (
    RunDir,
    fingerprint,
    normalize_rows,
    plan_record,
    refuse_changed,
    regroup,
)

__all__ = ["RunnerError", "RunTerminated", "execute_task", "failed_result", "run_flights"]

ProgressFn = Callable[..., None]


def failed_result(task: Task, reason: str) -> TaskResult:
    """Every flight of ``task`` failed for ``reason`` (NaN results)."""
    rows = pd.DataFrame({"flight_id": np.asarray(task.flight_ids, dtype=np.int64)})
    for c in RESULT_COLUMNS:
        rows[c] = np.nan
    rows["status"], rows["reason"] = "failed", reason
    return TaskResult(rows, None, pd.DataFrame())


def execute_task(task: Task) -> TaskResult:
    """Fly one task; never raises for a flight's failure (it becomes a failed row)."""
    ids = np.asarray(task.flight_ids)
    try:
        batch = FlightBatch.from_task(task)
        with batch.make_plant() as plant:
            res = fly_guided(
                plant,
                batch.law,
                batch.law_context,
                np.asarray(batch.strategies),
                batch.initial,
                batch.reference_airspeed_mps,
                batch.vehicle.mass_kg,
                batch.loop,
                sensing=batch.make_sensing(),
            )
    except TransientError:  # the machine's problem, not the flights': lost, flown again on a resume
        raise
    except Exception as exc:  # a plant that cannot even start fails its flights, not the sweep
        msg = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
        return failed_result(task, msg)
    rows = res.to_frame().drop(columns=["strategy", "initial_heading_deg"])
    rows.insert(0, "flight_id", ids)
    history = None
    if res.history is not None:
        history = res.history.copy()
        history.insert(0, "flight_id", ids[history.pop("flight").to_numpy()])
    upd = res.updates  # this task's own frame: renumbered in place
    upd.insert(0, "flight_id", ids[upd.pop("flight").to_numpy()])
    budget = res.budget_frame()
    if budget is not None:
        budget.insert(0, "flight_id", ids)
    return TaskResult(rows[["flight_id", *RESULT_COLUMNS]], history, upd, budget)


class RunTerminated(KeyboardInterrupt):
    """SIGTERM during a run: handled like Ctrl-C (finished parts kept, workers stopped)."""


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        raise RunTerminated("SIGTERM")

    try:
        old = signal.signal(signal.SIGTERM, handler)
    except (ValueError, OSError):  # pragma: no cover - embedded interpreters
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextlib.contextmanager
def _jsbsim_log(run_dir: RunDir | None) -> Iterator[None]:
    """JSBSim's console output of this run (and of its local worker processes, which inherit the
    environment) goes to ``<run dir>/jsbsim.log``; without a run directory it is discarded."""
    from harness.plants.jsbsim.console import LOG_ENV

    old = os.environ.get(LOG_ENV)
    if run_dir is not None:
        run_dir.root.mkdir(parents=True, exist_ok=True)
        os.environ[LOG_ENV] = str(run_dir.root.resolve() / "jsbsim.log")
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(LOG_ENV, None)
        else:
            os.environ[LOG_ENV] = old


def _progress_reporter(progress: ProgressFn | None) -> Callable[[int, int, int, float, float], None]:
    """Call ``progress`` with the work figures when it takes them (``work_done``/``work_total``
    keywords, e.g. :class:`~harness.study.progress.Progress`), else with the counts alone."""
    if progress is None:
        return lambda *a: None
    try:
        params = inspect.signature(progress).parameters
    except (TypeError, ValueError):  # pragma: no cover - builtins without a signature
        params = {}  # type: ignore[assignment]
    takes_work = "work_done" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())

    def report(done: int, total: int, failed: int, work_done: float, work_total: float) -> None:
        if takes_work:
            progress(done, total, failed, work_done=work_done, work_total=work_total)
        else:
            progress(done, total, failed)

    return report


def run_flights(
    experiment: Experiment,
    flights: pd.DataFrame,
    *,
    out_dir: str | os.PathLike[str] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: ProgressFn | None = None,
    execute: Callable[[Task], TaskResult] = execute_task,
    max_batch: int = POINTMASS_CHUNK,
    log: Callable[[str], None] | None = None,
    security: object | None = None,
) -> pd.DataFrame:
    """Fly every flight of ``flights`` (from :func:`harness.config.expand_flights`) and
    return the table with :data:`~harness.study.plan.RESULT_COLUMNS` added, in flight_id order.

    ``workers``: None every core, 1 in this process, N processes. ``scheduler``: a Dask
    scheduler address (``tcp://HOST:8786``, ``tls://HOST:8786`` with ``security`` a
    ``distributed.Security``, or None to take the certificates from the Dask configuration) or
    ``"local-cluster"``. With ``out_dir`` every
    finished task is saved at once (see :class:`~harness.study.rundir.RunDir`) and
    ``resume=True`` flies only what a previous, interrupted run of the same experiment did not
    finish. ``progress(done, total, failed, work_done=, work_total=)`` is called as tasks finish
    (work: the cost model's units, :func:`~harness.study.plan.expected_cost`). ``execute`` flies one
    task (module-level, picklable; default :func:`execute_task`). On a resume, saved parts that
    are corrupt or foreign are moved to ``quarantine/`` (one line each to ``log``) and flown
    again. ``df.attrs`` holds ``wall_s`` and ``flights_per_s``.
    """
    t0 = time.perf_counter()
    unsplit = plan_tasks(experiment, flights)
    base = experiment.model_dump(mode="json", exclude=set(EXECUTION_SECTIONS))
    points = experiment.sweep_points()
    run_dir = RunDir(out_dir) if out_dir is not None else None
    fp = fingerprint(base, points, flights)
    stored = None
    if run_dir is not None:
        if resume and run_dir.plan_path.is_file():
            plan = run_dir.read_plan()
            refuse_changed(plan, fp, base, points, len(flights))
            stored = regroup(unsplit, plan["tasks"])
        elif resume and run_dir.existing_parts():
            raise RunnerError(
                f"{run_dir.root}: cannot resume: {len(run_dir.existing_parts())} finished parts but no "
                "plan.json to tell which flights they hold; start again in another --out directory"
            )
        elif run_dir.existing_parts():
            raise RunnerError(
                f"{run_dir.root} already holds a run ({len(run_dir.existing_parts())} finished parts): "
                "continue it with --resume or choose another --out directory"
            )
    total = int(len(flights))
    done = failed = 0
    fresh: dict[int, pd.DataFrame] = {}
    with _sigterm_as_interrupt(), _jsbsim_log(run_dir), open_executor(workers, scheduler, security) as executor:
        tasks = stored if stored is not None else split_tasks(unsplit, executor.parallelism, max_batch=max_batch)
        todo = tasks
        if run_dir is not None:
            run_dir.prepare()
            if stored is None:
                run_dir.write_plan(plan_record(fp, base, points, tasks, len(flights)))
            else:
                run_dir.quarantine_strays(tasks, log)
            todo = []
            for t in tasks:
                saved = run_dir.load_finished(t, log)
                if saved is None:
                    todo.append(t)
                    continue
                fresh[t.flight_ids[0]] = saved
                done += t.n
                failed += int((saved["status"] != "ok").sum())
        resumed = done
        cost = {t.flight_ids[0]: expected_cost(t) for t in tasks}
        work_total = sum(cost.values())
        work_done = work_total - sum(cost[t.flight_ids[0]] for t in todo)
        report = _progress_reporter(progress)
        report(done, total, failed, work_done, work_total)
        with contextlib.closing(executor.run(schedule_order(todo), execute)) as outcomes:
            for out in outcomes:
                task = out.task
                if out.error is None and out.result is not None:
                    if run_dir is not None:
                        run_dir.write_result(task, out.result)
                    rows = normalize_rows(out.result.rows)
                else:  # the executor layer lost the task: failed now, retried by a resume
                    rows = normalize_rows(failed_result(task, out.error or "lost").rows)
                fresh[task.flight_ids[0]] = rows
                done += task.n
                failed += int((rows["status"] != "ok").sum())
                work_done += cost[task.flight_ids[0]]
                report(done, total, failed, work_done, work_total)
        executor_name = executor.name
        parallelism = executor.parallelism
    parts = [fresh[k] for k in sorted(fresh)]
    res = (
        pd.concat(parts, ignore_index=True)
        if parts
        else normalize_rows(pd.DataFrame(columns=["flight_id", *RESULT_COLUMNS]))
    )
    out_df = flights.merge(res, on="flight_id", how="left", validate="one_to_one")
    out_df = out_df.sort_values("flight_id", kind="stable").reset_index(drop=True)
    wall = time.perf_counter() - t0
    flown = done - resumed
    out_df.attrs.update(
        wall_s=wall,
        flights_flown=flown,
        flights_resumed=resumed,
        flights_per_s=(flown / wall) if wall > 0 else float("nan"),
        n_tasks=len(tasks),
        executor=executor_name,
        parallelism=parallelism,
    )
    return out_df
