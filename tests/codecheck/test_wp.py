"""The ``wp`` gate (issue 10 §2): Frama-C WP with CVC4 and Z3 proves every goal of the
generated supervisor's contracts (1-safety, each P-invariant kept, firing only when
enabled, plus the run-time-error guards of -wp-rte); a changed table entry leaves goals
unproved; Why3's configuration is created by the run, so no ~/.why3.conf is needed."""

from __future__ import annotations

import os
import shutil
from dataclasses import replace

import pytest

from codegen.c_printer import print_c
from codegen.errors import CodegenError
from codegen.supervisor import supervisor_model
from petrikit.analysis.bounds import state_space_bounds
from petrikit.analysis.reachability import explore
from petrikit.models import carry_feedback
from petrikit.net import NetBuilder
from verification.codecheck.wp import check_supervisor_wp, run_wp, why3_config
from verification.errors import CheckInputError, ToolError

pytestmark = pytest.mark.cc


@pytest.fixture(scope="module")
def carry_proof(tmp_path_factory):
    """WP on the whole carry-feedback supervisor, with a HOME that has no Why3 config."""
    net = carry_feedback()
    model = supervisor_model(net, state_space_bounds(explore(net)).max_tokens_in_place)
    home = tmp_path_factory.mktemp("home")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("HOME", str(home))
        result = check_supervisor_wp(print_c(model), tmp_path_factory.mktemp("wp"))
    assert not (home / ".why3.conf").exists()
    return model, result


def test_every_goal_of_the_carry_supervisor_is_proved(carry_proof):
    model, result = carry_proof
    assert result.passed, result.to_dict()["unproved"]
    assert result.proved == result.total >= 100 and result.unproved == ()
    assert result.by_prover["qed"] > 0 and set(result.provers) == {"cvc4", "z3"}
    names = {g.name for g in result.properties}
    prefix = "ep_carry_feedback_fire"
    for label in model.transition_ids:  # one behaviour per transition
        for clause in ("effect", "invariants_kept", "stays_bounded"):
            assert f"{prefix}_fires_{label}_ensures_{clause}" in names
    for clause in ("fires_only_when_enabled", "unchanged_unless_fired", "not_enabled"):
        assert f"{prefix}_ensures_{clause}" in names
    assert "ep_carry_feedback_initial_ensures_bounded" in names
    assert any(name.startswith(f"{prefix}_assert_rte_") for name in names)
    data = result.to_dict()
    assert data["passed"] is True and data["proved"] == data["total"] == result.total


def _ring():
    return (NetBuilder("ring").place("idle", tokens=1).place("busy")
            .transition("start", {"idle": 1}, {"busy": 1})
            .transition("stop", {"busy": 1}, {"idle": 1}).build())


def test_a_changed_table_entry_leaves_the_invariant_and_the_bound_unproved(tmp_path):
    """The C's N+ of ``start`` puts 2 tokens in ``busy``; the contract, printed from the net,
    says 1: the effect, the invariant idle + busy and 1-safety are no longer proved."""
    model = supervisor_model(_ring(), 1)
    assert model.p_invariants == ((1, 1),)
    sources = print_c(model)
    row = "    {0u, 1u}, /* start */"
    assert sources.source.count(row) == 1
    mutant = replace(sources, source=sources.source.replace(row, "    {0u, 2u}, /* start */"))
    result = check_supervisor_wp(mutant, tmp_path, goal_timeout_s=1,
                                 functions=["ep_ring_fire"])
    assert not result.passed and result.proved < result.total
    assert {g.name for g in result.unproved} == {
        "ep_ring_fire_fires_start_ensures_effect",
        "ep_ring_fire_fires_start_ensures_invariants_kept",
        "ep_ring_fire_fires_start_ensures_stays_bounded"}
    assert result.functions == ("ep_ring_fire",)
    # everything else about fire (the out-of-range and stop behaviours, the guards) still holds
    assert result.total - result.proved == 3


def test_the_invariants_the_contracts_state_are_checked_before_printing():
    with pytest.raises(CodegenError, match=r"P-invariant 0 of net 'ring' is not one: firing "
                                           r"start changes its weighted sum by 1"):
        supervisor_model(_ring(), 1, p_invariants=[(0, 1)])
    with pytest.raises(CodegenError, match=r"P-invariant 0 of net 'ring' is \[1, 1, 1\]: it "
                                           r"should hold 2 non-negative integers"):
        supervisor_model(_ring(), 1, p_invariants=[(1, 1, 1)])
    # none given: the contracts state none, and the bound is claimed from M0 alone
    bare = print_c(supervisor_model(_ring(), 1, p_invariants=()))
    assert "ep_ring_is_consistent(ep_ring_marking *m) = \\true;" in bare.source
    assert "invariants_kept" not in bare.source


def test_why3_config_is_written_where_the_run_says(tmp_path):
    config = why3_config(tmp_path / "conf")
    text = config.read_text()
    assert config == tmp_path / "conf" / "why3.conf"
    assert 'name = "CVC4"' in text and 'name = "Z3"' in text


def test_bad_input_and_a_missing_prover_are_one_line_errors(tmp_path, monkeypatch):
    source = tmp_path / "ring.c"
    with pytest.raises(CheckInputError, match=r"^C source .*ring\.c: no such file$"):
        run_wp([source])
    source.write_text("int ep_ring;\n")
    with pytest.raises(CheckInputError, match="goal_timeout_s is 0"):
        run_wp([source], goal_timeout_s=0)
    with pytest.raises(CheckInputError, match="provers is empty"):
        run_wp([source], provers=())
    # frama-c and why3 present, cvc4 missing
    tools = tmp_path / "bin"
    tools.mkdir()
    for name in ("frama-c", "why3", "z3"):
        path = shutil.which(name)
        assert path is not None, f"{name} is not installed: apt-get install -y frama-c-base why3 z3"
        os.symlink(path, tools / name)
    monkeypatch.setenv("PATH", str(tools))
    with pytest.raises(ToolError, match=r"^cvc4: not found on PATH; the wp check needs it "
                                        r"\(install it with `apt-get install -y cvc4`\)$"):
        run_wp([source])
