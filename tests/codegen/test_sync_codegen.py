"""The common reference of a synchronised step in the generated code (SPEC §2.4, issue 10 §1).

``<prefix>_advance`` and ``<prefix>_group_reference`` against
:func:`eventplan.controller.sync.advance` and :meth:`GroupReference.reference`: the generated
C and the generated Python agree bit for bit on every field of the group state and on every
arm's reference; each agrees with the reference to 1e-12 relative in the max norm with a
floor of 1 (``|x - x_ref|_inf <= 1e-12 max(|x_ref|_inf, 1)``), and the cap's decision and the
pacer are the same. The inputs: the carry task's limits, gains and bias, one or two arms of
either sign, group states anywhere on (and a little past) the common scale, and measured
progress with one arm blocked, pushed back, ahead, at the edge of the lead, or all free.

``<prefix>_estimate`` (the progress the advance is given) against
:func:`eventplan.controller.sync.estimate_progress`: the same bits, at a step's first cycle
and after it, fed back on itself, and a bad count, gain, period or measurement flagged with
the state held.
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
from eventplan.controller.sync import (
    PROGRESS_GAIN,
    SYNC_LEAD_M,
    GroupReference,
    ProgressEstimate,
    advance,
    estimate_progress,
)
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


def _mutants(arms, folder, function: str, old: str, new: str
             ) -> tuple[GeneratedController, GeneratedController, GeneratedController]:
    """The generated C, and the C and Python of a program whose ``function`` has the
    expression ``old`` of an assignment replaced by ``new``."""
    models, names = arms
    base = GeneratedController(models, names, "c", folder)
    program = step_program(base.model)
    functions = tuple(replace(f, body=_mutate(f.body, old, new)) if f.name == function else f
                      for f in program.functions)
    assert functions != program.functions
    mutant = replace(program, functions=functions)
    return (base, GeneratedController(models, names, "c", folder,
                                      code=print_controller_c(base.model, mutant)),
            GeneratedController(models, names, "python", folder,
                                code=print_controller_python(base.model, mutant)))


def test_a_broken_printer_is_caught(arms, tmp_path):
    """A mutant program (the lead taken off the slowest arm's position instead of added):
    the mutant's C and Python still agree with each other, and both fail against the
    reference on seeded inputs."""
    base, c, py = _mutants(arms, tmp_path, "advance", "scaled[pacer] + g->lead",
                           "scaled[pacer] - g->lead")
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


# --------------------------------------------------------------------------- the estimate

#: s_i anywhere on a step and a little past it [m]; a rate up to twice v_max's scale [m/s].
_S = st.floats(-0.1, 1.5)
_RATE = st.floats(-1.0, 1.0)


@st.composite
def estimate_cases(draw: st.DrawFn
                   ) -> tuple[ProgressEstimate | None, np.ndarray, np.ndarray, float]:
    n = draw(st.integers(1, 2))
    previous = draw(st.one_of(st.none(), st.builds(
        lambda s, r: ProgressEstimate(s=np.array(s), rate=np.array(r)),
        st.lists(_S, min_size=n, max_size=n), st.lists(_RATE, min_size=n, max_size=n))))
    measured = np.array(draw(st.lists(_S, min_size=n, max_size=n)))
    rates = np.array(draw(st.lists(_RATE, min_size=n, max_size=n)))
    dt = draw(st.sampled_from([DT_S, 1e-4]) | st.floats(1e-5, 1e-2))
    return previous, measured, rates, dt


def _estimate(ctl: GeneratedController, previous: ProgressEstimate | None,
              measured: np.ndarray, rates: np.ndarray, dt: float = DT_S, n: int | None = None,
              gain: float = PROGRESS_GAIN) -> tuple[np.ndarray, np.ndarray, int]:
    return ctl.estimate(None if previous is None else (previous.s, previous.rate), measured,
                        rates, gain, dt, n)


@given(case=estimate_cases())
def test_the_generated_estimate_is_the_reference_estimate(controllers, case):
    previous, measured, rates, dt = case
    expected = estimate_progress(previous, measured, rates, dt)
    for ctl in controllers:
        s, rate, flags = _estimate(ctl, previous, measured, rates, dt)
        assert flags == 0
        assert s.tobytes() == expected.s.tobytes()
        assert rate.tobytes() == expected.rate.tobytes()


@pytest.mark.parametrize("target", ["c", "python"])
def test_the_pipelines_estimate_fed_back_is_the_references(arms, tmp_path, target):
    """400 cycles of a noisy measured s (0.1 mm) of two arms moving at 0.2 and 0.3 m/s, arm 2
    stopped after 200: the pipeline's estimate is the reference's, bit for bit, every cycle,
    and it is smoother than what it is given (the filter is there, not a copy)."""
    models, names = arms
    pipeline = GeneratedPipeline(models, names, target, tmp_path)
    rng = np.random.default_rng(3)
    ours = theirs = None
    true = np.zeros(2)
    worst_given = worst_estimate = 0.0
    for cycle in range(400):
        rates = np.array([0.2, 0.0 if cycle >= 200 else 0.3])
        true = true + rates * DT_S
        measured = true + rng.normal(0.0, 1e-4, 2)
        ours = pipeline.estimate_progress(ours, measured, rates, DT_S)
        theirs = estimate_progress(theirs, measured, rates, DT_S)
        assert pipeline.last_progress_flags == 0
        assert ours.s.tobytes() == theirs.s.tobytes()
        assert ours.rate.tobytes() == theirs.rate.tobytes()
        if cycle >= 100:
            worst_given = max(worst_given, float(np.max(np.abs(measured - true))))
            worst_estimate = max(worst_estimate, float(np.max(np.abs(ours.s - true))))
    assert worst_estimate < 0.5 * worst_given


@given(case=estimate_cases(), bad=_BAD, where=st.sampled_from(["measured", "rates", "s", "rate"]))
def test_a_non_finite_estimate_input_is_flagged_and_the_state_held(controllers, case, bad,
                                                                   where):
    previous, measured, rates, dt = case
    if where in ("s", "rate"):
        if previous is None:
            previous = ProgressEstimate(s=measured.copy(), rate=rates.copy())
        values = getattr(previous, where).copy()
        values[-1] = bad
        previous = replace(previous, **{where: values})
    elif where == "measured":
        measured = measured.copy()
        measured[0] = bad
    else:
        rates = rates.copy()
        rates[-1] = bad
    held = (np.zeros(len(measured)), np.zeros(len(measured))) if previous is None else (
        previous.s, previous.rate)
    for ctl in controllers:
        s, rate, flags = _estimate(ctl, previous, measured, rates, dt)
        assert flags == FLAG_NONFINITE
        assert s.tobytes() == np.asarray(held[0], dtype=float).tobytes()
        assert rate.tobytes() == np.asarray(held[1], dtype=float).tobytes()


@pytest.mark.parametrize(("n", "gain", "dt"), [
    (0, PROGRESS_GAIN, DT_S), (3, PROGRESS_GAIN, DT_S), (-1, PROGRESS_GAIN, DT_S),
    (2, math.nan, DT_S), (2, -0.01, DT_S), (2, 1.01, DT_S), (2, math.inf, DT_S),
    (2, PROGRESS_GAIN, 0.0), (2, PROGRESS_GAIN, -DT_S), (2, PROGRESS_GAIN, math.nan),
    (2, PROGRESS_GAIN, math.inf)])
def test_a_bad_count_gain_or_period_is_flagged_and_the_state_held(controllers, n, gain, dt):
    previous = ProgressEstimate(s=np.array([0.1, -0.2]), rate=np.array([0.3, -0.05]))
    for ctl in controllers:
        s, rate, flags = _estimate(ctl, previous, np.array([0.11, -0.19]), np.array([0.3, 0.0]),
                                   dt, n, gain)
        assert flags == FLAG_BAD_INPUT
        assert s.tobytes() == previous.s.tobytes() and rate.tobytes() == previous.rate.tobytes()


def test_the_pipeline_holds_its_estimate_on_a_flag(arms, tmp_path):
    """A NaN measurement: the pipeline keeps the last estimate (the reference would carry the
    NaN into the common reference), and at a step's first cycle returns what it was given."""
    models, names = arms
    pipeline = GeneratedPipeline(models, names, "c", tmp_path)
    first = pipeline.estimate_progress(None, np.array([0.1, 0.2]), np.array([0.3, 0.3]), DT_S)
    held = pipeline.estimate_progress(first, np.array([math.nan, 0.2]), np.array([0.3, 0.3]),
                                      DT_S)
    assert pipeline.last_progress_flags == FLAG_NONFINITE and held is first
    given_back = pipeline.estimate_progress(None, np.array([0.1, math.inf]), np.zeros(2), DT_S)
    assert pipeline.last_progress_flags == FLAG_NONFINITE
    assert given_back.s[0] == 0.1 and math.isinf(given_back.s[1])


def test_a_broken_estimate_printer_is_caught(arms, tmp_path):
    """A mutant (the rectangle rule, this cycle's rate alone, for the trapezoid): its C and
    Python agree with each other and both differ from the reference on a rate that changes."""
    base, c, py = _mutants(arms, tmp_path, "estimate",
                           "prev->s[i] + 0.5 * (prev->rate[i] + rates[i]) * dt",
                           "prev->s[i] + rates[i] * dt")
    previous = ProgressEstimate(s=np.array([0.1, -0.2]), rate=np.array([0.1, -0.1]))
    measured, rates = np.array([0.1002, -0.2003]), np.array([0.3, -0.2])
    expected = estimate_progress(previous, measured, rates, DT_S)
    got = [_estimate(ctl, previous, measured, rates) for ctl in (c, py)]
    assert got[0][0].tobytes() == got[1][0].tobytes()
    assert got[0][2] == 0 and not np.array_equal(got[0][0], expected.s)
    assert _estimate(base, previous, measured, rates)[0].tobytes() == expected.s.tobytes()
