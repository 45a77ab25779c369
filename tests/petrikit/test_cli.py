"""The petrikit and eventplan command lines: output, JSON keys, exit codes, error lines."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from eventplan.cli import main as eventplan_main
from petrikit.cli import main as petrikit_main
from petrikit.models import CARRY_MODELS

MCC = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"


@pytest.fixture
def runner():
    return CliRunner()


def _export(runner, tmp_path, name):
    result = runner.invoke(petrikit_main, ["export-model", name])
    assert result.exit_code == 0, result.output
    path = tmp_path / f"{name}.pnml"
    path.write_text(result.stdout)
    return path


@pytest.mark.parametrize("name", list(CARRY_MODELS))
def test_export_model_reimports_to_the_same_net(runner, tmp_path, name):
    from petrikit.pnml import read_pnml

    assert read_pnml(_export(runner, tmp_path, name)) == CARRY_MODELS[name]()


def test_verify_json_tells_the_three_nets_apart(runner, tmp_path):
    reports = {}
    for name in CARRY_MODELS:
        path = _export(runner, tmp_path, name)
        result = runner.invoke(petrikit_main, ["verify", str(path), "--json"])
        assert result.exit_code == 0, result.output
        reports[name] = json.loads(result.stdout)
    for report in reports.values():
        for key in ("bounded", "bounds", "deadlock", "deadlock_trace", "quasi_live", "live",
                    "reversible", "states", "edges"):
            assert key in report
    printed, open_loop, feedback = (reports[n] for n in CARRY_MODELS)
    assert printed["bounded"] is True and printed["deadlock"] is True
    # One carry cycle: each of t1..t7 once (t5 and t6 may come in either order).
    assert len(printed["deadlock_trace"]) == 7
    assert sorted(printed["deadlock_trace"]) == ["t1", "t2", "t3", "t4", "t5", "t6", "t7"]
    assert printed["deadlock_marking"] == "{P2: 1, P3: 1}"
    assert open_loop["bounded"] is False and open_loop["bounds"]["P1"] == "inf"
    assert open_loop["pumping"]["P1"]["pump"] == ["t0"]
    assert feedback["safe"] is True and feedback["live"] is True
    assert feedback["reversible"] is True and feedback["deadlock"] is False
    assert {"P0": 1, "P1": 1} in feedback["invariants"]["p_semiflows"]
    assert feedback["states"] == 26 and feedback["edges"] == 48


def test_verify_queries_with_traces(runner, tmp_path):
    path = _export(runner, tmp_path, "carry-feedback")
    result = runner.invoke(petrikit_main, [
        "verify", str(path), "--json", "-q", "EF P6 >= 1 and P2 = 0", "-q", "AG P1 <= 1",
        "-q", "EF P1 >= 2",
    ])
    assert result.exit_code == 0, result.output
    queries = json.loads(result.stdout)["queries"]
    ef, ag, refuted = queries
    assert ef["verdict"] is True and ef["trace"][-1] == "t3"
    assert ag["verdict"] is True
    assert refuted["verdict"] is False and refuted["technique"] == "state_equation"


BAD_PNML = {
    "missing.pnml": (
        '<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">\n'
        '<place id="p"/>\n<arc id="a1" source="p" target="ghost"/>\n</page></net></pnml>',
        "missing.pnml:3: element 'a1': arc target 'ghost' is not a place or transition",
    ),
    "negative.pnml": (
        '<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">\n'
        '<place id="p"/><transition id="t"/>\n<arc id="a1" source="p" target="t">'
        "<inscription><text>-2</text></inscription></arc>\n</page></net></pnml>",
        "negative.pnml:3: element 'a1': inscription (arc weight) '-2' is negative",
    ),
    "malformed.pnml": ("<pnml><net id='n'\n<page>", "malformed.pnml:2: malformed XML"),
    "laughs.pnml": (
        '<?xml version="1.0"?>\n<!DOCTYPE l [<!ENTITY a "x"><!ENTITY b "&a;&a;&a;&a;">]>\n'
        "<pnml>&b;</pnml>",
        "laughs.pnml:2: XML entity declaration 'a' refused",
    ),
    "xxe.pnml": (
        '<?xml version="1.0"?>\n<!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]>\n'
        "<pnml>&e;</pnml>",
        "xxe.pnml:2: XML external entity declaration 'e' refused",
    ),
}


@pytest.mark.parametrize("name", list(BAD_PNML))
def test_bad_input_is_one_clear_line_and_exit_1(runner, tmp_path, name):
    text, message = BAD_PNML[name]
    path = tmp_path / name
    path.write_text(text)
    result = runner.invoke(petrikit_main, ["verify", str(path)])
    assert result.exit_code == 1
    assert result.stdout == ""
    assert len(result.stderr.strip().splitlines()) == 1
    assert result.stderr.startswith("error: ") and message in result.stderr
    assert "Traceback" not in result.stderr


def test_unknown_examination_and_missing_option(runner, monkeypatch):
    model = str(MCC / "Eratosthenes-PT-010")
    result = runner.invoke(petrikit_main, ["mcc", model, "-e", "Foo"])
    assert result.exit_code == 1
    assert result.stderr.startswith("error: unknown examination 'Foo'; known: StateSpace")
    monkeypatch.delenv("BK_EXAMINATION", raising=False)
    result = runner.invoke(petrikit_main, ["mcc", model])
    assert result.exit_code == 1
    assert "give --examination or set BK_EXAMINATION" in result.stderr


def test_mcc_reads_bk_examination(runner, monkeypatch):
    monkeypatch.setenv("BK_EXAMINATION", "ReachabilityDeadlock")
    result = runner.invoke(petrikit_main, ["mcc", str(MCC / "Eratosthenes-PT-010")])
    assert result.exit_code == 0
    assert result.stdout == "FORMULA ReachabilityDeadlock TRUE TECHNIQUES EXPLICIT\n"


def test_bad_query_names_the_column(runner, tmp_path):
    path = _export(runner, tmp_path, "carry-feedback")
    result = runner.invoke(petrikit_main, ["verify", str(path), "-q", "EF P99 > 1"])
    assert result.exit_code == 1
    assert result.stderr == (
        "error: query 'EF P99 > 1': column 4: unknown place 'P99' in net 'carry-feedback'\n"
    )


def test_usage_errors_exit_2(runner):
    assert runner.invoke(petrikit_main, ["verify"]).exit_code == 2
    assert runner.invoke(petrikit_main, ["mcc", "x", "--max-states", "0"]).exit_code == 2


def test_eventplan_demo_verifies_the_carry_nets(runner):
    result = runner.invoke(eventplan_main, ["demo", "--nets-only"])
    assert result.exit_code == 0, result.output
    assert "all verdicts as SPEC §3 requires" in result.stdout
    assert "deadlock:     yes after [t1 t2 t3 t4 " in result.stdout
    assert "t7] -> {P2: 1, P3: 1}" in result.stdout


def test_verify_writes_dot(runner, tmp_path):
    path = _export(runner, tmp_path, "carry-printed")
    dot = tmp_path / "graph.dot"
    result = runner.invoke(petrikit_main, ["verify", str(path), "--dot", str(dot)])
    assert result.exit_code == 0, result.output
    text = dot.read_text()
    assert text.startswith('digraph "carry-printed" {')
    assert text.count(" -> ") == 11


def test_dot_of_an_unbounded_net_writes_its_explored_prefix(runner, tmp_path):
    path = _export(runner, tmp_path, "carry-no-feedback")
    result = runner.invoke(petrikit_main, ["verify", str(path), "--dot", str(tmp_path / "g")])
    assert result.exit_code == 0, result.output
    assert "bounded:      no (unbounded: P1)" in result.stdout
    assert "// partial (state_limit): 10000 states" in (tmp_path / "g").read_text()


def test_eventplan_demo_json(runner):
    result = runner.invoke(eventplan_main, ["demo", "--json", "--nets-only"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["as_spec_requires"] is True
    assert data["nets"]["carry-feedback"]["live"] is True


def test_verify_settles_boundedness_by_exploration_when_coverability_runs_out(monkeypatch):
    import petrikit.verify as verify
    from petrikit import NetBuilder
    from petrikit.analysis.coverability import coverability

    # Not structurally bounded (t would pump q), but t is dead, so the net is bounded.
    net = (NetBuilder("dead-pump").place("a").place("q").place("p", tokens=1)
           .transition("t", {"a": 1}, {"a": 1, "q": 1}).transition("u", {"p": 1}, {"p": 1})
           .build())
    monkeypatch.setattr(verify, "COVERABILITY_SHARE", 1e-12)
    # really undecided
    assert coverability(net, max_seconds=1e-9).is_bounded is verify.Verdict.UNKNOWN
    report = verify.verify_net(net).to_dict()
    assert report["structurally_bounded"] is False
    assert report["bounded"] is True and report["states"] == 1
    assert report["bounds"] == {"a": 0, "q": 0, "p": 1}


def test_mcc_json_is_the_answers_as_data(runner):
    model = str(MCC / "Eratosthenes-PT-010")
    result = runner.invoke(petrikit_main, ["mcc", model, "-e", "ReachabilityDeadlock",
                                           "-e", "StateSpace", "--json"])
    assert result.exit_code == 0, result.output
    answers = json.loads(result.stdout)
    assert answers[0] == {"examination": "ReachabilityDeadlock", "key": "ReachabilityDeadlock",
                          "value": True, "techniques": ["EXPLICIT"], "reason": None,
                          "competes": True}
    lines = runner.invoke(petrikit_main, ["mcc", model, "-e", "ReachabilityDeadlock",
                                          "-e", "StateSpace"]).stdout.splitlines()
    assert len(answers) == len(lines) == 5
    states = answers[1]
    assert states["examination"] == "StateSpace" and states["key"] == "STATES"
    assert f"STATE_SPACE STATES {states['value']} TECHNIQUES EXPLICIT" == lines[1]


def test_export_model_json_holds_the_pnml(runner):
    plain = runner.invoke(petrikit_main, ["export-model", "carry-feedback"])
    result = runner.invoke(petrikit_main, ["export-model", "carry-feedback", "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout) == {"name": "carry-feedback", "pnml": plain.stdout}


def test_unknown_model_is_one_line_exit_1(runner):
    result = runner.invoke(petrikit_main, ["export-model", "carry-nothing"])
    assert result.exit_code == 1 and result.stdout == ""
    assert result.stderr == ("error: unknown model 'carry-nothing'; known: carry-printed, "
                             "carry-no-feedback, carry-feedback\n")


def test_max_seconds_must_be_positive_usage_error(runner, tmp_path):
    path = _export(runner, tmp_path, "carry-feedback")
    result = runner.invoke(petrikit_main, ["verify", str(path), "--max-seconds", "0"])
    assert result.exit_code == 2 and "x>0" in result.stderr
    help_text = runner.invoke(petrikit_main, ["verify", "--help"]).stdout
    assert "x>0" in help_text and "x>=0" not in help_text


def test_a_bug_is_not_reported_as_bad_input(runner, tmp_path, monkeypatch):
    import petrikit.verify as verify

    def broken(*args, **kwargs):
        raise KeyError("internal table")

    path = _export(runner, tmp_path, "carry-feedback")
    monkeypatch.setattr(verify, "verify_net", broken)
    result = runner.invoke(petrikit_main, ["verify", str(path)])
    # The KeyError escapes (click's runner records it), instead of an "error:" line.
    assert isinstance(result.exception, KeyError)
    assert "error:" not in result.stderr


def test_cli_limit_defaults_are_the_library_defaults(runner):
    from petrikit.analysis.reachability import ExplorationLimits
    from petrikit.cli import make_limits

    params = {p.name: p.default for p in petrikit_main.commands["verify"].params}
    assert make_limits(params["max_states"], params["max_memory_mb"],
                       params["max_seconds"]) == ExplorationLimits()


@pytest.mark.parametrize("name", list(CARRY_MODELS))
def test_verify_json_is_exactly_the_report_to_dict(runner, tmp_path, name):
    from petrikit.pnml import read_pnml
    from petrikit.verify import verify_net

    path = _export(runner, tmp_path, name)
    result = runner.invoke(petrikit_main, ["verify", str(path), "--json", "-q", "EF P1 >= 1"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout) == verify_net(read_pnml(path), ["EF P1 >= 1"]).to_dict()
