"""Computed torque on the PUMA 560 model: the "feed-forward and feedback linearisation" of
SPEC §2.3, pure numpy (no PyBullet), so that the controller, the code generator and the
stability analysis all call the same functions.

With the model's equation of motion ``tau = M(q) qdd + C(q, qd) qd + g(q)`` (friction as the
model's ``friction`` option says), the torque

    tau = M(q) u + C(q, qd) qd + g(q)

turns the arm into a double integrator ``qdd = u`` driven by the commanded acceleration u
(joint space, :func:`computed_torque`) or, through the Jacobian, ``Xdd = u`` in task space
(:func:`task_space_computed_torque`). The outer loop (the PD law of SPEC eq. 5-6 and the
bias of eq. 7) chooses u; :func:`joint_pd_acceleration` is eq. 5 written in joint
coordinates, which the hold scenario of the plant uses.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from verification.robot.dynamics import rne
from verification.robot.errors import SingularConfigurationError
from verification.robot.kinematics import as_joint_vector, jacob0, jacob_dot_qd

if TYPE_CHECKING:
    from verification.robot.model import Puma560

__all__ = [
    "computed_torque",
    "joint_pd_acceleration",
    "joint_pd_torque",
    "task_space_computed_torque",
]

#: Above this condition number of J, task-space computed torque refuses the configuration.
JACOBIAN_CONDITION_LIMIT = 1e12


def computed_torque(model: Puma560, q: np.ndarray, qd: np.ndarray,
                    qdd_cmd: np.ndarray) -> np.ndarray:
    """Joint-space computed torque ``tau = M(q) u + C(q, qd) qd + g(q)``.

    Evaluated as one recursive Newton-Euler call, ``rne(q, qd, u)``, which is the same sum.

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm (payload included while one is held).
    q : np.ndarray, shape (6,), rad
        Measured joint angles.
    qd : np.ndarray, shape (6,), rad/s
        Measured joint rates.
    qdd_cmd : np.ndarray, shape (6,), rad/s^2
        Commanded joint acceleration u.

    Returns
    -------
    np.ndarray, shape (6,), N m
        Joint torques.

    Examples
    --------
    >>> from verification.robot import puma560
    >>> robot = puma560()
    >>> tau = computed_torque(robot, robot.qn, np.zeros(6), np.zeros(6))
    >>> bool(np.allclose(tau, robot.gravload(robot.qn)))
    True
    """
    return rne(model, q, qd, qdd_cmd)


def task_space_computed_torque(model: Puma560, q: np.ndarray, qd: np.ndarray,
                               u: np.ndarray, jacobian: np.ndarray | None = None) -> np.ndarray:
    """Task-space computed torque: the joint torque that gives the tool acceleration u.

    The joint acceleration ``qdd = J(q)^-1 (u - Jdot(q, qd) qd)`` makes the tool frame's
    acceleration (world coordinates) equal to u; the torque is then
    :func:`computed_torque` of that ``qdd``.

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm.
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s
    u : np.ndarray, shape (6,), m/s^2 and rad/s^2
        Commanded tool acceleration ``[linear; angular]`` in the world frame (SPEC eq. 5-7).
    jacobian : np.ndarray, shape (6, 6), optional
        ``jacob0(model, q)`` when the caller has it already (a controller that measured the
        tool's twist with it), so that it is not computed twice per cycle.

    Returns
    -------
    np.ndarray, shape (6,), N m

    Raises
    ------
    SingularConfigurationError
        Where the Jacobian is singular (condition number above 1e12).

    Examples
    --------
    >>> from verification.robot import puma560
    >>> robot = puma560()
    >>> tau = task_space_computed_torque(robot, robot.qn, np.zeros(6), np.zeros(6))
    >>> bool(np.allclose(tau, robot.gravload(robot.qn)))
    True
    """
    q = as_joint_vector(q)
    qd = as_joint_vector(qd, "qd")
    u = as_joint_vector(u, "u")
    J = jacob0(model, q) if jacobian is None else jacobian
    if _is_singular(J):
        raise SingularConfigurationError(
            f"task-space computed torque undefined at q = {q.tolist()} rad: "
            "the Jacobian is singular")
    qdd = np.linalg.solve(J, u - jacob_dot_qd(model, q, qd))
    return computed_torque(model, q, qd, qdd)


def _is_singular(J: np.ndarray) -> bool:
    """``np.linalg.cond(J) > JACOBIAN_CONDITION_LIMIT``, the same answer at half the cost.

    np.linalg.cond is the ratio of the extreme singular values behind an errstate context
    and NaN bookkeeping that cost as much as the SVD itself, once per arm and control cycle;
    a zero smallest singular value is singular (cond answers inf), a NaN ratio is not
    (cond answers NaN for a matrix with NaN entries).
    """
    s = np.linalg.svd(J, compute_uv=False)
    s_max, s_min = float(s[0]), float(s[-1])
    return s_min == 0.0 or s_max / s_min > JACOBIAN_CONDITION_LIMIT


def joint_pd_acceleration(q: np.ndarray, qd: np.ndarray, q_ref: np.ndarray,
                          qd_ref: np.ndarray, qdd_ref: np.ndarray, k_p: float,
                          k_v: float) -> np.ndarray:
    """The PD law of SPEC eq. 5 in joint coordinates: ``u = qdd_ref + k_v e_dot + k_p e``.

    Parameters
    ----------
    q : np.ndarray, shape (6,), rad
        Measured joint angles.
    qd : np.ndarray, shape (6,), rad/s
        Measured joint rates.
    q_ref : np.ndarray, shape (6,), rad
    qd_ref : np.ndarray, shape (6,), rad/s
    qdd_ref : np.ndarray, shape (6,), rad/s^2
        Reference angles, rates and accelerations.
    k_p : float, 1/s^2
        Position gain.
    k_v : float, 1/s
        Velocity gain.

    Returns
    -------
    np.ndarray, shape (6,), rad/s^2
        Commanded joint acceleration u.
    """
    return (np.asarray(qdd_ref, dtype=float) + k_v * (np.asarray(qd_ref, dtype=float) - qd)
            + k_p * (np.asarray(q_ref, dtype=float) - q))


def joint_pd_torque(model: Puma560, q: np.ndarray, qd: np.ndarray, q_ref: np.ndarray,
                    qd_ref: np.ndarray, qdd_ref: np.ndarray, k_p: float,
                    k_v: float) -> np.ndarray:
    """Computed torque with the joint-space PD outer loop (:func:`joint_pd_acceleration`).

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm (payload included while one is held).
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s
        Measured state.
    q_ref : np.ndarray, shape (6,), rad
    qd_ref : np.ndarray, shape (6,), rad/s
    qdd_ref : np.ndarray, shape (6,), rad/s^2
        Reference.
    k_p : float, 1/s^2
    k_v : float, 1/s
        Outer-loop gains.

    Returns
    -------
    np.ndarray, shape (6,), N m
    """
    return computed_torque(model, q, qd,
                           joint_pd_acceleration(q, qd, q_ref, qd_ref, qdd_ref, k_p, k_v))
