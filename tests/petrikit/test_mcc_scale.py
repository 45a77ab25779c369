"""The two scale-limit models: one explored exactly, one answered from structure and walks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from petrikit.analysis.reachability import ExplorationLimits
from petrikit.mcc.examinations import EXAMINATIONS, answer_examinations
from petrikit.pnml import read_pnml

MCC = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"


def _model(name: str) -> Path:
    path = MCC / name
    if not path.is_dir():
        pytest.fail(f"{path} is missing: needs ../shared/mcc", pytrace=False)
    return path


def _oracle_lines(model: Path) -> dict[tuple[str, str], str]:
    answers = {}
    for out in (model / "oracle").glob("*.out"):
        for line in out.read_text().splitlines()[1:]:
            words = line.split()
            answers[(words[0], words[1])] = words[2]
    return answers


@pytest.mark.slow
@pytest.mark.mcc_large
def test_swimming_pool_03_is_explored_exactly_in_under_4_gb():
    model = _model("SwimmingPool-PT-03")
    oracle = json.loads((model / "oracle.json").read_text())["state_space"]
    # VmHWM, not ru_maxrss: a forked child inherits the parent's ru_maxrss, and this
    # pytest process may hold gigabytes from an earlier test.
    script = (
        "import re, sys\n"
        "from petrikit.cli import main\n"
        "try:\n"
        f"    main(['mcc', {str(model)!r}, '-e', 'StateSpace', '--engine', 'explicit'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "status = open('/proc/self/status').read()\n"
        "print('RSS_KB', re.search(r'VmHWM:\\s+(\\d+)', status).group(1), file=sys.stderr)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, check=True)
    assert done.stdout.splitlines() == [
        f"STATE_SPACE STATES {oracle['states']} TECHNIQUES EXPLICIT",
        f"STATE_SPACE TRANSITIONS {oracle['transitions']} TECHNIQUES EXPLICIT",
        f"STATE_SPACE MAX_TOKEN_IN_PLACE {oracle['max_token_in_place']} TECHNIQUES EXPLICIT",
        f"STATE_SPACE MAX_TOKEN_PER_MARKING {oracle['max_token_per_marking']} "
        "TECHNIQUES EXPLICIT",
    ]
    rss_kb = int(done.stderr.split("RSS_KB")[-1])
    assert rss_kb * 1024 < 4 * 2**30, f"peak RSS {rss_kb / 2**20:.2f} GiB"


@pytest.mark.slow
def test_philosophers_20_answers_what_structure_and_walks_can_prove():
    model = _model("Philosophers-PT-000020")
    net = read_pnml(model / "model.pnml")
    # 3.5e9 states: the exploration is cut at 10^6 on purpose.
    limits = ExplorationLimits(max_states=1_000_000, max_seconds=120)
    answers = answer_examinations(net, EXAMINATIONS, model, limits, engine="explicit")
    oracle = _oracle_lines(model)
    undecided = []
    for answer in answers:
        words = answer.line().split()
        if words[2] == "CANNOT_COMPUTE":
            undecided.append(answer)
            continue
        assert oracle[(words[0], words[1])] == words[2], answer.line()
    global_answers = {a.examination: a.value for a in answers if a.key == a.examination}
    assert global_answers == {
        "ReachabilityDeadlock": True, "OneSafe": True, "QuasiLiveness": True,
        "Liveness": False, "StableMarking": False,
    }
    formulas = [a for a in answers if a.examination in ("UpperBounds",
                "ReachabilityCardinality", "ReachabilityFireability")]
    assert all(a.value is not None for a in formulas if a.examination == "UpperBounds")
    undecided_formulas = [a for a in undecided if a.examination != "StateSpace"]
    # Measured: every one of the 48 formulas is decided (seeded walks, so deterministic).
    assert not undecided_formulas, [a.key for a in undecided_formulas]
    assert {a.key for a in undecided if a.examination == "StateSpace"} == {
        "STATES", "TRANSITIONS", "MAX_TOKEN_IN_PLACE", "MAX_TOKEN_PER_MARKING"}
