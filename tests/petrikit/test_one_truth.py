"""One truth per question: verify, mcc and the Python API agree (issue 13 §2)."""

from __future__ import annotations

import json
import shutil

import pytest
from click.testing import CliRunner

from petrikit.analysis.properties import (
    Evidence,
    decide_deadlock,
    decide_liveness,
    decide_one_safe,
)
from petrikit.analysis.reachability import ExplorationLimits, explore
from petrikit.cli import main as petrikit_main
from petrikit.mcc.examinations import answer_examinations
from petrikit.net import NetBuilder, PetriNet
from petrikit.pnml import read_pnml, write_pnml
from petrikit.verdict import Verdict
from petrikit.verify import verify_net
from tests.conftest import shared_path


def unbounded_with_a_dead_marking() -> PetriNet:
    """grow pumps q while p holds its token; kill takes it, and then nothing fires."""
    return (NetBuilder("dead-one-step").place("p", tokens=1).place("q")
            .transition("grow", inputs={"p": 1}, outputs={"p": 1, "q": 1})
            .transition("kill", inputs={"p": 1}).build())


def with_a_dead_transition() -> PetriNet:
    """t and u swap a token between p and q; never needs r, which stays empty."""
    return (NetBuilder("dead-transition").place("p", tokens=1).place("q").place("r")
            .transition("t", inputs={"p": 1}, outputs={"q": 1})
            .transition("u", inputs={"q": 1}, outputs={"p": 1})
            .transition("never", inputs={"r": 1}, outputs={"p": 1}).build())


def mcc_dir(tmp_path, net: PetriNet):
    (tmp_path / "model.pnml").write_bytes(write_pnml(net))
    return tmp_path


SMALL = ExplorationLimits(max_states=10_000, max_seconds=60)


def mcc_value(net: PetriNet, examination: str, limits: ExplorationLimits = SMALL,
              tmp_path=None, engine: str = "auto") -> bool | None:
    answers = answer_examinations(net, [examination], tmp_path, limits, engine=engine)
    assert len(answers) == 1
    return answers[0].value


def test_a_dead_marking_one_step_away_is_found_by_verify_as_by_mcc():
    net = unbounded_with_a_dead_marking()
    report = verify_net(net, ["EF p = 0"], SMALL)
    data = report.to_dict()
    assert data["bounded"] is False
    assert data["deadlock"] is True and data["deadlock_trace"] == ["kill"]
    assert data["live"] is False
    assert data["queries"][0]["verdict"] is True
    assert mcc_value(net, "ReachabilityDeadlock") is True
    assert mcc_value(net, "Liveness") is False
    # The Python API: the same procedure.
    evidence = Evidence(net, explore(net, ExplorationLimits(max_states=100)))
    assert decide_deadlock(evidence).has_deadlock is Verdict.TRUE


def test_dekker_one_safe_under_a_small_state_limit_is_the_same_in_both():
    net = read_pnml(shared_path("mcc", "Dekker-PT-010", "model.pnml"))
    limits = ExplorationLimits(max_states=200, max_seconds=60)
    # The explicit engine's partial run (auto would answer from the symbolic set).
    data = verify_net(net, limits=limits, engine="explicit").to_dict()
    value = mcc_value(net, "OneSafe", limits, engine="explicit")
    assert data["exploration"] == "state_limit" and data["states_explored"] == 200
    assert value is True
    assert data["safe"] is True and data["safe_techniques"] == ["STATE_EQUATION"]


def test_quasi_liveness_false_on_a_complete_graph(tmp_path):
    net = with_a_dead_transition()
    data = verify_net(net).to_dict()
    assert data["quasi_live"] is False
    assert data["quasi_live_transitions"]["never"] is False
    assert mcc_value(net, "QuasiLiveness") is False
    result = CliRunner().invoke(petrikit_main, ["mcc", str(mcc_dir(tmp_path, net)), "-e",
                                                "QuasiLiveness", "--max-states", "1000"])
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("FORMULA QuasiLiveness FALSE")


@pytest.mark.parametrize("net_factory", [unbounded_with_a_dead_marking, with_a_dead_transition])
def test_verify_and_mcc_agree_on_every_global_property(net_factory):
    net = net_factory()
    data = verify_net(net, limits=SMALL).to_dict()
    for examination, key in (("ReachabilityDeadlock", "deadlock"), ("OneSafe", "safe"),
                             ("QuasiLiveness", "quasi_live"), ("Liveness", "live")):
        assert mcc_value(net, examination) == data[key], examination
    evidence = Evidence(net, explore(net, ExplorationLimits(max_states=10_000)))
    assert decide_one_safe(evidence).verdict.to_json() == data["safe"]
    assert decide_liveness(evidence).is_quasi_live.to_json() == data["quasi_live"]


def test_partial_runs_report_states_and_edges_explored():
    net = read_pnml(shared_path("mcc", "Dekker-PT-010", "model.pnml"))
    from petrikit.verify import format_report
    report = verify_net(net, limits=ExplorationLimits(max_states=200, max_seconds=60),
                        engine="explicit")
    data = report.to_dict()
    assert data["states_explored"] == 200 and data["edges_explored"] > 0
    assert (f"partial (state_limit): 200 states, {data['edges_explored']} edges explored"
            in format_report(report))


def test_dot_of_an_unbounded_net_writes_the_explored_prefix_marked_partial(tmp_path):
    (tmp_path / "n.pnml").write_bytes(write_pnml(unbounded_with_a_dead_marking()))
    dot = tmp_path / "g.dot"
    result = CliRunner().invoke(petrikit_main, ["verify", str(tmp_path / "n.pnml"), "--json",
                                                "--max-states", "500000", "--dot", str(dot)])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["bounded"] is False  # the report is kept
    text = dot.read_text()
    assert "// partial (state_limit): 100 states" in text
    assert 'label="partial (state_limit)' in text
    assert " -> " in text


def test_dot_of_a_partial_graph_keeps_the_report(tmp_path):
    src = shared_path("mcc", "Dekker-PT-010", "model.pnml")
    shutil.copy(src, tmp_path / "model.pnml")
    dot = tmp_path / "g.dot"
    result = CliRunner().invoke(petrikit_main, ["verify", str(tmp_path / "model.pnml"),
                                                "--max-states", "50", "--dot", str(dot),
                                                "--engine", "explicit"])
    assert result.exit_code == 0, result.output
    assert "partial (state_limit): 50 states" in result.stdout
    assert "// partial (state_limit): 50 states" in dot.read_text()


def test_a_partial_mcc_run_says_how_far_it_explored(shared_dir):
    """The contest lines have no place for it, so it is a note on stderr (issue 13 §2)."""
    from click.testing import CliRunner

    from petrikit.cli import main as petrikit_main

    result = CliRunner().invoke(petrikit_main, [
        "mcc", str(shared_dir / "mcc" / "Dekker-PT-010"), "-e", "StateSpace",
        "--max-states", "100", "--engine", "explicit"])
    assert result.exit_code == 0
    assert result.stderr == "note: exploration stopped (state_limit) after 100 states and " \
                            "159 edges\n"
    assert "STATE_SPACE STATES CANNOT_COMPUTE" in result.stdout
    complete = CliRunner().invoke(petrikit_main, [
        "mcc", str(shared_dir / "mcc" / "Dekker-PT-010"), "-e", "StateSpace"])
    assert complete.stderr == ""


def test_the_default_engine_answers_past_the_explicit_state_limit(shared_dir):
    """`mcc` and `verify` pick the engine by default (auto): past --max-states the symbolic
    set answers, with the oracle's numbers, where the explicit engine alone cannot."""
    import json

    from click.testing import CliRunner

    from petrikit.cli import main as petrikit_main

    model = shared_dir / "mcc" / "Dekker-PT-010"
    oracle = json.loads((model / "oracle.json").read_text())
    result = CliRunner().invoke(petrikit_main, [
        "mcc", str(model), "-e", "StateSpace", "--max-states", "100"])
    assert result.exit_code == 0, result.output
    lines = [line.split() for line in result.stdout.splitlines()]
    states = next(line for line in lines if line[1] == "STATES")
    assert states[2] == str(oracle["state_space"]["states"])
    assert states[3:] == ["TECHNIQUES", "DECISION_DIAGRAMS"]
    verify = CliRunner().invoke(petrikit_main, [
        "verify", str(model / "model.pnml"), "--max-states", "100", "--json"])
    assert verify.exit_code == 0, verify.output
    report = json.loads(verify.stdout)
    assert report["engine"] == "symbolic"
    assert report["states"] == oracle["state_space"]["states"]


def test_auto_answers_from_a_complete_probe_only_where_asked(shared_dir):
    """Dekker-PT-010: its structural bounds allow 2^50 markings, so `auto` probes; the probe
    finds all 6144 states. Within 10^5 states the explicit engine would fit: `verify` keeps
    it (its queries and --dot read the graph), `mcc` answers from the complete set."""
    from petrikit.analysis.reachability import ExplorationLimits
    from petrikit.mcc.examinations import answer_examinations
    from petrikit.pnml import read_pnml
    from petrikit.symbolic.answers import count_states
    from petrikit.symbolic.engine import choose_engine

    model = shared_dir / "mcc" / "Dekker-PT-010"
    net = read_pnml(model / "model.pnml")
    limits = ExplorationLimits(max_states=100_000)
    assert choose_engine(net, "auto", limits).engine == "explicit"
    kept = choose_engine(net, "auto", limits, keep_complete_probe=True)
    assert kept.engine == "symbolic" and kept.space is not None
    assert count_states(kept.space) == 6144
    states = next(a for a in answer_examinations(net, ["StateSpace"], model, limits)
                  if a.key == "STATES")
    assert (states.value, states.techniques) == (6144, ("DECISION_DIAGRAMS",))
