"""The symbolic engine on every MCC model: its lines equal the oracle's and the explicit
engine's, line for line (TECHNIQUES aside), for every examination it answers.

The pattern of test_mcc_oracle.py: the oracle's own answer files, and oracle.json for the
two StateSpace token maxima that some of them omit. Models of 10**5 states or more are
slow/mcc_large and compared with the oracle alone (test_mcc_oracle.py compares the explicit
engine with it); Philosophers-PT-000020 (3.5e9 states, beyond the explicit engine) takes
about two seconds and is in the default subset.
"""

from __future__ import annotations

import json

import pytest

from petrikit.analysis.reachability import ExplorationLimits
from petrikit.mcc.examinations import EXAMINATIONS, answer_examinations
from petrikit.pnml import read_pnml
from tests.conftest import shared_path
from tests.petrikit.test_mcc_oracle import _oracle_lines, _strip

MCC = shared_path("mcc")
EXPLICIT_BEYOND = {"Philosophers-PT-000020"}
# The default subset stays fast: the larger medium models join the slow run.
SLOW = {"Dekker-PT-010", "Peterson-PT-2", "LamportFastMutEx-PT-3", "TokenRing-PT-010",
        "SwimmingPool-PT-01", "Philosophers-PT-000010", "BridgeAndVehicles-PT-V04P05N02",
        "SharedMemory-PT-000005"}


def _models() -> list[str]:
    return sorted(d.name for d in MCC.iterdir() if (d / "oracle.json").is_file())


def _params() -> list:
    params = []
    for model in _models():
        states = json.loads((MCC / model / "oracle.json").read_text())["state_space"]["states"]
        # Philosophers-PT-000020 takes about a second symbolically: in the default subset.
        marks = ([] if model in EXPLICIT_BEYOND
                 else [pytest.mark.mcc_large, pytest.mark.slow] if states >= 100_000
                 else [pytest.mark.slow] if model in SLOW else [])
        params.append(pytest.param(model, marks=marks, id=model))
    return params


def _expected(model: str, examination: str) -> list[str]:
    expected = _oracle_lines(model, examination)
    if examination == "StateSpace":
        space = json.loads((MCC / model / "oracle.json").read_text())["state_space"]
        expected = sorted({*expected,
                           f"STATE_SPACE MAX_TOKEN_IN_PLACE {space['max_token_in_place']}",
                           f"STATE_SPACE MAX_TOKEN_PER_MARKING {space['max_token_per_marking']}"})
    return sorted(expected)


def _printed(answers) -> dict[str, list[str]]:
    printed: dict[str, list[str]] = {}
    for answer in answers:
        printed.setdefault(answer.examination, []).append(_strip(answer.line()))
    return {k: sorted(v) for k, v in printed.items()}


# Beyond the symbolic engine within the budget below, these examinations may answer
# CANNOT_COMPUTE (with a reason), and must otherwise be right: Peterson-PT-3's reachable set
# has a large BDD with the FORCE order (all nine take about 15 min with the default budget).
SYMBOLIC_HARD = {"Peterson-PT-3": set(EXAMINATIONS)}
BUDGET = ExplorationLimits(max_seconds=240)


@pytest.mark.parametrize("model", _params())
def test_symbolic_engine_matches_the_oracle_and_the_explicit_engine(model):
    net = read_pnml(MCC / model / "model.pnml")
    symbolic = answer_examinations(net, EXAMINATIONS, MCC / model, BUDGET, engine="symbolic")
    hard = SYMBOLIC_HARD.get(model, set())
    for answer in symbolic:  # an unanswered line says why, and only where allowed
        if answer.value is None:
            assert answer.examination in hard and answer.reason, answer
    symbolic = [a for a in symbolic if a.value is not None]
    got = _printed(symbolic)
    mismatches = [(ex, sorted(set(got[ex]) ^ set(_expected(model, ex))))
                  for ex in got if got[ex] != _expected(model, ex)]
    assert not mismatches, mismatches
    assert set(got) >= set(EXAMINATIONS) - hard
    # Every line was decided by the decision diagrams (Liveness may fall back to
    # Commoner's theorem, which is named TOPOLOGICAL).
    for answer in symbolic:
        assert answer.techniques in (("DECISION_DIAGRAMS",), ("TOPOLOGICAL",)), answer
    states = json.loads((MCC / model / "oracle.json").read_text())["state_space"]["states"]
    if states < 100_000 and not hard:  # else explicit = oracle is test_mcc_oracle's check
        explicit = _printed(answer_examinations(net, EXAMINATIONS, MCC / model,
                                                ExplorationLimits()))
        assert got == explicit
