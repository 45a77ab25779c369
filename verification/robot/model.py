"""The PUMA 560 model object: parameters as arrays plus the toolbox-style methods.

:func:`puma560` is the public entry. The methods mirror the Robotics Toolbox for Python
(``fkine``, ``jacob0``, ``inertia``, ``rne``, ``coriolis``, ``gravload``, ``ikine_a``) and
delegate to the free functions of :mod:`~verification.robot.kinematics`,
:mod:`~verification.robot.dynamics` and :mod:`~verification.robot.ik`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from trajgen.serialise import json_number, json_numbers
from verification.robot import dynamics, ik, kinematics
from verification.robot.errors import ParameterError, ShapeError
from verification.robot.inertia import correct_inertia, lump
from verification.robot.params import Puma560Params, load_params


@dataclass(frozen=True)
class Payload:
    """A rigid body fixed to link 6 (a grasped workpiece).

    Attributes
    ----------
    mass_kg : float, kg
    com : np.ndarray, shape (3,), m
        Centre of mass in DH frame {6}.
    inertia : np.ndarray, shape (3, 3), kg m^2
        About the centre of mass, axes parallel to frame {6}.
    """

    mass_kg: float
    com: np.ndarray
    inertia: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (docs/conventions.md).

        Returns
        -------
        dict
            ``{"mass_kg": float, "com_m": [3 floats], "inertia_kg_m2": 3 x 3 nested list}``.
        """
        return {"mass_kg": json_number(float(self.mass_kg)),
                "com_m": json_numbers(np.asarray(self.com, dtype=float).tolist()),
                "inertia_kg_m2": [json_numbers(row) for row in
                                  np.asarray(self.inertia, dtype=float).tolist()]}


def _frozen(x: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=float).copy()
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Puma560:
    """PUMA 560 kinematics and dynamics (standard DH, SI units).

    Build it with :func:`puma560`; derive variants with :meth:`with_payload`,
    :meth:`with_tool`, :meth:`with_base`, :meth:`with_options`.

    Attributes
    ----------
    a, d, alpha, offset : np.ndarray, shape (6,)
        DH table (m, m, rad, rad).
    mass_kg : np.ndarray, shape (6,), kg
        Link masses (link 6 includes the payload, if any).
    com : np.ndarray, shape (6, 3), m
        Centres of mass in DH frames {i}.
    inertia_com : np.ndarray, shape (6, 3, 3), kg m^2
        Inertias about the centres of mass, axes parallel to frame {i}.
    jm_g2 : np.ndarray, shape (6,), kg m^2
        Reflected motor inertia ``Jm G^2`` (zeros when ``motor_inertia`` is False).
    viscous_joint : np.ndarray, shape (6,), N m s/rad
        ``B G^2``.
    coulomb_joint : np.ndarray, shape (6, 2), N m
        ``|G| [Tc+, Tc-]``.
    qlim : np.ndarray, shape (6, 2), rad
    tau_max : np.ndarray, shape (6,), N m
    gravity : np.ndarray, shape (3,), m/s^2
        In the world frame.
    base, tool : np.ndarray, shape (4, 4)
        World pose of frame {0}; pose of the tool frame in frame {6}.
    friction : str
        ``"none"`` (default), ``"viscous"`` or ``"full"``: what :meth:`rne` adds.
    motor_inertia : bool
        Whether ``Jm G^2`` is on the diagonal of M (default True, as the toolbox).
    payload : Payload or None
    inertia_policy : str
        ``"published"`` or ``"physical"`` (links 1 and 3 corrected, see
        :mod:`verification.robot.inertia`).
    params : Puma560Params
        The parameter file the model came from.
    """

    a: np.ndarray
    d: np.ndarray
    alpha: np.ndarray
    offset: np.ndarray
    mass_kg: np.ndarray
    com: np.ndarray
    inertia_com: np.ndarray
    jm_g2: np.ndarray
    viscous_joint: np.ndarray
    coulomb_joint: np.ndarray
    qlim: np.ndarray
    tau_max: np.ndarray
    gravity: np.ndarray
    base: np.ndarray
    tool: np.ndarray
    friction: str
    motor_inertia: bool
    payload: Payload | None
    inertia_policy: str
    params: Puma560Params

    n = 6

    # ------------------------------------------------------------------ poses
    @property
    def qz(self) -> np.ndarray:
        """Zero angles (rad)."""
        return self.params.poses["qz"].copy()

    @property
    def qr(self) -> np.ndarray:
        """Ready pose, arm straight up (rad)."""
        return self.params.poses["qr"].copy()

    @property
    def qn(self) -> np.ndarray:
        """Nominal non-singular table-top pose (rad)."""
        return self.params.poses["qn"].copy()

    @property
    def qs(self) -> np.ndarray:
        """Arm stretched out horizontally (rad)."""
        return self.params.poses["qs"].copy()

    @cached_property
    def gravity_base(self) -> np.ndarray:
        """Gravity in frame {0}.

        Returns
        -------
        np.ndarray, shape (3,), m/s^2
        """
        return _frozen(self.base[:3, :3].T @ self.gravity)

    # ------------------------------------------------------------ kinematics
    def fkine(self, q: np.ndarray) -> np.ndarray:
        """Tool pose in the world; the last DH frame when ``tool`` is identity.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        np.ndarray, shape (4, 4)
            Homogeneous transform, translation in m.
        """
        return kinematics.fkine(self, q)

    def fkine_all(self, q: np.ndarray) -> np.ndarray:
        """World poses of DH frames {0}..{6}.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        np.ndarray, shape (7, 4, 4)
        """
        return kinematics.link_frames(self, q)

    def jacob0(self, q: np.ndarray) -> np.ndarray:
        """Geometric Jacobian of the tool frame, world coordinates.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        np.ndarray, shape (6, 6)
            Rows ``[v (m/s); omega (rad/s)]`` per unit joint rate (rad/s).
        """
        return kinematics.jacob0(self, q)

    def jacob_dot_qd(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """``Jdot qd`` of :meth:`jacob0`: the tool's acceleration when qdd = 0.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s

        Returns
        -------
        np.ndarray, shape (6,)
            ``[m/s^2; rad/s^2]``.
        """
        return kinematics.jacob_dot_qd(self, q, qd)

    def ikine_a(self, T: np.ndarray, config: str = "lun", tol: float = 1e-9) -> ik.IKSolution:
        """Analytic inverse kinematics (see :func:`verification.robot.ik.ikine_a`).

        Parameters
        ----------
        T : np.ndarray, shape (4, 4)
            Target pose of the tool frame in the world (translation in m).
        config : str
            Configuration flags, one of each pair ``l/r``, ``u/d``, ``n/f``.
        tol : float
            Accepted residual (m and rad).

        Returns
        -------
        IKSolution
        """
        return ik.ikine_a(self, T, config, tol)

    def manipulability(self, q: np.ndarray) -> float:
        """Yoshikawa manipulability ``sqrt(det(J J^T))`` of :meth:`jacob0`.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        float
            Units of m^3.
        """
        return kinematics.singularity_measures(self, q).manipulability

    # -------------------------------------------------------------- dynamics
    def rne(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
            gravity: np.ndarray | None = None, fext: np.ndarray | None = None) -> np.ndarray:
        """Inverse dynamics: gravity and ``Jm G^2`` included, friction per option.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s
        qdd : np.ndarray, shape (6,), rad/s^2
        gravity : np.ndarray, shape (3,), m/s^2, optional
            World-frame gravity; default the model's.
        fext : np.ndarray, shape (6,), optional
            Wrench ``[N; N m]`` the last link exerts on its environment, frame {6}.

        Returns
        -------
        np.ndarray, shape (6,), N m
        """
        return dynamics.rne(self, q, qd, qdd, gravity, fext)

    def inertia(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        np.ndarray, shape (6, 6), kg m^2
        """
        return dynamics.inertia(self, q)

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Coriolis matrix in Christoffel form.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s

        Returns
        -------
        np.ndarray, shape (6, 6), N m s/rad
        """
        return dynamics.coriolis(self, q, qd)

    def gravload(self, q: np.ndarray) -> np.ndarray:
        """Gravity torque.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        np.ndarray, shape (6,), N m
        """
        return dynamics.gravload(self, q)

    def inertia_x(self, q: np.ndarray) -> np.ndarray:
        """Task-space inertia of the tool frame.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad

        Returns
        -------
        np.ndarray, shape (6, 6)
            kg, kg m and kg m^2 blocks (see :func:`verification.robot.dynamics.inertia_x`).
        """
        return dynamics.inertia_x(self, q)

    def accel(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Forward dynamics: joint accelerations.

        Parameters
        ----------
        q : np.ndarray, shape (6,), rad
        qd : np.ndarray, shape (6,), rad/s
        tau : np.ndarray, shape (6,), N m

        Returns
        -------
        np.ndarray, shape (6,), rad/s^2
        """
        return dynamics.forward_dynamics(self, q, qd, tau)

    # -------------------------------------------------------------- variants
    def with_payload(self, payload: Payload | None) -> Puma560:
        """The same arm with ``payload`` fixed to link 6.

        Parameters
        ----------
        payload : Payload or None
            None removes the payload.

        Returns
        -------
        Puma560
        """
        return _build(self.params, base=self.base, tool=self.tool, friction=self.friction,
                      motor_inertia=self.motor_inertia, payload=payload,
                      inertia_policy=self.inertia_policy)

    def with_tool(self, tool: np.ndarray) -> Puma560:
        """The same arm with another tool transform.

        Parameters
        ----------
        tool : np.ndarray, shape (4, 4)
            Tool frame in frame {6} (translation in m).

        Returns
        -------
        Puma560
        """
        return replace(self, tool=_pose(tool, "tool"))

    def with_base(self, base: np.ndarray) -> Puma560:
        """The same arm on another base.

        Parameters
        ----------
        base : np.ndarray, shape (4, 4)
            World pose of frame {0} (translation in m).

        Returns
        -------
        Puma560
        """
        return replace(self, base=_pose(base, "base"))

    def with_options(self, *, friction: str | None = None, motor_inertia: bool | None = None,
                     inertia_policy: str | None = None) -> Puma560:
        """The same arm with other modelling options (None keeps the current one).

        Parameters
        ----------
        friction : {"none", "viscous", "full"}, optional
        motor_inertia : bool, optional
        inertia_policy : {"published", "physical"}, optional

        Returns
        -------
        Puma560
        """
        return _build(self.params, base=self.base, tool=self.tool,
                      friction=self.friction if friction is None else friction,
                      motor_inertia=self.motor_inertia if motor_inertia is None else motor_inertia,
                      payload=self.payload,
                      inertia_policy=self.inertia_policy if inertia_policy is None
                      else inertia_policy)


INERTIA_POLICIES = ("published", "physical")


def _pose(T: np.ndarray, name: str) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ShapeError(f"{name} has shape {T.shape}, should be (4, 4)")
    R = T[:3, :3]
    if not (np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.isclose(np.linalg.det(R), 1.0)
            and np.allclose(T[3], [0, 0, 0, 1])):
        raise ParameterError(f"{name} should be a rigid transform (orthonormal rotation, "
                             "last row [0, 0, 0, 1])")
    return _frozen(T)


def physical_inertias(params: Puma560Params) -> np.ndarray:
    """The link inertias with the two invalid published tensors corrected (shape (6, 3, 3)).

    Link 1 keeps its axial moment (about y of frame {1}, the joint-1 axis); link 3 has its
    smallest moment raised to satisfy the triangle inequality (docs/plant.md).

    Parameters
    ----------
    params : Puma560Params

    Returns
    -------
    np.ndarray, shape (6, 3, 3), kg m^2
    """
    out = np.array(params.inertia, dtype=float)
    # joint-1 axis z0 seen in frame {1}: last row of R(0, 1) = [0, sin a1, cos a1]
    axis1 = np.array([0.0, np.sin(params.alpha[0]), np.cos(params.alpha[0])])
    for i in range(6):
        out[i] = correct_inertia(out[i], axis=axis1 if i == 0 else None,
                                 margin=1e-3 if i == 0 else 0.0)
    return out


def _build(params: Puma560Params, *, base: np.ndarray, tool: np.ndarray, friction: str,
           motor_inertia: bool, payload: Payload | None, inertia_policy: str) -> Puma560:
    if friction not in dynamics.FRICTION_MODES:
        raise ParameterError(f"friction {friction!r} should be one of {dynamics.FRICTION_MODES}")
    if inertia_policy not in INERTIA_POLICIES:
        raise ParameterError(f"inertia_policy {inertia_policy!r} should be one of "
                             f"{INERTIA_POLICIES}")
    mass = np.array(params.mass_kg, dtype=float)
    com = np.array(params.com, dtype=float)
    inertias = (physical_inertias(params) if inertia_policy == "physical"
                else np.array(params.inertia, dtype=float))
    if payload is not None:
        p_com = np.asarray(payload.com, dtype=float)
        p_inertia = np.asarray(payload.inertia, dtype=float)
        if p_com.shape != (3,) or p_inertia.shape != (3, 3):
            raise ShapeError(f"payload com shape {p_com.shape} and inertia shape "
                             f"{p_inertia.shape} should be (3,) and (3, 3)")
        if not payload.mass_kg >= 0:
            raise ParameterError(f"payload mass {payload.mass_kg} kg should be >= 0")
        if np.min(np.linalg.eigvalsh(0.5 * (p_inertia + p_inertia.T))) < -1e-12:
            raise ParameterError(f"payload inertia {p_inertia.tolist()} kg m^2 should be "
                                 "positive semi-definite")
        mass[5], com[5], inertias[5] = lump(mass[5], com[5], inertias[5],
                                            payload.mass_kg, p_com, p_inertia)
    G = params.gear_ratio
    jm_g2 = params.motor_inertia * G**2 if motor_inertia else np.zeros(6)
    return Puma560(
        a=_frozen(params.a), d=_frozen(params.d), alpha=_frozen(params.alpha),
        offset=_frozen(params.theta_offset), mass_kg=_frozen(mass), com=_frozen(com),
        inertia_com=_frozen(inertias), jm_g2=_frozen(jm_g2),
        viscous_joint=_frozen(params.viscous_friction * G**2),
        coulomb_joint=_frozen(params.coulomb_friction * np.abs(G)[:, None]),
        qlim=_frozen(params.qlim), tau_max=_frozen(params.tau_max),
        gravity=_frozen(params.gravity), base=_pose(base, "base"), tool=_pose(tool, "tool"),
        friction=friction, motor_inertia=bool(motor_inertia), payload=payload,
        inertia_policy=inertia_policy, params=params)


def puma560(params: str | Path | Puma560Params | None = None, *, base: np.ndarray | None = None,
            tool: np.ndarray | None = None, friction: str = "none", motor_inertia: bool = True,
            payload: Payload | None = None, inertia_policy: str = "published") -> Puma560:
    """The PUMA 560 model (Corke & Armstrong-Helouvry consensus, standard DH).

    Parameters
    ----------
    params : path or Puma560Params, optional
        A parameter file or parsed set; default the packaged copy of
        ``../shared/puma560/params.json``.
    base : np.ndarray, shape (4, 4), optional
        World pose of frame {0} (default identity).
    tool : np.ndarray, shape (4, 4), optional
        Tool frame in frame {6} (default identity: ``fkine`` is the last DH frame).
    friction : {"none", "viscous", "full"}
        What :meth:`Puma560.rne` adds for friction (default none).
    motor_inertia : bool
        Include ``Jm G^2`` (default True, as the Robotics Toolbox).
    payload : Payload, optional
        A body fixed to link 6.
    inertia_policy : {"published", "physical"}
        ``"published"`` keeps the file's tensors (and matches the toolbox);
        ``"physical"`` corrects links 1 and 3 as the PyBullet plant does.

    Returns
    -------
    Puma560

    Examples
    --------
    >>> robot = puma560()
    >>> np.round(robot.fkine(robot.qz)[:3, 3], 4)
    array([ 0.4521, -0.15  ,  1.1036])
    """
    if not isinstance(params, Puma560Params):
        params = load_params(params)
    return _build(params, base=np.eye(4) if base is None else base,
                  tool=np.eye(4) if tool is None else tool, friction=friction,
                  motor_inertia=motor_inertia, payload=payload, inertia_policy=inertia_policy)
