"""The supervisor printed as a Promela model for SPIN (issue 10 §2, the ``spin`` check).

The model is the same net as the C and Python supervisors, printed from the same
:class:`~codegen.supervisor.SupervisorModel`:

- the marking is one global ``byte m[N_PLACES]``, initialised to M0 in its declaration (no
  initialisation step, so SPIN's first state *is* M0);
- one process loops over one ``d_step`` per transition: its guard is the enabling rule
  ``m >= N−[t]``, its body asserts that no place passes ``BOUND`` and then writes
  ``m := m − N−[t] + N+[t]`` (SPEC §3; printed for the places it changes, a self-loop
  place is in the guard only). A ``d_step`` is one indivisible step, so SPIN stores
  no intermediate state and its stored states are exactly the reachable markings;
- one monitor option per property (each P-invariant ``y·m = y·M0``, the place bound): it is
  executable only on a marking that breaks the property, and then its assertion fails. On a
  correct net the monitors never run, so they add no state and no transition, and they check
  every reachable marking, M0 and dead markings included. Where a property fails, its
  monitor is a self-loop that makes the marking non-dead, so the monitors sit inside
  ``#ifndef BARE_NET``: ``spin -DBARE_NET -a`` gives the net alone, whose end states and
  edges are the net's even then;
- **end states**: the loop carries no ``end`` label and never terminates, so SPIN's *invalid
  end state* is exactly a reachable marking at which no transition is enabled: a deadlock.

The P-invariants are data handed in (petrikit's P-semiflows and their values y·M0, see
:func:`place_invariants`); nothing here derives them.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from codegen.c_printer import c_identifier
from codegen.errors import CodegenError
from codegen.supervisor import GENERATOR_VERSION, SupervisorModel
from petrikit.analysis.invariants import InvariantResult

__all__ = ["BARE_NET", "PlaceInvariant", "PromelaSource", "place_invariants", "print_promela"]

#: The preprocessor name that leaves the monitors out (``spin -DBARE_NET -a``).
BARE_NET = "BARE_NET"
_INDENT = "    "


@dataclass(frozen=True)
class PlaceInvariant:
    """One P-invariant ``sum_p weights[p] * m[p] == value``.

    Attributes
    ----------
    weights : tuple of int
        The P-semiflow y, one non-negative weight per place in the model's order.
    value : int
        y·M0 [tokens], the constant the weighted sum keeps on every reachable marking.
    text : str
        The invariant as petrikit writes it (``'P1 + P0'``), printed in the comment.
    """

    weights: tuple[int, ...]
    value: int
    text: str


@dataclass(frozen=True)
class PromelaSource:
    """The printed Promela model.

    Attributes
    ----------
    file_name : str
        ``ep_<net>.pml``.
    text : str
        The model.
    digest : str
        The SupervisorModel's SHA-256, as printed in the header.
    n_places, n_transitions, n_invariants : int
        The sizes printed.
    bound : int
        The place bound asserted [tokens].
    """

    file_name: str
    text: str
    digest: str
    n_places: int
    n_transitions: int
    n_invariants: int
    bound: int


def place_invariants(model: SupervisorModel,
                     invariants: InvariantResult) -> tuple[PlaceInvariant, ...]:
    """petrikit's P-invariants of the net, as the printer takes them.

    Parameters
    ----------
    model : SupervisorModel
        The supervisor, whose place order the weights follow.
    invariants : InvariantResult
        :func:`petrikit.analysis.invariants.invariant_analysis` of the net the model was built
        from: its P-semiflows and their values y·M0.

    Returns
    -------
    tuple of PlaceInvariant
        One per P-semiflow, in petrikit's order.

    Raises
    ------
    CodegenError
        The semiflows are over other places than the model's.

    Examples
    --------
    >>> from petrikit.analysis.invariants import invariant_analysis
    >>> from petrikit.models import carry_feedback
    >>> from codegen.supervisor import supervisor_model
    >>> net = carry_feedback()
    >>> [(i.text, i.value) for i in place_invariants(supervisor_model(net, 1),
    ...                                              invariant_analysis(net))][0]
    ('P1 + P0', 1)
    """
    semiflows = invariants.p_semiflows
    if semiflows.ids != model.place_ids:
        raise CodegenError(f"the P-semiflows are over places {semiflows.ids}, the supervisor "
                           f"of net {model.name!r} has {model.place_ids}")
    return tuple(PlaceInvariant(tuple(int(w) for w in vector), int(value), text)
                 for vector, value, text in zip(semiflows.vectors, invariants.invariant_values,
                                                semiflows.format(), strict=True))


def _safe(text: str) -> str:
    """A name as comment text: ids are free strings, and ``*/`` or a newline would end or
    break the comment."""
    return re.sub(r"[\r\n]", " ", text).replace("*/", "* /")


def _cell(p: int) -> str:
    return f"m[{p}]"


def _weighted_sum(weights: Sequence[int]) -> str:
    terms = [_cell(p) if w == 1 else f"{w}*{_cell(p)}" for p, w in enumerate(weights) if w]
    return " + ".join(terms) if terms else "0"


def _invariant_expression(invariant: PlaceInvariant) -> str:
    return f"{_weighted_sum(invariant.weights)} == {invariant.value}"


def _bound_expression(p: int) -> str:
    return f"{_cell(p)} <= BOUND"


def _guard(pre: np.ndarray) -> str:
    tests = [f"{_cell(p)} >= {int(w)}" for p, w in enumerate(pre) if w]
    return " && ".join(tests) if tests else "true"


def _effect(pre: np.ndarray, post: np.ndarray) -> list[str]:
    """The bound assertions (before any write, so a byte never wraps), then the writes."""
    deltas = [(p, int(post[p]) - int(pre[p])) for p in range(len(pre)) if post[p] != pre[p]]
    checks = [f"assert({_cell(p)} + {d} <= BOUND);" for p, d in deltas if d > 0]
    writes = [f"{_cell(p)} = {_cell(p)} {'+' if d > 0 else '-'} {abs(d)};" for p, d in deltas]
    return checks + writes or ["skip;"]


def _arcs(ids: tuple[str, ...], row: np.ndarray) -> str:
    return ", ".join(_safe(ids[p]) if w == 1 else f"{int(w)}*{_safe(ids[p])}"
                     for p, w in enumerate(row) if w) or "none"


def _firing_option(model: SupervisorModel, t: int) -> list[str]:
    pre, post = model.pre[t], model.post[t]
    body = [f"{_INDENT * 3}{line}" for line in _effect(pre, post)]
    return [f"{_INDENT}/* {_safe(model.transition_ids[t])}: takes {_arcs(model.place_ids, pre)}; "
            f"gives {_arcs(model.place_ids, post)} */",
            f"{_INDENT}:: d_step {{ {_guard(pre)} ->", *body, f"{_INDENT}   }}"]


def _monitor_option(comment: str, expression: str) -> list[str]:
    return [f"{_INDENT}/* {_safe(comment)} */",
            f"{_INDENT}:: d_step {{ !({expression}) -> assert({expression}) }}"]


def _banner(model: SupervisorModel) -> str:
    places = ", ".join(f"{i} {_safe(p)}" for i, p in enumerate(model.place_ids))
    transitions = ", ".join(f"{i} {_safe(t)}" for i, t in enumerate(model.transition_ids))
    return "\n".join([
        f"/* Generated by {GENERATOR_VERSION} from net '{_safe(model.name)}' (model sha256 "
        f"{model.digest()}).",
        "   Do not edit: regenerate with `eventplan codegen`.",
        f"   Places (m[i]): {places}.",
        f"   Transitions: {transitions}.",
        "   End states: the loop has no `end` label and never terminates, so an invalid end",
        "   state is exactly a reachable marking that enables no transition (a deadlock).",
        "   Monitors: executable only where a property fails, so on a correct net they add",
        f"   no state and no transition; `spin -D{BARE_NET} -a` leaves them out. */"])


def _declarations(model: SupervisorModel) -> list[str]:
    tokens = ", ".join(str(int(v)) for v in model.initial)
    return [f"#define N_PLACES {model.n_places}",
            f"#define BOUND {model.bound}",
            "",
            "/* The marking, initialised to M0 here: SPIN's initial state is M0 itself. */",
            f"byte m[N_PLACES] = {{{tokens}}};"]


def _process(model: SupervisorModel, invariants: Sequence[PlaceInvariant]) -> list[str]:
    options: list[str] = []
    for t in range(model.n_transitions):
        options += _firing_option(model, t)
    options.append(f"#ifndef {BARE_NET}")
    for invariant in invariants:
        options += _monitor_option(f"P-invariant {invariant.text} = {invariant.value}",
                                   _invariant_expression(invariant))
    for p, place in enumerate(model.place_ids):
        options += _monitor_option(f"{place} holds at most BOUND = {model.bound} tokens",
                                   _bound_expression(p))
    options.append(f"#endif /* {BARE_NET} */")
    return ["active proctype supervisor()", "{", f"{_INDENT}do", *options, f"{_INDENT}od",
            "}"]


def print_promela(model: SupervisorModel,
                  invariants: Sequence[PlaceInvariant]) -> PromelaSource:
    """Print the supervisor as a Promela model.

    Parameters
    ----------
    model : SupervisorModel
        The description (the same one the C and Python printers take).
    invariants : sequence of PlaceInvariant
        The P-invariants to assert, as petrikit computed them (:func:`place_invariants`).

    Returns
    -------
    PromelaSource
        The model's text and sizes.

    Raises
    ------
    CodegenError
        An invariant's weights are not one per place, or negative.

    Examples
    --------
    >>> from petrikit.net import NetBuilder
    >>> from codegen.supervisor import supervisor_model
    >>> builder = NetBuilder("flip")
    >>> _ = builder.place("a", tokens=1).place("b")
    >>> _ = builder.transition("t", {"a": 1}, {"b": 1})
    >>> model = supervisor_model(builder.build(), 1)
    >>> text = print_promela(model, [PlaceInvariant((1, 1), 1, "a + b")]).text
    >>> print(text[text.index("    /* t:"):text.index("#ifndef BARE_NET")].rstrip())
        /* t: takes a; gives b */
        :: d_step { m[0] >= 1 ->
                assert(m[1] + 1 <= BOUND);
                m[0] = m[0] - 1;
                m[1] = m[1] + 1;
           }
    """
    for invariant in invariants:
        if len(invariant.weights) != model.n_places or min(invariant.weights, default=0) < 0:
            raise CodegenError(f"P-invariant {invariant.text!r} has weights "
                               f"{invariant.weights}: it needs {model.n_places} non-negative "
                               f"weights, one per place of net {model.name!r}")
    lines = [_banner(model), "", *_declarations(model), "", *_process(model, invariants), ""]
    return PromelaSource(file_name=f"ep_{c_identifier(model.name)}.pml", text="\n".join(lines),
                         digest=model.digest(), n_places=model.n_places,
                         n_transitions=model.n_transitions, n_invariants=len(invariants),
                         bound=model.bound)
