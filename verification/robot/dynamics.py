"""Rigid-body dynamics of the PUMA 560 in numpy (compiled RNE; SPEC §2.3 "feed-forward").

The equation of motion in the Robotics Toolbox's convention is

    tau = M(q) qdd + C(q, qd) qd + g(q) + tau_friction(qd) + J^T w_ext

with the reflected motor inertia ``Jm G^2`` on the diagonal of M and the friction
torque ``B G^2 qd + |G| Tc(sign qd)`` (what the motors must add to overcome it) included
only when the model's ``friction`` option asks for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from verification.robot import _kernels as k
from verification.robot.errors import ParameterError, SingularConfigurationError
from verification.robot.kinematics import as_joint_vector, jacob0

if TYPE_CHECKING:
    from verification.robot.model import Puma560

FRICTION_MODES = ("none", "viscous", "full")
_NO_WRENCH = np.zeros(6)


_Arrays8 = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                 np.ndarray, np.ndarray]


def _args(model: Puma560) -> _Arrays8:
    return (model.a, model.d, model.alpha, model.offset, model.mass_kg, model.com,
            model.inertia_com, model.jm_g2)


def friction_torque(model: Puma560, qd: np.ndarray, mode: str | None = None) -> np.ndarray:
    """Torque the joints need to overcome friction at velocity qd (joint side).

    ``B G^2 qd`` (viscous) plus ``|G| Tc+`` for ``qd > 0`` / ``|G| Tc-`` for ``qd < 0``
    (Coulomb, ``"full"`` only; zero at rest, no stiction). This is minus the Robotics
    Toolbox's ``Link.friction``.

    Parameters
    ----------
    model : Puma560
    qd : np.ndarray, shape (6,), rad/s
    mode : {"none", "viscous", "full"}, optional
        Default: the model's ``friction``.

    Returns
    -------
    np.ndarray, shape (6,), N m
    """
    mode = model.friction if mode is None else mode
    if mode not in FRICTION_MODES:
        raise ParameterError(f"friction mode {mode!r} should be one of {FRICTION_MODES}")
    qd = as_joint_vector(qd, "qd")
    if mode == "none":
        return np.zeros(6)
    tau = model.viscous_joint * qd
    if mode == "full":
        tau = tau + np.where(qd > 0, model.coulomb_joint[:, 0],
                             np.where(qd < 0, model.coulomb_joint[:, 1], 0.0))
    return tau


def rne(model: Puma560, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
        gravity: np.ndarray | None = None, fext: np.ndarray | None = None,
        friction: str | None = None) -> np.ndarray:
    """Inverse dynamics by recursive Newton-Euler: the joint torques for (q, qd, qdd).

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s
    qdd : np.ndarray, shape (6,), rad/s^2
    gravity : np.ndarray, shape (3,), m/s^2, optional
        Gravitational acceleration in the world frame; default the model's.
    fext : np.ndarray, shape (6,), optional
        Wrench ``[f (N); n (N m)]`` that the last DH link exerts on its environment,
        in frame {6} (Robotics Toolbox convention).
    friction : {"none", "viscous", "full"}, optional
        Default: the model's option.

    Returns
    -------
    np.ndarray, shape (6,), N m
    """
    q = as_joint_vector(q)
    qd = as_joint_vector(qd, "qd")
    qdd = as_joint_vector(qdd, "qdd")
    grav = model.gravity_base if gravity is None else (
        model.base[:3, :3].T @ as_joint_vector(gravity, "gravity", 3))
    wrench = _NO_WRENCH if fext is None else as_joint_vector(fext, "fext", 6)
    tau = k.rne(*_args(model), q, qd, qdd, np.ascontiguousarray(grav), wrench)
    if friction is not None or model.friction != "none":
        tau = tau + friction_torque(model, qd, friction)
    return tau


def inertia(model: Puma560, q: np.ndarray) -> np.ndarray:
    """Joint-space mass matrix M(q), motor inertia ``Jm G^2`` included if the model has it.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad

    Returns
    -------
    np.ndarray, shape (6, 6), kg m^2
        Symmetric positive definite.
    """
    return k.mass_matrix(*_args(model), as_joint_vector(q))


def coriolis(model: Puma560, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Coriolis/centrifugal matrix C(q, qd) in Christoffel form (``dM/dt - 2C`` skew).

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s

    Returns
    -------
    np.ndarray, shape (6, 6), N m s/rad
        ``C(q, qd) qd`` is the velocity-product torque.
    """
    return k.coriolis_matrix(*_args(model), as_joint_vector(q), as_joint_vector(qd, "qd"))


def gravload(model: Puma560, q: np.ndarray, gravity: np.ndarray | None = None) -> np.ndarray:
    """Gravity torque g(q): what the joints must supply to hold still.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    gravity : np.ndarray, shape (3,), m/s^2, optional
        Gravitational acceleration in the world frame; default the model's.

    Returns
    -------
    np.ndarray, shape (6,), N m
    """
    zero = np.zeros(6)
    return rne(model, q, zero, zero, gravity=gravity, friction="none")


def forward_dynamics(model: Puma560, q: np.ndarray, qd: np.ndarray,
                     tau: np.ndarray) -> np.ndarray:
    """Forward dynamics: the joint accelerations ``M^-1 (tau - C qd - g - friction)``.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s
    tau : np.ndarray, shape (6,), N m
        Joint torques.

    Returns
    -------
    np.ndarray, shape (6,), rad/s^2
    """
    bias = rne(model, q, qd, np.zeros(6))
    return np.linalg.solve(inertia(model, q), as_joint_vector(tau, "tau") - bias)


def inertia_x(model: Puma560, q: np.ndarray) -> np.ndarray:
    """Task-space (operational-space) inertia ``(J M^-1 J^T)^-1`` of the tool frame.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad

    Returns
    -------
    np.ndarray, shape (6, 6)
        Units kg (force/linear block), kg m (coupling), kg m^2 (moment/angular block).

    Raises
    ------
    SingularConfigurationError
        At a singular configuration (J not invertible).
    """
    J = jacob0(model, q)
    Minv_JT = np.linalg.solve(inertia(model, q), J.T)
    lam_inv = J @ Minv_JT
    if np.linalg.cond(lam_inv) > 1e12:
        raise SingularConfigurationError(
            f"task-space inertia undefined at q = {np.asarray(q).tolist()} rad: "
            "the Jacobian is singular")
    lam = np.linalg.inv(lam_inv)
    return 0.5 * (lam + lam.T)


def rigid_link_torque(model: Puma560, q: np.ndarray, qd: np.ndarray, tau: np.ndarray,
                      rotor_inertia: np.ndarray, tau_ext: np.ndarray | None = None,
                      ) -> np.ndarray:
    """Torque that makes a rigid-link simulator move the arm as if it had rotor inertia.

    A simulator without joint armature (PyBullet) integrates ``M qdd = tau_links - h +
    tau_ext``; the arm with rotors obeys ``(M + D) qdd = tau - h + tau_ext``. With
    ``qdd* = (M + D)^-1 (tau - h + tau_ext)`` the choice ``tau_links = tau - D qdd*`` makes
    the two identical.

    Parameters
    ----------
    model : Puma560
        The rigid links as the simulator has them (``motor_inertia=False``; payload
        included when one is held).
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s
    tau : np.ndarray, shape (6,), N m
        Motor torques.
    rotor_inertia : np.ndarray, shape (6,), kg m^2
        D, e.g. ``Jm G^2``.
    tau_ext : np.ndarray, shape (6,), N m, optional
        Best estimate of the external (contact) joint torque.

    Returns
    -------
    np.ndarray, shape (6,), N m
    """
    ext = np.zeros(6) if tau_ext is None else as_joint_vector(tau_ext, "tau_ext")
    return k.rigid_link_torque(
        model.a, model.d, model.alpha, model.offset, model.mass_kg, model.com, model.inertia_com,
        as_joint_vector(q), as_joint_vector(qd, "qd"), as_joint_vector(tau, "tau"),
        as_joint_vector(rotor_inertia, "rotor_inertia"), ext,
        np.ascontiguousarray(model.gravity_base))


@dataclass(frozen=True, eq=False)
class RotorCompensation:
    """One arm's motor torques as a rigid-link simulator needs them, every step.

    Saturation to the motor limits, then :func:`rigid_link_torque`, in one compiled call with
    the model's arrays bound once (a plant calls it every period; build a new one when the
    model changes, e.g. with a payload).

    Parameters
    ----------
    model : Puma560
        The rigid links as the simulator has them (``motor_inertia=False``; payload included
        when one is held).
    rotor_inertia : np.ndarray, shape (6,), kg m^2
        D, e.g. ``Jm G^2``; all zeros: no compensation (the links get the saturated torque).
    tau_max_n_m : np.ndarray, shape (6,), N m
        The motor limits (positive).

    Examples
    --------
    >>> from verification.robot import puma560
    >>> rigid = puma560(motor_inertia=False)
    >>> compensate = RotorCompensation(rigid, puma560().jm_g2, rigid.tau_max)
    >>> q, qd = rigid.qn, np.zeros(6)
    >>> applied, links = compensate(q, qd, rigid.gravload(q) + 1e3, np.zeros(6))
    >>> bool(np.array_equal(applied, np.minimum(rigid.gravload(q) + 1e3, rigid.tau_max)))
    True
    >>> bool(np.allclose(links, rigid_link_torque(rigid, q, qd, applied, puma560().jm_g2)))
    True
    """

    model: Puma560
    rotor_inertia: np.ndarray
    tau_max_n_m: np.ndarray
    _args: tuple[np.ndarray, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        rotor = as_joint_vector(self.rotor_inertia, "rotor_inertia")
        tau_max = as_joint_vector(self.tau_max_n_m, "tau_max_n_m")
        if not (np.all(np.isfinite(rotor)) and np.all(rotor >= 0.0)):
            raise ParameterError(f"rotor_inertia {rotor.tolist()} should be finite and >= 0")
        if not (np.all(np.isfinite(tau_max)) and np.all(tau_max > 0.0)):
            raise ParameterError(f"tau_max_n_m {tau_max.tolist()} should be finite and > 0")
        m = self.model
        object.__setattr__(self, "_args", (
            m.a, m.d, m.alpha, m.offset, m.mass_kg, m.com, m.inertia_com,
            np.ascontiguousarray(m.gravity_base), rotor, tau_max))

    def __call__(self, q: np.ndarray, qd: np.ndarray, tau_cmd: np.ndarray,
                 tau_ext: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The saturated motor torques and the links' torque for them.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s
        tau_cmd : np.ndarray, shape (6,), N m
            The commanded motor torques.
        tau_ext : np.ndarray, shape (6,), N m
            Best estimate of the external (contact) joint torque.

        Returns
        -------
        applied : np.ndarray, shape (6,), N m
            ``tau_cmd`` clipped to ``[-tau_max, tau_max]``.
        links : np.ndarray, shape (6,), N m
            What the rigid links must be given (``applied`` without rotors).

        Raises
        ------
        ParameterError
            A command is not finite.
        """
        a, d, alpha, offset, mass, com, inertia, grav, rotor, tau_max = self._args
        applied, links, finite = k.saturated_rigid_link_torque(
            a, d, alpha, offset, mass, com, inertia, grav, rotor, tau_max, as_joint_vector(q),
            as_joint_vector(qd, "qd"), as_joint_vector(tau_cmd, "tau_cmd"),
            as_joint_vector(tau_ext, "tau_ext"))
        if not finite:
            raise ParameterError(f"torque command {np.asarray(tau_cmd).tolist()} should be "
                                 "6 finite N m")
        return applied, links
