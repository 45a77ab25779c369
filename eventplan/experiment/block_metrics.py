"""What a block did to the blocked arm: stop latency and speed after release (issue 9 §4).

Pure functions over the blocked arm's per-cycle samples, kept by the runner from the first
contact until the resumed motion has been watched (:class:`BlockSeries`). Two instants
frame the metrics, both measured, neither scheduled:

- *contact*: the first cycle in which the filtered contact force on the arm exceeds
  ``CONTACT_FORCE_N`` (the runner's ``contact_s``);
- *release*: the last cycle, while the stick was out of its park, in which the filtered
  force still exceeded ``CONTACT_FORCE_N`` (:func:`release_time`). The stick's hand holds
  it for the block's duration and then needs ``(approach + depth) / speed`` to withdraw,
  while the arm may lean on its side all the way out: the block's nominal end
  (``start + duration``) is not when the arm is free. Measured on the campaign's run 4
  (``eventplan run --campaign-seed 1 --campaign-index 4``), the stick shoved the arm back
  along its path at 2.8 m/s 0.4 s after the nominal end, still in contact; the old window
  (nominal end + 0.3 s) counted that shove as the speed "after release".

The stop latency is contact to the first cycle, before release, in which the tool speed's
trailing median over ``SPEED_MEDIAN_STEPS`` cycles (the width of the contact-force filter)
is below the threshold; the median keeps a reversal of a bouncing arm, where the speed
passes zero for a cycle or two, from counting as a stop. The speed after release is the
largest tool speed (and, separately, path speed ds/dt) in the ``window_s`` after release
while the blocked event still runs: that is the motion the event-based law resumes; a later
event has its own plan and its own v_max.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["AFTER_RELEASE_S", "CONTACT_FORCE_N", "SPEED_MEDIAN_STEPS", "BlockSeries",
           "release_time", "slowest_touching", "speed_after_release", "stop_time",
           "trailing_median"]

#: A filtered contact force above this is a touch [N].
CONTACT_FORCE_N = 1.0
#: How long after release the resumed motion is watched [s].
AFTER_RELEASE_S = 2.7
#: Width of the trailing median of the tool speed (the contact-force filter's width).
SPEED_MEDIAN_STEPS = 5


@dataclass(frozen=True)
class BlockSeries:
    """The blocked arm's samples, one per control cycle, from the first contact on.

    Attributes
    ----------
    t_s : np.ndarray, shape (n,), s
        Simulated time.
    speed_m_s : np.ndarray, shape (n,), m/s
        Tool point speed |V|.
    path_rate_m_s : np.ndarray, shape (n,), m/s
        ds/dt along the blocked event's current path (NaN when it is on none).
    force_n : np.ndarray, shape (n,), N
        Filtered net contact force on the arm.
    in_event : np.ndarray, shape (n,), bool
        The blocked event still runs.
    stick_out : np.ndarray, shape (n,), bool
        The stick is out of its park (coming in, held, or withdrawing).
    """

    t_s: np.ndarray
    speed_m_s: np.ndarray
    path_rate_m_s: np.ndarray
    force_n: np.ndarray
    in_event: np.ndarray
    stick_out: np.ndarray


def trailing_median(x: np.ndarray, width: int = SPEED_MEDIAN_STEPS) -> np.ndarray:
    """Median of each sample and the ``width - 1`` before it (fewer at the start).

    Parameters
    ----------
    x : np.ndarray, shape (n,)
        The series.
    width : int
        Window length in samples (>= 1).

    Returns
    -------
    np.ndarray, shape (n,)
        The filtered series.

    Examples
    --------
    >>> trailing_median(np.array([1.0, 0.0, 1.0, 1.0, 0.0, 1.0]), 3).tolist()
    [1.0, 0.5, 1.0, 1.0, 1.0, 1.0]
    """
    x = np.asarray(x, dtype=float)
    if width <= 1 or len(x) == 0:
        return x.copy()
    head = [float(np.median(x[:k + 1])) for k in range(min(width - 1, len(x)))]
    if len(x) < width:
        return np.array(head)
    body = np.median(np.lib.stride_tricks.sliding_window_view(x, width), axis=1)
    return np.concatenate([head, body])


def release_time(series: BlockSeries, threshold_n: float = CONTACT_FORCE_N) -> float | None:
    """When the stick last touched the arm: the last cycle with the stick out and a force.

    Parameters
    ----------
    series : BlockSeries
        From the first contact on.
    threshold_n : float, N
        A filtered force above this is a touch.

    Returns
    -------
    float or None, s
        None when the stick still touches at the end of the samples (the run ended first).
    """
    touching = (series.force_n > threshold_n) & series.stick_out
    if not touching.any():
        return None
    last = int(np.flatnonzero(touching)[-1])
    if last == len(series.t_s) - 1 and series.stick_out[-1]:
        return None
    return float(series.t_s[last])


def stop_time(t_s: np.ndarray, speed_m_s: np.ndarray, contact_s: float, until_s: float,
              threshold_m_s: float, width: int = SPEED_MEDIAN_STEPS) -> float | None:
    """The first time in ``[contact_s, until_s]`` the trailing-median speed is under a threshold.

    Parameters
    ----------
    t_s : np.ndarray, shape (n,), s
        Sample times.
    speed_m_s : np.ndarray, shape (n,), m/s
        Tool speed.
    contact_s, until_s : float, s
        The interval searched (contact and release).
    threshold_m_s : float, m/s
        A tool slower than this has stopped.
    width : int
        The median's width in samples.

    Returns
    -------
    float or None, s
        None when the tool never got that slow in the interval.
    """
    slow = (trailing_median(speed_m_s, width) < threshold_m_s) & (t_s >= contact_s) \
        & (t_s <= until_s)
    if not slow.any():
        return None
    return float(t_s[int(np.argmax(slow))])


def slowest_touching(t_s: np.ndarray, speed_m_s: np.ndarray, contact_s: float, until_s: float,
                     width: int = SPEED_MEDIAN_STEPS) -> float | None:
    """The lowest trailing-median tool speed in ``[contact_s, until_s]``.

    Beside :func:`stop_time`: how near a stop the arm came when it never got under the
    threshold (an arm that creeps along the stick, or settles slowly against it).

    Parameters
    ----------
    t_s : np.ndarray, shape (n,), s
        Sample times.
    speed_m_s : np.ndarray, shape (n,), m/s
        Tool speed.
    contact_s, until_s : float, s
        The interval searched (contact and release).
    width : int
        The median's width in samples.

    Returns
    -------
    float or None, m/s
        None when no sample lies in the interval.
    """
    inside = (t_s >= contact_s) & (t_s <= until_s)
    if not inside.any():
        return None
    return float(np.min(trailing_median(speed_m_s, width)[inside]))


def speed_after_release(series: BlockSeries, release_s: float,
                        window_s: float = AFTER_RELEASE_S) -> tuple[float | None, float | None]:
    """The largest tool speed and path speed in the window after release, in the blocked event.

    Parameters
    ----------
    series : BlockSeries
        From the first contact on.
    release_s : float, s
        :func:`release_time`.
    window_s : float, s
        How long after release.

    Returns
    -------
    tool_m_s : float or None, m/s
        max |V|; None when the event ended at release (nothing resumed to watch).
    path_m_s : float or None, m/s
        max |ds/dt| on the event's path (None as above, or when it was on no path).
    """
    t = series.t_s
    inside = (t > release_s) & (t <= release_s + window_s) & series.in_event
    if not inside.any():
        return None, None
    rates = np.abs(series.path_rate_m_s[inside])
    rates = rates[np.isfinite(rates)]
    return (float(np.max(series.speed_m_s[inside])),
            float(np.max(rates)) if len(rates) else None)

