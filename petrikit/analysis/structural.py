"""Structural checks by linear programming, and the net classes of the structure theory.

* Structural boundedness: a y >= 1 with y^T C <= 0 exists iff the net is bounded for every
  initial marking; y is the certificate, and y . M <= y . M0 gives per-place bounds.
* State-equation bounds: max M(p) subject to M = M0 + C x, M >= 0, x >= 0 (the LP relaxation
  of the state equation) is a sound upper bound on M(p) over the reachable markings.
* Conservativeness and consistency by LP (exact decisions, unlike partial Farkas results).
* Classification: ordinary, pure, state machine, marked graph, free choice, extended free
  choice, each with the node that breaks the rule.

All LPs use ``scipy.optimize.linprog`` with HiGHS. Certificates are rounded to rationals and
checked in exact integer arithmetic before they are reported as proofs.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from petrikit.limits import LP_MAX_MAGNITUDE
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

__all__ = [
    "ClassCheck",
    "LPBoundsResult",
    "LPBoundsStatus",
    "NetClassification",
    "PositiveVectorResult",
    "PositiveVectorStatus",
    "SEMIFLOW_CERTIFICATE",
    "StructuralBoundednessResult",
    "StructuralBoundednessStatus",
    "classify",
    "is_conservative_lp",
    "is_consistent_lp",
    "lp_place_bounds",
    "structural_boundedness",
]


def _linprog(**problem: Any) -> Any:
    """``scipy.optimize.linprog`` imported on first use.

    scipy.optimize takes about 0.4 s to import, most of a small net's ``petrikit verify``;
    only the analyses that solve a program pay it.
    """
    from scipy.optimize import linprog

    return linprog(**problem)

# Tolerance for reading LP optima as integers; bounds are floor(value + _TOL).
_TOL = 1e-6

#: The message of a structural-boundedness certificate made of P-semiflows (no LP solved).
SEMIFLOW_CERTIFICATE = "the sum of the P-semiflows covers every place (y^T C = 0)"


class StructuralBoundednessStatus(enum.StrEnum):
    """The outcome of the structural-boundedness LP."""

    STRUCTURALLY_BOUNDED = "structurally_bounded"
    NOT_STRUCTURALLY_BOUNDED = "not_structurally_bounded"
    UNKNOWN = "unknown"


class PositiveVectorStatus(enum.StrEnum):
    """The outcome of the LP search for a strictly positive semiflow."""

    FOUND = "found"
    NONE = "none"
    UNKNOWN = "unknown"


class LPBoundsStatus(enum.StrEnum):
    """How the per-place LP bounds ended."""

    COMPLETE = "complete"
    PARTIAL_MAX_SECONDS = "partial_max_seconds"
    SOLVER_ERROR = "solver_error"
    OUT_OF_RANGE = "out_of_range"


@dataclass(frozen=True)
class StructuralBoundednessResult:
    """Outcome of the LP test for a y >= 1 with y^T C <= 0.

    Attributes
    ----------
    status : StructuralBoundednessStatus
        ``STRUCTURALLY_BOUNDED`` (certificate found and checked exactly),
        ``NOT_STRUCTURALLY_BOUNDED`` (the LP is infeasible: some initial marking makes the net
        unbounded; this one may still be bounded), or ``UNKNOWN`` (solver failure or a
        certificate that did not survive the exact check).
    is_structurally_bounded : Verdict
        TRUE, FALSE, or UNKNOWN for status ``UNKNOWN``.
    certificate : dict
        Place id -> positive integer weight y_p with y^T C <= 0; empty unless proven.
    bounds : dict
        Place id -> floor(y . M0 / y_p) [tokens] from the certificate; empty unless proven.
    message : str
        The solver's message.
    """

    status: StructuralBoundednessStatus
    is_structurally_bounded: Verdict
    certificate: dict[str, int]
    bounds: dict[str, int]
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``structurally_bounded`` (true, false, null), ``certificate``,
            ``bounds``, ``message``.
        """
        return {"status": self.status.value,
                "structurally_bounded": self.is_structurally_bounded.to_json(),
                "certificate": dict(self.certificate), "bounds": dict(self.bounds),
                "message": self.message}


@dataclass(frozen=True)
class PositiveVectorResult:
    """Outcome of an LP search for a strictly positive semiflow.

    Attributes
    ----------
    status : PositiveVectorStatus
        ``FOUND`` (checked exactly), ``NONE`` (LP infeasible) or ``UNKNOWN``.
    holds : Verdict
        Whether the property (conservative / consistent) holds; UNKNOWN for ``UNKNOWN``.
    vector : dict
        Node id -> positive integer entry of the semiflow; empty unless found.
    message : str
        The solver's message.
    """

    status: PositiveVectorStatus
    holds: Verdict
    vector: dict[str, int]
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``holds`` (true, false or null), ``vector``, ``message``.
        """
        return {"status": self.status.value, "holds": self.holds.to_json(),
                "vector": dict(self.vector), "message": self.message}


@dataclass(frozen=True)
class LPBoundsResult:
    """Per-place upper bounds from the LP relaxation of the state equation.

    Attributes
    ----------
    status : LPBoundsStatus
        ``COMPLETE`` (every place solved), ``PARTIAL_MAX_SECONDS`` (time ran out; places not
        reached are missing from ``bounds``) or ``SOLVER_ERROR`` (a place's LP failed; it is
        missing from ``bounds``).
    bounds : dict
        Place id -> floor of max M(p) [tokens], or None where the LP is unbounded (which does
        not prove that the place is unbounded).
    seconds : float
        Wall time [s].
    """

    status: LPBoundsStatus
    bounds: dict[str, int | None]
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data (a bound the LP could not give is null).

        Returns
        -------
        dict
            ``status``, ``bounds``, ``seconds``.
        """
        return {"status": self.status.value, "bounds": dict(self.bounds),
                "seconds": self.seconds}


@dataclass(frozen=True)
class ClassCheck:
    """Whether a net belongs to one class, and a witness when it does not.

    Attributes
    ----------
    holds : bool
        Whether the net is in the class (always decided: the check is syntactic).
    offending_node : str or None
        A place or transition id that breaks the rule; None when it holds.
    reason : str
        The rule broken, in words; empty when it holds.
    """

    holds: bool
    offending_node: str | None
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """The check as JSON-ready data.

        Returns
        -------
        dict
            ``holds``, ``offending_node`` (null when it holds), ``reason``.
        """
        return {"holds": self.holds, "offending_node": self.offending_node,
                "reason": self.reason}


@dataclass(frozen=True)
class NetClassification:
    """Membership of a net in the classes of Petri-net structure theory (Murata 1989).

    Classification is a finite syntactic check, so it is always complete.

    Attributes
    ----------
    ordinary, pure, state_machine, marked_graph, free_choice, extended_free_choice : ClassCheck
    """

    ordinary: ClassCheck
    pure: ClassCheck
    state_machine: ClassCheck
    marked_graph: ClassCheck
    free_choice: ClassCheck
    extended_free_choice: ClassCheck

    def to_dict(self) -> dict[str, bool]:
        """Class name -> membership, as JSON-ready data.

        Returns
        -------
        dict of str to bool
        """
        return {
            name: getattr(self, name).holds
            for name in (
                "ordinary", "pure", "state_machine", "marked_graph", "free_choice",
                "extended_free_choice",
            )
        }


def _rational_vector(values: np.ndarray, max_denominator: int = 10**6) -> list[int]:
    """Integer vector proportional to a rounded rational approximation of ``values``."""
    fracs = [Fraction(float(v)).limit_denominator(max_denominator) for v in values]
    lcm = 1
    for f in fracs:
        lcm = lcm * f.denominator // math.gcd(lcm, f.denominator)
    ints = [int(f * lcm) for f in fracs]
    g = 0
    for v in ints:
        g = math.gcd(g, v)
    return [v // g for v in ints] if g > 1 else ints


def _int_matmul(vec: list[int], matrix: np.ndarray) -> list[int]:
    """vec^T matrix in Python ints (no overflow)."""
    rows = [[int(v) for v in row] for row in matrix]
    n_cols = matrix.shape[1]
    out = [0] * n_cols
    for coef, row in zip(vec, rows, strict=True):
        if coef:
            for j in range(n_cols):
                if row[j]:
                    out[j] += coef * row[j]
    return out


def out_of_range_message(net: PetriNet) -> str | None:
    """Why the floating-point solvers are not trusted on ``net``, or None when they are.

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    str or None
    """
    if net.magnitude <= LP_MAX_MAGNITUDE:
        return None
    return (f"a weight or initial token count of {net.magnitude} exceeds {LP_MAX_MAGNITUDE} "
            "(petrikit.limits.LP_MAX_MAGNITUDE), past which the floating-point LP is not trusted")


def structural_boundedness(
    net: PetriNet, semiflows: Sequence[Sequence[int]] = ()
) -> StructuralBoundednessResult:
    """Decide structural boundedness: does a y >= 1 with y^T C <= 0 exist?

    If such a y exists, y . M = y . M0 + y^T C x <= y . M0 for every reachable M (eq. of the
    state equation with x the firing counts), so every place is bounded by
    floor(y . M0 / y_p) whatever the initial marking. Infeasibility means some initial marking
    makes the net unbounded, not that this one does.

    Parameters
    ----------
    net : PetriNet
    semiflows : sequence of sequence of int
        P-semiflows already known (one weight per place, in place order), for example
        :func:`petrikit.analysis.invariants.p_semiflows`' vectors. When their sum is positive
        on every place it is a certificate (y^T C = 0) and no LP is solved: scipy.optimize's
        import alone is most of a small net's ``petrikit verify``. The sum is checked in
        exact integers like the LP's certificate; a sum that fails is ignored.

    Returns
    -------
    StructuralBoundednessResult
        ``message`` says which way the certificate came (the LP's message, or the
        semiflows').

    Examples
    --------
    >>> from petrikit.models import carry_feedback, carry_no_feedback
    >>> structural_boundedness(carry_feedback()).status.value
    'structurally_bounded'
    >>> structural_boundedness(carry_no_feedback()).status.value
    'not_structurally_bounded'
    """
    n_p = net.n_places
    if n_p == 0:
        return StructuralBoundednessResult(
            StructuralBoundednessStatus.STRUCTURALLY_BOUNDED, Verdict.TRUE, {}, {}, "no places")
    if semiflows:
        covering = [sum(int(v[i]) for v in semiflows) for i in range(n_p)]
        if min(covering) >= 1 and all(v <= 0 for v in _int_matmul(covering, net.incidence)):
            return _certified(net, covering, SEMIFLOW_CERTIFICATE)
    c = net.incidence.astype(float)
    res = _linprog(
        c=np.ones(n_p), A_ub=c.T if net.n_transitions else None,
        b_ub=np.zeros(net.n_transitions) if net.n_transitions else None,
        bounds=[(1, None)] * n_p, method="highs",
    )
    if res.status == 2 and out_of_range_message(net):
        # A certificate is checked exactly below; "infeasible" cannot be, past the range.
        return StructuralBoundednessResult(
            StructuralBoundednessStatus.UNKNOWN, Verdict.UNKNOWN, {}, {},
            str(out_of_range_message(net)))
    if res.status == 2:
        return StructuralBoundednessResult(
            StructuralBoundednessStatus.NOT_STRUCTURALLY_BOUNDED, Verdict.FALSE, {}, {},
            res.message,
        )
    if res.status != 0:
        return StructuralBoundednessResult(
            StructuralBoundednessStatus.UNKNOWN, Verdict.UNKNOWN, {}, {}, res.message)
    y = _rational_vector(res.x)
    if min(y) < 1 or any(v > 0 for v in _int_matmul(y, net.incidence)):
        return StructuralBoundednessResult(
            StructuralBoundednessStatus.UNKNOWN, Verdict.UNKNOWN, {}, {},
            "LP certificate failed the exact integer check",
        )
    return _certified(net, y, res.message)


def _certified(net: PetriNet, y: list[int], message: str) -> StructuralBoundednessResult:
    """The result for an exactly checked certificate ``y`` (y >= 1, y^T C <= 0)."""
    m0 = [int(v) for v in net.initial_marking]
    total = sum(a * b for a, b in zip(y, m0, strict=True))
    return StructuralBoundednessResult(
        status=StructuralBoundednessStatus.STRUCTURALLY_BOUNDED,
        is_structurally_bounded=Verdict.TRUE,
        certificate=dict(zip(net.place_ids, y, strict=True)),
        bounds={p: total // w for p, w in zip(net.place_ids, y, strict=True)},
        message=message,
    )


def _positive_semiflow(matrix: np.ndarray, ids: tuple[str, ...]) -> PositiveVectorResult:
    """Find v >= 1 with matrix^T v = 0 (rows of ``matrix`` are the unknowns)."""
    largest = int(np.abs(matrix).max(initial=0))
    n = matrix.shape[0]
    if n == 0:
        return PositiveVectorResult(PositiveVectorStatus.FOUND, Verdict.TRUE, {}, "empty")
    res = _linprog(
        c=np.ones(n), A_eq=matrix.T.astype(float) if matrix.shape[1] else None,
        b_eq=np.zeros(matrix.shape[1]) if matrix.shape[1] else None,
        bounds=[(1, None)] * n, method="highs",
    )
    if res.status == 2 and largest > LP_MAX_MAGNITUDE:
        return PositiveVectorResult(
            PositiveVectorStatus.UNKNOWN, Verdict.UNKNOWN, {},
            f"a weight of {largest} exceeds {LP_MAX_MAGNITUDE} (petrikit.limits."
            "LP_MAX_MAGNITUDE), past which an infeasible LP is not trusted")
    if res.status == 2:
        return PositiveVectorResult(PositiveVectorStatus.NONE, Verdict.FALSE, {}, res.message)
    if res.status != 0:
        return PositiveVectorResult(PositiveVectorStatus.UNKNOWN, Verdict.UNKNOWN, {},
                                    res.message)
    v = _rational_vector(res.x)
    if min(v) < 1 or any(_int_matmul(v, matrix)):
        return PositiveVectorResult(PositiveVectorStatus.UNKNOWN, Verdict.UNKNOWN, {},
                                    "LP solution failed the exact check")
    return PositiveVectorResult(PositiveVectorStatus.FOUND, Verdict.TRUE,
                                dict(zip(ids, v, strict=True)), res.message)


def is_conservative_lp(net: PetriNet) -> PositiveVectorResult:
    """Decide conservativeness: is there a P-semiflow y >= 1 (y^T C = 0)?

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    PositiveVectorResult

    Examples
    --------
    >>> from petrikit.models import carry_feedback, carry_printed
    >>> is_conservative_lp(carry_feedback()).holds, is_conservative_lp(carry_printed()).holds
    (<Verdict.TRUE: 'true'>, <Verdict.FALSE: 'false'>)
    """
    return _positive_semiflow(net.incidence, net.place_ids)


def is_consistent_lp(net: PetriNet) -> PositiveVectorResult:
    """Decide consistency: is there a T-semiflow x >= 1 (C x = 0)?

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    PositiveVectorResult

    Examples
    --------
    >>> from petrikit.models import carry_feedback, carry_printed
    >>> is_consistent_lp(carry_feedback()).holds, is_consistent_lp(carry_printed()).holds
    (<Verdict.TRUE: 'true'>, <Verdict.FALSE: 'false'>)
    """
    return _positive_semiflow(net.incidence.T, net.transition_ids)


def _reduced_columns(c: np.ndarray) -> np.ndarray:
    """Columns of C without zero and duplicate columns: the reachable set of M0 + C x, x >= 0,
    does not change when a column is dropped that equals another one."""
    if c.shape[1] == 0:
        return c
    nonzero = np.any(c != 0, axis=0)
    c = c[:, nonzero]
    if c.shape[1] == 0:
        return c
    return np.unique(c, axis=1)


def lp_place_bounds(
    net: PetriNet,
    places: list[str] | None = None,
    max_seconds: float | None = None,
) -> LPBoundsResult:
    """Upper bounds max M(p) s.t. M = M0 + C x, M >= 0, x >= 0 (LP relaxation), per place.

    Every reachable marking satisfies the state equation with x the firing counts, so the LP
    optimum is an upper bound on the true bound; None means the LP is unbounded (the place may
    still be bounded). One LP per place over the reduced incidence matrix (zero and duplicate
    columns removed, which leaves the feasible markings unchanged).

    Parameters
    ----------
    net : PetriNet
    places : list of str, optional
        Which places; default all.
    max_seconds : float, optional
        Wall-time limit [s]; places not reached in time are left out and the status says so.

    Returns
    -------
    LPBoundsResult

    Examples
    --------
    >>> from petrikit.models import carry_no_feedback
    >>> b = lp_place_bounds(carry_no_feedback()).bounds
    >>> b["P1"] is None, b["P4"]
    (True, 1)
    """
    start = time.perf_counter()
    idx = [net.place_index(p) for p in (places if places is not None else net.place_ids)]
    if out_of_range_message(net):
        return LPBoundsResult(LPBoundsStatus.OUT_OF_RANGE, {}, time.perf_counter() - start)
    c = _reduced_columns(net.incidence).astype(float)
    m0 = net.initial_marking.astype(float)
    bounds: dict[str, int | None] = {}
    status = LPBoundsStatus.COMPLETE
    n_x = c.shape[1]
    for p in idx:
        pid = net.place_ids[p]
        if max_seconds is not None and time.perf_counter() - start > max_seconds:
            status = LPBoundsStatus.PARTIAL_MAX_SECONDS
            break
        if n_x == 0 or not np.any(c[p] > 0):
            # No transition adds to p: the bound is its initial marking.
            bounds[pid] = int(net.initial_marking[p])
            continue
        res = _linprog(c=-c[p], A_ub=-c, b_ub=m0, bounds=(0, None), method="highs")
        if res.status in (2, 3):
            # x = 0 is feasible, so HiGHS's "infeasible or unbounded" can only mean unbounded.
            bounds[pid] = None
        elif res.status == 0:
            bounds[pid] = int(math.floor(m0[p] - res.fun + _TOL))
        else:
            status = LPBoundsStatus.SOLVER_ERROR
    return LPBoundsResult(status, bounds, time.perf_counter() - start)


def _check(holds: bool, node: str | None = None, reason: str = "") -> ClassCheck:
    if holds:
        return ClassCheck(True, None, "")
    return ClassCheck(False, node, reason)


def classify(net: PetriNet) -> NetClassification:
    """Classify a net: ordinary, pure, state machine, marked graph, (extended) free choice.

    Definitions follow Murata (1989): state machines, marked graphs and (extended) free-choice
    nets are ordinary nets (every arc weight 1), so a weighted arc excludes them.

    * state machine: every transition has exactly one input and one output place;
    * marked graph: every place has exactly one input and one output transition;
    * free choice: for every arc p -> t, p has t as its only output or t has p as its only
      input (equivalently p* = {t} or *t = {p});
    * extended free choice: places sharing an output transition have equal postsets;
    * pure: no place is both input and output of one transition (no self-loop).

    Parameters
    ----------
    net : PetriNet

    Returns
    -------
    NetClassification

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> c = classify(carry_feedback())
    >>> c.free_choice.holds, c.state_machine.holds, c.state_machine.offending_node
    (True, False, 't1')
    """
    pre, post = net.pre, net.post
    pid, tid = net.place_ids, net.transition_ids
    weighted = np.argwhere((pre > 1) | (post > 1))
    if len(weighted):
        p, t = weighted[0]
        ordinary = _check(False, tid[t], f"arc between {pid[p]} and {tid[t]} has weight > 1")
    else:
        ordinary = _check(True)
    loops = np.argwhere((pre > 0) & (post > 0))
    if len(loops):
        p, t = loops[0]
        pure = _check(False, tid[t], f"{pid[p]} is both input and output of {tid[t]}")
    else:
        pure = _check(True)

    def needs_ordinary(check: ClassCheck) -> ClassCheck:
        if not ordinary.holds:
            return _check(False, ordinary.offending_node, "not ordinary: " + ordinary.reason)
        return check

    n_in_t = np.count_nonzero(pre, axis=0)
    n_out_t = np.count_nonzero(post, axis=0)
    bad_t = np.flatnonzero((n_in_t != 1) | (n_out_t != 1))
    sm = _check(True) if not len(bad_t) else _check(
        False, tid[bad_t[0]],
        f"{tid[bad_t[0]]} has {n_in_t[bad_t[0]]} input and {n_out_t[bad_t[0]]} output places; "
        "a state machine needs exactly one of each",
    )
    n_out_p = np.count_nonzero(pre, axis=1)
    n_in_p = np.count_nonzero(post, axis=1)
    bad_p = np.flatnonzero((n_in_p != 1) | (n_out_p != 1))
    mg = _check(True) if not len(bad_p) else _check(
        False, pid[bad_p[0]],
        f"{pid[bad_p[0]]} has {n_in_p[bad_p[0]]} input and {n_out_p[bad_p[0]]} output "
        "transitions; a marked graph needs exactly one of each",
    )
    fc = _check(True)
    for p, t in np.argwhere(pre > 0):
        if n_out_p[p] != 1 and n_in_t[t] != 1:
            fc = _check(
                False, pid[p],
                f"{pid[p]} -> {tid[t]}: {pid[p]} has other output transitions and {tid[t]} "
                "has other input places",
            )
            break
    efc = _check(True)
    postsets = [frozenset(np.flatnonzero(pre[p]).tolist()) for p in range(net.n_places)]
    for t in range(net.n_transitions):
        inputs = np.flatnonzero(pre[:, t])
        sets = {postsets[p] for p in inputs}
        if len(sets) > 1:
            efc = _check(
                False, tid[t],
                f"input places of {tid[t]} have different sets of output transitions",
            )
            break
    return NetClassification(
        ordinary=ordinary,
        pure=pure,
        state_machine=needs_ordinary(sm),
        marked_graph=needs_ordinary(mg),
        free_choice=needs_ordinary(fc),
        extended_free_choice=needs_ordinary(efc),
    )

