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
from dataclasses import dataclass

import numpy as np

from codegen.errors import CodegenError
from petrikit.net import PetriNet

__all__ = ["GENERATOR_VERSION", "MAX_TOKENS", "SupervisorModel", "supervisor_model"]

#: Printed in every file header, with the model's hash.
GENERATOR_VERSION = "eventplan-codegen 0.1"
#: The largest count an ``unsigned char`` marking holds.
MAX_TOKENS = 255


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
    """

    name: str
    place_ids: tuple[str, ...]
    transition_ids: tuple[str, ...]
    pre: np.ndarray
    post: np.ndarray
    initial: np.ndarray
    bound: int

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
                                "initial": self.initial.tolist(), "bound": self.bound},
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


def supervisor_model(net: PetriNet, bound: int) -> SupervisorModel:
    """The supervisor description of a bounded net.

    Parameters
    ----------
    net : PetriNet
        The net.
    bound : int
        Its bound (the largest token count of any reachable marking), as petrikit found it.

    Returns
    -------
    SupervisorModel
        The tables, as small unsigned integers.

    Raises
    ------
    CodegenError
        A weight, an initial count or the bound does not fit an ``unsigned char``, or the net
        has no place or no transition.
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
        initial=_small("the initial marking", net.initial_marking), bound=int(bound))
