"""Seeded mutants of generated C and the kill matrix (issue 10 §2, ``mutants``)."""

from __future__ import annotations

import dataclasses
import difflib

import pytest

from codegen.c_printer import print_c
from codegen.supervisor import supervisor_model
from petrikit.models import carry_feedback
from verification.codecheck.bisimulation import check_bisimulation
from verification.codecheck.mutants import (
    OPERATORS,
    c_mutants,
    code_mask,
    equivalent_comparisons,
    kill_matrix,
    matrix_of,
    run_mutant,
)

SUPERVISOR = print_c(supervisor_model(carry_feedback(), 1))


def _changed_lines(a: str, b: str) -> list[str]:
    return [line for line in difflib.unified_diff(a.splitlines(), b.splitlines(), lineterm="",
                                                  n=0)
            if line[:1] in "+-" and not line.startswith(("+++", "---"))]


def test_every_mutant_changes_one_code_line_and_never_a_comment_or_contract():
    mutants = c_mutants(SUPERVISOR.source, "sup.c", per_operator=50)
    assert {m.operator for m in mutants} >= {"table_entry", "comparison_flip", "sign_change"}
    mask = code_mask(SUPERVISOR.source)
    lines = SUPERVISOR.source.splitlines(keepends=True)
    for m in mutants:
        assert m.source != SUPERVISOR.source
        changed = _changed_lines(SUPERVISOR.source, m.source)
        assert len(changed) == 2, (m.name, changed)  # one line out, one line in
        offset = sum(len(line) for line in lines[:m.line - 1])
        line = lines[m.line - 1]
        site = offset + line.index(m.original) if m.original in line else -1
        assert site >= 0 and mask[site], m.name
        assert "@" not in changed[0] and not changed[0].lstrip("-").lstrip().startswith("/*")
    names = [m.name for m in mutants]
    assert len(names) == len(set(names))


def test_clamp_removal_replaces_the_call_by_its_first_argument():
    text = "double f(double x)\n{\n    return ep_clamp(sqrt(x), 0.0, 1.0) + 1.0;\n}\n"
    (mutant,) = c_mutants(text, "f.c", operators=["clamp_removed"], clamp_functions=["ep_clamp"])
    assert "return (sqrt(x)) + 1.0;" in mutant.source
    assert c_mutants(text, "f.c", operators=["clamp_removed"]) == ()
    with pytest.raises(ValueError, match="per_operator"):
        c_mutants(text, "f.c", per_operator=0)
    assert set(OPERATORS) == {"table_entry", "comparison_flip", "sign_change", "clamp_removed"}


def test_the_matrix_counts_kills_per_check_and_lists_survivors():
    mutants = c_mutants(SUPERVISOR.source, "sup.c", per_operator=2)
    tables = {m.name for m in mutants if m.operator == "table_entry"}
    checks = {
        "sees_tables": lambda m: m.name not in tables,  # passes (mutant lives) elsewhere
        "blind": lambda m: True,
        "expensive": lambda m: False,
    }
    km = kill_matrix(mutants, checks, run_only_on_survivors=["expensive"])
    assert km.kills["sees_tables"] == len(tables) and km.kills["blind"] == 0
    assert km.runs["expensive"] == len(mutants) - len(tables)  # only where nothing killed
    assert km.passed and km.kill_rate == 1.0 and km.survivors == ()
    weak = kill_matrix(mutants, {"sees_tables": checks["sees_tables"]})
    assert not weak.passed
    assert set(weak.survivors) == {m.name for m in mutants} - tables
    assert weak.kill_rate == pytest.approx(len(tables) / len(mutants))
    assert weak.to_dict()["survivors"] == list(weak.survivors)


@pytest.mark.cc
def test_bisimulation_kills_a_changed_table_entry_and_passes_the_original(tmp_path):
    net = carry_feedback()
    assert check_bisimulation(net, SUPERVISOR, tmp_path / "ok").passed
    mutant = next(m for m in c_mutants(SUPERVISOR.source, "sup.c")
                  if m.operator == "table_entry")
    result = check_bisimulation(net, dataclasses.replace(SUPERVISOR, source=mutant.source),
                                tmp_path / "mutant")
    assert result.built and not result.passed
    assert result.missing_states or result.extra_states or result.missing_edges \
        or result.extra_edges
    assert result.message


@pytest.mark.cc
def test_bisimulation_stops_one_marking_past_the_nets_count(tmp_path):
    """A mutant whose t0 puts a token back on its own input place (N+ 0u -> 1u) pumps that
    place up to 255: its graph is not the net's once it has one marking more, and the
    search stops there instead of running on to max_states."""
    net = carry_feedback()
    row = "    {1u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u}, /* t0 */"  # N+ of t0: P1
    at = SUPERVISOR.source.index(row, SUPERVISOR.source.index("_post["))
    pumped = (SUPERVISOR.source[:at] + row.replace("0u}", "1u}")  # and P0, t0's input
              + SUPERVISOR.source[at + len(row):])
    result = check_bisimulation(net, dataclasses.replace(SUPERVISOR, source=pumped), tmp_path)
    assert not result.passed and result.generated_states == result.states
    assert "more markings than the net's" in result.message


def test_a_flip_at_a_clamp_is_equivalent_and_not_made():
    text = ("double f(double x)\n{\n    if (x > 1.0) {\n        x = 1.0;\n    }\n"
            "    return x < 0.0 ? 0.0 : x;\n}\n"
            "double g(double x)\n{\n    if (x > 1.0) {\n        x = 2.0;\n    }\n"
            "    return x;\n}\n")
    names = [m.name for m in c_mutants(text, "f.c", operators=["comparison_flip"])]
    assert names == ["comparison_flip@f.c:10:11 (> -> >=)"]  # only g's, which is not a clamp
    assert [s.split(" ")[0] for s in equivalent_comparisons(text, "f.c")] == \
        ["f.c:3:11", "f.c:6:14"]


def test_a_flip_at_a_clamp_to_a_parenthesised_bound_is_not_made():
    """The controller's printer writes negative bounds in parentheses: ``if (x < (-1.0))
    { x = (-1.0); }`` is a clamp, and ``<=`` there gives the same value."""
    text = ("double f(double x)\n{\n    if (x < (-1.0)) {\n        x = (-1.0);\n    }\n"
            "    return x;\n}\n")
    assert c_mutants(text, "f.c", operators=["comparison_flip"]) == ()
    assert [s.split(" ")[0] for s in equivalent_comparisons(text, "f.c")] == ["f.c:3:11"]


def test_first_kill_stops_each_mutant_at_its_first_failing_check():
    mutants = c_mutants(SUPERVISOR.source, "sup.c", per_operator=2)
    tables = {m.name for m in mutants if m.operator == "table_entry"}
    calls: list[str] = []

    def check(name, kills):
        def run(m):
            calls.append(name)
            return not kills(m)
        return run

    checks = {"cheap": check("cheap", lambda m: m.name in tables),
              "blind": check("blind", lambda m: False),
              "dear": check("dear", lambda m: True)}
    km = kill_matrix(mutants, checks, first_kill=True)
    assert km.kills == {"cheap": len(tables), "blind": 0, "dear": len(mutants) - len(tables)}
    assert km.runs["cheap"] == len(mutants) and km.runs["blind"] == len(mutants) - len(tables)
    assert calls.count("dear") == len(mutants) - len(tables)
    for o in km.outcomes:
        assert len(o.killed_by) == 1
        assert o.not_run == (("blind", "dear") if o.mutant in tables else ())
    # without it every check runs on every mutant, and one mutant's run is the matrix's row
    every = kill_matrix(mutants, checks)
    assert every.runs == dict.fromkeys(checks, len(mutants))
    one = run_mutant(mutants[0], checks, first_kill=True)
    assert one[0] == km.outcomes[0] and matrix_of([one], list(checks), 0.0).outcomes == \
        (km.outcomes[0],)


def test_the_time_limit_leaves_mutants_unchecked_and_counted():
    import time as _time

    mutants = c_mutants(SUPERVISOR.source, "sup.c", per_operator=2)
    km = kill_matrix(mutants, {"slow": lambda m: _time.sleep(0.02) or False}, timeout_s=0.01)
    assert km.timed_out == len(mutants) - 1 and not km.passed
    assert km.runs["slow"] == 1
