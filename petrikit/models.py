"""The two-arm carry-task nets of SPEC §3, in the three variants the toolkit tells apart.

Places P1..P9 and transitions t1..t7 follow SPEC §3; the arcs are reconstructed from the
meaning of each place and transition because the printed matrices are illegible
(SPEC §3, **[reconstructed]**). The vision transition t0 and the feedback place P0 model
the dashed loop of the paper's Fig. 3 (also reconstructed; see docs/reconstruction.md, A3 and A4).
"""

from __future__ import annotations

from collections.abc import Callable

from petrikit.errors import UnknownModelError
from petrikit.net import NetBuilder, PetriNet

PLACE_MEANINGS: dict[str, str] = {
    "P0": "vision may look for the next workpiece (feedback)",
    "P1": "the vision system has the position of a recognised workpiece",
    "P2": "arm 2 is at its initial position and idle",
    "P3": "arm 1 is at its initial position and idle",
    "P4": "arm 1 is above the workpiece",
    "P5": "arm 1 holds the workpiece",
    "P6": "arms 2 and 1 are at the handover position",
    "P7": "arm 1 has released the workpiece",
    "P8": "arm 2 holds the workpiece",
    "P9": "arm 2 is at the release position",
}

TRANSITION_MEANINGS: dict[str, str] = {
    "t0": "the vision system locates a workpiece",
    "t1": "arm 1 moves from its idle position to above the workpiece",
    "t2": "arm 1 grasps the workpiece",
    "t3": "both arms move to the handover position (synchronised)",
    "t4": "handover between the two arms (synchronised)",
    "t5": "arm 2 moves to the release position",
    "t6": "arm 1 returns from the handover position to its initial position",
    "t7": "arm 2 releases the workpiece and returns to idle",
}

# Transitions whose motion involves both arms and so runs on a common action reference
# (SPEC §2.4).
SYNCHRONISED_TRANSITIONS: frozenset[str] = frozenset({"t3", "t4"})


def _carry_core(builder: NetBuilder, with_feedback: bool) -> NetBuilder:
    for p in ("P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8", "P9"):
        builder.place(p, tokens=1 if p in ("P1", "P2", "P3") else 0, name=PLACE_MEANINGS[p])
    t = TRANSITION_MEANINGS
    t1_out = {"P4": 1, "P0": 1} if with_feedback else {"P4": 1}
    builder.transition("t1", {"P1": 1, "P3": 1}, t1_out, name=t["t1"])
    builder.transition("t2", {"P4": 1}, {"P5": 1}, name=t["t2"])
    builder.transition("t3", {"P5": 1, "P2": 1}, {"P6": 1}, name=t["t3"])
    builder.transition("t4", {"P6": 1}, {"P7": 1, "P8": 1}, name=t["t4"])
    builder.transition("t5", {"P8": 1}, {"P9": 1}, name=t["t5"])
    builder.transition("t6", {"P7": 1}, {"P3": 1}, name=t["t6"])
    builder.transition("t7", {"P9": 1}, {"P2": 1}, name=t["t7"])
    return builder


def carry_printed() -> PetriNet:
    """The 9-place, 7-transition net as printed: one workpiece, then a deadlock.

    Returns
    -------
    PetriNet

    Examples
    --------
    >>> net = carry_printed()
    >>> net.n_places, net.n_transitions, net.initial_marking.tolist()
    (9, 7, [1, 1, 1, 0, 0, 0, 0, 0, 0])
    """
    return _carry_core(NetBuilder("carry-printed"), with_feedback=False).build()


def carry_no_feedback() -> PetriNet:
    """The printed net plus the vision source t0 (-> P1) with no feedback: P1 is unbounded.

    Returns
    -------
    PetriNet
    """
    builder = _carry_core(NetBuilder("carry-no-feedback"), with_feedback=False)
    builder.transition("t0", {}, {"P1": 1}, name=TRANSITION_MEANINGS["t0"])
    return builder.build()


def carry_feedback() -> PetriNet:
    """The vision source guarded by the feedback place P0: 1-safe, P0 + P1 = 1, live.

    Returns
    -------
    PetriNet

    Examples
    --------
    >>> net = carry_feedback()
    >>> net.place_ids[-1], int(net.initial_marking[net.place_index("P0")])
    ('P0', 0)
    """
    builder = _carry_core(NetBuilder("carry-feedback"), with_feedback=True)
    builder.place("P0", tokens=0, name=PLACE_MEANINGS["P0"])
    builder.transition("t0", {"P0": 1}, {"P1": 1}, name=TRANSITION_MEANINGS["t0"])
    return builder.build()


CARRY_MODELS: dict[str, Callable[[], PetriNet]] = {
    "carry-printed": carry_printed,
    "carry-no-feedback": carry_no_feedback,
    "carry-feedback": carry_feedback,
}


def carry_model(name: str) -> PetriNet:
    """One of the built-in carry-task nets by name (see :data:`CARRY_MODELS`).

    Parameters
    ----------
    name : str
        ``'carry-printed'``, ``'carry-no-feedback'`` or ``'carry-feedback'``.

    Returns
    -------
    PetriNet

    Raises
    ------
    UnknownModelError
        If no built-in model has that name.
    """
    try:
        return CARRY_MODELS[name]()
    except KeyError:
        known = ", ".join(CARRY_MODELS)
        raise UnknownModelError(f"unknown model '{name}'; known: {known}") from None
