"""The common action reference of several robots (SPEC §2.4, eq. 8): a pure function of progress.

n robots perform the actions T = {e_i} together; robot i needs the path length
l_i = s_i^f - s_i^0 != 0 and has travelled s_i (measured from s_i^0). Every control cycle:

1. l_max = max_i |l_i|
2. k_i = l_i / l_max
3. s_c(T) = min_i s_i / k_i
4. each robot's action reference is k_i s_c(T).

If one robot's s_i stops, s_c cannot pass s_i / k_i, so every reference stops and the group
halts like one robot; it resumes when that robot moves again. The source prints **max** in
step 3; with max the others keep going when one is blocked (:func:`printed_max_reference`
is kept only so that the tests can show it). **[reconstructed]** ``docs/trajgen.md``.
Step 1 takes magnitudes so that k_i keeps the sign of l_i and s_i / k_i >= 0 for a path
walked backwards; for the paper's positive lengths it is the printed max_i l_i.

For a task whose synchronised action sets are T_1 ... T_f, the unified reference sequence
S_c = {s_c(T_j)} (eq. 8) is used one element at a time, in the order the events happen:
:class:`ReferenceSequence`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from trajgen.errors import SyncError


@dataclass(frozen=True)
class ActionSet:
    """One synchronised action T: who takes part and how far each must go.

    Attributes
    ----------
    name : str
        The event (transition) the action belongs to, e.g. ``"t3"``.
    robots : tuple of str
        The robots, in the order of every progress vector.
    lengths : tuple of float
        l_i [m] (or [rad]), none zero.
    l_max : float
        max_i |l_i|.
    ratios : tuple of float
        k_i = l_i / l_max, in [-1, 1] without 0.

    Examples
    --------
    >>> T = action_set({"arm1": 0.4, "arm2": 0.8}, name="t3")
    >>> T.ratios
    (0.5, 1.0)
    """

    name: str
    robots: tuple[str, ...]
    lengths: tuple[float, ...]
    l_max: float
    ratios: tuple[float, ...]


def action_set(lengths: Mapping[str, float] | Sequence[float], name: str = "T") -> ActionSet:
    """Build an :class:`ActionSet` from l_i per robot (a mapping, or a sequence for robots 0..n-1).

    Parameters
    ----------
    lengths : mapping of str to float, or sequence of float
        l_i per robot [m] (or [rad]), none zero.
    name : str
        The event the action belongs to.

    Returns
    -------
    ActionSet

    Raises
    ------
    SyncError
        No robot, or an l_i that is zero or not finite.
    """
    if isinstance(lengths, Mapping):
        robots = tuple(str(k) for k in lengths)
        values = list(lengths.values())
    else:
        values = list(lengths)
        robots = tuple(str(i) for i in range(len(values)))
    if not values:
        raise SyncError(f"action set {name!r} should have at least one robot")
    floats = []
    for robot, value in zip(robots, values, strict=True):
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise SyncError(f"path length l_{robot} = {value!r} of action set {name!r} should "
                            "be a finite number other than zero") from None
        if value == 0.0 or not math.isfinite(value):
            raise SyncError(f"path length l_{robot} = {value!r} of action set {name!r} should "
                            "be a finite number other than zero")
        floats.append(value)
    l_max = max(abs(x) for x in floats)
    return ActionSet(name=name, robots=robots, lengths=tuple(floats), l_max=l_max,
                     ratios=tuple(x / l_max for x in floats))


def _progress(action: ActionSet, progress: np.ndarray | Sequence[float]) -> np.ndarray:
    p = np.asarray(progress, dtype=np.float64)
    if p.shape[-1:] != (len(action.robots),):
        raise SyncError(f"progress of shape {p.shape} should end in the number of robots "
                        f"{len(action.robots)} of action set {action.name!r}")
    return p


def normalised_progress(action: ActionSet, progress: np.ndarray | Sequence[float]) -> np.ndarray:
    """s_i / k_i: each robot's progress on the common scale [0, l_max].

    Parameters
    ----------
    action : ActionSet
    progress : np.ndarray, shape (..., n_robots), [m]
        s_i - s_i^0 for each robot (any leading shape: cycles, samples).

    Returns
    -------
    np.ndarray, the shape of ``progress``, [m]

    Examples
    --------
    >>> T = action_set([0.4, 0.8])
    >>> normalised_progress(T, [0.1, 0.3]).tolist()
    [0.2, 0.3]
    """
    return _progress(action, progress) / np.asarray(action.ratios)


def common_reference(action: ActionSet, progress: np.ndarray | Sequence[float]
                     ) -> np.ndarray | float:
    """s_c(T) = min_i s_i / k_i (step 3).

    Parameters
    ----------
    action : ActionSet
    progress : np.ndarray, shape (..., n_robots), [m]

    Returns
    -------
    float, or np.ndarray of the leading shape of ``progress``

    Examples
    --------
    >>> common_reference(action_set([0.4, 0.8]), [0.1, 0.3])
    0.2
    """
    out = normalised_progress(action, progress).min(axis=-1)
    return float(out) if out.ndim == 0 else out


def action_references(action: ActionSet, progress: np.ndarray | Sequence[float]) -> np.ndarray:
    """k_i s_c(T): the reference each robot's planner is indexed by (step 4).

    Parameters
    ----------
    action : ActionSet
    progress : np.ndarray, shape (..., n_robots), [m]

    Returns
    -------
    np.ndarray, shape of ``progress``, [m]

    Examples
    --------
    >>> action_references(action_set([0.4, 0.8]), [0.1, 0.3]).tolist()
    [0.1, 0.2]
    """
    s_c = np.asarray(common_reference(action, progress))
    return s_c[..., None] * np.asarray(action.ratios)


def printed_max_reference(action: ActionSet, progress: np.ndarray | Sequence[float]
                          ) -> np.ndarray | float:
    """max_i s_i / k_i, as the source prints step 3. Wrong: it does not stop a blocked group.

    Parameters
    ----------
    action : ActionSet
    progress : np.ndarray, shape (..., n_robots), [m]

    Returns
    -------
    float, or np.ndarray of the leading shape of ``progress``

    Examples
    --------
    >>> printed_max_reference(action_set([0.4, 0.8]), [0.0, 0.3])  # arm 0 is blocked
    0.3
    """
    out = normalised_progress(action, progress).max(axis=-1)
    return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class ReferenceSequence:
    """S_c of eq. 8: the synchronised action sets of a task, in the order their events happen.

    Examples
    --------
    >>> seq = reference_sequence([{"arm1": 0.5, "arm2": 0.7}, {"arm1": 0.1, "arm2": 0.1}],
    ...                          names=["t3", "t4"])
    >>> seq.index("t4"), seq.action_sets[0].ratios
    (1, (0.7142857142857143, 1.0))
    """

    action_sets: tuple[ActionSet, ...]

    @property
    def names(self) -> tuple[str, ...]:
        """The event of each element, in order."""
        return tuple(x.name for x in self.action_sets)

    def index(self, name: str) -> int:
        """Position of the action set of event ``name``.

        Parameters
        ----------
        name : str
            The event.

        Returns
        -------
        int

        Raises
        ------
        SyncError
            No action set has that name.
        """
        for i, x in enumerate(self.action_sets):
            if x.name == name:
                return i
        raise SyncError(f"no synchronised action set is named {name!r}; "
                        f"known: {', '.join(self.names)}")


def reference_sequence(sets: Sequence[ActionSet | Mapping[str, float] | Sequence[float]],
                       names: Sequence[str] | None = None) -> ReferenceSequence:
    """Build S_c (eq. 8) from the action sets T_1 ... T_f of a task, in event order.

    Parameters
    ----------
    sets : sequence of ActionSet, mapping or sequence of float
        The action sets, each as :func:`action_set` takes it (or already built).
    names : sequence of str, optional
        The event of each set; by default each ActionSet's own name, else T1, T2, ...

    Returns
    -------
    ReferenceSequence

    Raises
    ------
    SyncError
        Names of the wrong number, or duplicated, or an ill-formed action set.
    """
    if names is not None and len(names) != len(sets):
        raise SyncError(f"{len(names)} names for {len(sets)} action sets")
    built = []
    for j, x in enumerate(sets):
        name = names[j] if names is not None else (x.name if isinstance(x, ActionSet)
                                                   else f"T{j + 1}")
        if isinstance(x, ActionSet):
            built.append(x if names is None else
                         action_set(dict(zip(x.robots, x.lengths, strict=True)), name=name))
        else:
            built.append(action_set(x, name=name))
    if len({x.name for x in built}) != len(built):
        raise SyncError("action set names should be unique: " + ", ".join(x.name for x in built))
    return ReferenceSequence(tuple(built))
