"""The ``eva`` gate (issue 10 §2): Frama-C Eva on the generated supervisor under a harness
that fires any transition index from any reachable marking: 0 alarms and every precondition
valid; and each half of the verdict shown able to fail (an alarm; 0 alarms but a libc
precondition left unknown, which the summary's alarm count alone would miss)."""

from __future__ import annotations

import pytest

from codegen.c_printer import print_c
from codegen.supervisor import supervisor_model
from petrikit.analysis.bounds import state_space_bounds
from petrikit.analysis.reachability import explore
from petrikit.models import carry_feedback
from verification.codecheck.eva import check_supervisor_eva, print_supervisor_harness, run_eva
from verification.errors import CheckInputError, ToolError

pytestmark = pytest.mark.cc


@pytest.fixture(scope="module")
def sources():
    net = carry_feedback()
    return print_c(supervisor_model(net, state_space_bounds(explore(net)).max_tokens_in_place))


def test_the_supervisor_has_no_alarm_and_every_precondition_is_valid(sources, tmp_path):
    result = check_supervisor_eva(sources, tmp_path)
    assert result.passed, result.to_dict()
    assert result.alarms == 0 and result.alarm_properties == ()
    assert (result.errors, result.warnings, result.messages) == (0, 0, ())
    # \valid(m) of the three functions at their calls, Frama_C_interval's order, ...
    assert result.preconditions >= 8 and result.preconditions_not_valid == ()
    assert result.invalid == () and result.statuses["Valid"] >= result.preconditions
    # every function and statement of the supervisor reached
    assert result.functions_analyzed == result.functions_total == 4
    assert result.statements_reached == result.statements_total > 0
    assert (tmp_path / "eva-report.csv").is_file()
    assert result.to_dict()["coverage"]["functions"] == [4, 4]


def test_a_harness_reading_out_of_bounds_is_an_alarm(sources, tmp_path):
    (tmp_path / sources.header_name).write_text(sources.header)
    source = tmp_path / f"{sources.prefix}.c"
    source.write_text(sources.source)
    harness = tmp_path / "reads_out_of_bounds.c"
    # t ranges over [-1, n_transitions]: m.tokens[-1] is outside the marking
    harness.write_text(print_supervisor_harness(sources).replace(
        "(void)ep_carry_feedback_fire(&m, t);",
        "(void)ep_carry_feedback_fire(&m, t);\n        (void)m.tokens[t];"))
    result = run_eva([source], harness)
    assert not result.passed
    assert result.alarms == 1
    [alarm] = result.alarm_properties
    assert alarm.kind == "index_bound" and alarm.function == "main"
    assert alarm.status == "Unknown"


def test_a_division_by_a_possibly_zero_input_is_an_alarm(tmp_path):
    (tmp_path / "ratio.c").write_text("int ratio(int a, int b) { return a / b; }\n")
    (tmp_path / "main.c").write_text(
        '#include "__fc_builtin.h"\nint ratio(int a, int b);\n'
        "int main(void) { return ratio(7, Frama_C_interval(-2, 2)); }\n")
    result = run_eva([tmp_path / "ratio.c"], tmp_path / "main.c")
    assert not result.passed and result.alarms == 1
    assert [p.kind for p in result.alarm_properties] == ["division_by_zero"]
    assert result.preconditions_not_valid == ()


def test_zero_alarms_but_an_unknown_libc_precondition_fails(tmp_path):
    (tmp_path / "root.c").write_text("#include <math.h>\ndouble root(double x) "
                                     "{ return sqrt(x); }\n")
    (tmp_path / "main.c").write_text(
        '#include "__fc_builtin.h"\ndouble root(double x);\n'
        "int main(void) { return root(Frama_C_double_interval(-1.0, 1.0)) > 0.5; }\n")
    result = run_eva([tmp_path / "root.c"], tmp_path / "main.c")
    assert result.alarms == 0 and result.alarm_properties == ()
    assert not result.passed
    assert {(p.kind, p.status, p.text.split(":")[0]) for p in result.preconditions_not_valid} \
        == {("precondition of sqrt", "Unknown", "arg_positive"),
            ("precondition", "Unknown", "arg_positive")}


def test_a_function_without_code_or_specification_fails(tmp_path):
    """Eva would assume what such a function does (Frama-C 25's fmin/fmax are such)."""
    (tmp_path / "lib.c").write_text("int foo(int);\nint bar(int a) { return foo(a); }\n")
    (tmp_path / "main.c").write_text("int bar(int);\nint main(void) { return bar(1); }\n")
    result = run_eva([tmp_path / "lib.c"], tmp_path / "main.c")
    assert result.alarms == 0 and result.preconditions_not_valid == ()
    assert not result.passed and (result.errors, result.warnings) == (0, 1)
    [message] = result.messages
    assert "Neither code nor specification for function foo" in message


def test_bad_input_and_a_missing_tool_are_one_line_errors(sources, tmp_path, monkeypatch):
    source = tmp_path / "ratio.c"
    source.write_text("int ratio(int a, int b) { return a / b; }\n")
    with pytest.raises(CheckInputError, match=r"^Eva harness .*main\.c: no such file$"):
        run_eva([source], tmp_path / "main.c")
    (tmp_path / "main.c").write_text("int main(void) { return 0 }\n")
    with pytest.raises(ToolError, match="frama-c -eva on ratio.c, main.c ended without a summary"):
        run_eva([source], tmp_path / "main.c")
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(ToolError, match=r"^frama-c: not found on PATH; the eva check needs it "
                                        r"\(install it with `apt-get install -y frama-c-base`\)$"):
        check_supervisor_eva(sources, tmp_path / "eva")
