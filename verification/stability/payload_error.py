"""A held payload's mass modelled wrong: the errors with which an event-based motion starts.

At the start of a motion the arm is at rest on its path, where the profile has
``v_d(s0) = 0`` and ``a(s0) = 0``: the event-based law (eq. 6–7) commands only the bias along
the path, ``u = b n`` (``b`` the drive, ``k0 f(s_f - s0)`` for an event of its own). The
controller turns u into torque with its model of the arm, whose payload mass is ``1 + e``
times the true one: at rest ``tau = M̂(q) J⁻¹ u + ĝ(q)`` (the task-space computed torque of
:mod:`verification.robot.control`). The true arm then accelerates its tool by
``J M(q)⁻¹ (tau - g(q))``; along the path, ``a_n(e)``. The payload's mass enters ``M̂`` and
``ĝ`` linearly (its centre of mass and its inertia about it held), so
``a_n(e) = a_n(0) + B e`` exactly, with ``a_n(0) = b`` (the model right: computed torque
gives u). The arm sets off when ``a_n(e) > 0``; where it is not, the motion never starts,
since at rest nothing but the bias drives it (the reference stays at the measured s). There
is no integral action to take the error up.

So every motion has an open interval of mass errors it starts with: ``e < -b / B`` when the
error pushes against the path (``B < 0``: a heavier model pushes the tool up on a path
that goes down), ``e > -b / B`` when it pushes along it; a mass cannot be negative, so the
interval never reaches below ``e = -1``.

This is the start only. Near the goal the bias fades (``f(0) = 0``), so the same error
leaves the arm short of its goal or past it; whether the motion then completes depends on
how it arrives (the completion rule may take it in passing), which no condition at rest
decides (docs/stability.md, "A payload modelled wrong").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from trajgen.serialise import json_number
from verification.robot import Payload, Puma560
from verification.robot.control import task_space_computed_torque
from verification.stability.errors import InvalidParameterError, check_positive

__all__ = ["PayloadStartRange", "payload_start_range"]


@dataclass(frozen=True)
class PayloadStartRange:
    """The payload mass errors with which a motion starts from rest.

    Attributes
    ----------
    low, high : float
        The open interval ``(low, high)`` of ``e`` (the controller's payload mass is
        ``1 + e`` times the true one) for which the arm sets off; ``low`` is at least -1,
        ``high`` may be infinite.
    drive_m_s2 : float, m/s²
        The commanded acceleration along the path at the start (the bias).
    slope_m_s2 : float, m/s²
        ``B``: how the tool's acceleration along the path changes per unit of ``e``.
    """

    low: float
    high: float
    drive_m_s2: float
    slope_m_s2: float

    def contains(self, error: float) -> bool:
        """Whether the motion starts with this mass error.

        Parameters
        ----------
        error : float
            ``e`` [-].

        Returns
        -------
        bool
        """
        return self.low < error < self.high

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures (infinity as ``"inf"``).

        Returns
        -------
        dict
        """
        return {"low": json_number(self.low), "high": json_number(self.high),
                "drive_m_s2": json_number(self.drive_m_s2),
                "slope_m_s2": json_number(self.slope_m_s2)}


def _along_path(arm: Puma560, payload: Payload, believed_mass_kg: float, q: np.ndarray,
                direction: np.ndarray, drive_m_s2: float) -> float:
    """The true arm's tool acceleration along ``direction`` at rest at q [m/s²], under the
    torque the controller computes for ``u = drive n`` with its payload mass."""
    true = arm.with_payload(payload)
    believed = arm.with_payload(replace(payload, mass_kg=believed_mass_kg))
    u = np.concatenate([drive_m_s2 * direction, np.zeros(3)])
    rest = np.zeros(6)
    tau = task_space_computed_torque(believed, q, rest, u)
    qdd = np.linalg.solve(true.inertia(q), tau - true.gravload(q))
    return float(direction @ (true.jacob0(q)[:3] @ qdd))


def payload_start_range(arm: Puma560, payload: Payload, q_rad: np.ndarray,
                        direction: np.ndarray, drive_m_s2: float) -> PayloadStartRange:
    """The mass errors of a held payload with which an event-based motion starts at q.

    Parameters
    ----------
    arm : Puma560
        The arm without its payload (the controller's model and the true arm are the same
        but for the payload's mass).
    payload : Payload
        The true payload (mass > 0).
    q_rad : np.ndarray, shape (6,), rad
        The motion's start configuration.
    direction : np.ndarray, shape (3,)
        The path's direction (world), unit.
    drive_m_s2 : float, m/s²
        The commanded acceleration along the path at the start (> 0; the bias).

    Returns
    -------
    PayloadStartRange

    Raises
    ------
    InvalidParameterError
        A mass, drive or direction that is not finite and positive (unit, for the direction).
    SingularConfigurationError
        Where the Jacobian is singular at q.

    Examples
    --------
    >>> from verification.robot import puma560
    >>> robot = puma560()
    >>> load = Payload(0.5, np.array([0.0, 0.0, 0.15]), np.eye(3) * 2e-4)
    >>> down = np.array([0.0, 0.0, -1.0])
    >>> r = payload_start_range(robot, load, robot.qn, down, 0.2)
    >>> bool(r.slope_m_s2 < 0), bool(r.contains(0.0)), r.low
    (True, True, -1.0)
    """
    mass = check_positive("payload mass", float(payload.mass_kg), "kg")
    drive = check_positive("drive", float(drive_m_s2), "m/s^2")
    n = np.asarray(direction, dtype=float)
    if n.shape != (3,) or not np.all(np.isfinite(n)) or abs(float(n @ n) - 1.0) > 1e-9:
        raise InvalidParameterError(f"direction {n.tolist()} should be a finite unit 3-vector")
    q = np.asarray(q_rad, dtype=float)
    a0 = _along_path(arm, payload, mass, q, n, drive)
    slope = _along_path(arm, payload, 2.0 * mass, q, n, drive) - a0
    low, high = -1.0, math.inf
    if slope < 0.0:
        high = -a0 / slope
    elif slope > 0.0:
        low = max(-1.0, -a0 / slope)
    return PayloadStartRange(low=low, high=high, drive_m_s2=a0, slope_m_s2=slope)
