"""The generated controllers in the loop (issue 10 §3): the carry task run by the code
``eventplan codegen`` prints (the continuous law, the common reference and the supervisor
that decides the events) gives the reference run's events and tool trajectories."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import codegen.c_printer
from eventplan.controller import law
from eventplan.controller.generated import GeneratedPipeline, GeneratedSupervisor
from eventplan.experiment.blocks import Block
from eventplan.experiment.runner import (
    CodeKind,
    ControllerKind,
    RunConfig,
    RunStatus,
    run_task,
)
from eventplan.experiment.scenarios import SCENARIOS
from eventplan.task import load_task
from petrikit.supervisor import initial_state, startable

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
def test_the_generated_controller_repeats_the_reference_run(reference, code, monkeypatch):
    """The same events (time, transition, arms, the marking after it) as the reference run,
    each one fired by the generated supervisor, and tool points within 1e-9 m."""
    fired = []
    generated_complete = GeneratedSupervisor.complete

    def counted(self, net, state, transition):
        fired.append((self.target, transition))
        return generated_complete(self, net, state, transition)

    monkeypatch.setattr(GeneratedSupervisor, "complete", counted)
    run = _run(code)
    assert run.success and run.code is code
    assert list(run.events) == list(reference.events)
    target = "c" if code is CodeKind.GENERATED_C else "python"
    assert fired == [(target, e["transition"]) for e in reference.events]
    assert _largest_tool_difference(run, reference) <= 1e-9


@pytest.mark.sim
@pytest.mark.cc
def test_the_generated_supervisor_decides_which_events_start(monkeypatch):
    """Generated C whose t1 also asks for a token on P4 (empty at M0): petrikit would start
    t1 at once, the broken generated supervisor starts nothing, so the run deadlocks."""
    task = load_task("carry")
    net = task.net
    t1 = net.transition_index("t1")
    assert t1 in startable(net, initial_state(net))
    printed = codegen.c_printer.print_c

    def broken(model):
        sources = printed(model)
        row = "    {1u, 0u, 1u, 0u, 0u, 0u, 0u, 0u, 0u, 0u}, /* t1 */"  # N- of t1
        assert sources.source.count(row) == 1
        return dataclasses.replace(sources, source=sources.source.replace(
            row, row.replace("{1u, 0u, 1u, 0u", "{1u, 0u, 1u, 1u")))

    monkeypatch.setattr(codegen.c_printer, "print_c", broken)
    run = run_task(task, RunConfig(code=CodeKind.GENERATED_C, workpieces=1, max_time_s=1.0))
    assert run.status is RunStatus.DEADLOCK and run.events == ()


@pytest.mark.sim
@pytest.mark.cc
@pytest.mark.slow
def test_a_synchronised_block_and_the_time_law_too(monkeypatch):
    """The common reference under a block (computed by the generated ``<prefix>_advance``
    and ``<prefix>_follow``, then a given reference and the follower's offset for the
    generated step), and eq. 5, each against the reference code over the first 12 s."""
    calls = {"advance": 0}
    generated_advance = GeneratedPipeline.advance

    def counted(self, *args):
        calls["advance"] += 1
        return generated_advance(self, *args)

    monkeypatch.setattr(GeneratedPipeline, "advance", counted)
    led = {"cycles": 0}
    generated_follow = GeneratedPipeline.follow

    def following(self, *args):
        out = generated_follow(self, *args)
        led["cycles"] += out.leader is not None
        return out

    monkeypatch.setattr(GeneratedPipeline, "follow", following)
    block = (Block(2, "forearm", 2.0, 1.0, during="t3"),)
    for controller, blocks in ((ControllerKind.EVENT, block), (ControllerKind.TIME, ())):
        ref = _run(CodeKind.REFERENCE, controller, blocks, max_time_s=12.0)
        gen = _run(CodeKind.GENERATED_C, controller, blocks, max_time_s=12.0)
        assert [e["transition"] for e in gen.events] == [e["transition"] for e in ref.events]
        assert _largest_tool_difference(gen, ref) <= 1e-9, controller
        if controller is ControllerKind.EVENT:
            # every cycle of the synchronised t3 (from about 6 s on) ran the generated advance
            assert calls["advance"] > 1000
            # and under the block the generated follow rule led (the offset in the steps)
            assert led["cycles"] > 100


@pytest.mark.sim
@pytest.mark.cc
@pytest.mark.slow
def test_block_free_with_the_bound_on_the_velocity_reference(monkeypatch):
    """block-free (two workpieces, ``make demo``'s run): arm 1, pushed off t1's path and let
    go, returns under the bound on its velocity reference; the generated C prints the bound,
    so its run gives the reference's events and tool points within 1e-9 m (without the bound
    in the generated step the arm returns faster and the runs part by centimetres)."""
    active = {"cycles": 0}
    bounded_reference = law.bounded_velocity_reference

    def counted(*args):
        out = bounded_reference(*args)
        active["cycles"] += out is not None
        return out

    monkeypatch.setattr(law, "bounded_velocity_reference", counted)
    blocks = SCENARIOS["block-free"].blocks
    config = RunConfig(workpieces=2, blocks=blocks)
    ref = run_task(load_task("carry"), config)
    assert active["cycles"] > 100  # the reference's bound acted (after the release)
    gen = run_task(load_task("carry"), dataclasses.replace(config, code=CodeKind.GENERATED_C))
    assert gen.status is ref.status and gen.code is CodeKind.GENERATED_C
    assert list(gen.events) == list(ref.events)
    assert _largest_tool_difference(gen, ref) <= 1e-9


@pytest.mark.sim
def test_the_trace_holds_the_tool_points(reference):
    assert np.all(np.isfinite(reference.trace["tool1_x"]))
    start = np.array([reference.trace[k][0] for k in TOOL_KEYS[:3]])
    assert 0.2 < float(np.linalg.norm(start)) < 1.2  # arm 1's tool, near its base
