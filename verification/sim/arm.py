"""One PUMA 560 in a PyBullet client: loading, torque-mode set-up, state and dynamics.

PyBullet rules followed here (SPEC plant, issue 4): the default velocity motors are
disabled (``VELOCITY_CONTROL`` with force 0), joint and link damping are zero, torques
are sent with ``TORQUE_CONTROL`` every step (PyBullet keeps them for one step only), and
every array handed to PyBullet is a plain list of floats.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from verification.robot import Puma560
from verification.robot.urdf import UrdfLinkMap, published_inertia_overrides, puma560_urdf
from verification.sim._pybullet import pybullet as p
from verification.sim.errors import SimConfigError

LINKS = UrdfLinkMap()
JOINTS = list(range(6))


def _floats(x) -> list[float]:
    return [float(v) for v in x]


def quaternion_from_matrix(R: np.ndarray) -> list[float]:
    """PyBullet quaternion of a rotation matrix.

    Parameters
    ----------
    R : np.ndarray, shape (3, 3)

    Returns
    -------
    list of float
        ``[x, y, z, w]``.
    """
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    return _floats(q)


def matrix_from_quaternion(quat) -> np.ndarray:
    """Rotation matrix of a PyBullet quaternion.

    Parameters
    ----------
    quat : sequence of float
        ``[x, y, z, w]``.

    Returns
    -------
    np.ndarray, shape (3, 3)
    """
    x, y, z, w = quat
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@dataclass(frozen=True, eq=False)
class PyBulletArm:
    """A PUMA 560 body in a PyBullet client.

    Attributes
    ----------
    client : int
        PyBullet physics client id.
    body : int
        Body unique id.
    model : Puma560
        The numpy model of the same arm (base pose included, no payload).
    inertia_policy : str
        ``"physical"`` (URDF tensors as written) or ``"published"`` (link 3 restored).
    urdf_path : str
    """

    client: int
    body: int
    model: Puma560
    inertia_policy: str
    urdf_path: str

    @property
    def neg_tau_max(self) -> np.ndarray:
        """``-tau_max`` (N m), the lower saturation bound."""
        return -self.model.tau_max

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """The joints' true state.

        Returns
        -------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s
        """
        states = p.getJointStates(self.body, JOINTS, physicsClientId=self.client)
        return (np.array([s[0] for s in states]), np.array([s[1] for s in states]))

    def reset(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """Teleport the joints.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s, optional
            Default zero.
        """
        qd = np.zeros(6) if qd is None else qd
        for j in JOINTS:
            p.resetJointState(self.body, j, float(q[j]), float(qd[j]),
                              physicsClientId=self.client)

    def send_torques(self, tau: np.ndarray) -> None:
        """Joint torques for the next step only.

        Parameters
        ----------
        tau : np.ndarray, shape (6,), N m
        """
        p.setJointMotorControlArray(self.body, JOINTS, p.TORQUE_CONTROL,
                                    forces=np.asarray(tau, dtype=float).tolist(),
                                    physicsClientId=self.client)

    def link_pose(self, link_index: int) -> np.ndarray:
        """World pose (4, 4) of a massless frame link (``frame6`` or ``tool``).

        Uses the centre-of-mass frame PyBullet reports (exact for these massless links;
        its ``worldLinkFramePosition`` carries single-precision rounding, ~5e-8 m).

        Parameters
        ----------
        link_index : int
            PyBullet link index (:data:`LINKS`).

        Returns
        -------
        np.ndarray, shape (4, 4)
        """
        st = p.getLinkState(self.body, link_index, computeForwardKinematics=True,
                            physicsClientId=self.client)
        T = np.eye(4)
        T[:3, :3] = matrix_from_quaternion(st[1])
        T[:3, 3] = st[0]
        return T

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """PyBullet's joint-space mass matrix (no motor inertia).

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        np.ndarray, shape (6, 6), kg m^2
        """
        return np.array(p.calculateMassMatrix(self.body, _floats(q), physicsClientId=self.client))

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """PyBullet's inverse dynamics with the world's gravity (no motor inertia).

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s
        qdd : np.ndarray, shape (6,), rad/s^2

        Returns
        -------
        np.ndarray, shape (6,), N m
        """
        return np.array(p.calculateInverseDynamics(self.body, _floats(q), _floats(qd),
                                                   _floats(qdd), physicsClientId=self.client))


def load_arm(client: int, model: Puma560, *, inertia_policy: str = "physical",
             urdf_dir: str | Path | None = None, name: str = "puma560") -> PyBulletArm:
    """Write the URDF of ``model``, load it fixed at ``model.base`` and set torque mode.

    Parameters
    ----------
    client : int
        PyBullet client (``p.connect(p.DIRECT)``).
    model : Puma560
        The arm; its ``base`` places it in the world, its ``tool`` sets the tool link.
    inertia_policy : {"physical", "published"}
        ``"published"`` restores link 3's published tensor after loading
        (``changeDynamics(localInertiaDiagonal=...)``; PyBullet accepts it there although it
        rejects it in the URDF), so PyBullet reproduces the toolbox's dynamics.
    urdf_dir : path, optional
        Where to write the URDF (default a temporary directory).
    name : str

    Returns
    -------
    PyBulletArm
    """
    if inertia_policy not in ("physical", "published"):
        raise SimConfigError(f"inertia_policy {inertia_policy!r} should be 'physical' or "
                             "'published'")
    if model.payload is not None:
        raise SimConfigError("load the bare arm: a payload is a separate body in the world")
    directory = Path(urdf_dir) if urdf_dir is not None else Path(tempfile.mkdtemp(prefix="puma_"))
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{name}.urdf"
    urdf_model = model.with_options(inertia_policy="published") if inertia_policy == "published" \
        else model.with_options(inertia_policy="physical")
    path.write_text(puma560_urdf(urdf_model, name=name), encoding="utf-8")
    base = np.asarray(model.base)
    body = p.loadURDF(str(path), basePosition=_floats(base[:3, 3]),
                      baseOrientation=quaternion_from_matrix(base[:3, :3]), useFixedBase=True,
                      flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    if inertia_policy == "published":
        for link, diagonal in published_inertia_overrides(urdf_model).items():
            p.changeDynamics(body, link, localInertiaDiagonal=diagonal, physicsClientId=client)
    for link in range(-1, p.getNumJoints(body, physicsClientId=client)):
        p.changeDynamics(body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                         physicsClientId=client)
    p.setJointMotorControlArray(body, JOINTS, p.VELOCITY_CONTROL, forces=[0.0] * 6,
                                physicsClientId=client)
    return PyBulletArm(client, body, urdf_model.with_options(inertia_policy=inertia_policy),
                       inertia_policy, str(path))
