"""The block metrics of issue 9 §4 on series shaped like the measured ones: the release is when
the stick last touched, a stop is a median speed under the threshold while it touches, and the
speed after release is the resumed event's."""

from __future__ import annotations

import numpy as np
import pytest

from eventplan.experiment.block_metrics import (
    BlockSeries,
    release_time,
    slowest_touching,
    speed_after_release,
    stop_time,
    trailing_median,
)

DT = 1e-3


def _series(t_end: float, force, speed, rate=None, in_event=None, stick_back: float = np.inf):
    t = np.arange(0.0, t_end, DT)
    return BlockSeries(t_s=t, speed_m_s=speed(t), path_rate_m_s=(rate or speed)(t),
                       force_n=force(t), in_event=np.ones_like(t, dtype=bool) if in_event is None
                       else in_event(t), stick_out=t <= stick_back)


def test_a_shove_while_the_stick_still_touches_is_not_the_speed_after_release():
    # campaign run 4 (eventplan run --campaign-seed 1 --campaign-index 4): the block's nominal
    # end at 10.6 s, the stick withdraws from 11.07 s and parks at 11.53 s; the arm, still on
    # the stick, is shoved back at 2.8 m/s at 11.0 s; afterwards it resumes at about 0.43 m/s
    force = lambda t: np.where(t < 11.05, 100.0, 0.0)  # noqa: E731
    speed = lambda t: np.where((t > 10.99) & (t < 11.01), 2.8, 0.43)  # noqa: E731
    s = _series(15.0, force, speed, stick_back=11.53)
    release = release_time(s)
    assert release == pytest.approx(11.049, abs=2 * DT)
    tool, path = speed_after_release(s, release)
    assert tool == pytest.approx(0.43) and path == pytest.approx(0.43)


def test_release_is_none_while_the_stick_still_touches_at_the_end():
    s = _series(5.0, lambda t: np.full_like(t, 50.0), lambda t: np.zeros_like(t))
    assert release_time(s) is None


def test_a_touch_after_the_stick_is_parked_is_not_the_stick():
    # the arm touches something else (a workpiece) after the stick is back in its park
    force = lambda t: np.where((t < 2.0) | (t > 4.0), 30.0, 0.0)  # noqa: E731
    s = _series(5.0, force, lambda t: np.full_like(t, 0.1), stick_back=3.0)
    assert release_time(s) == pytest.approx(2.0 - DT, abs=2 * DT)


def test_the_speed_after_release_is_the_blocked_events_not_the_next_ones():
    # the blocked event ends 1 s after release; the next event (another v_max) runs faster
    speed = lambda t: np.where(t < 3.0, 0.3, 0.9)  # noqa: E731
    s = _series(6.0, lambda t: np.where(t < 2.0, 10.0, 0.0), speed,
                in_event=lambda t: t < 3.0)
    tool, _ = speed_after_release(s, release_time(s))
    assert tool == pytest.approx(0.3)
    # an event that ends at release leaves nothing to watch
    s = _series(6.0, lambda t: np.where(t < 2.0, 10.0, 0.0), speed,
                in_event=lambda t: t < 2.0)
    assert speed_after_release(s, release_time(s)) == (None, None)


def test_path_speed_is_the_rate_along_the_path_not_the_spring_back():
    # block-free: after release the tool returns sideways (0.32 m/s) while it moves along the
    # path at 0.385 m/s: tool speed 0.5 m/s, path speed 0.385 m/s
    s = _series(4.0, lambda t: np.where(t < 1.0, 45.0, 0.0),
                lambda t: np.full_like(t, np.hypot(0.385, 0.32)),
                rate=lambda t: np.full_like(t, 0.385))
    tool, path = speed_after_release(s, release_time(s))
    assert tool == pytest.approx(0.5007, abs=1e-3) and path == pytest.approx(0.385)


def test_stop_is_searched_until_release_not_until_the_nominal_end():
    # block-free: contact 18.778 s, nominal end 19.772 s, the tool under 1 mm/s at 20.62 s,
    # the stick leaves at 20.69 s
    t = np.arange(18.7, 21.0, DT)
    speed = np.interp(t, [18.7, 18.778, 20.06, 20.62, 20.69, 21.0],
                      [0.4, 0.35, 0.008, 0.00099, 0.0009, 0.2])
    assert stop_time(t, speed, 18.778, 19.772, 1e-3) is None  # the old rule
    assert stop_time(t, speed, 18.778, 20.69, 1e-3) == pytest.approx(20.62, abs=5 * DT)


def test_a_bounce_through_zero_speed_is_not_a_stop():
    # an arm bouncing off the stick passes through zero speed for two cycles
    t = np.arange(0.0, 1.0, DT)
    speed = np.full_like(t, 0.3)
    speed[500:502] = 0.0
    assert stop_time(t, speed, 0.0, 1.0, 1e-3) is None
    assert stop_time(t, speed, 0.0, 1.0, 1e-3, width=1) == pytest.approx(0.5)


def test_trailing_median_is_causal_and_keeps_its_length():
    x = np.array([0.0, 5.0, 0.0, 0.0, 9.0, 9.0, 9.0])
    assert trailing_median(x, 3).tolist() == [0.0, 2.5, 0.0, 0.0, 0.0, 9.0, 9.0]
    assert trailing_median(x[:2], 5).tolist() == [0.0, 2.5]


def test_the_slowest_touching_speed_says_how_near_a_stop_an_arm_came():
    # block-free measured: never under 1 mm/s while touching, 1.04 mm/s at release
    t = np.arange(0.0, 2.0, DT)
    speed = 1.04e-3 + 0.3 * np.exp(-t / 0.3)
    assert stop_time(t, speed, 0.0, 1.9, 1e-3) is None
    assert slowest_touching(t, speed, 0.0, 1.9) == pytest.approx(1.04e-3 + 0.3 * np.exp(-1.9 / 0.3),
                                                                rel=1e-2)
    assert slowest_touching(t, speed, 3.0, 4.0) is None
