"""Paths: map a profile along s to the desired A_d, V_d, X_d of eq. 6 (and of eq. 5 in time).

A profile gives magnitudes along the path (speed v = sqrt(w) and acceleration a); the path
geometry gives the direction. Three straight paths, each with its path length:

- :class:`CartesianSegment` P0 -> P1, length |P1 - P0| [m], direction cosines
  [cos alpha, cos beta, cos gamma] (the direction of eq. 7's bias):
  X_d = P0 + (s - s0) e, V_d = v e, A_d = a e.
- :class:`OrientationChange` R0 -> R1, driven by the angle turned through about the fixed
  axis k of R1 R0^T (length = that angle [rad], SPEC §2.3's action reference for
  orientation): R_d = Rot(k, s - s0) R0, angular velocity v k, angular acceleration a k.
- :class:`JointSegment` q0 -> q1 in joint space, length |q1 - q0| [rad]:
  q_d = q0 + (s - s0) e, with e the unit joint direction.

:func:`desired_along_path` gives the s-indexed references of eq. 6 (what the non-time-based
controller uses); :func:`desired_at_time` the time-indexed references of eq. 5, for the
time-based baseline (the profile must then have a finite duration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from trajgen.errors import PathError
from trajgen.profile import PathProfile

_ROTATION_TOL = 1e-9


class Desired(NamedTuple):
    """Desired motion at n samples.

    ``x``: positions, shape (n, d) (rotation matrices, shape (n, 3, 3), for an orientation);
    ``v``: velocities, shape (n, d) (angular velocity for an orientation);
    ``a``: accelerations, shape (n, d) (angular acceleration for an orientation).
    """

    x: np.ndarray
    v: np.ndarray
    a: np.ndarray


def _vector(name: str, value, size: int | None = None) -> np.ndarray:
    array = np.array(value, dtype=np.float64).reshape(-1)
    if size is not None and array.shape != (size,):
        raise PathError(f"{name} should have {size} coordinates, not {array.shape[0]}")
    if not np.all(np.isfinite(array)):
        raise PathError(f"{name} = {array.tolist()} should be finite")
    array.setflags(write=False)
    return array


def _unit(name: str, start: np.ndarray, end: np.ndarray) -> tuple[float, np.ndarray]:
    if start.shape != end.shape:
        raise PathError(f"{name}: start {start.shape} and end {end.shape} should have the same "
                        "shape")
    delta = end - start
    length = float(np.linalg.norm(delta))
    if not length > 0.0:
        raise PathError(f"{name} has zero length: its start and end coincide")
    direction = delta / length
    direction.setflags(write=False)
    return length, direction


@dataclass(frozen=True, eq=False)
class CartesianSegment:
    """A straight Cartesian segment P0 -> P1.

    Attributes
    ----------
    p0, p1 : np.ndarray, shape (3,), [m]
    length_m : float
        |P1 - P0| [m].
    direction_cosines : np.ndarray, shape (3,)
        [cos alpha, cos beta, cos gamma] of P0 P1 in the reference frame.

    Examples
    --------
    >>> seg = CartesianSegment.between([0, 0, 0], [3, 4, 0])
    >>> seg.length_m, seg.direction_cosines.tolist()
    (5.0, [0.6, 0.8, 0.0])
    """

    p0: np.ndarray
    p1: np.ndarray
    length_m: float
    direction_cosines: np.ndarray

    @property
    def s_f(self) -> float:
        """The path length, s at the end of the path [m] (s = 0 at P0)."""
        return self.length_m

    @classmethod
    def between(cls, p0, p1) -> CartesianSegment:
        """The segment from ``p0`` to ``p1``.

        Parameters
        ----------
        p0, p1 : array_like, shape (3,), [m]
            Start and end.

        Returns
        -------
        CartesianSegment

        Raises
        ------
        PathError
            Not 3 finite coordinates, or p0 = p1.
        """
        a, b = _vector("P0", p0, 3), _vector("P1", p1, 3)
        length, direction = _unit("Cartesian segment", a, b)
        return cls(a, b, length, direction)


@dataclass(frozen=True, eq=False)
class JointSegment:
    """A straight segment q0 -> q1 in joint space.

    Attributes
    ----------
    q0, q1 : np.ndarray, shape (n_joints,), [rad]
    length_rad : float
        |q1 - q0| [rad].
    direction : np.ndarray, shape (n_joints,)
        Unit joint direction.

    Examples
    --------
    >>> JointSegment.between([0, 0], [0.3, -0.4]).length_rad
    0.5
    """

    q0: np.ndarray
    q1: np.ndarray
    length_rad: float
    direction: np.ndarray

    @property
    def s_f(self) -> float:
        """The path length, s at the end of the path [rad] (s = 0 at q0)."""
        return self.length_rad

    @classmethod
    def between(cls, q0, q1) -> JointSegment:
        """The joint-space segment from ``q0`` to ``q1``.

        Parameters
        ----------
        q0, q1 : array_like, shape (n_joints,), [rad]
            Start and end.

        Returns
        -------
        JointSegment

        Raises
        ------
        PathError
            Shapes differ, a value is not finite, or q0 = q1.
        """
        a, b = _vector("q0", q0), _vector("q1", q1)
        length, direction = _unit("joint segment", a, b)
        return cls(a, b, length, direction)


def _check_rotation(name: str, value) -> np.ndarray:
    r = np.array(value, dtype=np.float64)
    if r.shape != (3, 3) or not np.all(np.isfinite(r)):
        raise PathError(f"{name} should be a finite 3x3 rotation matrix")
    if (np.abs(r.T @ r - np.eye(3)).max() > _ROTATION_TOL
            or abs(np.linalg.det(r) - 1.0) > _ROTATION_TOL):
        raise PathError(f"{name} should be a rotation matrix (R^T R = I, det R = +1, within "
                        f"{_ROTATION_TOL:g})")
    r.setflags(write=False)
    return r


def rotation_about(axis: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """Rodrigues' formula: rotations by ``angle_rad`` about a unit ``axis``.

    Parameters
    ----------
    axis : np.ndarray, shape (3,)
        Unit rotation axis.
    angle_rad : np.ndarray, shape (n,), [rad]
        Rotation angles.

    Returns
    -------
    np.ndarray, shape (n, 3, 3)

    Examples
    --------
    >>> rotation_about(np.array([0.0, 0.0, 1.0]), np.array([np.pi / 2])).round(12)[0].tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    k = np.asarray(axis, dtype=np.float64)
    skew = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    angle = np.asarray(angle_rad, dtype=np.float64).reshape(-1, 1, 1)
    return np.eye(3) + np.sin(angle) * skew + (1.0 - np.cos(angle)) * (skew @ skew)


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """The log map of SO(3), the inverse of :func:`rotation_about`: axis times angle.

    Closed form, for one matrix per call (the control loop's rotation error); accurate near
    0 (first-order series) and near pi (from the symmetric part).

    Parameters
    ----------
    rotation : np.ndarray, shape (3, 3)
        A rotation matrix.

    Returns
    -------
    np.ndarray, shape (3,), [rad]
        ``k theta`` with theta in [0, pi].

    Examples
    --------
    >>> R = rotation_about(np.array([0.0, 0.6, 0.8]), np.array([0.5]))[0]
    >>> rotation_vector(R).round(12).tolist()
    [0.0, 0.3, 0.4]
    """
    r = np.asarray(rotation, dtype=np.float64)
    cos = min(max(0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0), -1.0), 1.0)
    skew = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    angle = math.acos(cos)
    if angle < 1e-6:
        return 0.5 * skew  # sin(theta) ~ theta: v = theta k = skew / 2 to second order
    if angle < math.pi - 1e-4:
        return skew * (angle / (2.0 * math.sin(angle)))
    # near pi: the symmetric part is (R + R^T) / 2 = cos I + (1 - cos) k k^T, so
    # ((R + R^T) / 2 + I) / 2 ~ k k^T; take its largest column, the skew part gives the sign
    sym = 0.5 * (0.5 * (r + r.T) + np.eye(3))
    j = int(np.argmax(np.diag(sym)))
    axis = sym[:, j] / math.sqrt(max(sym[j, j], 1e-300))
    if axis @ skew < 0:
        axis = -axis
    return axis / np.linalg.norm(axis) * angle


@dataclass(frozen=True, eq=False)
class OrientationChange:
    """A rotation R0 -> R1 about one fixed axis, indexed by the angle turned through.

    Attributes
    ----------
    r0, r1 : np.ndarray, shape (3, 3)
        Start and goal orientations (reference frame <- body).
    angle_rad : float
        Angle turned through [rad], in (0, pi]: the path length of the orientation.
    axis : np.ndarray, shape (3,)
        Unit axis of R1 R0^T in the reference frame.

    Examples
    --------
    >>> import numpy as np
    >>> turn = OrientationChange.between(np.eye(3), rotation_about([1.0, 0, 0], [0.5])[0])
    >>> round(turn.angle_rad, 12), turn.axis.round(12).tolist()
    (0.5, [1.0, 0.0, 0.0])
    """

    r0: np.ndarray
    r1: np.ndarray
    angle_rad: float
    axis: np.ndarray

    @property
    def s_f(self) -> float:
        """The path length, s at the end of the path: the angle [rad] (s = 0 at R0)."""
        return self.angle_rad

    @classmethod
    def between(cls, r0, r1) -> OrientationChange:
        """The rotation from ``r0`` to ``r1``.

        Parameters
        ----------
        r0, r1 : array_like, shape (3, 3)
            Start and goal rotation matrices.

        Returns
        -------
        OrientationChange

        Raises
        ------
        PathError
            A matrix is not a rotation, or r0 = r1.
        """
        from scipy.spatial.transform import Rotation

        a, b = _check_rotation("R0", r0), _check_rotation("R1", r1)
        rotvec = Rotation.from_matrix(b @ a.T).as_rotvec()
        angle = float(np.linalg.norm(rotvec))
        if not angle > 1e-12:
            raise PathError("orientation change has zero angle: R0 and R1 coincide")
        axis = rotvec / angle
        axis.setflags(write=False)
        return cls(a, b, angle, axis)


Path = CartesianSegment | OrientationChange | JointSegment


def _check_lengths(path: Path, profile: PathProfile) -> None:
    if not math.isclose(profile.length_m, path.s_f, rel_tol=1e-9, abs_tol=0.0):
        raise PathError(f"profile length L = {profile.length_m!r} should equal the path length "
                        f"{path.s_f!r} of the {type(path).__name__}")


def _map(path: Path, progress: np.ndarray, v: np.ndarray, a: np.ndarray) -> Desired:
    progress = np.clip(progress, 0.0, path.s_f)
    if isinstance(path, OrientationChange):
        x = rotation_about(path.axis, progress) @ path.r0
        e = path.axis
    elif isinstance(path, CartesianSegment):
        e = path.direction_cosines
        x = path.p0 + progress[:, None] * e
    else:
        e = path.direction
        x = path.q0 + progress[:, None] * e
    return Desired(x=x, v=v[:, None] * e, a=a[:, None] * e)


def desired_along_path(path: Path, profile: PathProfile, s) -> Desired:
    """X_d(s), V_d(s), A_d(s) of eq. 6 at path lengths s.

    Parameters
    ----------
    path : CartesianSegment | OrientationChange | JointSegment
    profile : PathProfile
        A ``Profile`` or a ``JerkProfile``, planned for the path's length ``path.s_f``.
    s : np.ndarray, shape (n,), [m] or [rad]
        Travelled path length (s0 at the start of the path).

    Returns
    -------
    Desired

    Raises
    ------
    PathError
        The profile was planned for another length.

    Examples
    --------
    >>> from trajgen.profile import plan_profile
    >>> seg = CartesianSegment.between([0, 0, 0], [3, 4, 0])
    >>> d = desired_along_path(seg, plan_profile(5.0, 1.0, 1.0, 1.0), [2.5])
    >>> d.x.tolist(), d.v.round(12).tolist()
    ([[1.5, 2.0, 0.0]], [[0.6, 0.8, 0.0]])
    """
    _check_lengths(path, profile)
    s = np.asarray(s, dtype=np.float64).reshape(-1)
    x = profile.evaluate(s)
    return _map(path, s - profile.s0, x.v, x.a)


def desired_at_time(path: Path, profile: PathProfile, t) -> Desired:
    """X_d(t), V_d(t), A_d(t) of eq. 5: the same path and profile, planned against time.

    Parameters
    ----------
    path, profile
        As for :func:`desired_along_path`.
    t : np.ndarray, shape (n,), [s]
        Time on the profile's clock.

    Returns
    -------
    Desired

    Raises
    ------
    PathError
        The profile has no finite duration (no regularisation), or another length.
    """
    _check_lengths(path, profile)
    if not math.isfinite(profile.duration_s):
        raise PathError("a time-based reference needs a profile with a finite duration: plan "
                        "it with a regularisation (StartSpeed, Truncation or VelocityBias)")
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    s, v, a = profile.kinematics_at_time(t)
    return _map(path, s - profile.s0, v, a)
