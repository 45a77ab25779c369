"""A run-time supervisor over a net: events that take time, started and completed.

An event (a transition whose action lasts a while: an arm's motion) is *started* when it is
enabled, and the transition *fires* when the event completes. Starting reserves the
transition's input tokens, so that no other event can take them while it runs; the
marking itself changes only when the transition fires, atomically, by ``M' = M + C e_t``
(SPEC §3). So every marking the supervisor shows is a marking of the net's reachability
graph, and its firing sequence is a path of that graph, however the events overlap in time.

The supervisor is a value: :func:`start` and :func:`complete` return a new state. Which of
the startable transitions to start is the caller's choice (an application knows which arms
are free); :func:`startable` lists them in the net's transition order, so a caller that
takes them in that order is deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from petrikit.errors import FiringError
from petrikit.net import TOKEN_DTYPE, PetriNet

__all__ = ["SupervisorState", "complete", "initial_state", "startable", "start"]


@dataclass(frozen=True)
class SupervisorState:
    """The supervisor's state: the marking, the tokens held by running events, and history.

    Attributes
    ----------
    marking : np.ndarray, shape (n_places,), tokens
        The net's marking: changes only when a transition fires.
    running : tuple of int
        Indices of the transitions whose events have started and not completed, in the
        order they started.
    reserved : np.ndarray, shape (n_places,), tokens
        The input tokens the running events hold: ``sum of N- e_t`` over ``running``.
    fired : tuple of int
        Every transition fired so far, in order (a path of the reachability graph).
    """

    marking: np.ndarray
    running: tuple[int, ...]
    reserved: np.ndarray
    fired: tuple[int, ...]

    @property
    def free(self) -> np.ndarray:
        """Tokens not held by a running event: ``marking - reserved``, shape (n_places,)."""
        return self.marking - self.reserved


def _frozen(array: np.ndarray) -> np.ndarray:
    out = np.array(array, dtype=TOKEN_DTYPE)
    out.setflags(write=False)
    return out


def initial_state(net: PetriNet, marking: np.ndarray | None = None) -> SupervisorState:
    """The supervisor at a marking, nothing running.

    Parameters
    ----------
    net : PetriNet
        The net supervised.
    marking : np.ndarray, shape (n_places,), optional
        Where to start (default the net's initial marking).

    Returns
    -------
    SupervisorState
        Nothing running, nothing fired.
    """
    m = net.initial_marking if marking is None else net.marking(marking)
    return SupervisorState(marking=_frozen(m), running=(),
                           reserved=_frozen(np.zeros(net.n_places)), fired=())


def startable(net: PetriNet, state: SupervisorState) -> tuple[int, ...]:
    """The transitions an event may start for: enabled by the tokens no running event holds.

    Parameters
    ----------
    net : PetriNet
        The net supervised.
    state : SupervisorState
        The present state.

    Returns
    -------
    tuple of int
        Transition indices in the net's order (the documented deterministic choice).
    """
    return tuple(int(t) for t in np.flatnonzero(net.enabled(state.free)))


def start(net: PetriNet, state: SupervisorState, transition: str | int) -> SupervisorState:
    """Start the event of a transition: reserve its input tokens.

    Parameters
    ----------
    net : PetriNet
        The net supervised.
    state : SupervisorState
        The present state.
    transition : str or int
        The transition's id or index.

    Returns
    -------
    SupervisorState
        With the transition running.

    Raises
    ------
    FiringError
        The transition is not enabled by the free tokens.
    """
    t = net.transition_index(transition)
    if not np.all(net.pre[:, t] <= state.free):
        raise FiringError(f"transition '{net.transition_ids[t]}' cannot start: not enabled by "
                          "the tokens that running events leave free "
                          f"({net.format_marking(state.free)})")
    return SupervisorState(marking=state.marking, running=(*state.running, t),
                           reserved=_frozen(state.reserved + net.pre[:, t]), fired=state.fired)


def complete(net: PetriNet, state: SupervisorState, transition: str | int) -> SupervisorState:
    """Complete a running event: its transition fires, ``M' = M + C e_t``.

    Parameters
    ----------
    net : PetriNet
        The net supervised.
    state : SupervisorState
        The present state.
    transition : str or int
        A running transition's id or index.

    Returns
    -------
    SupervisorState
        With the new marking, the transition no longer running and appended to ``fired``.

    Raises
    ------
    FiringError
        The transition is not running.
    """
    t = net.transition_index(transition)
    if t not in state.running:
        raise FiringError(f"transition '{net.transition_ids[t]}' cannot complete: it is not "
                          "running")
    running = list(state.running)
    running.remove(t)
    return SupervisorState(marking=_frozen(net.fire(state.marking, t)), running=tuple(running),
                           reserved=_frozen(state.reserved - net.pre[:, t]),
                           fired=(*state.fired, t))
