"""notebooks/stability.py (jupytext percent script) runs from top to bottom without error."""

from __future__ import annotations

from pathlib import Path

import jupytext
import nbclient
import pytest

NOTEBOOK = Path(__file__).resolve().parents[2] / "notebooks" / "stability.py"


@pytest.mark.notebook
def test_stability_notebook_executes(tmp_path):
    notebook = jupytext.read(NOTEBOOK)
    client = nbclient.NotebookClient(
        notebook, timeout=60, kernel_name="python3", resources={"metadata": {"path": tmp_path}}
    )
    client.execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert "default gains: stable kv_min 4.0" in text
    assert "resumed halted True" in text
