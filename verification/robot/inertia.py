"""Rigid-body inertia tensors: validity (triangle inequality), correction, payload lumping.

A real rigid body's principal moments satisfy ``I_a + I_b >= I_c`` for every
permutation. Two published PUMA 560 tensors do not (see ``docs/plant.md``):

* link 1: ``m = 0``, ``I = diag(0, 0.35, 0)`` kg m^2: only the moment about the joint-1
  axis (y of DH frame {1}) is known. Link 1 of a fixed-base arm only ever rotates about
  that axis, so the two other moments never enter the joint torques; they are raised to
  half the axial moment (plus a margin), which changes no joint torque.
* link 3: ``diag(0.066, 0.086, 0.0125)``: ``0.066 + 0.0125 < 0.086``. The smallest moment
  is raised until the inequality holds with equality (``Izz = 0.020``), the least change
  that makes the tensor physical; this does change the dynamics a little, and the
  simulation's controller model uses the same corrected tensor.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from trajgen.serialise import json_number, json_numbers
from verification.robot.errors import ParameterError, ShapeError

#: Relative slack accepted in the triangle inequality (rounding of published values).
TRIANGLE_RTOL = 1e-9


class InertiaStatus(StrEnum):
    """Whether an inertia tensor is that of a real rigid body."""

    OK = "ok"
    TRIANGLE_VIOLATED = "triangle_violated"
    NOT_POSITIVE_SEMIDEFINITE = "not_positive_semidefinite"


@dataclass(frozen=True, eq=False)
class InertiaCheck:
    """Result of :func:`check_inertia`.

    Attributes
    ----------
    status : InertiaStatus
        ``OK``, ``TRIANGLE_VIOLATED`` or ``NOT_POSITIVE_SEMIDEFINITE``.
    principal_moments : np.ndarray, shape (3,), kg m^2
    principal_axes : np.ndarray, shape (3, 3)
        Columns are the principal axes in the tensor's frame.
    violation : float, kg m^2
        ``max(I_c - I_a - I_b)`` over the permutations (<= 0 when valid).
    """

    status: InertiaStatus
    principal_moments: np.ndarray
    principal_axes: np.ndarray
    violation: float

    @property
    def is_valid(self) -> bool:
        """True when the tensor is that of a real rigid body."""
        return self.status == InertiaStatus.OK

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (docs/conventions.md).

        Returns
        -------
        dict
            ``status``, ``principal_moments_kg_m2``, ``principal_axes``, ``violation_kg_m2``.
        """
        return {"status": str(self.status),
                "principal_moments_kg_m2": json_numbers(self.principal_moments.tolist()),
                "principal_axes": [json_numbers(r) for r in self.principal_axes.tolist()],
                "violation_kg_m2": json_number(self.violation)}


def _as_tensor(inertia: np.ndarray, name: str = "inertia") -> np.ndarray:
    tensor = np.asarray(inertia, dtype=float)
    if tensor.shape != (3, 3):
        raise ShapeError(f"{name} has shape {tensor.shape}, should be (3, 3)")
    if not np.allclose(tensor, tensor.T, rtol=0, atol=1e-12):
        raise ParameterError(f"{name} {tensor.tolist()} kg m^2 should be symmetric")
    return tensor


def check_inertia(inertia: np.ndarray) -> InertiaCheck:
    """Whether an inertia tensor about the centre of mass is physically valid.

    Parameters
    ----------
    inertia : np.ndarray, shape (3, 3), kg m^2

    Returns
    -------
    InertiaCheck

    Examples
    --------
    >>> str(check_inertia(np.diag([0.066, 0.086, 0.0125])).status)
    'triangle_violated'
    """
    tensor = _as_tensor(inertia)
    moments, axes = np.linalg.eigh(tensor)
    scale = max(float(np.max(np.abs(moments))), 1e-300)
    violation = float(moments[2] - moments[0] - moments[1])
    if moments[0] < -TRIANGLE_RTOL * scale:
        status = InertiaStatus.NOT_POSITIVE_SEMIDEFINITE
    elif violation > TRIANGLE_RTOL * scale:
        status = InertiaStatus.TRIANGLE_VIOLATED
    else:
        status = InertiaStatus.OK
    return InertiaCheck(status, moments, axes, violation)


def correct_inertia(inertia: np.ndarray, axis: np.ndarray | None = None,
                    margin: float = 1e-4) -> np.ndarray:
    """The least change that makes an inertia tensor satisfy the triangle inequality.

    Parameters
    ----------
    inertia : np.ndarray, shape (3, 3), kg m^2
        Tensor about the centre of mass.
    axis : np.ndarray, shape (3,), optional
        If given, the only axis the body ever rotates about (link 1 of a fixed-base arm):
        the moment about it is kept and the two moments orthogonal to it are raised to
        ``(1 + margin) / 2`` of it, which leaves every joint torque unchanged.
        Otherwise the smallest principal moment is raised to ``I_max - I_mid``.
    margin : float
        Relative margin added so that PyBullet's own check passes after rounding.

    Returns
    -------
    np.ndarray, shape (3, 3), kg m^2
        The corrected tensor (the input itself when already valid).

    Examples
    --------
    >>> np.round(np.diag(correct_inertia(np.diag([0.066, 0.086, 0.0125]), margin=0)), 4)
    array([0.066, 0.086, 0.02 ])
    """
    tensor = _as_tensor(inertia)
    check = check_inertia(tensor)
    if check.status == InertiaStatus.NOT_POSITIVE_SEMIDEFINITE:
        raise ParameterError(f"inertia {tensor.tolist()} kg m^2 has a negative principal "
                             f"moment {check.principal_moments[0]}; it cannot be corrected")
    if check.is_valid:
        return tensor
    if axis is not None:
        u = np.asarray(axis, dtype=float)
        if u.shape != (3,) or not np.isclose(np.linalg.norm(u), 1.0):
            raise ShapeError(f"axis {u.tolist()} should be a unit vector of shape (3,)")
        axial = float(u @ tensor @ u)
        if not np.allclose(tensor @ u, axial * u, atol=1e-12):
            raise ParameterError(f"axis {u.tolist()} is not a principal axis of "
                                 f"{tensor.tolist()} kg m^2")
        proj = np.eye(3) - np.outer(u, u)
        lateral = proj @ tensor @ proj
        lateral_moments = np.linalg.eigvalsh(lateral)[1:]  # the zero one is along u
        raise_by = max(0.0, 0.5 * (1.0 + margin) * axial - float(np.min(lateral_moments)))
        corrected = axial * np.outer(u, u) + lateral + raise_by * proj
    else:
        moments = check.principal_moments.copy()
        moments[0] = (moments[2] - moments[1]) * (1.0 + margin)
        axes = check.principal_axes
        corrected = axes @ np.diag(moments) @ axes.T
    corrected = 0.5 * (corrected + corrected.T)
    if not check_inertia(corrected).is_valid:
        raise ParameterError(f"inertia {tensor.tolist()} kg m^2 could not be corrected "
                             f"(result {corrected.tolist()} still fails the triangle inequality)")
    return corrected


def lump(mass_a: float, com_a: np.ndarray, inertia_a: np.ndarray,
         mass_b: float, com_b: np.ndarray, inertia_b: np.ndarray,
         ) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and central inertia of two rigid bodies fixed together.

    Both bodies are given in the same frame (centres of mass in m, central inertias in
    kg m^2 with axes parallel to that frame); the result is in that frame too
    (parallel-axis theorem).

    Parameters
    ----------
    mass_a, mass_b : float, kg
    com_a, com_b : np.ndarray, shape (3,), m
        Centres of mass.
    inertia_a, inertia_b : np.ndarray, shape (3, 3), kg m^2
        Inertias about the centres of mass.

    Returns
    -------
    mass : float, kg
    com : np.ndarray, shape (3,), m
    inertia : np.ndarray, shape (3, 3), kg m^2
        About the common centre of mass.
    """
    mass = mass_a + mass_b
    if mass <= 0:
        return 0.0, np.zeros(3), np.asarray(inertia_a, float) + np.asarray(inertia_b, float)
    ca = np.asarray(com_a, dtype=float)
    cb = np.asarray(com_b, dtype=float)
    com = (mass_a * ca + mass_b * cb) / mass

    def shifted(m: float, c: np.ndarray, inertia: np.ndarray) -> np.ndarray:
        dv = c - com
        return np.asarray(inertia, float) + m * (float(dv @ dv) * np.eye(3) - np.outer(dv, dv))

    return mass, com, shifted(mass_a, ca, inertia_a) + shifted(mass_b, cb, inertia_b)
