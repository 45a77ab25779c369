"""The supervisor's description: a net's tables as the generated code holds them (issue 10 §1).

The generated supervisor stores the marking and the input and output matrices N−, N+ of
SPEC §3 as small unsigned integers (``unsigned char``): :func:`supervisor_model` checks
that every weight, every initial token count and the net's bound fit, and refuses the net
otherwise. The description is immutable; the printers (:mod:`codegen.c_printer`,
:mod:`codegen.py_printer`) print it, and nothing else decides what the code contains.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from codegen.errors import CodegenError
from petrikit.analysis.invariants import p_semiflows
from petrikit.net import PetriNet

__all__ = [
    "GENERATOR_VERSION", "MAX_TOKENS", "SUPERVISOR_MAX_STATES", "SupervisorModel",
    "supervisor_model", "supervisor_model_of",
]

#: Printed in every file header, with the model's hash.
GENERATOR_VERSION = "eventplan-codegen 0.1"
#: The largest count an ``unsigned char`` marking holds.
MAX_TOKENS = 255
#: The largest reachability graph explored to find a net's bound (markings).
SUPERVISOR_MAX_STATES = 10**6


@dataclass(frozen=True, eq=False)
class SupervisorModel:
    """A net's supervisor, as printed.

    Attributes
    ----------
    name : str
        The net's name (a C identifier is derived from it).
    place_ids, transition_ids : tuple of str
        In the net's order; the generated indices are these positions.
    pre, post : np.ndarray, shape (n_transitions, n_places), uint8
        N− and N+ transposed: row t holds transition t's input and output weights.
    initial : np.ndarray, shape (n_places,), uint8
        The initial marking.
    bound : int
        The largest token count any place reaches (from the reachability graph).
    p_invariants : tuple of tuple of int
        P-invariants y of the net (y >= 0, y^T C = 0), each over ``place_ids``: the weighted
        token sum y . M is the same at every reachable marking. The C printer states that
        firing preserves each one (ACSL, checked by WP); empty when none is known.
    """

    name: str
    place_ids: tuple[str, ...]
    transition_ids: tuple[str, ...]
    pre: np.ndarray
    post: np.ndarray
    initial: np.ndarray
    bound: int
    p_invariants: tuple[tuple[int, ...], ...] = ()

    @property
    def n_places(self) -> int:
        """Number of places."""
        return len(self.place_ids)

    @property
    def n_transitions(self) -> int:
        """Number of transitions."""
        return len(self.transition_ids)

    def digest(self) -> str:
        """SHA-256 of the model's tables and names (printed in the generated files' header).

        Returns
        -------
        str
            64 hexadecimal digits.
        """
        canonical = json.dumps({"name": self.name, "places": self.place_ids,
                                "transitions": self.transition_ids,
                                "pre": self.pre.tolist(), "post": self.post.tolist(),
                                "initial": self.initial.tolist(), "bound": self.bound,
                                "p_invariants": [list(y) for y in self.p_invariants]},
                               sort_keys=True)
        return hashlib.sha256(canonical.encode()).hexdigest()


def _small(name: str, array: np.ndarray) -> np.ndarray:
    values = np.asarray(array)
    if values.size and (values.min() < 0 or values.max() > MAX_TOKENS):
        raise CodegenError(f"{name} holds {int(values.max())}: the generated supervisor keeps "
                           f"counts in unsigned char, at most {MAX_TOKENS}")
    out = values.astype(np.uint8)
    out.setflags(write=False)
    return out


def _checked_invariants(net: PetriNet, vectors: Sequence[Sequence[int]]
                        ) -> tuple[tuple[int, ...], ...]:
    out = []
    for k, vector in enumerate(vectors):
        y = tuple(int(v) for v in vector)
        if len(y) != net.n_places or min(y) < 0 or max(y) == 0 or \
                any(v != int(v) for v in vector):
            raise CodegenError(f"P-invariant {k} of net {net.name!r} is {list(vector)}: it "
                               f"should hold {net.n_places} non-negative integers, not all zero")
        flow = np.asarray(y, dtype=np.int64) @ net.incidence
        if np.any(flow != 0):
            t = net.transition_ids[int(np.flatnonzero(flow)[0])]
            raise CodegenError(f"P-invariant {k} of net {net.name!r} is not one: firing {t} "
                               f"changes its weighted sum by {int(flow[net.transition_index(t)])}")
        out.append(y)
    return tuple(out)


def supervisor_model(net: PetriNet, bound: int,
                     p_invariants: Sequence[Sequence[int]] | None = None) -> SupervisorModel:
    """The supervisor description of a bounded net.

    Parameters
    ----------
    net : PetriNet
        The net.
    bound : int
        Its bound (the largest token count of any reachable marking), as petrikit found it.
    p_invariants : sequence of sequence of int, optional
        P-invariants to state in the C contracts, each over ``net.place_ids``. By default the
        minimal P-semiflows petrikit computes (:func:`petrikit.analysis.invariants.p_semiflows`;
        when its row limit stops it, the ones it listed, which are genuine invariants).

    Returns
    -------
    SupervisorModel
        The tables, as small unsigned integers.

    Raises
    ------
    CodegenError
        A weight, an initial count or the bound does not fit an ``unsigned char``, the net
        has no place or no transition, or a given P-invariant is malformed or is not one.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> supervisor_model(carry_feedback(), 1).p_invariants[0]
    (1, 0, 0, 0, 0, 0, 0, 0, 0, 1)
    """
    if net.n_places == 0 or net.n_transitions == 0:
        raise CodegenError(f"net {net.name!r} has {net.n_places} places and "
                           f"{net.n_transitions} transitions: nothing to supervise")
    if not 0 <= bound <= MAX_TOKENS:
        raise CodegenError(f"net {net.name!r} is {bound}-bounded: the generated supervisor keeps "
                           f"counts in unsigned char, at most {MAX_TOKENS}")
    return SupervisorModel(
        name=net.name, place_ids=net.place_ids, transition_ids=net.transition_ids,
        pre=_small("N-", net.pre.T), post=_small("N+", net.post.T),
        initial=_small("the initial marking", net.initial_marking), bound=int(bound),
        p_invariants=_checked_invariants(
            net, p_semiflows(net).vectors if p_invariants is None else p_invariants))


def supervisor_model_of(net: PetriNet) -> SupervisorModel:
    """The supervisor description of a net, sized by its reachability graph.

    Parameters
    ----------
    net : PetriNet
        The net.

    Returns
    -------
    SupervisorModel

    Raises
    ------
    CodegenError
        The graph is not complete within :data:`SUPERVISOR_MAX_STATES` markings (no bound
        to size the tables with), or :func:`supervisor_model` refuses the net.
    """
    from petrikit.analysis.bounds import state_space_bounds
    from petrikit.analysis.reachability import ExplorationLimits, explore

    graph = explore(net, ExplorationLimits(max_states=SUPERVISOR_MAX_STATES))
    if not graph.is_complete:
        raise CodegenError(f"the net's reachability graph is not complete within "
                           f"10^{round(math.log10(SUPERVISOR_MAX_STATES))} states "
                           f"({graph.status}): no bound to size the tables with")
    return supervisor_model(net, state_space_bounds(graph).max_tokens_in_place)
