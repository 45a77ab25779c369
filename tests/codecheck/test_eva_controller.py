"""The ``eva`` gate on the generated continuous controller (issue 10 §2): Frama-C Eva on
:func:`~verification.codecheck.eva.print_controller_harness` over the carry task's real steps
and loads, in an unbounded loop with every input over its declared interval and past it:
0 alarms and every precondition valid; and the verdict shown able to fail on the same
harness when a clamp before a sqrt, or the bound on a pivot, is removed from the source.
"""

from __future__ import annotations

import csv
import re

import pytest

from codegen.controller_c import ControllerCSources, print_controller_c
from codegen.controller_model import LinkSixData
from eventplan.controller.generated import describe
from eventplan.generated.files import arm_models
from eventplan.generated.gate import controller_check_inputs
from eventplan.task import load_task
from verification.codecheck.eva import (
    CONTROLLER_Q_MARGIN_RAD,
    CONTROLLER_TARGET_MARGIN_M,
    check_controller_eva,
    print_controller_harness,
    run_eva,
)
from verification.errors import CheckInputError

pytestmark = pytest.mark.cc

#: Eva's wall time on the harness must fit the gate's minute on 2 cores [s].
EVA_SECONDS_MAX = 60.0


@pytest.fixture(scope="module")
def carry():
    """The controller's model, its printed C, the carry task's steps and link-6 loads."""
    model, steps, loads = controller_check_inputs(load_task("carry"))
    return model, print_controller_c(model), steps, loads


def _report(folder) -> list[dict[str, str]]:
    with (folder / "eva-report.csv").open(newline="") as handle:
        return list(csv.DictReader(handle, delimiter="\t"))


def test_the_carry_controller_has_no_alarm_and_every_precondition_is_valid(carry, tmp_path):
    model, sources, steps, loads = carry
    assert {s.has_segment for s in steps} == {True, False}
    assert all(s.time_table is not None for s in steps)
    result = check_controller_eva(sources, model, steps, loads, tmp_path)
    assert result.passed, result.to_dict()
    assert result.alarms == 0 and result.alarm_properties == ()
    assert (result.errors, result.warnings, result.messages) == (0, 0, ())
    assert result.invalid == () and result.preconditions_not_valid == ()
    assert result.preconditions >= 100
    # every function of the step, the common reference's advance and an arm's reference from
    # it, the follow rule and the progress estimate reached, and main; of the step's
    # statements, 1634 of 1705 (measured before the advance was printed): the
    # others are the float branch of isfinite's type-generic macro (55 calls) and 16 that
    # these inputs never need: clamps of the steps' constant data (w < 0 of the profiles'
    # end states and of the clock, u_max < 1e-300), t < 0 (t_s >= 0 is declared), rows 2-4
    # of the Jacobian's first column (identically 0) as its pivot, 6 multiplier bounds
    assert result.functions_analyzed == result.functions_total == 18
    assert result.seconds < EVA_SECONDS_MAX, result.seconds
    # each libm call's preconditions, at each call site, reached and valid: the harness
    # reaches the event law (expm1), both profiles' and the clock's sqrt, and the log map
    calls = {(row["function"], row["property kind"].removeprefix("precondition of "))
             for row in _report(tmp_path) if row["property kind"].startswith("precondition of")
             and row["status"] == "Valid"}
    assert {("profile_state", "sqrt"), ("time_profile_state", "sqrt"),
            ("time_reference", "sqrt"), ("time_reference", "exp"),
            ("rotation_vector", "sqrt"), ("rotation_vector", "acos"),
            (f"{sources.prefix}_step", "expm1"), (f"{sources.prefix}_advance", "expm1"),
            (f"{sources.prefix}_advance", "fabs")} <= calls


def _mutated(sources: ControllerCSources, old: str, new: str) -> ControllerCSources:
    assert sources.source.count(old) >= 1, old
    return ControllerCSources(sources.prefix, sources.header_name, sources.header,
                              sources.source.replace(old, new, 1), sources.cdef,
                              sources.n_arms)


def test_without_the_clamp_before_the_profiles_sqrt_its_precondition_is_unknown(carry,
                                                                                 tmp_path):
    """w = v^2 on a braking arc can round below zero at its end: the clamp keeps sqrt's
    argument >= 0; without it Eva leaves sqrt's arg_positive unknown (0 alarms: the
    summary's count alone would miss it)."""
    model, sources, steps, loads = carry
    clamp = ("    if (w < 0.0) {\n        w = 0.0;\n    }\n"
             "    if (s <= p->s0 || s >= p->s0 + p->length) {")
    assert sources.source.count(clamp) == 1
    mutant = _mutated(sources, clamp, "    if (s <= p->s0 || s >= p->s0 + p->length) {")
    result = check_controller_eva(mutant, model, steps, loads, tmp_path)
    assert not result.passed and result.alarms == 0
    assert {(p.function, p.kind, p.status, p.text.split(":")[0])
            for p in result.preconditions_not_valid} == {
        ("profile_state", "precondition of sqrt", "Unknown", "arg_positive"),
        ("sqrt", "precondition", "Unknown", "arg_positive")}


def test_without_the_pivots_bound_its_reciprocal_is_an_alarm(carry, tmp_path):
    """The Jacobian is singular at configurations inside the joint ranges (the wrist at
    q5 = 0): without the bound on the first pivot, 1 / piv may be infinite."""
    model, sources, steps, loads = carry
    bound = re.search(r"    if \(piv < 1e-09\) \{\n        singular = 1;\n"
                      r"        piv = 1e-09;\n    \}\n", sources.source)
    assert bound is not None
    mutant = _mutated(sources, bound.group(0), "")
    result = check_controller_eva(mutant, model, steps, loads, tmp_path)
    assert not result.passed and result.alarms >= 1
    assert result.preconditions_not_valid == ()
    kinds = {(p.function, p.kind, p.status) for p in result.alarm_properties}
    assert kinds == {("solve6", "is_nan_or_infinite", "Unknown")}
    assert any("div_double((double)1.0, piv)" in p.text for p in result.alarm_properties)


def test_the_harness_ranges_come_from_the_model(carry):
    model, sources, steps, loads = carry
    text = print_controller_harness(sources, model, steps, loads)
    bounds = [tuple(map(float, m)) for m in re.findall(
        r"in\.q\[\d\] = Frama_C_double_interval\(([^,]+), ([^)]+)\);", text)]
    expected = [(lo - CONTROLLER_Q_MARGIN_RAD, hi + CONTROLLER_Q_MARGIN_RAD)
                for arm in model.arms for lo, hi in zip(arm.q_min_rad, arm.q_max_rad,
                                                        strict=True)]
    assert bounds == expected
    assert f"arm = Frama_C_interval(-1, {model.n_arms});" in text
    assert "in.mode = Frama_C_interval(-1, 4);" in text
    assert f"k = Frama_C_interval(0, {len(steps) - 1});" in text
    assert "while (Frama_C_nondet(0, 1))" in text
    # every double of the step data printed as the same double (shortest repr)
    assert f".s_f = {steps[0].s_f!r}," in text
    assert f".t_duration = {steps[0].time_table.duration_s!r}," in text
    assert f".speed_limit = {steps[0].speed_limit_m_s!r} }}" in text
    assert "nan" not in text.lower() and "inf" not in text.lower()


def test_the_harness_ranges_the_vision_target_over_its_region_and_past_it(carry):
    """The located target over the task's declared region widened on every side (so the
    step's check passes and fails), given or not; the region is the model's, printed."""
    model, sources, steps, loads = carry
    region = model.target_region
    assert region is not None and region.contains(load_task("carry").workpiece.start_m)
    text = print_controller_harness(sources, model, steps, loads)
    bounds = [tuple(map(float, m)) for m in re.findall(
        r"in\.target\[\d\] = Frama_C_double_interval\(([^,]+), ([^)]+)\);", text)]
    m = CONTROLLER_TARGET_MARGIN_M
    assert bounds == [(lo - m, hi + m) for lo, hi in zip(region.min_m, region.max_m,
                                                         strict=True)]
    assert "in.has_target = Frama_C_interval(0, 1);" in text
    assert ("static const double T_TARGET_MIN[3] = {0.32, 0.37, 0.25};"
            in sources.source)


def test_a_harness_without_steps_or_with_another_model_is_refused(carry):
    model, sources, steps, loads = carry
    with pytest.raises(CheckInputError, match="at least one step and one load: 0 steps"):
        print_controller_harness(sources, model, (), loads)
    models, names = arm_models(load_task("carry"))
    one_arm = describe(models[:1], names[:1])
    with pytest.raises(CheckInputError, match="has 1 arms, the sources ep_carry.h 2"):
        print_controller_harness(sources, one_arm, steps, loads)
    with pytest.raises(CheckInputError, match="q_margin_rad is -0.1"):
        print_controller_harness(sources, model, steps, loads, q_margin_rad=-0.1)
    bad = LinkSixData(float("nan"), loads[0].com_m, loads[0].inertia_kg_m2)
    with pytest.raises(CheckInputError, match="harness constant nan is not finite"):
        print_controller_harness(sources, model, steps, (bad,))


def test_steps_that_never_turn_leave_a_call_unreached_and_fail(carry, tmp_path):
    """The harness must reach every call: with only a step that does not turn, Rodrigues'
    formula is never evaluated and its sin and cos preconditions are Dead, not Valid."""
    model, sources, steps, loads = carry
    straight = next(s for s in steps if not s.has_turn)
    (tmp_path / sources.header_name).write_text(sources.header)
    (tmp_path / "unit.c").write_text(sources.source)
    (tmp_path / "main.c").write_text(print_controller_harness(sources, model, [straight],
                                                              loads[:1]))
    result = run_eva([tmp_path / "unit.c"], tmp_path / "main.c", [tmp_path])
    assert not result.passed and result.alarms == 0 and result.invalid == ()
    assert {(p.function, p.kind, p.status) for p in result.preconditions_not_valid} == {
        ("rotation_about", "precondition of sin", "Dead"),
        ("rotation_about", "precondition of cos", "Dead")}


def test_without_the_ratios_bound_the_common_references_division_is_an_alarm(carry, tmp_path):
    """The advance divides each measured s_i by its ratio |k_i|, refused below 1e-9 by the
    validation; without the bound written out where k is set, Eva sees a divisor that may
    be zero (the harness ranges the ratios over [-1, 1], zero included)."""
    model, sources, steps, loads = carry
    bound = "        if (k < 1e-09) {\n            k = 1e-09;\n        }\n"
    assert sources.source.count(bound) == 2  # in the loop over the arms, then for the pacer
    mutant = _mutated(sources, bound, "")
    result = check_controller_eva(mutant, model, steps, loads, tmp_path)
    assert not result.passed and result.alarms >= 1
    assert {(p.function, p.kind) for p in result.alarm_properties} == {
        (f"{sources.prefix}_advance", "is_nan_or_infinite")}
    assert any("div_double(*(progress + i), k)" in p.text for p in result.alarm_properties)
