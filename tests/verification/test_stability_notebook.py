"""notebooks/stability.py (jupytext percent script) runs and computes the documented verdicts.

The notebook is run with a probe cell appended that prints, as JSON, what its variables
hold; the test asserts on those values (an error in any cell makes nbclient raise).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tests.trajgen.test_trajgen_notebooks import run_notebook

NOTEBOOK = Path(__file__).resolve().parents[2] / "notebooks" / "stability.py"


@pytest.mark.notebook
def test_stability_notebook_computes_the_verdicts(tmp_path):
    probe = ('{"event_status": str(event.status), "kv_min": event.kv_min, '
             '"sync_status": str(sync.status), "halted": sync.halted, '
             '"u_max": profile.u_max, "slack": sync.max_slack, "slack_bound": sync.slack_bound, '
             '"force_event": float(event_based.force_n), "bound": event_based.force_bound_n, '
             '"force_time_max": float(np.max(time_based.force_n))}')
    out = run_notebook(NOTEBOOK, probe, tmp_path)
    assert out["event_status"] == "stable"   # the default gains
    assert out["kv_min"] == pytest.approx(math.sqrt(out["u_max"])) == pytest.approx(4.0)
    assert out["sync_status"] == "resumed" and out["halted"] is True
    assert out["slack"] <= out["slack_bound"]
    # the blocked arm: bounded under eq. 6-7, far larger under eq. 5 after 2 s held
    assert out["force_event"] <= out["bound"] < out["force_time_max"]
