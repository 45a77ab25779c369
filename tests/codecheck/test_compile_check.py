"""The ``compile`` gate (issue 10 §2): the generated supervisor has zero findings under gcc's
strict flags, gcc's analyzer and cppcheck, and each tool is shown to catch a seeded defect."""

from __future__ import annotations

import pytest

from codegen.c_printer import print_c
from codegen.supervisor import supervisor_model
from petrikit.analysis.bounds import state_space_bounds
from petrikit.analysis.reachability import explore
from petrikit.models import carry_feedback
from verification.codecheck.compile_check import compile_check
from verification.errors import CheckInputError, ToolError

pytestmark = pytest.mark.cc

# An unused variable (gcc -Wall), a shadowing declaration (cppcheck's shadowArgument; gcc's
# -Wshadow too) and a NULL dereference only the analyzer follows through a pointer.
_DEFECTS = """
int ep_seeded_defects(int t);
int ep_seeded_defects(int t)
{
    int unused = 3;
    int *none = (int *)0;
    if (t > 0) {
        int t = 2;
        return t + *none;
    }
    return 0;
}
"""


def _write(tmp_path, source_text):
    c = print_c(supervisor_model(carry_feedback(),
                                 state_space_bounds(explore(carry_feedback())).max_tokens_in_place))
    (tmp_path / c.header_name).write_text(c.header)
    source = tmp_path / f"{c.prefix}.c"
    source.write_text(source_text(c.source))
    return source


def test_the_generated_supervisor_has_no_finding(tmp_path):
    result = compile_check([_write(tmp_path, lambda text: text)])
    assert result.passed, result.findings_text
    assert result.counts == {"gcc": 0, "gcc -fanalyzer": 0, "cppcheck": 0}
    data = result.to_dict()
    assert data["passed"] is True and data["findings"] == {"gcc": [], "gcc -fanalyzer": [],
                                                           "cppcheck": []}
    assert set(data["seconds"]) == {"gcc", "gcc -fanalyzer", "cppcheck", "total"}


def test_each_tool_catches_its_seeded_defect(tmp_path):
    result = compile_check([_write(tmp_path, lambda text: text + _DEFECTS)])
    assert not result.passed
    findings = {t.tool: "\n".join(t.findings) for t in result.tools}
    assert "unused variable ‘unused’" in findings["gcc"]
    assert "shadows a parameter" in findings["gcc"]
    assert "[-Wanalyzer-null-dereference]" in findings["gcc -fanalyzer"]
    assert "[shadowArgument]" in findings["cppcheck"]
    assert result.counts["gcc"] == 2 and result.counts["gcc -fanalyzer"] == 1
    assert result.counts["cppcheck"] >= 2
    assert "[gcc -fanalyzer] " in result.findings_text


def test_a_suppression_comment_does_not_silence_cppcheck(tmp_path):
    text = ("int ep_shadow(int t);\nint ep_shadow(int t)\n{\n    if (t > 0) {\n"
            "        // cppcheck-suppress shadowArgument\n        int t = 2;\n"
            "        return t;\n    }\n    return 0;\n}\n")
    source = tmp_path / "shadow.c"
    source.write_text(text)
    result = compile_check([source])
    assert "[shadowArgument]" in "\n".join(result.tools[2].findings)


def test_bad_input_and_a_missing_tool_are_one_line_errors(tmp_path, monkeypatch):
    with pytest.raises(CheckInputError, match=r"^C source .*nowhere\.c: no such file$"):
        compile_check([tmp_path / "nowhere.c"])
    with pytest.raises(CheckInputError, match="timeout_s is -1"):
        compile_check([tmp_path / "nowhere.c"], timeout_s=-1)
    source = tmp_path / "empty.c"
    source.write_text("int ep_empty;\n")
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(ToolError, match=r"^gcc: not found on PATH; the compile check needs it "
                                        r"\(install it with `apt-get install -y gcc`\)$"):
        compile_check([source])


def test_a_subset_of_the_tools_runs_only_those(tmp_path):
    """The mutants check runs the strict gcc as the mutant's build, then the two analyzers
    alone: the same findings for those tools as the whole gate gives."""
    source = _write(tmp_path, lambda text: text + _DEFECTS)
    result = compile_check([source], tools=("gcc -fanalyzer", "cppcheck"))
    assert [t.tool for t in result.tools] == ["gcc -fanalyzer", "cppcheck"]
    assert not result.passed and result.counts["gcc -fanalyzer"] == 1
    assert "[shadowArgument]" in "\n".join(result.tools[1].findings)
    assert compile_check([source], tools=("gcc",)).counts == {"gcc": 2}
    (tmp_path / "ok").mkdir()
    clean = compile_check([_write(tmp_path / "ok", lambda text: text)], tools=("cppcheck",))
    assert clean.passed and clean.counts == {"cppcheck": 0}
    for bad in ((), ("clang",)):
        with pytest.raises(CheckInputError, match="each should be one of gcc, gcc -fanalyzer"):
            compile_check([source], tools=bad)
