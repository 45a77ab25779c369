"""Forward kinematics, geometric Jacobians, Jdot*qd and singularity measures (numpy).

All functions take a :class:`~verification.robot.model.Puma560` and joint angles in rad;
poses are 4x4 homogeneous transforms in the world frame (the model's ``base`` applied,
the ``tool`` applied where the docstring says so).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np

from trajgen.serialise import json_number
from verification.robot import _kernels as k
from verification.robot.errors import ShapeError

if TYPE_CHECKING:
    from verification.robot.model import Puma560


def as_joint_vector(x: np.ndarray, name: str = "q", n: int = 6) -> np.ndarray:
    """``x`` as a contiguous float64 array of shape (n,).

    Parameters
    ----------
    x : array_like
    name : str
        What ``x`` is, for the error message.
    n : int
        The expected length.

    Returns
    -------
    np.ndarray, shape (n,), float64

    Raises
    ------
    ShapeError
        ``x`` does not have shape (n,).
    """
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.shape != (n,):
        raise ShapeError(f"{name} has shape {arr.shape}, should be ({n},)")
    return arr


def link_frames(model: Puma560, q: np.ndarray) -> np.ndarray:
    """World poses of DH frames {0}..{6}.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad

    Returns
    -------
    np.ndarray, shape (7, 4, 4)
        ``[base, base T01, base T02, ..., base T06]`` (no tool).
    """
    q = as_joint_vector(q)
    return k.fk_all(model.a, model.d, model.alpha, model.offset, model.base, q)


def fkine(model: Puma560, q: np.ndarray) -> np.ndarray:
    """Pose of the tool frame ``base T06 tool`` (the last DH frame when ``tool`` is identity).

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad

    Returns
    -------
    np.ndarray, shape (4, 4)
        Homogeneous transform, translation in m.
    """
    return link_frames(model, q)[-1] @ model.tool


def jacob0(model: Puma560, q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian of the tool frame in world coordinates.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad

    Returns
    -------
    np.ndarray, shape (6, 6)
        Rows ``[v (m/s); omega (rad/s)]`` per unit joint rate (rad/s).
    """
    return fkine_jacob0(model, q)[1]


def fkine_jacob0(model: Puma560, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`fkine` and :func:`jacob0` from one pass of the link frames.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad

    Returns
    -------
    T : np.ndarray, shape (4, 4)
        The tool pose, translation in m.
    J : np.ndarray, shape (6, 6)
        The tool's geometric Jacobian in world coordinates.
    """
    return k.tool_frame_jacobian(model.a, model.d, model.alpha, model.offset, model.base,
                                 model.tool, as_joint_vector(q))


def tool_state(model: Puma560, q: np.ndarray, qd: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`fkine_jacob0` and the tool's twist, in one compiled call (the control loop's).

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s

    Returns
    -------
    T : np.ndarray, shape (4, 4)
        The tool pose, translation in m.
    J : np.ndarray, shape (6, 6)
        The tool's geometric Jacobian in world coordinates.
    twist : np.ndarray, shape (6,)
        ``J qd``: ``[v (m/s); omega (rad/s)]`` in world coordinates.
    """
    return k.tool_state(model.a, model.d, model.alpha, model.offset, model.base, model.tool,
                        as_joint_vector(q), as_joint_vector(qd, "qd"))


def tool_wrench(jacobian: np.ndarray, tau_n_m: np.ndarray) -> np.ndarray:
    """The wrench at the tool whose joint torques ``J^T w`` are ``tau`` (statics).

    A contact anywhere on the arm that exerts joint torques ``tau`` is, for the joints, the
    same as this wrench at the tool: what a tool-space force bound can be compared with.

    Parameters
    ----------
    jacobian : np.ndarray, shape (6, 6)
        The tool's geometric Jacobian (:func:`jacob0`).
    tau_n_m : np.ndarray, shape (6,), N m
        Joint torques.

    Returns
    -------
    np.ndarray, shape (6,)
        ``[force (N); moment (N m)]`` in world coordinates; NaN where J is singular.
    """
    try:
        return np.linalg.solve(np.asarray(jacobian, dtype=float).T,
                               np.asarray(tau_n_m, dtype=float))
    except np.linalg.LinAlgError:
        return np.full(6, np.nan)


def point_jacobian(model: Puma560, q: np.ndarray, point: np.ndarray, link: int) -> np.ndarray:
    """Geometric Jacobian (6, 6) of a world point attached to DH link ``link`` (1..6).

    Columns of joints beyond ``link`` are zero. Used to map a contact force on a link to
    joint torques (``tau = J^T F``).

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    point : np.ndarray, shape (3,), m
        The point in world coordinates, at configuration ``q``.
    link : int
        1..6; 0 (the base) gives a zero Jacobian.

    Returns
    -------
    np.ndarray, shape (6, 6)
        Rows ``[v (m/s); omega (rad/s)]`` of the point per unit joint rate (rad/s).
    """
    if not 0 <= link <= 6:
        raise ShapeError(f"link {link} should be between 0 and 6")
    frames = link_frames(model, q)
    J = np.zeros((6, 6))
    if link:
        J[:, :link] = k.jacobian(frames[: link + 1], np.asarray(point, dtype=float))
    return J


def jacob_dot_qd(model: Puma560, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """``Jdot(q, qd) qd`` of :func:`jacob0`: the tool's acceleration when qdd = 0.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s

    Returns
    -------
    np.ndarray, shape (6,)
        ``[a (m/s^2); alpha (rad/s^2)]`` in world coordinates.
    """
    q = as_joint_vector(q)
    qd = as_joint_vector(qd, "qd")
    tool_p = np.ascontiguousarray(model.tool[:3, 3])
    acc = k.bias_acceleration(model.a, model.d, model.alpha, model.offset, q, qd, tool_p)
    R = link_frames(model, q)[-1][:3, :3]
    return np.concatenate([R @ acc[:3], R @ acc[3:]])


def tool_velocity(model: Puma560, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Tool twist in world coordinates: ``jacob0(q) qd``.

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    qd : np.ndarray, shape (6,), rad/s

    Returns
    -------
    np.ndarray, shape (6,)
        ``[v (m/s); omega (rad/s)]``.
    """
    return jacob0(model, q) @ as_joint_vector(qd, "qd")


class SingularityStatus(StrEnum):
    """Whether a configuration is singular, and which singularity is nearest."""

    OK = "ok"
    WRIST = "wrist"
    ELBOW = "elbow"
    SHOULDER = "shoulder"


@dataclass(frozen=True)
class SingularityMeasures:
    """How close a configuration is to the PUMA 560's singularities.

    Attributes
    ----------
    manipulability : float
        Yoshikawa's ``sqrt(det(J J^T))`` of :func:`jacob0` (units of m^3).
    condition_number : float
        ``sigma_max / sigma_min`` of the Jacobian with the linear rows scaled by
        ``1 / characteristic_length_m`` (inf at a singularity).
    wrist : float
        ``|sin q5|``: 0 when joints 4 and 6 align (wrist singularity).
    elbow : float
        Sine of the angle between the upper arm (o1 to o2) and the line from the elbow to
        the wrist centre, both projected on the arm's plane: 0 with the arm stretched out
        or folded back (elbow singularity).
    shoulder_m : float, m
        Distance of the wrist centre from the joint-1 axis beyond the shoulder offset,
        ``sqrt(px^2 + py^2 - d3^2)`` in frame {0}: 0 at the shoulder singularity.
    status : SingularityStatus
        ``OK``, or the nearest singularity when a measure is below 1e-6.
    """

    manipulability: float
    condition_number: float
    wrist: float
    elbow: float
    shoulder_m: float
    status: SingularityStatus

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (docs/conventions.md; an infinite condition number is ``"inf"``).

        Returns
        -------
        dict
            The fields by name.
        """
        return {"manipulability": json_number(self.manipulability),
                "condition_number": json_number(self.condition_number),
                "wrist": json_number(self.wrist), "elbow": json_number(self.elbow),
                "shoulder_m": json_number(self.shoulder_m), "status": str(self.status)}


def singularity_measures(model: Puma560, q: np.ndarray,
                         characteristic_length_m: float = 0.5) -> SingularityMeasures:
    """Singularity measures of configuration ``q`` (see :class:`SingularityMeasures`).

    Parameters
    ----------
    model : Puma560
    q : np.ndarray, shape (6,), rad
    characteristic_length_m : float, m
        Scales the linear rows of J for the condition number.

    Returns
    -------
    SingularityMeasures
    """
    q = as_joint_vector(q)
    J = jacob0(model, q)
    manip = float(np.prod(np.linalg.svd(J, compute_uv=False)))
    Js = J.copy()
    Js[:3] /= characteristic_length_m
    sv = np.linalg.svd(Js, compute_uv=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 1e-300 else float("inf")
    wrist = abs(float(np.sin(q[4] + model.offset[4])))
    frames = link_frames(model, q)
    base_inv = np.linalg.inv(model.base)
    o1 = (base_inv @ frames[1])[:3, 3]
    o2 = (base_inv @ frames[2])[:3, 3]
    wc = (base_inv @ frames[4])[:3, 3]
    upper = o2 - o1
    # the elbow's own offset: project out the shoulder-offset direction z2
    z2 = (base_inv @ frames[2])[:3, 2]
    fore = wc - o2
    fore = fore - (fore @ z2) * z2
    upper = upper - (upper @ z2) * z2
    lengths = float(np.linalg.norm(upper) * np.linalg.norm(fore))
    elbow = float(np.linalg.norm(np.cross(upper, fore))) / max(lengths, 1e-300)
    shoulder = float(np.sqrt(max(wc[0] ** 2 + wc[1] ** 2 - model.d[2] ** 2, 0.0)))
    named = {"wrist": wrist, "elbow": elbow, "shoulder": shoulder}
    nearest = min(named, key=lambda name: named[name])
    status = SingularityStatus(nearest) if named[nearest] < 1e-6 else SingularityStatus.OK
    return SingularityMeasures(manip, cond, wrist, elbow, shoulder, status)
