"""The follow rule of a synchronised step in the generated code (issue 9 §2).

``<prefix>_follow`` against :func:`eventplan.controller.sync.follow`: the generated C and the
generated Python give the reference's leader and the bits of its offset, for one or two
arms, errors under, near and past the thresholds, paths in any direction (or none, a turn),
with and without a leader of the last cycle; a bad count, leader, threshold, error or
direction is flagged with no leader and a zero offset.
"""

from __future__ import annotations

import math
import struct
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from codegen.controller_c import print_controller_c
from codegen.controller_program import FLAG_BAD_INPUT, FLAG_NONFINITE, step_program
from codegen.controller_py import print_controller_python
from eventplan.controller.generated import GeneratedController
from eventplan.controller.sync import FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M, follow
from eventplan.experiment.world_setup import world_config
from eventplan.task import load_task
from tests.codegen.test_sync_codegen import _mutate
from verification.sim.scenarios import controller_model

pytestmark = pytest.mark.cc

#: Error components: the thresholds' scale and well past them [m].
_COMPONENT = st.one_of(st.floats(-2 * FOLLOW_ENGAGE_M, 2 * FOLLOW_ENGAGE_M),
                       st.floats(-0.05, 0.05), st.sampled_from([0.0, FOLLOW_ENGAGE_M,
                                                                FOLLOW_RELEASE_M]))


@pytest.fixture(scope="module")
def controllers(tmp_path_factory):
    task = load_task("carry")
    config = world_config(task)
    models = [controller_model(config, i) for i in range(2)]
    names = [arm.name for arm in task.arms]
    folder = tmp_path_factory.mktemp("follow")
    return (GeneratedController(models, names, "c", folder),
            GeneratedController(models, names, "python", folder))


#: Path directions: the axes, a diagonal, none (a step that only turns).
_DIRECTION = st.sampled_from([(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -1.0),
                              (0.6, 0.0, 0.8), (0.0, 0.0, 0.0)])

#: Along x, the two arms' paths.
_ALONG_X = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])


@st.composite
def cases(draw: st.DrawFn) -> tuple[int | None, np.ndarray, np.ndarray]:
    n = draw(st.integers(1, 2))
    errors = np.array([[draw(_COMPONENT) for _ in range(3)] for _ in range(n)])
    if n == 2 and draw(st.booleans()):  # a follower on its shifted point, give or take
        errors[1] = errors[0] + np.array([draw(st.floats(-1e-3, 1e-3)) for _ in range(3)])
    directions = np.array([draw(_DIRECTION) for _ in range(n)])
    previous = draw(st.one_of(st.none(), st.integers(0, n - 1)))
    return previous, errors, directions


def _bits(values: tuple[float, ...]) -> bytes:
    return b"".join(struct.pack("<d", v) for v in values)


@given(case=cases())
def test_the_generated_follow_is_the_reference_follow(controllers, case):
    previous, errors, directions = case
    expected = follow(previous, errors, directions)
    for ctl in controllers:
        leader, offset, flags = ctl.follow(-1 if previous is None else previous, errors,
                                           directions, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M)
        assert flags == 0
        assert leader == (-1 if expected.leader is None else expected.leader)
        assert _bits(offset) == _bits(tuple(expected.offset_m))


def test_the_rule_engages_holds_hands_over_and_lets_go():
    pushed = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2 * FOLLOW_ENGAGE_M]])
    assert follow(None, pushed, _ALONG_X).leader == 1
    assert follow(None, pushed * 0.9 / 2, _ALONG_X).leader is None  # under the engage threshold
    # the follower on its shifted point: the leader keeps the lead, the follower gets its error
    held = follow(1, np.array([[0.0, 0.0, 1.9e-3], [0.0, 0.0, 2e-3]]), _ALONG_X)
    assert held.leader == 1
    np.testing.assert_array_equal(held.offset(0), [0.0, 0.0, 2e-3])
    assert held.offset(1) is None
    # the follower pushed off its shifted point more than the leader is off its own: it leads
    assert follow(1, np.array([[0.0, 5e-3, 2e-3], [0.0, 0.0, 2e-3]]), _ALONG_X).leader == 0
    # between release and engage the leader stays; under release it is let go
    assert follow(1, np.array([[0.0, 0.0, 3e-4], [0.0, 0.0, 3e-4]]), _ALONG_X).leader == 1
    let_go = follow(1, np.array([[0.0, 0.0, 2e-4], [0.0, 0.0, 2e-4]]), _ALONG_X)
    assert let_go.leader is None and let_go.offset(0) is None
    np.testing.assert_array_equal(let_go.offset_m, np.zeros(3))


def test_a_lead_along_the_path_is_no_push_but_is_followed_once_a_push_leads():
    """An arm ahead of its reference along its path (the reference stopped under it) does
    not lead: only a push moves an arm off its straight path. A leader pushed across and
    ahead gives its whole error (the part along too: the common reference waits for an arm
    that lags, not for one pushed ahead), and is held until its whole error is back under
    the release threshold (its lead along the path after the push is gone)."""
    ahead = np.array([[5e-3, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert follow(None, ahead, _ALONG_X).leader is None
    # a turn alone has no direction: its whole error is across, and leads
    turning = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert follow(None, ahead, turning).leader == 0
    pushed = np.array([[0.0, 0.0, 0.0], [4e-3, 1e-3, 0.0]])
    led = follow(None, pushed, _ALONG_X)
    assert led.leader == 1
    np.testing.assert_array_equal(led.offset(0), [4e-3, 1e-3, 0.0])
    # the push gone, the lead along remains: still led, the follower still shifted
    lead = np.array([[4e-3, 0.0, 0.0], [4e-3, 0.0, 0.0]])
    assert follow(1, lead, _ALONG_X).leader == 1
    # a follower that lags on its shifted point along its path is not the one pushed
    lagging = np.array([[-6e-3, 0.0, 0.0], [4e-3, 0.0, 0.0]])
    assert follow(1, lagging, _ALONG_X).leader == 1
    # across its path it is
    assert follow(1, np.array([[4e-3, 5e-3, 0.0], [4e-3, 0.0, 0.0]]), _ALONG_X).leader == 0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_error_is_flagged_with_no_leader(controllers, bad):
    errors = np.array([[0.0, 0.01, 0.0], [0.0, 0.0, bad]])
    for ctl in controllers:
        assert ctl.follow(0, errors, _ALONG_X, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M) == (
            -1, (0.0, 0.0, 0.0), FLAG_NONFINITE)
        # and a direction that is not finite
        assert ctl.follow(0, np.zeros((2, 3)), np.array([[1.0, 0.0, 0.0], [bad, 0.0, 0.0]]),
                          FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M) == (
            -1, (0.0, 0.0, 0.0), FLAG_NONFINITE)


@pytest.mark.parametrize(("n", "previous", "engage", "release"), [
    (0, -1, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M), (3, -1, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M),
    (-1, -1, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M), (2, 2, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M),
    (2, -2, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M), (1, 1, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M),
    (2, -1, math.nan, FOLLOW_RELEASE_M), (2, -1, FOLLOW_ENGAGE_M, -1e-4),
    (2, -1, math.inf, FOLLOW_RELEASE_M)])
def test_a_bad_count_leader_or_threshold_is_flagged_with_no_leader(controllers, n, previous,
                                                                    engage, release):
    errors = np.array([[0.0, 0.01, 0.0], [0.0, 0.0, 0.0]])
    for ctl in controllers:
        assert ctl.follow(previous, errors, _ALONG_X, engage, release, n) == (
            -1, (0.0, 0.0, 0.0), FLAG_BAD_INPUT)


def test_a_broken_printer_is_caught(controllers, tmp_path):
    """A mutant program (the offset taken from the follower pushed furthest instead of the
    leader): its C and Python agree with each other, and both differ from the reference."""
    c, _ = controllers
    model = c.model
    program = step_program(model)
    functions = tuple(replace(f, body=_mutate(f.body, "errors[3 * leader + k]",
                                              "errors[3 * pushed + k]"))
                      if f.name == "follow" else f for f in program.functions)
    assert functions != program.functions
    mutant = replace(program, functions=functions)
    models = [controller_model(world_config(load_task("carry")), i) for i in range(2)]
    names = [arm.name for arm in model.arms]
    mutants = (GeneratedController(models, names, "c", tmp_path,
                                   code=print_controller_c(model, mutant)),
               GeneratedController(models, names, "python", tmp_path,
                                   code=print_controller_python(model, mutant)))
    # a follower 0.1 mm off its shifted point: the leader keeps the lead and gives its error
    errors = np.array([[0.0, 0.0, 3e-3], [0.0, 0.0, 2.9e-3]])
    expected = follow(1, errors, _ALONG_X)
    assert expected.leader == 1
    results = [ctl.follow(1, errors, _ALONG_X, FOLLOW_ENGAGE_M, FOLLOW_RELEASE_M)
               for ctl in mutants]
    assert results[0] == results[1]
    assert results[0][0] == 1 and results[0][1] != tuple(expected.offset_m)
