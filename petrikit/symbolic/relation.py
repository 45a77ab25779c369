"""The BDD manager of a net, its marking predicates, and one relation per transition.

A transition's relation ranges over the places it changes only (its *support*); the places it
merely tests (pre = post) add a guard on current bits and stay out of the quantification.
Addition of the net effect ``post - pre`` is a ripple-carry relation over a place's bits
(linear in the bits, never an enumeration of token values), so large bounds cost nothing
extra.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import dd.cudd as cudd

from petrikit.net import PetriNet
from petrikit.symbolic.encoding import MarkingEncoding, PlaceEncoding

BDD = Any
"""A ``dd.cudd.Function`` (the binding ships no type stubs)."""


@dataclass(frozen=True)
class TransitionRelation:
    """One transition as BDDs.

    Attributes
    ----------
    transition : int
        Column of the transition in the net.
    enabled : BDD
        The markings that enable it, over current bits.
    relation : BDD
        Guard and effect, over the current and next bits of ``changed`` and the current
        bits of the places it only tests.
    changed : tuple of int
        Places whose token count it changes.
    current_vars, next_vars : tuple of str
        The bits of ``changed``, quantified by the image and the pre-image.
    top_level : int
        The highest (smallest) BDD level of its support, for the chaining order.
    """

    transition: int
    enabled: BDD
    relation: BDD
    changed: tuple[int, ...]
    current_vars: tuple[str, ...]
    next_vars: tuple[str, ...]
    top_level: int

    @property
    def to_next(self) -> dict[str, str]:
        """Renaming of the changed places' current bits to next bits."""
        return dict(zip(self.current_vars, self.next_vars, strict=True))

    @property
    def to_current(self) -> dict[str, str]:
        """Renaming of the changed places' next bits to current bits."""
        return dict(zip(self.next_vars, self.current_vars, strict=True))


class SymbolicNet:
    """A net's encoding, variable order and BDD manager, with its marking predicates.

    Parameters
    ----------
    net : PetriNet
    encoding : MarkingEncoding
    order : sequence of int
        Places from the top of the BDD to the bottom.
    """

    def __init__(self, net: PetriNet, encoding: MarkingEncoding, order: tuple[int, ...]) -> None:
        self.net = net
        self.encoding = encoding
        self.order = order
        self.bdd = cudd.BDD()
        # The order is chosen from the structure; CUDD's sifting would break the
        # interleaving of current and next bits that the renamings rely on.
        self.bdd.configure(reordering=False)
        names: list[str] = []
        for p in order:
            enc = encoding.places[p]
            for bit in reversed(range(enc.bits)):
                names.extend((enc.current(bit), enc.next(bit)))
        self.bdd.declare(*names)
        self.n_levels = len(names)
        self.current_names = tuple(n for n in names if n.startswith("x"))
        self._relations: tuple[TransitionRelation, ...] | None = None

    # -- predicates over current bits ---------------------------------------------------
    def place(self, p: int) -> PlaceEncoding:
        """The encoding of place row ``p``.

        Parameters
        ----------
        p : int
            Place row.

        Returns
        -------
        PlaceEncoding
        """
        return self.encoding.places[p]

    def marking(self, marking: Any) -> BDD:
        """The single marking as a cube of current bits.

        Parameters
        ----------
        marking : array-like, shape (n_places,), tokens

        Returns
        -------
        BDD
        """
        cube: dict[str, bool] = {}
        for enc in self.encoding.places:
            value = int(marking[enc.place])
            if value >> enc.bits:
                return self.bdd.false  # beyond the structural bound: not reachable
            for bit in range(enc.bits):
                cube[enc.current(bit)] = bool((value >> bit) & 1)
        return self.bdd.cube(cube)

    def at_least(self, p: int, tokens: int) -> BDD:
        """M(p) >= tokens, by a comparator over the place's bits (least significant first).

        Parameters
        ----------
        p : int
            Place row.
        tokens : int

        Returns
        -------
        BDD
        """
        enc = self.place(p)
        if tokens <= 0:
            return self.bdd.true
        if tokens >> enc.bits:
            return self.bdd.false
        result = self.bdd.true
        for bit in range(enc.bits):
            x = self.bdd.var(enc.current(bit))
            result = (x & result) if (tokens >> bit) & 1 else (x | result)
        return result

    def value_of(self, p: int, assignment: dict[str, bool]) -> int:
        """The token count of place ``p`` in a satisfying assignment of current bits.

        Parameters
        ----------
        p : int
            Place row.
        assignment : dict of str to bool
            Values of the current-state variables (missing ones are False).

        Returns
        -------
        int
            Tokens.
        """
        enc = self.place(p)
        return sum(1 << bit for bit in range(enc.bits) if assignment.get(enc.current(bit)))

    # -- relations ----------------------------------------------------------------------
    def _add(self, enc: PlaceEncoding, delta: int) -> BDD:
        """y = x + delta over the place's bits, without overflow or going below zero."""
        low, high = (enc.current, enc.next) if delta >= 0 else (enc.next, enc.current)
        step = abs(delta)
        if step >> enc.bits:
            return self.bdd.false
        # carry[c] is the relation of the bits above, given carry-in c.
        carry = [self.bdd.true, self.bdd.false]
        for bit in reversed(range(enc.bits)):
            a, b = self.bdd.var(low(bit)), self.bdd.var(high(bit))
            d = (step >> bit) & 1
            nxt = []
            for c in (0, 1):
                total0, total1 = d + c, 1 + d + c  # a = 0, a = 1
                when0 = (b if total0 & 1 else ~b) & carry[total0 >> 1]
                when1 = (b if total1 & 1 else ~b) & carry[total1 >> 1]
                nxt.append(self.bdd.ite(a, when1, when0))
            carry = nxt
        return carry[0]

    def relation(self, t: int) -> TransitionRelation:
        """The relation of transition column ``t``.

        Parameters
        ----------
        t : int

        Returns
        -------
        TransitionRelation
        """
        net = self.net
        enabled = self.bdd.true
        relation = self.bdd.true
        changed = []
        for p in self.order:  # top to bottom: the conjunction grows in order
            need, give = int(net.pre[p, t]), int(net.post[p, t])
            if need == 0 and give == 0:
                continue
            guard = self.at_least(p, need)
            enabled &= guard
            if need == give:
                relation &= guard
            else:
                relation &= guard & self._add(self.place(p), give - need)
                changed.append(p)
        current = tuple(self.place(p).current(b) for p in changed
                        for b in range(self.place(p).bits))
        nxt = tuple(self.place(p).next(b) for p in changed for b in range(self.place(p).bits))
        support = self.bdd.support(relation) | self.bdd.support(enabled)
        top = min((self.bdd.level_of_var(v) for v in support), default=self.n_levels)
        return TransitionRelation(t, enabled, relation, tuple(changed), current, nxt, top)

    @property
    def relations(self) -> tuple[TransitionRelation, ...]:
        """Every transition's relation, in net order (built once)."""
        if self._relations is None:
            self._relations = tuple(self.relation(t) for t in range(self.net.n_transitions))
        return self._relations

    def image(self, states: BDD, rel: TransitionRelation) -> BDD:
        """The markings reached from ``states`` by firing ``rel``'s transition once.

        Parameters
        ----------
        states : BDD
        rel : TransitionRelation

        Returns
        -------
        BDD
        """
        if not rel.changed:
            return states & rel.relation
        step = cudd.and_exists(states, rel.relation, set(rel.current_vars))
        return self.bdd.let(rel.to_current, step)

    def preimage(self, states: BDD, rel: TransitionRelation,
                 relation: BDD | None = None) -> BDD:
        """The markings from which firing ``rel``'s transition once reaches ``states``.

        Parameters
        ----------
        states : BDD
        rel : TransitionRelation
        relation : BDD, optional
            ``rel.relation`` conjoined with the current-state markings to keep (a backward
            search inside the reachable set): the pre-image of all encodable markings can
            be far larger than its part inside the set.

        Returns
        -------
        BDD
        """
        relation = rel.relation if relation is None else relation
        if not rel.changed:
            return states & relation
        shifted = self.bdd.let(rel.to_next, states)
        return cudd.and_exists(shifted, relation, set(rel.next_vars))
