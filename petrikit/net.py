"""The Place/Transition net as an immutable value.

A net is the paper's pair of input and output matrices N- (``pre``) and N+ (``post``),
both of shape (n_places, n_transitions), with an initial marking. Markings are integer
numpy arrays at the API and ``bytes`` of a fixed-width encoding inside the explorers, so
that they hash by value.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from petrikit.errors import FiringError, NetDefinitionError, TokenOverflowError
from petrikit.limits import MAX_TOKENS

TOKEN_DTYPE = np.int64
_INT64_MAX = int(np.iinfo(np.int64).max)


def _too_many(value: int, what: str) -> NetDefinitionError:
    return NetDefinitionError(
        f"{what} is {value}; arc weights and initial tokens must be at most {MAX_TOKENS} "
        "(2**62, petrikit.limits.MAX_TOKENS)")


def _frozen(array: np.ndarray, what: str = "value") -> np.ndarray:
    raw = np.asarray(array)
    if raw.dtype.kind not in "iu" and raw.size:
        # Python ints past int64, floats: check each value before numpy converts it.
        for value in raw.reshape(-1).tolist():
            if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
                raise NetDefinitionError(f"{what} holds {value!r}; tokens are integers")
            if abs(int(value)) > MAX_TOKENS:
                raise _too_many(int(value), what)
    elif raw.dtype.kind == "u" and raw.size and int(raw.max()) > MAX_TOKENS:
        raise _too_many(int(raw.max()), what)
    array = np.array(raw, dtype=TOKEN_DTYPE, copy=True)
    if array.size and int(np.abs(array).max()) > MAX_TOKENS:
        raise _too_many(int(np.abs(array).max()), what)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class PetriNet:
    """An immutable P/T net with arc weights and an initial marking.

    Parameters
    ----------
    place_ids : tuple of str
        Unique place identifiers, in matrix row order.
    transition_ids : tuple of str
        Unique transition identifiers, in matrix column order.
    pre : np.ndarray, shape (n_places, n_transitions), int
        Input matrix N-: ``pre[p, t]`` tokens consumed from place p by firing t.
    post : np.ndarray, shape (n_places, n_transitions), int
        Output matrix N+: ``post[p, t]`` tokens produced in place p by firing t.
    initial_marking : np.ndarray, shape (n_places,), int
        Tokens per place at the start.
    place_names, transition_names : tuple of str, optional
        Human-readable names; default to the ids.
    name : str
        The net's name.

    Examples
    --------
    >>> net = (NetBuilder("loop").place("p", tokens=1).place("q")
    ...        .transition("t", inputs={"p": 1}, outputs={"q": 1})
    ...        .transition("u", inputs={"q": 1}, outputs={"p": 1}).build())
    >>> net.enabled(net.initial_marking).tolist()
    [True, False]
    >>> net.fire(net.initial_marking, "t").tolist()
    [0, 1]
    """

    place_ids: tuple[str, ...]
    transition_ids: tuple[str, ...]
    pre: np.ndarray
    post: np.ndarray
    initial_marking: np.ndarray
    place_names: tuple[str, ...] = ()
    transition_names: tuple[str, ...] = ()
    name: str = "net"
    _place_index: dict[str, int] = field(init=False, repr=False, compare=False)
    _transition_index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "place_ids", tuple(self.place_ids))
        set_(self, "transition_ids", tuple(self.transition_ids))
        n_p, n_t = len(self.place_ids), len(self.transition_ids)
        pre, post = _frozen(self.pre, "an entry of pre"), _frozen(self.post, "an entry of post")
        if pre.shape != (n_p, n_t) or post.shape != (n_p, n_t):
            raise NetDefinitionError(
                f"pre {pre.shape} and post {post.shape} must both be "
                f"(n_places, n_transitions) = ({n_p}, {n_t})"
            )
        if (pre < 0).any() or (post < 0).any():
            p, t = np.argwhere((pre < 0) | (post < 0))[0]
            raise NetDefinitionError(
                f"arc weight between place '{self.place_ids[p]}' and transition "
                f"'{self.transition_ids[t]}' is negative; weights must be >= 0"
            )
        m0 = _frozen(self.initial_marking, "an initial token count").reshape(-1)
        if m0.shape != (n_p,):
            raise NetDefinitionError(f"initial marking has {m0.size} entries, expected {n_p}")
        if (m0 < 0).any():
            p = int(np.argmax(m0 < 0))
            raise NetDefinitionError(
                f"initial marking of place '{self.place_ids[p]}' is {m0[p]}; must be >= 0"
            )
        for kind, ids in (("place", self.place_ids), ("transition", self.transition_ids)):
            seen: set[str] = set()
            for node_id in ids:
                if node_id in seen:
                    raise NetDefinitionError(f"duplicate {kind} id '{node_id}'")
                seen.add(node_id)
        shared = set(self.place_ids) & set(self.transition_ids)
        if shared:
            first = sorted(shared)[0]
            raise NetDefinitionError(f"id '{first}' names both a place and a transition")
        set_(self, "pre", pre)
        set_(self, "post", post)
        set_(self, "initial_marking", m0)
        set_(self, "place_names", tuple(self.place_names) or self.place_ids)
        set_(self, "transition_names", tuple(self.transition_names) or self.transition_ids)
        if len(self.place_names) != n_p or len(self.transition_names) != n_t:
            raise NetDefinitionError("one name per place and per transition is required")
        set_(self, "_place_index", {p: i for i, p in enumerate(self.place_ids)})
        set_(self, "_transition_index", {t: i for i, t in enumerate(self.transition_ids)})

    # -- size and structure -------------------------------------------------
    @property
    def n_places(self) -> int:
        """Number of places."""
        return len(self.place_ids)

    @property
    def n_transitions(self) -> int:
        """Number of transitions."""
        return len(self.transition_ids)

    @cached_property
    def incidence(self) -> np.ndarray:
        """Incidence matrix C = N+ - N-, shape (n_places, n_transitions).

        Returns
        -------
        np.ndarray, shape (n_places, n_transitions), int64, read-only
        """
        c: np.ndarray = self.post - self.pre
        c.setflags(write=False)
        return c

    @cached_property
    def magnitude(self) -> int:
        """The largest arc weight or initial token count [tokens] (0 for an empty net).

        The floating-point analyses compare it with
        :data:`petrikit.limits.LP_MAX_MAGNITUDE` before they trust a solver.

        Returns
        -------
        int
        """
        return int(max(self.pre.max(initial=0), self.post.max(initial=0),
                       self.initial_marking.max(initial=0)))

    @property
    def n_arcs(self) -> int:
        """Number of arcs (a self-loop counts as two)."""
        return int(np.count_nonzero(self.pre) + np.count_nonzero(self.post))

    def place_index(self, place: str | int) -> int:
        """Row index of a place given by id or index.

        Parameters
        ----------
        place : str or int
            A place id, or an index (checked).

        Returns
        -------
        int

        Raises
        ------
        NetDefinitionError
            If there is no such place.
        """
        return self._lookup(place, self._place_index, "place")

    def transition_index(self, transition: str | int) -> int:
        """Column index of a transition given by id or index.

        Parameters
        ----------
        transition : str or int
            A transition id, or an index (checked).

        Returns
        -------
        int

        Raises
        ------
        NetDefinitionError
            If there is no such transition.
        """
        return self._lookup(transition, self._transition_index, "transition")

    @staticmethod
    def _lookup(key: str | int, table: Mapping[str, int], kind: str) -> int:
        if isinstance(key, (int, np.integer)):
            if 0 <= key < len(table):
                return int(key)
            raise NetDefinitionError(f"{kind} index {key} out of range 0..{len(table) - 1}")
        try:
            return table[key]
        except KeyError:
            raise NetDefinitionError(f"unknown {kind} '{key}'") from None

    def preset(self, transition: str | int) -> tuple[str, ...]:
        """Ids of the input places of a transition.

        Parameters
        ----------
        transition : str or int

        Returns
        -------
        tuple of str
        """
        t = self.transition_index(transition)
        return tuple(self.place_ids[p] for p in np.flatnonzero(self.pre[:, t]))

    def postset(self, transition: str | int) -> tuple[str, ...]:
        """Ids of the output places of a transition.

        Parameters
        ----------
        transition : str or int

        Returns
        -------
        tuple of str
        """
        t = self.transition_index(transition)
        return tuple(self.place_ids[p] for p in np.flatnonzero(self.post[:, t]))

    # -- semantics ----------------------------------------------------------
    def marking(self, tokens: Mapping[str, int] | Sequence[int] | np.ndarray) -> np.ndarray:
        """A marking as an integer array from a place->tokens mapping or a sequence.

        Parameters
        ----------
        tokens : mapping of str to int, sequence of int or np.ndarray
            Tokens per place id (absent places hold none), or one count per place in order.

        Returns
        -------
        np.ndarray, shape (n_places,), int64

        Raises
        ------
        NetDefinitionError
            If a place is unknown or the sequence has the wrong length.
        """
        if isinstance(tokens, Mapping):
            m = np.zeros(self.n_places, dtype=TOKEN_DTYPE)
            for place, count in tokens.items():
                m[self.place_index(place)] = count
            return m
        m = np.asarray(tokens, dtype=TOKEN_DTYPE)
        if m.shape != (self.n_places,):
            raise NetDefinitionError(f"marking has shape {m.shape}, expected ({self.n_places},)")
        return m

    def enabled(self, marking: np.ndarray) -> np.ndarray:
        """Which transitions the marking enables: t is enabled iff M >= N- e_t.

        Parameters
        ----------
        marking : np.ndarray, shape (n_places,), int

        Returns
        -------
        np.ndarray, shape (n_transitions,), bool
        """
        m = np.asarray(marking)
        enabled: np.ndarray = np.all(self.pre <= m[:, None], axis=0)
        return enabled

    def is_enabled(self, marking: np.ndarray, transition: str | int) -> bool:
        """Whether one transition is enabled in the marking.

        Parameters
        ----------
        marking : np.ndarray, shape (n_places,), int
        transition : str or int

        Returns
        -------
        bool
        """
        t = self.transition_index(transition)
        return bool(np.all(self.pre[:, t] <= np.asarray(marking)))

    def fire(self, marking: np.ndarray, transition: str | int) -> np.ndarray:
        """The marking M' = M + C e_t reached by firing an enabled transition.

        Parameters
        ----------
        marking : np.ndarray, shape (n_places,), int
        transition : str or int

        Returns
        -------
        np.ndarray, shape (n_places,), int64

        Raises
        ------
        FiringError
            If the transition is not enabled in the marking.
        TokenOverflowError
            If a place would hold more than 2**63 - 1 tokens (int64).
        """
        t = self.transition_index(transition)
        m = np.asarray(marking, dtype=TOKEN_DTYPE)
        if not np.all(self.pre[:, t] <= m):
            raise FiringError(f"transition '{self.transition_ids[t]}' is not enabled")
        over = m > _INT64_MAX - np.maximum(self.incidence[:, t], 0)
        if np.any(over):
            p = int(np.flatnonzero(over)[0])
            raise TokenOverflowError(
                f"firing '{self.transition_ids[t]}' puts more than {_INT64_MAX} tokens "
                f"(int64) into place '{self.place_ids[p]}'")
        after: np.ndarray = m + self.incidence[:, t]
        return after

    def fire_sequence(self, sequence: Iterable[str | int],
                      marking: np.ndarray | None = None) -> np.ndarray:
        """Fire a sequence from ``marking`` (default M0) and return the final marking.

        Parameters
        ----------
        sequence : iterable of str or int
            Transition ids or indices, in firing order.
        marking : np.ndarray, shape (n_places,), int, optional
            The marking to start from; default the initial marking.

        Returns
        -------
        np.ndarray, shape (n_places,), int64

        Raises
        ------
        FiringError
            If a transition of the sequence is not enabled when its turn comes.
        """
        m = self.initial_marking if marking is None else np.asarray(marking, dtype=TOKEN_DTYPE)
        for t in sequence:
            m = self.fire(m, t)
        return m

    def format_marking(self, marking: np.ndarray) -> str:
        """A marking as ``{P1: 1, P3: 2}``, listing only marked places.

        Parameters
        ----------
        marking : np.ndarray, shape (n_places,), int

        Returns
        -------
        str
        """
        m = np.asarray(marking)
        parts = [f"{self.place_ids[p]}: {int(m[p])}" for p in np.flatnonzero(m)]
        return "{" + ", ".join(parts) + "}"

    # -- value semantics ----------------------------------------------------
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PetriNet):
            return NotImplemented
        return (
            self.place_ids == other.place_ids
            and self.transition_ids == other.transition_ids
            and np.array_equal(self.pre, other.pre)
            and np.array_equal(self.post, other.post)
            and np.array_equal(self.initial_marking, other.initial_marking)
        )

    def __hash__(self) -> int:
        return hash(
            (self.place_ids, self.transition_ids, self.pre.tobytes(), self.post.tobytes(),
             self.initial_marking.tobytes())
        )

    def __repr__(self) -> str:
        return (
            f"PetriNet(name={self.name!r}, places={self.n_places}, "
            f"transitions={self.n_transitions}, arcs={self.n_arcs})"
        )


class NetBuilder:
    """Builds a :class:`PetriNet` node by node; ``build()`` validates and freezes it.

    Examples
    --------
    >>> b = NetBuilder("n")
    >>> _ = b.place("p", tokens=2).transition("t", inputs={"p": 2})
    >>> b.build().pre.tolist()
    [[2]]
    """

    def __init__(self, name: str = "net") -> None:
        self.name = name
        self._places: dict[str, tuple[str, int]] = {}
        self._transitions: dict[str, str] = {}
        self._arcs: list[tuple[str, str, int]] = []

    def place(self, place_id: str, tokens: int = 0, name: str | None = None) -> NetBuilder:
        """Add a place with an initial token count.

        Parameters
        ----------
        place_id : str
            Unique among places and transitions.
        tokens : int
            Initial marking, >= 0.
        name : str, optional
            Human-readable name; default the id.

        Returns
        -------
        NetBuilder
            This builder, for chaining.

        Raises
        ------
        NetDefinitionError
            On a duplicate id or a bad token count.
        """
        if place_id in self._places or place_id in self._transitions:
            raise NetDefinitionError(f"duplicate id '{place_id}'")
        if isinstance(tokens, bool) or not isinstance(tokens, (int, np.integer)) or tokens < 0:
            raise NetDefinitionError(
                f"initial marking of place '{place_id}' is {tokens!r}; must be an integer >= 0"
            )
        if tokens > MAX_TOKENS:
            raise _too_many(int(tokens), f"initial marking of place '{place_id}'")
        self._places[place_id] = (name or place_id, int(tokens))
        return self

    def transition(
        self,
        transition_id: str,
        inputs: Mapping[str, int] | None = None,
        outputs: Mapping[str, int] | None = None,
        name: str | None = None,
    ) -> NetBuilder:
        """Add a transition, with optional input and output arcs ``{place: weight}``.

        Parameters
        ----------
        transition_id : str
            Unique among places and transitions.
        inputs, outputs : mapping of str to int, optional
            Arc weights from input places and to output places.
        name : str, optional
            Human-readable name; default the id.

        Returns
        -------
        NetBuilder
            This builder, for chaining.

        Raises
        ------
        NetDefinitionError
            On a duplicate id or a bad weight.
        """
        if transition_id in self._places or transition_id in self._transitions:
            raise NetDefinitionError(f"duplicate id '{transition_id}'")
        self._transitions[transition_id] = name or transition_id
        for place, weight in (inputs or {}).items():
            self.arc(place, transition_id, weight)
        for place, weight in (outputs or {}).items():
            self.arc(transition_id, place, weight)
        return self

    def arc(self, source: str, target: str, weight: int = 1) -> NetBuilder:
        """Add an arc place->transition or transition->place; parallel arcs add up.

        Parameters
        ----------
        source, target : str
            Node ids: one place and one transition.
        weight : int
            Positive.

        Returns
        -------
        NetBuilder
            This builder, for chaining.

        Raises
        ------
        NetDefinitionError
            On a weight that is not a positive integer.
        """
        if isinstance(weight, bool) or not isinstance(weight, (int, np.integer)) or weight < 1:
            raise NetDefinitionError(
                f"arc {source} -> {target} has weight {weight!r}; must be a positive integer"
            )
        if weight > MAX_TOKENS:
            raise _too_many(int(weight), f"weight of arc {source} -> {target}")
        self._arcs.append((source, target, int(weight)))
        return self

    def build(self) -> PetriNet:
        """Validate the arcs and return the frozen net.

        Returns
        -------
        PetriNet

        Raises
        ------
        NetDefinitionError
            If an arc names an unknown node or joins two nodes of one kind.
        """
        place_ids = tuple(self._places)
        transition_ids = tuple(self._transitions)
        p_index = {p: i for i, p in enumerate(place_ids)}
        t_index = {t: i for i, t in enumerate(transition_ids)}
        # Python ints: parallel arcs add up without overflow, PetriNet checks the sums.
        pre = np.zeros((len(place_ids), len(transition_ids)), dtype=object)
        post = np.zeros_like(pre)
        for source, target, weight in self._arcs:
            if source in p_index and target in t_index:
                pre[p_index[source], t_index[target]] += weight
            elif source in t_index and target in p_index:
                post[p_index[target], t_index[source]] += weight
            else:
                missing = [n for n in (source, target) if n not in p_index and n not in t_index]
                problem = (
                    f"unknown node '{missing[0]}'" if missing
                    else "arcs must join a place and a transition"
                )
                raise NetDefinitionError(f"arc {source} -> {target}: {problem}")
        return PetriNet(
            place_ids=place_ids,
            transition_ids=transition_ids,
            pre=pre,
            post=post,
            initial_marking=np.array([self._places[p][1] for p in place_ids], dtype=object),
            place_names=tuple(self._places[p][0] for p in place_ids),
            transition_names=tuple(self._transitions[t] for t in transition_ids),
            name=self.name,
        )
