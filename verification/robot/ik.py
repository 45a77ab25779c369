"""Analytic inverse kinematics of the PUMA 560 (spherical wrist), with configuration flags.

The arm solution follows Paul & Zhang, "Kinematics of the PUMA 560", IJRR 5(2), 1986,
pp. 32-44 (eqs. 38-57), as the Robotics Toolbox's ``Puma560.ikine_a`` transcribes it; the
wrist is a ZYZ Euler decomposition. Configuration flags, one letter of each pair:

* ``l`` / ``r``: left- / right-handed shoulder,
* ``u`` / ``d``: elbow up / down,
* ``n`` / ``f``: wrist not flipped / flipped.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from itertools import product
from typing import TYPE_CHECKING, Any

import numpy as np

from trajgen.serialise import json_number, json_numbers
from verification.robot.errors import ParameterError, ShapeError
from verification.robot.kinematics import as_joint_vector, fkine, link_frames

if TYPE_CHECKING:
    from verification.robot.model import Puma560

CONFIGS = tuple("".join(c) for c in product("lr", "ud", "nf"))
#: Below this |sin(theta5)| the wrist is treated as singular (q4 set to 0).
WRIST_SINGULAR_TOL = 1e-12


class IKStatus(StrEnum):
    """Whether :func:`ikine_a` reached the pose."""

    OK = "ok"
    UNREACHABLE = "unreachable"
    RESIDUAL = "residual"


@dataclass(frozen=True)
class IKSolution:
    """Result of :func:`ikine_a`.

    Attributes
    ----------
    q : np.ndarray, shape (6,), rad
        Joint angles in (-pi, pi], or their 2 pi equivalent where only that one lies inside
        the joint limits; NaN when ``status`` is ``UNREACHABLE``.
    status : IKStatus
        ``OK``, ``UNREACHABLE`` (no arm solution) or ``RESIDUAL`` (a solution that does not
        reproduce the pose within ``tol``).
    residual : float
        ``max(|dp| (m), |dR| (rad))`` between the pose of ``q`` and the target; inf when
        unreachable.
    config : str
        The configuration flags used.
    within_limits : bool
        Whether ``q`` lies inside the joint limits.
    """

    q: np.ndarray
    status: IKStatus
    residual: float
    config: str
    within_limits: bool

    @property
    def success(self) -> bool:
        """True when ``status`` is ``OK``."""
        return self.status == IKStatus.OK

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (docs/conventions.md): an unreachable ``q`` is nulls.

        Returns
        -------
        dict
            ``status``, ``q_rad``, ``residual`` (``"inf"`` when unreachable), ``config``,
            ``within_limits``.
        """
        return {"status": str(self.status), "q_rad": json_numbers(self.q.tolist()),
                "residual": json_number(self.residual), "config": self.config,
                "within_limits": self.within_limits}


def _wrap(x: np.ndarray) -> np.ndarray:
    return np.mod(np.asarray(x) + np.pi, 2 * np.pi) - np.pi


def _validate_config(config: str) -> str:
    if not isinstance(config, str) or sorted(set(config) & set("lrudnf")) != sorted(set(config)):
        raise ParameterError(f"configuration {config!r} should use only the letters l r u d n f")
    for pair in ("lr", "ud", "nf"):
        if sum(c in config for c in pair) != 1:
            raise ParameterError(f"configuration {config!r} should contain exactly one of "
                                 f"{pair[0]!r} and {pair[1]!r}")
    return config


def _check_geometry(model: Puma560) -> None:
    if np.any(model.a[[0, 3, 4, 5]] != 0) or np.any(model.d[[4]] != 0):
        raise ParameterError("analytic IK needs a1 = a4 = a5 = a6 = 0 and d5 = 0 (spherical "
                             f"wrist); got a = {model.a.tolist()}, d = {model.d.tolist()}")


def _arm_pose(model: Puma560, T: np.ndarray) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ShapeError(f"target pose has shape {T.shape}, should be (4, 4)")
    return np.linalg.inv(model.base) @ T @ np.linalg.inv(model.tool)


def _last_link_inverse(model: Puma560) -> np.ndarray:
    ca, sa = np.cos(model.alpha[5]), np.sin(model.alpha[5])
    tt = np.array([[1, 0, 0, model.a[5]], [0, ca, -sa, 0], [0, sa, ca, model.d[5]], [0, 0, 0, 1.0]])
    return np.linalg.inv(tt)


def _wrist_centre(model: Puma560, T06: np.ndarray) -> np.ndarray:
    """Origin of frames {4} and {5} (the wrist centre) in frame {0}, m."""
    return (T06 @ _last_link_inverse(model))[:3, 3]


def _arm_angles(model: Puma560, wc: np.ndarray, config: str) -> np.ndarray | None:
    """theta1..3 (offsets included) placing the wrist centre at wc; None if unreachable."""
    a2, a3, d1, d3, d4 = model.a[1], model.a[2], model.d[0], model.d[2], model.d[3]
    px, py, pz = wc[0], wc[1], wc[2] - d1
    r = np.hypot(px, py)
    if r < abs(d3) or r == 0:
        return None
    if "r" in config:
        t1 = np.arctan2(py, px) + np.arcsin(d3 / r)
    else:
        t1 = np.arctan2(py, px) + np.pi - np.arcsin(d3 / r)
    n2 = 1 if "u" in config else -1
    if "l" in config:
        n2 = -n2
    v114 = px * np.cos(t1) + py * np.sin(t1)
    rr = np.hypot(v114, pz)
    cos_psi = (a2**2 - d4**2 - a3**2 + v114**2 + pz**2) / (2.0 * a2 * rr)
    if not -1.0 <= cos_psi <= 1.0:
        return None
    t2 = np.arctan2(pz, v114) + n2 * np.arccos(cos_psi)
    num = np.cos(t2) * v114 + np.sin(t2) * pz - a2
    den = np.cos(t2) * pz - np.sin(t2) * v114
    t3 = np.arctan2(a3, d4) - np.arctan2(num, den)
    return np.array([t1, t2, t3])


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d], [0, 0, 0, 1.0]])


def _wrist_rotation(model: Puma560, theta123: np.ndarray, T06: np.ndarray) -> np.ndarray:
    T03 = np.eye(4)
    for j in range(3):
        T03 = T03 @ _dh(theta123[j], model.d[j], model.a[j], model.alpha[j])
    T34_fixed = _dh(0.0, model.d[3], 0.0, 0.0)
    return (np.linalg.inv(T03 @ T34_fixed) @ T06 @ _last_link_inverse(model))[:3, :3]


def _zyz(R: np.ndarray, flip: bool) -> np.ndarray:
    s = np.hypot(R[0, 2], R[1, 2])
    if s < WRIST_SINGULAR_TOL:
        phi = 0.0
        if R[2, 2] > 0:
            return np.array([0.0, 0.0, np.arctan2(R[1, 0], R[0, 0])])
        return np.array([phi, np.pi, np.arctan2(R[1, 0], R[1, 1])])
    if flip:
        return np.array([np.arctan2(-R[1, 2], -R[0, 2]), np.arctan2(-s, R[2, 2]),
                         np.arctan2(-R[2, 1], R[2, 0])])
    return np.array([np.arctan2(R[1, 2], R[0, 2]), np.arctan2(s, R[2, 2]),
                     np.arctan2(R[2, 1], -R[2, 0])])


def pose_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """Position error and rotation angle between two poses.

    Parameters
    ----------
    T_a, T_b : np.ndarray, shape (4, 4)
        Homogeneous transforms (translation in m).

    Returns
    -------
    dp : float, m
        Distance between the origins.
    dr : float, rad
        Angle of the rotation from ``T_a`` to ``T_b``.
    """
    dp = float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]))
    R = T_a[:3, :3].T @ T_b[:3, :3]
    # atan2 of the skew and symmetric parts: accurate near zero, unlike arccos of the trace
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return dp, float(np.arctan2(s, (np.trace(R) - 1.0) / 2.0))


def _into_limits(q: np.ndarray, qlim: np.ndarray) -> np.ndarray:
    """Each angle, or its 2 pi equivalent when only that one lies inside the joint limits."""
    out = q.copy()
    for j in range(q.shape[0]):
        if qlim[j, 0] <= q[j] <= qlim[j, 1]:
            continue
        for shifted in (q[j] - 2 * np.pi, q[j] + 2 * np.pi):
            if qlim[j, 0] <= shifted <= qlim[j, 1]:
                out[j] = shifted
                break
    return out


def ikine_a(model: Puma560, T: np.ndarray, config: str = "lun", tol: float = 1e-9) -> IKSolution:
    """Analytic inverse kinematics: the joint angles that give the tool pose T.

    Parameters
    ----------
    model : Puma560
    T : np.ndarray, shape (4, 4)
        Target pose of the tool frame in the world (translation in m).
    config : str
        One letter of each pair ``l/r``, ``u/d``, ``n/f`` (module docstring).
    tol : float
        Accepted residual (m and rad) when checking the solution by forward kinematics.

    Returns
    -------
    IKSolution
        ``status`` says whether the pose was reached; joint limits are reported, not enforced.

    Examples
    --------
    >>> from verification.robot import puma560
    >>> robot = puma560()
    >>> sol = ikine_a(robot, robot.fkine(robot.qn), "run")
    >>> str(sol.status), bool(np.allclose(robot.fkine(sol.q), robot.fkine(robot.qn)))
    ('ok', True)
    """
    config = _validate_config(config)
    _check_geometry(model)
    T_arm = _arm_pose(model, T)
    theta = _arm_angles(model, _wrist_centre(model, T_arm), config)
    if theta is None:
        return IKSolution(np.full(6, np.nan), IKStatus.UNREACHABLE, float("inf"), config, False)
    eul = _zyz(_wrist_rotation(model, theta, T_arm), "f" in config)
    if model.alpha[3] > 0:
        eul[1] = -eul[1]
    q = _into_limits(_wrap(np.concatenate([theta, eul]) - model.offset), model.qlim)
    dp, dr = pose_error(fkine(model, q), np.asarray(T, dtype=float))
    residual = max(dp, dr)
    within = bool(np.all((q >= model.qlim[:, 0]) & (q <= model.qlim[:, 1])))
    status = IKStatus.OK if residual <= tol else IKStatus.RESIDUAL
    return IKSolution(q, status, residual, config, within)


def ikine_all(model: Puma560, T: np.ndarray, tol: float = 1e-9) -> dict[str, IKSolution]:
    """All eight analytic solutions, keyed by configuration flags.

    Parameters
    ----------
    model : Puma560
    T : np.ndarray, shape (4, 4)
        Target pose of the tool frame in the world (translation in m).
    tol : float
        Accepted residual (m and rad), as in :func:`ikine_a`.

    Returns
    -------
    dict[str, IKSolution]
        One solution per configuration of :data:`CONFIGS`.
    """
    return {c: ikine_a(model, T, c, tol) for c in CONFIGS}


def configuration_flags(model: Puma560, q: np.ndarray) -> str:
    """The configuration flags of joint angles q (so ``ikine_a(fkine(q), flags)`` gives q).

    Decided geometrically: the shoulder by which side of the joint-1 axis the wrist centre
    lies on, the elbow by the sign of the angle between the upper arm and the line to the
    wrist centre, the wrist by the sign of theta5.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad

    Returns
    -------
    str
        Three letters, e.g. ``"run"``.
    """
    q = as_joint_vector(q)
    _check_geometry(model)
    theta = q + model.offset
    frames = link_frames(model, q)
    T06 = np.linalg.inv(model.base) @ frames[-1]
    wc = _wrist_centre(model, T06)
    px, py, pz = wc[0], wc[1], wc[2] - model.d[0]
    r = np.hypot(px, py)
    right = abs(_wrap(theta[0] - np.arctan2(py, px) - np.arcsin(model.d[2] / r))) < 1e-6 \
        or abs(_wrap(theta[0] - np.arctan2(py, px) - np.arcsin(model.d[2] / r))) < abs(
            _wrap(theta[0] - np.arctan2(py, px) - np.pi + np.arcsin(model.d[2] / r)))
    v114 = px * np.cos(theta[0]) + py * np.sin(theta[0])
    n2 = 1 if _wrap(theta[1] - np.arctan2(pz, v114)) >= 0 else -1
    up = n2 == (1 if right else -1)
    wrist5 = -theta[4] if model.alpha[3] > 0 else theta[4]
    flipped = wrist5 < 0
    return ("r" if right else "l") + ("u" if up else "d") + ("f" if flipped else "n")
