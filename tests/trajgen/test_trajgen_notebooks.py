"""The trajgen notebooks (jupytext percent scripts) execute and compute what they claim.

Each notebook is run with one probe cell appended, which prints as JSON what the notebook
left in its variables; the tests assert on those values (an error in any cell makes
nbclient raise, which fails the test too).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("trajgen_*.py"))
MARK = "NOTEBOOK-PROBE "


def run_notebook(path: Path, probe: str, workdir: Path) -> dict:
    """Execute the notebook at ``path`` plus a cell printing ``json.dumps(probe)``."""
    import jupytext
    import nbformat
    from nbclient import NotebookClient

    notebook = jupytext.read(path)
    notebook.cells.append(nbformat.v4.new_code_cell(
        f"import json as _json\nprint({MARK!r} + _json.dumps({probe}))"))
    NotebookClient(notebook, timeout=120, kernel_name="python3",
                   resources={"metadata": {"path": str(workdir)}}).execute()
    text = "".join(o.get("text", "") for o in notebook.cells[-1].get("outputs", [])
                   if o.get("output_type") == "stream")
    assert MARK in text, f"the probe printed nothing: {text!r}"
    return json.loads(text.split(MARK, 1)[1])


def test_there_are_notebooks():
    assert {p.name for p in NOTEBOOKS} >= {"trajgen_derivation.py", "trajgen_profiles.py",
                                           "trajgen_casadi.py"}


@pytest.mark.notebook
def test_derivation_notebook_matches_the_planner(tmp_path):
    out = run_notebook(ROOT / "notebooks" / "trajgen_derivation.py", '{"worst": worst}',
                       tmp_path)
    assert out["worst"] < 1e-12   # symbolic arcs = numeric planner, over 200 random limits


@pytest.mark.notebook
def test_profiles_notebook_shows_the_log_divergence_and_the_jerk_start(tmp_path):
    probe = ('{"steps": [float(x) for x in np.diff(durations)], '
             '"deltas": [float(x) for x in deltas], "u_max": lim[3], "r": jp.arc_lengths[0], '
             '"s": [float(x) for x in c["s"][1:60]], "w": [float(x) for x in c["w"][1:60]], '
             '"jerk_duration_s": jp.duration_s}')
    out = run_notebook(ROOT / "notebooks" / "trajgen_profiles.py", probe, tmp_path)
    # every decade of delta adds 2 ln 10 / sqrt(u_max) once delta is inside arc 1
    expected = 2 * math.log(10) / math.sqrt(out["u_max"])
    assert out["steps"] == pytest.approx([expected] * (len(out["deltas"]) - 1), rel=1e-9)
    # on the first arc (constant jerk from rest) w grows like s^(4/3); the duration is finite
    import numpy as np

    s, w = np.array(out["s"]), np.array(out["w"])
    first = s < out["r"]
    assert first.sum() >= 3
    slope = np.polyfit(np.log(s[first]), np.log(w[first]), 1)[0]
    assert slope == pytest.approx(4 / 3, rel=1e-6)
    assert math.isfinite(out["jerk_duration_s"]) and out["jerk_duration_s"] > 0


@pytest.mark.notebook
def test_casadi_notebook_converges_to_the_closed_form(tmp_path):
    probe = ('{"grid_dev": table_grid.column("switch_dev").tolist(), '
             '"grid_h": table_grid.column("h").tolist(), '
             '"eps_dev": table_eps.column("switch_dev_pure").tolist(), '
             '"w0_dev": table_w0.column("switch_dev_pure").tolist(), "length_m": lim[0]}')
    out = run_notebook(ROOT / "notebooks" / "trajgen_casadi.py", probe, tmp_path)
    # switching points within a grid step once the grid resolves the arcs (N >= 50; at
    # N = 25 the step, 0.4 m, is wider than the shortest arc), and closer as N grows
    pairs = list(zip(out["grid_dev"], out["grid_h"], strict=True))[1:]
    assert all(dev < h for dev, h in pairs)
    assert out["grid_dev"][-1] < out["grid_dev"][1] / 10
    # the cost regularisation leaves the pure profile's switching points (within a step)
    step = out["length_m"] / 400
    assert all(dev < step for dev in out["eps_dev"])
    # and w0 -> 0 converges to them
    assert out["w0_dev"][-1] < step and out["w0_dev"][-1] <= out["w0_dev"][0]
