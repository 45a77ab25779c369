"""Every examination of every MCC model that fits the CI budget, against the contest oracle.

The oracle's own answer lines (``oracle/<model>-<EX>.out``) are compared line by line with
what ``petrikit mcc --engine explicit`` prints, the TECHNIQUES part aside; StateSpace's two
token maxima, which some of those files omit, are compared with ``oracle.json``. The
symbolic engine's lines are compared in test_symbolic_oracle.py; ``auto`` (the default)
picks one of the two (test_one_truth.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from petrikit.analysis.reachability import ExplorationLimits
from petrikit.mcc.examinations import EXAMINATIONS, answer_examinations
from petrikit.pnml import read_pnml

MCC = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"
SUFFIX = {"StateSpace": "SS", "ReachabilityDeadlock": "RD", "OneSafe": "OS",
          "QuasiLiveness": "QL", "Liveness": "L", "StableMarking": "SM", "UpperBounds": "UB",
          "ReachabilityCardinality": "RC", "ReachabilityFireability": "RF"}
# Beyond explicit enumeration: answered from structure and walks in test_mcc_scale.py.
SCALE_LIMIT = {"Philosophers-PT-000020"}


def _models() -> list[str]:
    if not MCC.is_dir():
        pytest.fail(f"{MCC} is missing: the MCC oracle suite needs ../shared/mcc", pytrace=False)
    return sorted(d.name for d in MCC.iterdir() if (d / "oracle.json").is_file())


def _oracle_lines(model: str, examination: str) -> list[str]:
    text = (MCC / model / "oracle" / f"{model}-{SUFFIX[examination]}.out").read_text()
    return [_strip(line) for line in text.splitlines()[1:] if line.strip()]


def _strip(line: str) -> str:
    return line.split(" TECHNIQUES")[0].strip()


def _params() -> list:
    params = []
    for model in _models():
        if model in SCALE_LIMIT:
            continue
        states = json.loads((MCC / model / "oracle.json").read_text())["state_space"]["states"]
        marks = [pytest.mark.mcc_large, pytest.mark.slow] if states >= 100_000 else []
        params.append(pytest.param(model, marks=marks, id=model))
    return params


def test_the_oracle_set_is_complete():
    # 26 models, all but Philosophers-PT-000020 explored exactly here.
    assert len(_models()) == 26


@pytest.mark.parametrize("model", _params())
def test_every_examination_matches_the_oracle(model):
    oracle = json.loads((MCC / model / "oracle.json").read_text())
    net = read_pnml(MCC / model / "model.pnml")
    answers = answer_examinations(net, EXAMINATIONS, MCC / model, ExplorationLimits(),
                                  engine="explicit")
    printed: dict[str, list[str]] = {}
    for answer in answers:
        printed.setdefault(answer.examination, []).append(_strip(answer.line()))
    mismatches = []
    for examination in EXAMINATIONS:
        expected = _oracle_lines(model, examination)
        got = printed[examination]
        if examination == "StateSpace":
            space = oracle["state_space"]
            # Some oracle files omit the two token maxima; oracle.json has them all.
            expected = sorted({*expected,
                f"STATE_SPACE MAX_TOKEN_IN_PLACE {space['max_token_in_place']}",
                f"STATE_SPACE MAX_TOKEN_PER_MARKING {space['max_token_per_marking']}",
            })
        if sorted(got) != sorted(expected):
            mismatches.append((examination, sorted(set(got) ^ set(expected))))
    assert not mismatches, mismatches
