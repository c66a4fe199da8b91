"""The quick start, end to end, with the real runner (skipped until harness.runner exists)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("harness.runner")

ROOT = Path(__file__).resolve().parents[1]


def harness(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "harness.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
        timeout=900,
    )


def test_quickstart_end_to_end(tmp_path):
    out = tmp_path / "qs"
    proc = harness("run", str(ROOT / "experiments" / "quickstart.yaml"), "--out", str(out), "--no-progress",
                   cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert str(out) in proc.stdout
    for name in ("experiment.yaml", "manifest.json", "flights.parquet", "summary.csv",
                 "benefit_vs_wind.wavenumber_rad_per_m.png"):  # fmt: skip
        assert (out / name).is_file(), name
    flights = pd.read_parquet(out / "flights.parquet")
    assert len(flights) == 3 * 4 * 12
    for col in ("mean_power_w", "energy_corrected_mean_power_w", "shaft_mean_power_w", "status", "reason"):
        assert col in flights
    assert (flights.status == "ok").all(), flights[flights.status != "ok"].reason.unique()
    summary = pd.read_csv(out / "summary.csv")
    assert len(summary) == 3 * 4
    assert (summary[summary.strategy == "reference"].benefit_pct == 0).all()
    assert np.isfinite(summary.benefit_pct).all() and (summary.mean_power_w > 0).all()
    m = json.loads((out / "manifest.json").read_text())
    assert m["status"] == "complete" and m["n_failed"] == 0


def test_constant_wind_gives_zero_benefit(tmp_path):
    text = (ROOT / "experiments" / "paper-constant-wind.yaml").read_text()
    text = text.replace("updates: 50", "updates: 10").replace("step: 5}", "step: 90}")
    f = tmp_path / "cw.yaml"
    f.write_text(text)
    proc = harness("run", str(f), "--out", str(tmp_path / "cw"), "--no-progress", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    summary = pd.read_csv(tmp_path / "cw" / "summary.csv")
    assert summary.benefit_pct.to_numpy() == pytest.approx(0.0, abs=1e-6)
