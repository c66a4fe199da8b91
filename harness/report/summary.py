"""Benefits of the strategies over the reference, from the table of flights.

The paper's performance measure of a strategy i is P̄ⁱ, the mean over the initial headings of the
mean power of each flight; its relative benefit is B_i = 100·(P̄⁰ − P̄ⁱ)/P̄⁰ (%), with P̄⁰ the
reference strategy's measure in the same model, variant and sweep point.

Uncertainty: a paired 95 % t interval over the initial headings (the paired unit: the reference and
the strategy flown from the same heading) of the ratio estimator B, linearized (delta method): with
R = P̄ⁱ/P̄⁰, the per-heading influence z_h = −100·(Pⁱ_h − R·P⁰_h)/P̄⁰ has mean 0 and
B ± t_{0.975, n−1}·std(z)/√n is the interval (:func:`benefit_interval`). It is deterministic (no
resampling) and shrinks like 1/√n with more headings. The headings are a grid, not a random sample:
the interval says how well the heading average is pinned down by the headings flown.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pandas as pd

from harness.names import REFERENCE

#: Result measures, each with the name of its benefit column (when the column is present).
MEASURES: tuple[tuple[str, str], ...] = (
    ("mean_power_w", "benefit_pct"),
    ("energy_corrected_mean_power_w", "energy_corrected_benefit_pct"),
    ("shaft_mean_power_w", "shaft_benefit_pct"),
)
HEADING = "initial_heading_deg"
START_PHASE = "start_phase"


def pair_unit(frame: pd.DataFrame) -> list[str]:
    """The paired unit of the benefit (what a strategy and its reference share): the initial
    heading, and the start phase when the run has ``evaluation.start_phases`` > 1."""
    return [HEADING, START_PHASE] if START_PHASE in frame.columns else [HEADING]
#: Two-sided level of the confidence intervals.
CI_LEVEL = 0.95


def t_quantile(n: int, level: float = CI_LEVEL) -> float:
    """Two-sided Student-t quantile t_{(1+level)/2, n−1} (NaN for n < 2)."""
    if n < 2:
        return np.nan
    from scipy.special import stdtrit  # noqa: PLC0415  (lighter than scipy.stats)

    return float(stdtrit(n - 1, 0.5 + level / 2.0))


def benefit_influence(strategy_w: npt.ArrayLike, reference_w: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Per-heading influence z_h [points] of the benefit B = 100·(1 − mean(Pⁱ)/mean(P⁰)):
    z_h = −100·(Pⁱ_h − R·P⁰_h)/mean(P⁰), R = mean(Pⁱ)/mean(P⁰); mean(z) = 0 and
    std(z)/√n is the delta-method standard error of B. Inputs: paired powers [W]."""
    pi = np.asarray(strategy_w, float)
    p0 = np.asarray(reference_w, float)
    m0 = float(p0.mean())
    r = float(pi.mean()) / m0
    return np.asarray(-100.0 * (pi - r * p0) / m0, dtype=np.float64)


def interval(estimate: float, influence: npt.ArrayLike, level: float = CI_LEVEL) -> tuple[float, float]:
    """(low, high) of ``estimate`` ± t·std(influence, ddof 1)/√n; NaN with fewer than 2 values."""
    z = np.asarray(influence, float)
    z = z[np.isfinite(z)]
    n = len(z)
    if n < 2 or not np.isfinite(estimate):
        return np.nan, np.nan
    half = t_quantile(n, level) * float(z.std(ddof=1)) / np.sqrt(n)
    return estimate - half, estimate + half


def benefit_interval(
    strategy_w: npt.ArrayLike, reference_w: npt.ArrayLike, level: float = CI_LEVEL
) -> tuple[float, float, float]:
    """(B, low, high) in % of the paired powers [W] of one strategy and its reference."""
    pi = np.asarray(strategy_w, float)
    p0 = np.asarray(reference_w, float)
    if len(pi) == 0:
        return np.nan, np.nan, np.nan
    b = 100.0 * (float(p0.mean()) - float(pi.mean())) / float(p0.mean())
    lo, hi = interval(b, benefit_influence(pi, p0), level)
    return b, lo, hi


def paired_values(strategy: pd.Series, reference: pd.Series) -> tuple[pd.Series, pd.Series]:
    """Two heading-indexed series restricted to the headings where both are finite."""
    common = strategy.index.intersection(reference.index)
    s = strategy.loc[common]
    r = reference.loc[common]
    both = np.isfinite(s.to_numpy(float)) & np.isfinite(r.to_numpy(float))
    return s[both], r[both]


def _by_heading(frame: pd.DataFrame, column: str) -> pd.Series:
    """Values of ``column`` of the ok flights, indexed by initial heading (finite values only)."""
    ok = frame[(frame["status"] == "ok") & np.isfinite(frame[column].astype(float))]
    return ok.groupby(pair_unit(frame), sort=True)[column].mean()


def summarize(flights: pd.DataFrame, sweep_paths: list[str]) -> pd.DataFrame:
    """One row per model × variant × sweep point × strategy.

    Input: the :func:`harness.config.expand_flights` table with the runner's result columns
    ``mean_power_w`` (NaN for a failed flight), ``energy_corrected_mean_power_w``,
    ``shaft_mean_power_w`` (optional), ``status`` ("ok" | "failed") and ``reason``.

    Output columns: ``model``, ``variant``, ``sweep_point``, one per swept path, ``law`` (when the
    flights have it), ``strategy``,
    ``mean_power_w``, ``benefit_pct``, ``energy_corrected_mean_power_w``,
    ``energy_corrected_benefit_pct``, ``n_flights``, ``n_failed``, then ``n_paired``,
    ``shaft_mean_power_w`` and ``shaft_benefit_pct`` (when the shaft column is given), then
    ``benefit_ci_low_pct`` and ``benefit_ci_high_pct``: the paired 95 % interval of
    ``benefit_pct`` over the headings (module doc; NaN with fewer than 2 paired headings, [0, 0]
    for the reference).

    - ``mean_power_w`` (and the other ``*_w`` columns) is the mean over the *ok* flights of the
      group, i.e. over the headings that strategy completed.
    - ``benefit_pct`` = 100·(P̄⁰ − P̄ⁱ)/P̄⁰ with both means taken **pairwise-complete**: over the
      initial headings where the reference *and* the strategy are ok (and the measure is finite),
      so a heading lost by one strategy does not bias the comparison. ``n_paired`` counts those
      headings (for the paper's measure); the benefit is NaN when there are none. The reference's
      own benefit is 0 (NaN if it has no ok flight).
    - ``n_flights`` counts the flights of the group, ``n_failed`` those whose status is not "ok".

    Rows come in flight order (model/variant, sweep point, strategy).
    """
    flights = flights.sort_values("flight_id", kind="stable") if "flight_id" in flights else flights
    measures = [(m, b) for m, b in MEASURES if m in flights.columns]
    if len(flights) and pair_unit(flights) == [HEADING]:
        rows = _rows_by_arrays(flights, sweep_paths, measures)
    else:
        rows = _rows_by_groupby(flights, sweep_paths, measures)
    order = ["model", "variant", "sweep_point", *sweep_paths, *(["law"] if "law" in flights else []), "strategy"]
    order += ["mean_power_w", "benefit_pct", "energy_corrected_mean_power_w", "energy_corrected_benefit_pct"]
    order += ["n_flights", "n_failed", "n_paired"]
    if "shaft_mean_power_w" in flights.columns:
        order += ["shaft_mean_power_w", "shaft_benefit_pct"]
    order += ["benefit_ci_low_pct", "benefit_ci_high_pct"]
    out = pd.DataFrame(rows)
    if out.empty:
        return pd.DataFrame(columns=order)
    for col in order:
        if col not in out:
            out[col] = np.nan
    return out[order].reset_index(drop=True)


def _rows_by_groupby(
    flights: pd.DataFrame, sweep_paths: list[str], measures: list[tuple[str, str]]
) -> list[dict[str, object]]:
    """The rows of :func:`summarize` by pandas groups (any paired unit; the reference arithmetic)."""
    rows: list[dict[str, object]] = []
    for (model, variant, point), group in flights.groupby(
        ["model", "variant", "sweep_point"], sort=False, dropna=False
    ):
        reference = group[group["strategy"] == REFERENCE]
        ref_series = {m: _by_heading(reference, m) for m, _ in measures}
        for strategy, s in group.groupby("strategy", sort=False):
            ok = s["status"] == "ok"
            row: dict[str, object] = {"model": model, "variant": variant, "sweep_point": point}
            for p in sweep_paths:
                row[p] = s[p].iloc[0]
            if "law" in s:
                row["law"] = s["law"].iloc[0]
            row["strategy"] = strategy
            values: dict[str, _MeasureValues] = {}
            for m, _ in measures:
                pair = None
                if strategy != REFERENCE:
                    si, s0 = paired_values(_by_heading(s, m), ref_series[m])
                    pair = (si.to_numpy(float), s0.to_numpy(float))
                mean = float(s.loc[ok, m].astype(float).mean()) if ok.any() else np.nan
                values[m] = (mean, int(ref_series[m].size), pair)
            _fill_measures(row, measures, values)
            row["n_flights"] = int(len(s))
            row["n_failed"] = int((~ok).sum())
            rows.append(row)
    return rows


#: Per measure of one summary row: the mean over the ok flights, the number of the reference's
#: usable flights, and (for a strategy other than the reference) its and the reference's values
#: on the paired headings, heading by heading.
_MeasureValues = tuple[float, int, tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None]


def _fill_measures(row: dict[str, object], measures: list[tuple[str, str]], values: dict[str, _MeasureValues]) -> None:
    """The per-measure columns of one summary row, whichever path grouped the flights: each
    measure's mean and benefit (the reference's own benefit is 0, NaN without usable flights), and
    ``n_paired`` and the 95 % interval of the paper's measure."""
    n_paired = 0
    lo = hi = np.nan
    for m, b in measures:
        mean, n_ref, pair = values[m]
        row[m] = mean
        if pair is None:
            n = n_ref
            benefit = 0.0 if n else np.nan
            if m == "mean_power_w" and n:
                lo = hi = 0.0
        else:
            n = len(pair[0])
            benefit, b_lo, b_hi = benefit_interval(*pair)
            if m == "mean_power_w":
                lo, hi = b_lo, b_hi
        row[b] = benefit
        if m == "mean_power_w":
            n_paired = n
    row["n_paired"] = n_paired
    row["benefit_ci_low_pct"] = lo
    row["benefit_ci_high_pct"] = hi


def _mean_skipna(values: npt.NDArray[np.float64]) -> float:
    """``pd.Series(values).mean()`` bitwise (NaN skipped: filled with 0 in the sum, not counted)."""
    nan = np.isnan(values)
    count = values.size - int(nan.sum())
    if count == 0:
        return np.nan
    if nan.any():
        values = np.where(nan, 0.0, values)
    return float(values.sum() / np.float64(count))


def _rows_by_arrays(
    flights: pd.DataFrame, sweep_paths: list[str], measures: list[tuple[str, str]]
) -> list[dict[str, object]]:
    """The rows of :func:`summarize` on numpy arrays, bitwise what :func:`_rows_by_groupby` gives
    when the paired unit is the initial heading alone (one flight per heading and strategy in a
    group; otherwise it falls back to the groups), in a fraction of its time (no pandas object
    per group)."""
    codes = flights.groupby(["model", "variant", "sweep_point"], sort=False, dropna=False).ngroup().to_numpy()
    order = np.argsort(codes, kind="stable")
    bounds = np.flatnonzero(np.diff(codes[order])) + 1
    col = {c: flights[c].to_numpy() for c in ["model", "variant", "sweep_point", "strategy", *sweep_paths]}
    law = flights["law"].to_numpy() if "law" in flights else None
    ok_all = (flights["status"] == "ok").to_numpy()
    heading = flights[HEADING].to_numpy(float)
    value = {m: flights[m].astype(float).to_numpy() for m, _ in measures}
    usable = {m: ok_all & np.isfinite(value[m]) & ~np.isnan(heading) for m, _ in measures}

    def by_heading(
        idx: npt.NDArray[np.intp], m: str
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None:
        """(sorted headings, values + 0.0) of the usable flights (a one-value group mean is 0.0 + v),
        None if a heading repeats."""
        i = idx[usable[m][idx]]
        h = heading[i]
        o = np.argsort(h, kind="stable")
        h = h[o]
        if h.size > 1 and not np.all(h[1:] != h[:-1]):
            return None
        return h, 0.0 + value[m][i][o]

    rows: list[dict[str, object]] = []
    for g in np.split(order, bounds):
        strat = col["strategy"][g]
        ref_idx = g[strat == REFERENCE]
        ref = {m: by_heading(ref_idx, m) for m, _ in measures}
        if any(r is None for r in ref.values()):
            return _rows_by_groupby(flights, sweep_paths, measures)
        first = g[0]
        for strategy in pd.unique(strat):
            idx = g[strat == strategy]
            ok = ok_all[idx]
            row: dict[str, object] = {"model": col["model"][first], "variant": col["variant"][first],
                                      "sweep_point": col["sweep_point"][first]}  # fmt: skip
            for p in sweep_paths:
                row[p] = col[p][idx[0]]
            if law is not None:
                row["law"] = law[idx[0]]
            row["strategy"] = strategy
            values: dict[str, _MeasureValues] = {}
            for m, _ in measures:
                h0, p0 = ref[m]  # type: ignore[misc]
                pair = None
                if strategy != REFERENCE:
                    mine = by_heading(idx, m)
                    if mine is None:
                        return _rows_by_groupby(flights, sweep_paths, measures)
                    _, i_s, i_r = np.intersect1d(mine[0], h0, assume_unique=True, return_indices=True)
                    pair = (mine[1][i_s], p0[i_r])
                mean = _mean_skipna(value[m][idx[ok]]) if ok.any() else np.nan
                values[m] = (mean, int(h0.size), pair)
            _fill_measures(row, measures, values)
            row["n_flights"] = int(len(idx))
            row["n_failed"] = int((~ok).sum())
            rows.append(row)
    return rows
