"""Sampled simulations of the double integrator under eq. 5 and eq. 6-7, for the checks.

The plant is integrated exactly under the zero-order hold (no ODE solver error): with the
command ``u`` held over one period ``T``, ``x <- x + T v + T**2 u / 2`` and ``v <- v + T u``.
A command computed from the measurement at step k is applied over ``[(k+d)T, (k+d+1)T)``;
before the first measurement reaches the plant the held command is 0 for eq. 5 (a step from
rest) and the law at the initial state for eq. 6-7 (a run that starts mid-motion).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from trajgen.control import (
    BiasShape,
    along_path_acceleration,
    default_bias_shape,
    time_based_law,
)
from trajgen.profile import Profile
from verification.stability._json import json_array
from verification.stability.errors import (
    InvalidParameterError,
    check_delay,
    check_nonnegative,
    check_positive,
)
from verification.stability.status import RunStatus

__all__ = ["Trajectory", "simulate_along_path", "simulate_pd_error"]


@dataclass(frozen=True)
class Trajectory:
    """A sampled trajectory.

    Attributes
    ----------
    status : RunStatus
        ``finished``, or ``diverged`` when the state left ``|x| < 1e12`` and the run stopped.
    time_s : np.ndarray, shape (n,), s
    position_m : np.ndarray, shape (n,), m
        Error ``e`` (eq. 5) or path length ``s`` (eq. 6).
    velocity_m_s : np.ndarray, shape (n,), m/s
    command : np.ndarray, shape (n,), m/s²
        The command held over ``[t_k, t_k + T)``.
    """

    status: RunStatus
    time_s: np.ndarray
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    command: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (the arrays as lists; the last command, not held, is ``null``).

        Returns
        -------
        dict
        """
        return {"status": str(self.status), "time_s": json_array(self.time_s),
                "position_m": json_array(self.position_m),
                "velocity_m_s": json_array(self.velocity_m_s),
                "command": json_array(self.command)}


def simulate_pd_error(
    k_p: float,
    k_v: float,
    period_s: float,
    delay: int,
    e0: float,
    e_dot0: float,
    n_steps: int,
    inertia_ratio: float = 1.0,
) -> Trajectory:
    """Simulate the eq. 5 error dynamics as they run: sampled, held, delayed.

    Parameters
    ----------
    k_p, k_v : float
        Gains [1/s², 1/s], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.
    e0, e_dot0 : float
        Initial error [m] and error rate [m/s].
    n_steps : int
        Number of periods.
    inertia_ratio : float
        Real over model inertia ``m``; the plant sees ``u / m``.

    Returns
    -------
    Trajectory

    Examples
    --------
    >>> traj = simulate_pd_error(100.0, 20.0, 0.001, 1, 1.0, 0.0, 3000)
    >>> bool(abs(traj.position_m[-1]) < 1e-6)
    True
    """
    k_p = check_nonnegative("k_p", k_p, "1/s^2")
    k_v = check_nonnegative("k_v", k_v, "1/s")
    period_s = check_positive("period", period_s, "s")
    delay = check_delay(delay)
    ratio = check_positive("inertia_ratio", inertia_ratio)
    pending: deque[float] = deque([0.0] * delay)
    e, e_dot = float(e0), float(e_dot0)
    pos, vel, cmd = [e], [e_dot], []
    status = RunStatus.FINISHED
    for _ in range(int(n_steps)):
        pending.append(time_based_law(0.0, 0.0, 0.0, e_dot, e, k_p, k_v))  # eq. 5, error
        u = pending.popleft() / ratio
        e, e_dot = e + period_s * e_dot + 0.5 * period_s**2 * u, e_dot + period_s * u
        cmd.append(u)
        pos.append(e)
        vel.append(e_dot)
        if not abs(e) < 1e12:
            status = RunStatus.DIVERGED
            break
    cmd.append(np.nan)
    n = len(pos)
    return Trajectory(
        status=status,
        time_s=np.arange(n) * period_s,
        position_m=np.asarray(pos),
        velocity_m_s=np.asarray(vel),
        command=np.asarray(cmd),
    )


def simulate_along_path(
    profile: Profile,
    k_v: float,
    k0: float,
    k1: float,
    k2: float,
    period_s: float,
    delay: int,
    s_init: float,
    s_dot_init: float,
    duration_s: float,
    blocked: tuple[float, float] | None = None,
    shape: BiasShape = default_bias_shape,
) -> Trajectory:
    """Simulate eq. 6-7 along the path: ``s'' = a(s) + k_v (v_d(s) - s') + k0 f(s_f - s)``.

    Parameters
    ----------
    profile : Profile
    k_v : float
        Velocity gain [1/s], >= 0.
    k0, k1, k2 : float
        Bias gains [m/s², -, 1/m], >= 0.
    period_s : float
        Sampling period [s], > 0.
    delay : int
        Computation delay [samples], >= 0.
    s_init, s_dot_init : float
        Initial path length [m] and speed [m/s].
    duration_s : float
        Simulated time [s].
    blocked : tuple of float, optional
        ``(t_start, t_end)`` [s]: the arm is held still (``s' = 0``) over this interval.
    shape : callable, optional
        Bias shape ``f``.

    Returns
    -------
    Trajectory
        ``position_m`` is ``s``, ``velocity_m_s`` is ``s'``.

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> p = plan_profile(0.5, 0.5, 1.0, 16.0)
    >>> traj = simulate_along_path(p, 8.0, 0.2, 5.0, 20.0, 0.001, 1, 0.0, 0.0, 6.0)
    >>> bool(abs(traj.position_m[-1] - 0.5) < 1e-3)
    True
    """
    k_v = check_nonnegative("k_v", k_v, "1/s")
    for name, value in (("k0", k0), ("k1", k1), ("k2", k2)):
        check_nonnegative(name, value)
    period_s = check_positive("period", period_s, "s")
    delay = check_delay(delay)
    duration_s = check_positive("duration", duration_s, "s")
    if blocked is not None and not blocked[0] <= blocked[1]:
        raise InvalidParameterError(f"blocked interval {blocked!r} s should have start <= end")
    n_steps = int(round(duration_s / period_s))

    def law(s: float, s_dot: float) -> float:
        return along_path_acceleration(profile, s, s_dot, k_v, k0, k1, k2, shape)

    s, s_dot = float(s_init), float(s_dot_init)
    # A run that starts mid-motion has a controller that was already running: the commands in
    # flight are the law at the initial state, not zeros.
    pending: deque[float] = deque([law(s, s_dot)] * delay)
    pos, vel, cmd = [s], [s_dot], []
    for k in range(n_steps):
        pending.append(law(s, s_dot))
        u = pending.popleft()
        t_next = (k + 1) * period_s
        if blocked is not None and blocked[0] <= t_next and k * period_s < blocked[1]:
            s_dot = 0.0  # the obstacle holds the arm: the contact force absorbs u
        else:
            s, s_dot = s + period_s * s_dot + 0.5 * period_s**2 * u, s_dot + period_s * u
        cmd.append(u)
        pos.append(s)
        vel.append(s_dot)
    cmd.append(np.nan)
    n = len(pos)
    return Trajectory(
        status=RunStatus.FINISHED,
        time_s=np.arange(n) * period_s,
        position_m=np.asarray(pos),
        velocity_m_s=np.asarray(vel),
        command=np.asarray(cmd),
    )
