"""A URDF writer for the PUMA 560: DH table, inertial data and simple collision shapes.

Each URDF link ``link_i`` has the frame ``{i-1} Rz(q_i)`` (origin on the joint-i axis), so
the joint axis is z and the constant rest of the DH transform,
``X_i = Rz(offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, becomes the origin of the next joint and
of the link's inertial frame (centre of mass ``X_i r_i``, axes those of DH frame {i}, as
URDF and PyBullet want the inertia at the centre of mass). Two massless fixed links follow
link 6: ``frame6`` (DH frame {6}) and ``tool`` (``frame6 * tool``), the frame that grasp
constraints attach to.

Tensors that fail the triangle inequality (published links 1 and 3) are written corrected
(:func:`verification.robot.model.physical_inertias`); PyBullet would otherwise replace them
by zero. :func:`published_inertia_overrides` lists the diagonals a loader can restore with
``changeDynamics(localInertiaDiagonal=...)`` to reproduce the published (toolbox) dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from verification.robot.errors import ParameterError
from verification.robot.inertia import check_inertia
from verification.robot.model import Puma560, physical_inertias

#: Radii (m) of the schematic collision shapes: pedestal, upper arm, forearm, wrist, tool.
COLLISION_RADII = {"pedestal": 0.10, "shoulder": 0.09, "upper_arm": 0.07, "elbow": 0.06,
                   "forearm": 0.05, "wrist": 0.05, "tool": 0.025}


@dataclass(frozen=True)
class UrdfLinkMap:
    """Names and PyBullet link indices of the URDF written by :func:`puma560_urdf`.

    PyBullet numbers links by their parent joint: ``link_i`` (i = 1..6) has index ``i - 1``,
    ``frame6`` index 6 and ``tool`` index 7; the base is -1.
    """

    joint_names: tuple[str, ...] = tuple(f"joint{i}" for i in range(1, 7))
    link_names: tuple[str, ...] = tuple(f"link{i}" for i in range(1, 7))
    frame6_index: int = 6
    tool_index: int = 7


def _dh_fixed(model: Puma560, i: int) -> np.ndarray:
    """X_i = Rz(offset) Tz(d) Tx(a) Rx(alpha) of joint i (0-based), 4x4."""
    th, d, a, al = model.offset[i], model.d[i], model.a[i], model.alpha[i]
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])


def rpy_from_matrix(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw angles of a rotation, ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    Parameters
    ----------
    R : np.ndarray, shape (3, 3)
        Rotation matrix.

    Returns
    -------
    roll, pitch, yaw : float, rad
    """
    pitch = float(np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:
        return float(np.arctan2(-R[1, 2], R[1, 1])), pitch, 0.0
    return float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0]))


def _fmt(values) -> str:
    return " ".join(f"{float(v):.17g}" for v in values)


def _origin(T: np.ndarray) -> str:
    return f'<origin xyz="{_fmt(T[:3, 3])}" rpy="{_fmt(rpy_from_matrix(T[:3, :3]))}"/>'


def _segment(p0, p1, radius: float, colour: str) -> str:
    """Collision and visual cylinder between two points of a link frame (m)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        return _sphere(p0, radius, colour)
    z = axis / length
    x = np.cross([0.0, 0.0, 1.0], z) if abs(z[2]) < 0.9 else np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = 0.5 * (p0 + p1)
    geom = f'<geometry><cylinder radius="{radius:.6g}" length="{length:.17g}"/></geometry>'
    return (f"<collision>{_origin(T)}{geom}</collision>"
            f'<visual>{_origin(T)}{geom}<material name="{colour}"/></visual>')


def _sphere(p, radius: float, colour: str) -> str:
    T = np.eye(4)
    T[:3, 3] = p
    geom = f'<geometry><sphere radius="{radius:.6g}"/></geometry>'
    return (f"<collision>{_origin(T)}{geom}</collision>"
            f'<visual>{_origin(T)}{geom}<material name="{colour}"/></visual>')


def _inertial(mass: float, T_com: np.ndarray, inertia: np.ndarray) -> str:
    I = inertia
    return (f"<inertial>{_origin(T_com)}<mass value=\"{mass:.17g}\"/>"
            f'<inertia ixx="{I[0, 0]:.17g}" ixy="{I[0, 1]:.17g}" ixz="{I[0, 2]:.17g}" '
            f'iyy="{I[1, 1]:.17g}" iyz="{I[1, 2]:.17g}" izz="{I[2, 2]:.17g}"/></inertial>')


def _massless() -> str:
    return ('<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0"/>'
            '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>')


def urdf_inertias(model: Puma560) -> np.ndarray:
    """The tensors the URDF carries: the model's, with invalid ones corrected.

    Parameters
    ----------
    model : Puma560

    Returns
    -------
    np.ndarray, shape (6, 3, 3), kg m^2
        About the links' centres of mass.
    """
    corrected = physical_inertias(model.params)
    out = np.array(model.inertia_com, dtype=float)
    for i in range(6):
        if not check_inertia(out[i]).is_valid:
            out[i] = corrected[i]
    return out


def published_inertia_overrides(model: Puma560) -> dict[int, list[float]]:
    """Diagonals to restore after loading, so PyBullet reproduces ``model`` exactly.

    Parameters
    ----------
    model : Puma560

    Returns
    -------
    dict[int, list of float]
        ``{pybullet_link_index: [Ixx, Iyy, Izz]}`` (kg m^2) for every link whose URDF
        tensor differs from the model's, when the model's tensor is diagonal and not the
        link-1 case (whose correction changes no joint torque and whose zero moments
        PyBullet rejects).

    Raises
    ------
    ParameterError
        A tensor to restore is not diagonal.
    """
    written = urdf_inertias(model)
    out: dict[int, list[float]] = {}
    for i in range(1, 6):
        original = np.asarray(model.inertia_com[i])
        if np.array_equal(written[i], original):
            continue
        if np.count_nonzero(original - np.diag(np.diag(original))):
            raise ParameterError(f"link {i + 1}: cannot restore a non-diagonal inertia "
                             f"{original.tolist()} through localInertiaDiagonal")
        out[i] = [float(v) for v in np.diag(original)]
    return out


def puma560_urdf(model: Puma560, name: str = "puma560", tool_radius_m: float | None = None,
                 ) -> str:
    """URDF text of the arm (no payload: a grasped body is a separate PyBullet body).

    Parameters
    ----------
    model : Puma560
        Geometry, masses, centres of mass and inertias; ``model.tool`` sets the ``tool``
        link and the length of the gripper's collision cylinder.
    name : str
        The robot name.
    tool_radius_m : float, optional, m
        Radius of the gripper's collision cylinder (default ``COLLISION_RADII["tool"]``).

    Returns
    -------
    str
        URDF XML. Joint limits are the parameter file's ``qlim`` and ``tau_max``; damping and
        friction are zero (the plant adds friction explicitly when asked to).
    """
    if model.payload is not None:
        model = model.with_payload(None)
    r = COLLISION_RADII
    tool_r = r["tool"] if tool_radius_m is None else tool_radius_m
    inertias = urdf_inertias(model)
    X = [_dh_fixed(model, i) for i in range(6)]
    parts = [f'<?xml version="1.0"?>\n<robot name="{name}">',
             '<material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>',
             '<material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>',
             '<material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>']
    d1 = model.d[0]
    base_geom = _segment([0, 0, 0], [0, 0, d1 - 0.15], r["pedestal"], "dark")
    parts.append(f'<link name="base_link">{_massless()}{base_geom}</link>')
    # link-i geometry in the frame {i-1} Rz(q_i): the Tz(d_i) part lies on the joint-i axis
    # (belongs to link i-1 physically, drawn on both), the Tx(a_i) part moves with link i
    geometry = {
        0: _segment([0, 0, d1 - 0.15], [0, 0, d1], r["pedestal"], "grey")
        + _segment(X[0][:3, 3] - 0.12 * X[0][:3, 2], X[0][:3, 3] + 0.12 * X[0][:3, 2],
                   r["shoulder"], "grey"),
        1: _segment([0, 0, 0], X[1][:3, 3], r["upper_arm"], "orange")
        + _segment(X[1][:3, 3], X[1][:3, 3] + model.d[2] * X[1][:3, 2], r["elbow"], "orange"),
        2: _segment(X[2][:3, 3], X[2][:3, 3] + model.d[3] * X[2][:3, 2], r["forearm"],
                    "orange"),
        3: _sphere(X[3][:3, 3], r["wrist"], "grey"),
        4: _sphere(X[4][:3, 3], r["wrist"] * 0.9, "grey"),
        5: "",
    }
    tool = np.asarray(model.tool)
    tool_len = float(np.linalg.norm(tool[:3, 3]))
    if tool_len > 0.02:
        p_tool = (X[5] @ tool)[:3, 3]
        p6 = X[5][:3, 3]
        geometry[5] = _segment(p6 + 0.3 * (p_tool - p6), p_tool - 0.01 * (p_tool - p6) / tool_len,
                               tool_r, "dark")
    else:
        geometry[5] = _sphere(X[5][:3, 3], tool_r, "dark")
    parent = "base_link"
    for i in range(6):
        joint_origin = np.eye(4) if i == 0 else X[i - 1]
        lo, hi = model.qlim[i]
        parts.append(
            f'<joint name="joint{i + 1}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{i + 1}"/>{_origin(joint_origin)}<axis xyz="0 0 1"/>'
            f'<limit lower="{lo:.17g}" upper="{hi:.17g}" effort="{model.tau_max[i]:.17g}" '
            'velocity="10"/><dynamics damping="0" friction="0"/></joint>')
        T_com = X[i].copy()
        T_com[:3, 3] = X[i][:3, :3] @ model.com[i] + X[i][:3, 3]
        parts.append(f'<link name="link{i + 1}">'
                     f"{_inertial(model.mass_kg[i], T_com, inertias[i])}{geometry[i]}</link>")
        parent = f"link{i + 1}"
    parts.append(f'<joint name="frame6_joint" type="fixed"><parent link="link6"/>'
                 f'<child link="frame6"/>{_origin(X[5])}</joint>')
    parts.append(f'<link name="frame6">{_massless()}</link>')
    parts.append(f'<joint name="tool_joint" type="fixed"><parent link="frame6"/>'
                 f'<child link="tool"/>{_origin(tool)}</joint>')
    parts.append(f'<link name="tool">{_massless()}</link>')
    parts.append("</robot>\n")
    return "\n".join(parts)
