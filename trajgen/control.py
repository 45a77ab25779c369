"""The control laws of SPEC eq. 5-7 and the bias: pure functions of desired and measured state.

One home for the formulas, used by the stability analysis (``verification.stability``), the
closed-loop controller and the code generator; nothing here knows a robot, a plant or
PyBullet. After feed-forward and feedback linearisation the robot is a double integrator
driven by the commanded acceleration ``u`` (task space; not the u = da/ds of eq. 4):

- eq. 5, time-based: ``u = A_d(t) + k_v (V_d(t) - V) + k_p (X_d(t) - X)``
  (:func:`time_based_law`, the desired state planned in time);
- eq. 6, event-based: ``u = A_d(s) + k_v (V_d(s) - V) + k_p (X_d(s) - X) + P_bias``
  (:func:`event_based_law`, the desired state planned against the travelled length s);
- eq. 7, the bias along the path direction ``n = [cos a, cos b, cos g]``:
  ``P_bias = k0 f(s_f - s) n`` (:func:`bias_vector`; :func:`bias` is its magnitude along
  the path), with a pluggable shape ``f`` whose default (SPEC, [reconstructed]) is
  ``f(D) = sign(D) (1 - exp(-k1 |k2 D|))`` (:func:`default_bias_shape`).

Along a straight path the event-based law reads ``s'' = F(s) - k_v s'`` with
``F(s) = a(s) + k_v v_d(s) + b(s)`` (:func:`path_force`; docs/stability.md §3).

Gains and limits are validated where the user gives them (the analysis, the task model);
these functions trust their arguments. Units: positions [m], speeds [m/s], accelerations
[m/s^2], ``k_p`` [1/s^2], ``k_v`` [1/s], ``k0`` [m/s^2], ``k1`` [-], ``k2`` [1/m].
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeVar

import numpy as np

from trajgen.profile import Profile, evaluate, state_at

__all__ = [
    "BiasShape",
    "along_path_acceleration",
    "bias",
    "bias_vector",
    "default_bias_shape",
    "event_based_law",
    "path_force",
    "time_based_law",
]

BiasShape = Callable[[np.ndarray | float, float, float], np.ndarray | float]
"""A bias shape ``f(D, k1, k2)``: D = s_f - s [m] to a dimensionless value."""

_X = TypeVar("_X", np.ndarray, float)


def default_bias_shape(delta: np.ndarray | float, k1: float, k2: float) -> np.ndarray | float:
    """``f(D) = sign(D) (1 - exp(-k1 |k2 D|))``: SPEC's [reconstructed] default for eq. 7.

    Parameters
    ----------
    delta : float or np.ndarray, [m]
        Remaining length ``s_f - s``.
    k1 : float
        Shape gain [-].
    k2 : float
        Length weight [1/m].

    Returns
    -------
    float or np.ndarray
        Dimensionless, in (-1, 1); slope ``k1 k2`` at ``D = 0``. A float for a float
        ``delta`` (the per-step path of a controller), else an array of its shape.

    Examples
    --------
    >>> float(default_bias_shape(0.0, 5.0, 10.0)), float(default_bias_shape(10.0, 5.0, 10.0))
    (0.0, 1.0)
    """
    if isinstance(delta, float | int) and not isinstance(delta, bool):
        d = float(delta)
        return math.copysign(-math.expm1(-k1 * abs(k2 * d)), d) if d != 0.0 else 0.0
    arr = np.asarray(delta, dtype=float)
    return np.sign(arr) * -np.expm1(-k1 * np.abs(k2 * arr))


def bias(profile: Profile, s: np.ndarray | float, k0: float, k1: float, k2: float,
         shape: BiasShape = default_bias_shape) -> np.ndarray:
    """The along-path magnitude of eq. 7, ``b(s) = k0 f(s_f - s)`` [m/s^2].

    Parameters
    ----------
    profile : Profile
        The planned motion; only its goal ``s_f`` is used.
    s : float or np.ndarray, [m]
        Travelled path length.
    k0, k1, k2 : float
        Bias size [m/s^2], shape gain [-] and length weight [1/m].
    shape : callable, optional
        The bias shape ``f(D, k1, k2)``.

    Returns
    -------
    np.ndarray, the shape of s, [m/s^2]

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> float(bias(plan_profile(1.0, 0.5, 1.0, 20.0), 1.0, 0.2, 5.0, 10.0))
    0.0
    """
    return k0 * np.asarray(shape(profile.s_f - np.asarray(s, dtype=float), k1, k2))


def bias_vector(profile: Profile, s: float, direction: np.ndarray, k0: float, k1: float,
                k2: float, shape: BiasShape = default_bias_shape) -> np.ndarray:
    """``P_bias = k0 f(s_f - s) [cos a, cos b, cos g]^T`` of eq. 7.

    Parameters
    ----------
    profile : Profile
        The planned motion; only its goal ``s_f`` is used.
    s : float, [m]
        Travelled path length.
    direction : np.ndarray, shape (d,)
        Unit direction of the path (the direction cosines of P0 P1, or a rotation axis).
    k0, k1, k2 : float
        Bias gains [m/s^2, -, 1/m].
    shape : callable, optional
        The bias shape ``f(D, k1, k2)``.

    Returns
    -------
    np.ndarray, shape (d,), [m/s^2]

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> p = plan_profile(1.0, 0.5, 1.0, 20.0)
    >>> bias_vector(p, -10.0, np.array([0.6, 0.8, 0.0]), 0.2, 5.0, 10.0).round(12).tolist()
    [0.12, 0.16, 0.0]
    """
    magnitude = k0 * float(shape(profile.s_f - float(s), k1, k2))
    return magnitude * np.asarray(direction, dtype=float)


def time_based_law(a_d: _X, v_d: _X, x_d: _X, v: _X, x: _X, k_p: float, k_v: float) -> _X:
    """Eq. 5: ``u = A_d + k_v (V_d - V) + k_p (X_d - X)``, the desired state taken at time t.

    Parameters
    ----------
    a_d, v_d, x_d : float or np.ndarray, shape (d,)
        Desired acceleration [m/s^2], velocity [m/s] and position [m] at the current time.
    v, x : float or np.ndarray, shape (d,)
        Measured velocity [m/s] and position [m].
    k_p, k_v : float
        Position gain [1/s^2] and velocity gain [1/s].

    Returns
    -------
    float or np.ndarray, shape (d,), [m/s^2]
        The commanded acceleration.

    Examples
    --------
    >>> time_based_law(1.0, 0.5, 0.2, 0.4, 0.1, 100.0, 20.0)
    13.0
    """
    return a_d + k_v * (v_d - v) + k_p * (x_d - x)


def event_based_law(a_d: _X, v_d: _X, x_d: _X, v: _X, x: _X, k_p: float, k_v: float,
                    p_bias: _X | float = 0.0) -> _X:
    """Eq. 6 with the bias of eq. 7: ``u = A_d(s) + k_v (V_d(s) - V) + k_p (X_d(s) - X) + P_bias``.

    Parameters
    ----------
    a_d, v_d, x_d : float or np.ndarray, shape (d,)
        Desired acceleration [m/s^2], velocity [m/s] and position [m] at the travelled
        length s (the robot's own, or a common reference, SPEC §2.4).
    v, x : float or np.ndarray, shape (d,)
        Measured velocity [m/s] and position [m].
    k_p, k_v : float
        Position gain [1/s^2] and velocity gain [1/s].
    p_bias : float or np.ndarray, shape (d,)
        The bias of eq. 7 (:func:`bias_vector`, or :func:`bias` along the path) [m/s^2].

    Returns
    -------
    float or np.ndarray, shape (d,), [m/s^2]
        The commanded acceleration.

    Examples
    --------
    >>> event_based_law(1.0, 0.5, 0.2, 0.4, 0.1, 100.0, 20.0, 0.1)
    13.1
    """
    return a_d + k_v * (v_d - v) + k_p * (x_d - x) + p_bias  # type: ignore[return-value]


def path_force(profile: Profile, s: np.ndarray | float, k_v: float, k0: float, k1: float,
               k2: float, shape: BiasShape = default_bias_shape) -> np.ndarray:
    """``F(s) = a(s) + k_v v_d(s) + b(s)``: along the path eq. 6-7 is ``s'' = F(s) - k_v s'``.

    Parameters
    ----------
    profile : Profile
    s : float or np.ndarray, [m]
        Travelled path length.
    k_v : float
        Velocity gain [1/s].
    k0, k1, k2 : float
        Bias gains [m/s^2, -, 1/m].
    shape : callable, optional
        The bias shape ``f(D, k1, k2)``.

    Returns
    -------
    np.ndarray, the shape of s, [m/s^2]

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> float(path_force(plan_profile(1.0, 0.5, 1.0, 20.0), 0.5, 10.0, 0.0, 1.0, 1.0))
    5.0
    """
    samples = evaluate(profile, s)
    return samples.a + k_v * samples.v + bias(profile, s, k0, k1, k2, shape)


def along_path_acceleration(profile: Profile, s: float, s_dot: float, k_v: float, k0: float,
                            k1: float, k2: float, shape: BiasShape = default_bias_shape,
                            reference: float | None = None, k_p: float = 0.0) -> float:
    """Eq. 6-7 along a straight path, for one state: the commanded ``s''`` [m/s^2].

    ``u = a(r) + k_v (v_d(r) - s') + k_p (r - s) + k0 f(s_f - r)`` with the reference
    ``r = s`` (one robot: the position term vanishes) or a given ``reference`` (a robot of
    a synchronised group driven by the common action reference, SPEC §2.4).

    Parameters
    ----------
    profile : Profile
    s : float, [m]
        Travelled path length.
    s_dot : float, [m/s]
        Speed along the path.
    k_v : float
        Velocity gain [1/s].
    k0, k1, k2 : float
        Bias gains [m/s^2, -, 1/m].
    shape : callable, optional
        The bias shape ``f(D, k1, k2)``.
    reference : float, optional
        Where the desired state is taken [m]; ``s`` by default.
    k_p : float
        Position gain [1/s^2], used with a ``reference``.

    Returns
    -------
    float, [m/s^2]

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> along_path_acceleration(plan_profile(1.0, 0.5, 1.0, 20.0), 0.5, 0.5, 10.0, 0.0, 1.0, 1.0)
    0.0
    """
    r = s if reference is None else reference
    _, v_d, a_d, _ = state_at(profile, r)
    p_bias = k0 * float(shape(profile.s_f - r, k1, k2))
    return event_based_law(a_d, v_d, r, s_dot, s, k_p, k_v, p_bias)
