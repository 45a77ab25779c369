"""The profile benchmark runs end to end and reports every row and target it promises.

Whether the targets are met is the benchmark's to say (a table and a verdict per target), not
a timed unit test's: on a shared 2-core machine the same code measured planning at 3-6 us."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
@pytest.mark.casadi
def test_benchmark_runs_and_reports_targets():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_profile.py"),
                          "--json", "--points", "20000"], capture_output=True, text=True,
                         check=True, timeout=300)
    report = json.loads(out.stdout)
    times = report["seconds_per_call"]
    for key in ("plan_profile (w0)", "plan_jerk_limited", "state_at (one s)",
                "CasADi/ipopt solve (N = 200)", "ruckig calculate (j = u v)"):
        assert times[key] > 0.0
    targets = report["targets_met"]
    assert set(targets) == {"planning under 5 us", "evaluation over 1e7 points/s"}
    for name, target in targets.items():
        # each target with its measured figure, its threshold and a verdict that agrees
        assert isinstance(target["met"], bool) and target["measured"] > 0.0, name
        below = target["measured"] < target["threshold"]
        assert target["met"] == (below if name.startswith("planning") else not below), name
    assert report["ratios"]["CasADi solve / plan_profile"] > 100.0
    checks = report["checks"]
    assert abs(checks["jerk_duration_s"] - checks["ruckig_duration_s"]) < 1e-6
