"""The generated controllers in the loop (issue 10 §3): the carry task run by the code
``eventplan codegen`` prints gives the reference controller's events and tool trajectories."""

from __future__ import annotations

import numpy as np
import pytest

from eventplan.controller.generated import GeneratedPipeline
from eventplan.experiment.blocks import Block
from eventplan.experiment.runner import CodeKind, ControllerKind, RunConfig, run_task
from eventplan.task import load_task

TOOL_KEYS = ("tool1_x", "tool1_y", "tool1_z", "tool2_x", "tool2_y", "tool2_z")


def _run(code: CodeKind, controller: ControllerKind = ControllerKind.EVENT,
         blocks: tuple[Block, ...] = (), max_time_s: float = 300.0):
    return run_task(load_task("carry"), RunConfig(controller=controller, code=code,
                                                  workpieces=1, blocks=blocks,
                                                  max_time_s=max_time_s))


def _largest_tool_difference(a, b) -> float:
    assert len(a.trace["t_s"]) == len(b.trace["t_s"])
    return max(float(np.max(np.abs(a.trace[k] - b.trace[k]))) for k in TOOL_KEYS)


@pytest.fixture(scope="module")
def reference():
    return _run(CodeKind.REFERENCE)


@pytest.mark.sim
@pytest.mark.cc
@pytest.mark.slow
@pytest.mark.parametrize("code", [CodeKind.GENERATED_C, CodeKind.GENERATED_PYTHON])
def test_the_generated_controller_repeats_the_reference_run(reference, code):
    run = _run(code)
    assert run.success and run.code is code
    assert [(e["t_s"], e["transition"]) for e in run.events] == \
        [(e["t_s"], e["transition"]) for e in reference.events]
    assert _largest_tool_difference(run, reference) <= 1e-9


@pytest.mark.sim
@pytest.mark.cc
@pytest.mark.slow
def test_a_synchronised_block_and_the_time_law_too(monkeypatch):
    """The common reference under a block (computed by the generated ``<prefix>_advance``,
    then a given reference for the generated step), and eq. 5, each against the reference
    code over the first 12 s."""
    calls = {"advance": 0}
    generated_advance = GeneratedPipeline.advance

    def counted(self, *args):
        calls["advance"] += 1
        return generated_advance(self, *args)

    monkeypatch.setattr(GeneratedPipeline, "advance", counted)
    block = (Block(2, "forearm", 2.0, 1.0, during="t3"),)
    for controller, blocks in ((ControllerKind.EVENT, block), (ControllerKind.TIME, ())):
        ref = _run(CodeKind.REFERENCE, controller, blocks, max_time_s=12.0)
        gen = _run(CodeKind.GENERATED_C, controller, blocks, max_time_s=12.0)
        assert [e["transition"] for e in gen.events] == [e["transition"] for e in ref.events]
        assert _largest_tool_difference(gen, ref) <= 1e-9, controller
        if controller is ControllerKind.EVENT:
            # every cycle of the synchronised t3 (from about 6 s on) ran the generated advance
            assert calls["advance"] > 1000


@pytest.mark.sim
def test_the_trace_holds_the_tool_points(reference):
    assert np.all(np.isfinite(reference.trace["tool1_x"]))
    start = np.array([reference.trace[k][0] for k in TOOL_KEYS[:3]])
    assert 0.2 < float(np.linalg.norm(start)) < 1.2  # arm 1's tool, near its base
