"""The common reference of a synchronised step in the generated code (SPEC §2.4, issue 10 §1).

``<prefix>_advance`` and ``<prefix>_group_reference`` against
:func:`eventplan.controller.sync.advance` and :meth:`GroupReference.reference`: the generated
C and the generated Python agree bit for bit on every field of the group state and on every
arm's reference; each agrees with the reference to 1e-12 relative in the max norm with a
floor of 1 (``|x - x_ref|_inf <= 1e-12 max(|x_ref|_inf, 1)``), and the cap's decision and the
pacer are the same. The inputs: the carry task's limits, gains and bias, one or two arms of
either sign, group states anywhere on (and a little past) the common scale, and measured
progress with one arm blocked, pushed back, ahead, at the edge of the lead, or all free.
"""

from __future__ import annotations

import math
import struct
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from codegen.controller_c import print_controller_c
from codegen.controller_model import group_data
from codegen.controller_program import (
    FLAG_BAD_INPUT,
    FLAG_NONFINITE,
    Assign,
    For,
    If,
    Stmt,
    step_program,
)
from codegen.controller_py import print_controller_python
from codegen.errors import CodegenError
from eventplan.controller.back_to_back import RELATIVE_TOLERANCE
from eventplan.controller.generated import (
    GeneratedController,
    GeneratedPipeline,
    GroupState,
    sync_group_data,
)
from eventplan.controller.sync import SYNC_LEAD_M, GroupReference, advance
from eventplan.experiment.world_setup import world_config
from eventplan.task import load_task
from trajgen.profile import plan_profile
from trajgen.sync import action_set
from verification.sim.scenarios import controller_model

pytestmark = pytest.mark.cc

DT_S = 1e-3
_ROWS = tuple(load_task("carry").events.values())
_SCENARIOS = ("free", "blocked", "pushed back", "ahead", "at the lead", "anywhere")


@pytest.fixture(scope="module")
def arms():
    task = load_task("carry")
    config = world_config(task)
    return [controller_model(config, i) for i in range(2)], [arm.name for arm in task.arms]


@pytest.fixture(scope="module")
def controllers(arms, tmp_path_factory):
    models, names = arms
    folder = tmp_path_factory.mktemp("sync")
    return (GeneratedController(models, names, "c", folder),
            GeneratedController(models, names, "python", folder))


class _Case(tuple):
    """(row, group, progress, rates), with a short repr for hypothesis' reports."""

    def __repr__(self) -> str:
        row, group, progress, rates = self
        return (f"<case {row.limits}, ratios {group.action.ratios}, c {group.c!r}, "
                f"c_dot {group.c_dot!r}, progress {progress.tolist()}, rates {rates.tolist()}>")


@st.composite
def cases(draw: st.DrawFn) -> _Case:
    """A group state and measured progress of one synchronised cycle."""
    row = draw(st.sampled_from(_ROWS))
    n = draw(st.integers(1, 2))
    lengths = [draw(st.floats(0.02, 0.8)) * draw(st.sampled_from([1.0, -1.0])) for _ in range(n)]
    action = action_set(lengths, name="T")
    lim = row.limits
    profile = plan_profile(action.l_max, lim.v_max, lim.a_max, lim.u_max)
    c = draw(st.floats(-0.01, action.l_max + 0.01))
    c_dot = draw(st.floats(-1.2 * lim.v_max, 1.2 * lim.v_max))
    group = GroupReference(action=action, profile=profile, c=c, c_dot=c_dot, c_ddot=0.0,
                           capped=False)
    scenario = draw(st.sampled_from(_SCENARIOS))
    ahead = st.floats(0.002, 0.1)
    scaled = [c + draw(ahead) for _ in range(n)]
    slow = draw(st.integers(0, n - 1))
    rates = [draw(st.floats(-1.5 * lim.v_max, 1.5 * lim.v_max)) for _ in range(n)]
    if scenario == "blocked":
        scaled[slow] = c - draw(st.floats(0.0, 0.02))
        rates[slow] = draw(st.sampled_from([0.0, 1e-6, -1e-6]))
    elif scenario == "pushed back":
        scaled[slow] = c - draw(st.floats(0.005, 0.1))
        rates[slow] = -abs(rates[slow])
    elif scenario == "ahead":
        scaled[slow] = c + draw(st.floats(0.1, 0.5))
    elif scenario == "at the lead":
        scaled[slow] = c - SYNC_LEAD_M + draw(st.floats(-1e-5, 1e-5))
    elif scenario == "anywhere":
        scaled = [draw(st.floats(-0.05, action.l_max + 0.05)) for _ in range(n)]
    progress = np.array([x * k for x, k in zip(scaled, action.ratios, strict=True)])
    return _Case((row, group, progress, np.array(rates)))


def _state(group: GroupReference) -> GroupState:
    ref = group.pacer_reference
    return GroupState(c=group.c, c_dot=group.c_dot, c_ddot=group.c_ddot, capped=group.capped,
                      pacer=-1 if group.pacer is None else group.pacer,
                      pacer_reference=(0.0, 0.0, 0.0) if ref is None else (ref.s, ref.v, ref.a))


def _bits(values: tuple[float, ...]) -> bytes:
    return b"".join(struct.pack("<d", v) for v in values)


def _fields(state: GroupState) -> tuple[float, ...]:
    return (state.c, state.c_dot, state.c_ddot, float(state.capped), float(state.pacer),
            *state.pacer_reference)


def _relative(x: list[float], ref: list[float]) -> float:
    a, b = np.asarray(x), np.asarray(ref)
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1.0))


def _run(ctl: GeneratedController, case: _Case
         ) -> tuple[GroupState, list[tuple[float, float, float]]]:
    row, group, progress, rates = case
    g = ctl.group_struct(sync_group_data(group, row.gains, row.bias, DT_S))
    out = ctl.advance(g, _state(group), progress, rates)
    refs = []
    for i in range(len(group.action.ratios)):
        ref, flags = ctl.group_reference(g, out, i)
        assert flags == 0
        refs.append(ref)
    return out, refs


def _error(state: GroupState, refs: list[tuple[float, float, float]], case: _Case) -> float:
    """The generated result's relative error against eventplan's advance (inf: another cap
    decision or another pacer)."""
    row, group, progress, rates = case
    expected = advance(group, progress, rates, row.gains, row.bias, DT_S)
    if state.capped != expected.capped or state.flags != 0:
        return math.inf
    if expected.capped and state.pacer != expected.pacer:
        return math.inf
    got = [state.c, state.c_dot, state.c_ddot]
    want = [expected.c, expected.c_dot, expected.c_ddot]
    if expected.capped:
        pacer = expected.pacer_reference
        assert pacer is not None
        got += list(state.pacer_reference)
        want += [pacer.s, pacer.v, pacer.a]
    for i, ref in enumerate(refs):
        r = expected.reference(i)
        got += list(ref)
        want += [r.s, r.v, r.a]
    return _relative(got, want)


@given(case=cases())
def test_the_generated_advance_is_the_reference_advance(controllers, case):
    c, py = controllers
    c_state, c_refs = _run(c, case)
    py_state, py_refs = _run(py, case)
    assert _bits(_fields(c_state)) == _bits(_fields(py_state))
    assert _bits(tuple(x for r in c_refs for x in r)) == _bits(tuple(x for r in py_refs for x in r))
    assert _error(c_state, c_refs, case) <= RELATIVE_TOLERANCE


@pytest.mark.parametrize("target", ["c", "python"])
def test_a_blocked_arm_holds_the_group_over_many_cycles(arms, tmp_path, target):
    """The pipeline's advance fed back on itself for 400 cycles, arm 2 blocked after 100:
    the same states as eventplan's advance fed back on itself, capped from the block on."""
    models, names = arms
    pipeline = GeneratedPipeline(models, names, target, tmp_path)
    row = _ROWS[3]
    action = action_set({"arm1": 0.3, "arm2": -0.45}, name="t3")
    lim = row.limits
    profile = plan_profile(action.l_max, lim.v_max, lim.a_max, lim.u_max)
    ours = theirs = GroupReference(action=action, profile=profile, c=0.0, c_dot=0.0,
                                   c_ddot=0.0, capped=False)
    worst, capped, blocked_s = 0.0, 0, None
    for cycle in range(400):
        # the arms are where their references are; arm 2 stops at cycle 100 (s_2 held)
        s = [theirs.reference(i).s for i in range(2)]
        v = [theirs.reference(i).v for i in range(2)]
        if cycle == 100:
            blocked_s = s[1]
        if blocked_s is not None:
            s[1], v[1] = blocked_s, 0.0
        progress, rates = np.array(s), np.array(v)
        ours = pipeline.advance(ours, progress, rates, row.gains, row.bias, DT_S)
        theirs = advance(theirs, progress, rates, row.gains, row.bias, DT_S)
        assert pipeline.last_group_flags == 0
        assert ours.capped == theirs.capped and ours.pacer == theirs.pacer
        got = [ours.c, ours.c_dot, ours.c_ddot]
        want = [theirs.c, theirs.c_dot, theirs.c_ddot]
        for i in range(2):
            r, e = ours.reference(i), theirs.reference(i)
            got += [r.s, r.v, r.a]
            want += [e.s, e.v, e.a]
        worst = max(worst, _relative(got, want))
        capped += int(theirs.capped)
    assert worst <= RELATIVE_TOLERANCE
    assert capped >= 250  # capped from the block on: the blocked arm paces the group


_BAD = st.sampled_from([math.nan, math.inf, -math.inf])


@given(case=cases(), bad=_BAD, where=st.sampled_from(["progress", "rates", "c", "c_dot"]),
       n=st.sampled_from([None, 0, -1, 3]))
def test_bad_inputs_are_flagged_and_the_state_held(controllers, case, bad, where, n):
    row, group, progress, rates = case
    if n is None:  # a NaN or inf measurement or state
        if where == "progress":
            progress = progress.copy()
            progress[0] = bad
        elif where == "rates":
            rates = rates.copy()
            rates[-1] = bad
        else:
            group = replace(group, **{where: bad})
    expected_flag = FLAG_NONFINITE if n is None else FLAG_BAD_INPUT
    prev = _state(group)
    for ctl in controllers:
        g = ctl.group_struct(sync_group_data(group, row.gains, row.bias, DT_S))
        out = ctl.advance(g, prev, progress, rates, n)
        assert out.flags == expected_flag
        assert _bits(_fields(replace(out, flags=0))) == _bits(_fields(prev))


@pytest.mark.parametrize("field", ["ratio", "v_max", "lead", "dt", "k_v", "arc_w", "n"])
def test_bad_group_data_is_flagged_and_the_state_held(controllers, field):
    row = _ROWS[3]
    action = action_set([0.3, -0.45])
    profile = plan_profile(action.l_max, row.limits.v_max, row.limits.a_max, row.limits.u_max)
    group = GroupReference(action=action, profile=profile, c=0.1, c_dot=0.05, c_ddot=0.0,
                           capped=False)
    prev = _state(group)
    for ctl in controllers:
        g = ctl.group_struct(sync_group_data(group, row.gains, row.bias, DT_S))
        if field == "ratio":
            g.ratio[1] = 0.0
        elif field == "v_max":
            g.v_max = math.nan
        elif field == "lead":
            g.lead = -1e-4
        elif field == "dt":
            g.dt = 0.0
        elif field == "k_v":
            g.common.k_v = math.inf
        elif field == "arc_w":
            g.common.arc_w[3] = math.nan
        else:
            g.n = 1
        out = ctl.advance(g, prev, np.array([0.05, -0.1]), np.array([0.0, 0.0]))
        assert out.flags == FLAG_BAD_INPUT
        assert _bits(_fields(replace(out, flags=0))) == _bits(_fields(prev))


@pytest.mark.parametrize("arm", [-1, 2, 7])
def test_a_bad_arm_has_no_reference(controllers, arm):
    row = _ROWS[3]
    action = action_set([0.3, -0.45])
    profile = plan_profile(action.l_max, row.limits.v_max, row.limits.a_max, row.limits.u_max)
    group = GroupReference(action=action, profile=profile, c=0.1, c_dot=0.05, c_ddot=0.2,
                           capped=False)
    for ctl in controllers:
        g = ctl.group_struct(sync_group_data(group, row.gains, row.bias, DT_S))
        assert ctl.group_reference(g, _state(group), arm) == ((0.0, 0.0, 0.0), FLAG_BAD_INPUT)


def test_the_group_data_builder_refuses_bad_values():
    profile = plan_profile(0.8, 0.4, 1.0, 16.0)
    with pytest.raises(CodegenError, match="l_max"):
        group_data(action_set([0.4, 0.7]), profile, k_v=12.0, bias=(0.2, 1.0, 10.0),
                   lead_m=1e-4, dt_s=1e-3)
    with pytest.raises(CodegenError, match="dt_s"):
        group_data(action_set([0.4, 0.8]), profile, k_v=12.0, bias=(0.2, 1.0, 10.0),
                   lead_m=1e-4, dt_s=0.0)
    with pytest.raises(CodegenError, match="finite"):
        group_data(action_set([0.4, 0.8]), profile, k_v=math.nan, bias=(0.2, 1.0, 10.0),
                   lead_m=1e-4, dt_s=1e-3)


def _mutate(body: tuple[Stmt, ...], old: str, new: str) -> tuple[Stmt, ...]:
    """The statements with the expression ``old`` of an assignment replaced by ``new``."""
    out: list[Stmt] = []
    for s in body:
        if isinstance(s, Assign) and s.expr == old:
            s = Assign(s.target, new)
        elif isinstance(s, If):
            s = If(s.cond, _mutate(s.body, old, new), _mutate(s.orelse, old, new))
        elif isinstance(s, For):
            s = replace(s, body=_mutate(s.body, old, new))
        out.append(s)
    return tuple(out)


def test_a_broken_printer_is_caught(arms, tmp_path):
    """A mutant program (the lead taken off the slowest arm's position instead of added):
    the mutant's C and Python still agree with each other, and both fail against the
    reference on seeded inputs."""
    models, names = arms
    base = GeneratedController(models, names, "c", tmp_path)
    program = step_program(base.model)
    functions = tuple(replace(f, body=_mutate(f.body, "scaled[pacer] + g->lead",
                                              "scaled[pacer] - g->lead"))
                      if f.name == "advance" else f for f in program.functions)
    assert functions != program.functions
    mutant = replace(program, functions=functions)
    c = GeneratedController(models, names, "c", tmp_path,
                            code=print_controller_c(base.model, mutant))
    py = GeneratedController(models, names, "python", tmp_path,
                             code=print_controller_python(base.model, mutant))
    rng = np.random.default_rng(0)
    row = _ROWS[3]
    action = action_set([0.3, -0.45])
    profile = plan_profile(action.l_max, row.limits.v_max, row.limits.a_max, row.limits.u_max)
    caught = 0
    for _ in range(20):
        cc = float(rng.uniform(0.0, 0.45))
        group = GroupReference(action=action, profile=profile, c=cc, c_dot=0.05, c_ddot=0.0,
                               capped=False)
        progress = np.array([(cc - 0.01) * 2.0 / 3.0, -(cc + 0.02)])  # arm 1 behind: capped
        case = _Case((row, group, progress, np.array([0.0, -0.05])))
        c_state, c_refs = _run(c, case)
        py_state, py_refs = _run(py, case)
        assert _bits(_fields(c_state)) == _bits(_fields(py_state))
        caught += int(_error(c_state, c_refs, case) > RELATIVE_TOLERANCE)
        assert _error(*_run(base, case), case) <= RELATIVE_TOLERANCE
    assert caught == 20
