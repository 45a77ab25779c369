"""``petrikit batch``: the model folders, the oracle's answers, the per-task limit (a task
over its time is killed and answers CANNOT_COMPUTE), the agreement count, and the command
on a 2-worker LocalCluster."""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from petrikit.batch import (
    BatchError,
    BatchTask,
    TaskLimits,
    TaskOutcome,
    agreement,
    answer_task,
    expected_keys,
    find_models,
    oracle_answers,
)
from petrikit.cli import main
from petrikit.mcc.context import Answer
from tests.conftest import shared_path

SMALL = ("Dekker-PT-010", "Peterson-PT-2")


def _mcc() -> Path:
    return shared_path("mcc")


def test_find_models_takes_a_model_or_a_folder_of_models(tmp_path):
    mcc = _mcc()
    everything = find_models([mcc])
    assert len(everything) == 26 and everything == sorted(everything)
    assert find_models([mcc / "Dekker-PT-010", mcc]) [0] == mcc / "Dekker-PT-010"
    assert len(find_models([mcc / "Dekker-PT-010", mcc])) == 26  # none twice
    with pytest.raises(BatchError, match="neither holds model.pnml"):
        find_models([tmp_path])
    with pytest.raises(BatchError, match="no such folder"):
        find_models([tmp_path / "absent"])


def test_oracle_answers_from_the_out_files():
    dekker = _mcc() / "Dekker-PT-010"
    assert oracle_answers(dekker, "StateSpace") == {
        "STATES": "6144", "TRANSITIONS": "171530", "MAX_TOKEN_IN_PLACE": "1",
        "MAX_TOKEN_PER_MARKING": "20"}
    assert oracle_answers(dekker, "ReachabilityDeadlock") == {"ReachabilityDeadlock": "FALSE"}
    bounds = oracle_answers(dekker, "UpperBounds")
    assert len(bounds) == 16 and set(bounds) == set(expected_keys(dekker, "UpperBounds"))
    assert oracle_answers(dekker, "LTLFireability") is None


def _outcome(answers, oracle, status="ok"):
    return TaskOutcome(BatchTask(Path("M"), "UpperBounds"), status, tuple(answers), 1.0, "",
                       oracle)


def test_agreement_counts_agree_disagree_and_unanswered():
    outcomes = [
        _outcome([Answer("UpperBounds", "a", 1), Answer("UpperBounds", "b", 2),
                  Answer("UpperBounds", "c", None), Answer("UpperBounds", "d", 4)],
                 {"a": "1", "b": "3", "c": "5"}),
        _outcome([Answer("UpperBounds", "e", True)], None, status="timeout"),
    ]
    summary = agreement(outcomes)
    assert (summary["answers"], summary["with_oracle"]) == (5, 3)
    assert (summary["agree"], summary["disagree"], summary["unanswered"]) == (1, 1, 1)
    assert summary["timeouts"] == 1
    assert summary["disagreements"] == [{"model": "M", "examination": "UpperBounds",
                                         "key": "b", "value": "2", "oracle": "3"}]


@pytest.mark.slow
def test_a_task_agrees_with_the_oracle():
    outcome = answer_task(BatchTask(_mcc() / "Dekker-PT-010", "StateSpace"), TaskLimits(60))
    assert outcome.status == "ok"
    assert [r["agrees"] for r in outcome.rows()] == [True] * 4
    # The child's default engine is auto: Dekker-PT-010's set is symbolic (its structural
    # bounds allow 2^50 markings, the probe finds 6144).
    assert outcome.rows()[0]["line"] == "STATE_SPACE STATES 6144 TECHNIQUES DECISION_DIAGRAMS"


@pytest.mark.slow
def test_a_task_over_its_time_is_killed_and_answers_cannot_compute():
    # 0.1 s of budget and 0.5 s of grace: the child cannot even start in time
    task = BatchTask(_mcc() / "Dekker-PT-010", "UpperBounds")
    start = time.perf_counter()
    outcome = answer_task(task, TaskLimits(timeout_s=0.1, kill_grace_s=0.5))
    assert time.perf_counter() - start < 5
    assert outcome.status == "timeout"
    assert "killed after" in outcome.error
    lines = [a.line() for a in outcome.answers]
    assert len(lines) == 16
    assert all(line.endswith(" CANNOT_COMPUTE") for line in lines)
    assert agreement([outcome])["unanswered"] == 16


@pytest.mark.slow
def test_the_command_on_a_local_cluster(tmp_path):
    dirs = [str(_mcc() / name) for name in SMALL]
    out_csv = tmp_path / "answers.csv"
    result = CliRunner().invoke(main, ["batch", *dirs, "-e", "ReachabilityDeadlock",
                                       "-e", "StateSpace", "--workers", "2", "--timeout",
                                       "60", "--csv", str(out_csv), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert [(t["model"], t["examination"]) for t in data["tasks"]] == [
        (m, e) for m in SMALL for e in ("ReachabilityDeadlock", "StateSpace")]
    assert data["agreement"]["agree"] == data["agreement"]["with_oracle"] == 10
    with out_csv.open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 10 and {r["agrees"] for r in rows} == {"True"}
    assert rows[0]["line"].startswith("FORMULA ReachabilityDeadlock FALSE TECHNIQUES ")
    assert "10 of 10 oracle answers agree" in result.stderr


@pytest.mark.parametrize("args, message", [
    (["-e", "Nope"], "--examination 'Nope': unknown"),
    (["-e", "StateSpace", "--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "1"],
     "cannot connect within 1 s"),
    (["-e", "StateSpace", "--scheduler", "nonsense"], "not a scheduler address"),
])
def test_bad_input_is_one_line(args, message):
    result = CliRunner().invoke(main, ["batch", str(_mcc() / "Dekker-PT-010"), *args])
    assert result.exit_code == 1, result.output
    assert message in result.output and "Traceback" not in result.output
