"""Contact forces on the arms: per-link sums, their joint-torque equivalent, filtering.

PyBullet's first contact between two bodies resolves the penetration with an impulse that
shows up as a one-step spike in ``normalForce``; a sliding median over an odd number of
steps removes such spikes without delaying a sustained force by more than half its width.

The whole contact force is used, normal and lateral friction. PyBullet reports every
contact point in its solver's body order (body A, body B) with the normal force and both
friction forces acting on A. A query filtered by ``bodyA`` swaps points where the filter
body is the solver's B and flips the normal, but not the friction directions (checked on a
box held by friction on a slope, docs/plant.md), so the forces here are read from the
unfiltered query, in the solver's order, and negated where the arm is body B.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from verification.robot.kinematics import point_jacobian
from verification.sim._pybullet import pybullet as p
from verification.sim.arm import PyBulletArm

#: Links per arm in the contact arrays: base (index 0) and links 1..6 (URDF link index + 1).
N_LINK_SLOTS = 7


@dataclass(frozen=True, eq=False)
class ContactSample:
    """Contact on one arm during one step.

    Attributes
    ----------
    force_n : np.ndarray, shape (7, 3), N
        Net contact force (normal and friction) on the base and on links 1..6 (world
        frame).
    torque_n_m : np.ndarray, shape (6,), N m
        Joint torques those forces exert, ``sum J_c(q, point)^T F``.
    n_points : int
    """

    force_n: np.ndarray
    torque_n_m: np.ndarray
    n_points: int


NO_CONTACT = ContactSample(np.zeros((N_LINK_SLOTS, 3)), np.zeros(6), 0)


def contact_on_arm(arm: PyBulletArm, q: np.ndarray, other: int | None = None,
                   points: tuple | None = None) -> ContactSample:
    """Contact forces (normal and friction) on ``arm`` from ``other`` (a body id) or from
    every other body.

    Parameters
    ----------
    arm : PyBulletArm
    q : np.ndarray, shape (6,), rad
        The arm's current joint angles (for the contact Jacobians).
    other : int, optional
        Restrict to contacts with this body.
    points : tuple, optional
        This step's unfiltered ``getContactPoints()`` (the solver's body order), if
        already queried. A query filtered by body gives wrong friction signs (module
        docstring).

    Returns
    -------
    ContactSample
        :data:`NO_CONTACT` when nothing touches the arm.
    """
    if points is None:
        points = p.getContactPoints(physicsClientId=arm.client)
    if not points:
        return NO_CONTACT
    body = arm.body
    force = np.zeros((N_LINK_SLOTS, 3))
    torque = np.zeros(6)
    count = 0
    for pt in points:
        if pt[1] == body:
            sign, partner, link, where = 1.0, pt[2], pt[3], pt[5]
        elif pt[2] == body:
            sign, partner, link, where = -1.0, pt[1], pt[4], pt[6]
        else:
            continue
        if partner == body or (other is not None and partner != other):
            continue
        if link > 5:  # the massless frame links carry no geometry
            link = 5
        # on body A: normalForce along the normal on B, plus the two friction forces
        f = sign * (pt[9] * np.asarray(pt[7]) + pt[10] * np.asarray(pt[11])
                    + pt[12] * np.asarray(pt[13]))
        force[link + 1] += f
        if link >= 0:
            J = point_jacobian(arm.model, q, np.asarray(where), link + 1)
            torque += J[:3].T @ f
        count += 1
    return ContactSample(force, torque, count)


class MedianFilter:
    """Sliding median over the last ``width`` samples of an array (odd width).

    A state holder at the I/O edge of the simulation (not a value object). The window
    starts filled with zeros; while it holds only zeros the median is returned without
    sorting (the common no-contact case costs nothing), and :meth:`push_zero` says so
    without building the zero array.
    """

    def __init__(self, width: int, shape: tuple[int, ...]) -> None:
        self.width = width
        self.shape = shape
        self._buffer = np.zeros((width, *shape))
        self._nonzero = [False] * width
        self._n_nonzero = 0
        self._next = 0

    def __call__(self, x: np.ndarray, is_zero: bool = False) -> np.ndarray:
        """Push a sample (``is_zero``: the caller knows it is all zeros) and return the median."""
        if is_zero:
            median = self.push_zero()
            return np.zeros(self.shape) if median is None else median
        k = self._next
        self._next = (k + 1) % self.width
        x = np.asarray(x, dtype=float)
        self._buffer[k] = x
        nonzero = bool(np.any(x))
        self._n_nonzero += nonzero - self._nonzero[k]
        self._nonzero[k] = nonzero
        if not self._n_nonzero:
            return np.zeros(self.shape)
        if self.width == 1:
            return x.copy()
        return self._median()

    def push_zero(self) -> np.ndarray | None:
        """Push an all-zero sample.

        Returns
        -------
        np.ndarray or None
            The median, or None when the window holds only zeros (the median is zero).
        """
        k = self._next
        self._next = (k + 1) % self.width
        if self._nonzero[k]:
            self._buffer[k] = 0.0
            self._nonzero[k] = False
            self._n_nonzero -= 1
        return self._median() if self._n_nonzero else None

    def _median(self) -> np.ndarray:
        return np.partition(self._buffer, self.width // 2, axis=0)[self.width // 2]
