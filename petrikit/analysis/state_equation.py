"""The state equation M = M0 + C x, x >= 0 integer, as a refutation and bounding tool.

Every reachable marking M satisfies the state equation with x the firing counts of a firing
sequence that reaches it. So:

* if the state equation together with linear constraints on M has no integer solution, no
  reachable marking satisfies the constraints (a proof of unreachability);
* a solution is NOT a proof of reachability (the x found may not be firable in any order);
* the maximum of a weighted token sum a . M over the state equation is a sound upper bound on
  its maximum over the reachable markings.

Problems are solved with ``scipy.optimize.milp`` (HiGHS branch and bound) over x only, with
the marking eliminated as M = M0 + C x >= 0.
"""

from __future__ import annotations

import enum
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.errors import NetDefinitionError
from petrikit.limits import LP_MAX_MAGNITUDE
from petrikit.net import PetriNet

__all__ = [
    "COMPARISONS",
    "LinearBoundResult",
    "MarkingConstraint",
    "StateEquationResult",
    "max_linear",
    "state_equation_feasible",
]

COMPARISONS = ("<=", ">=", "==", "<", ">", "!=")
# Tolerance for reading solver values as integers.
_TOL = 1e-6


@dataclass(frozen=True)
class MarkingConstraint:
    """A linear constraint ``coefficients . M <comparison> constant`` on a marking.

    Parameters
    ----------
    coefficients : np.ndarray, shape (n_places,), int
        Weight of each place's tokens.
    comparison : str
        One of ``'<='``, ``'>='``, ``'=='``, ``'<'``, ``'>'``, ``'!='``.
    constant : int
        Right-hand side [tokens].

    Examples
    --------
    >>> MarkingConstraint(np.array([1, 0]), ">=", 2).comparison
    '>='
    """

    coefficients: np.ndarray
    comparison: str
    constant: int

    def __post_init__(self) -> None:
        coef = np.asarray(self.coefficients)
        if coef.ndim != 1:
            raise NetDefinitionError(
                f"constraint coefficients have shape {coef.shape}; expected (n_places,)"
            )
        if (
            coef.size
            and not np.issubdtype(coef.dtype, np.integer)
            and not np.all(np.equal(np.mod(coef, 1), 0))
        ):
            raise NetDefinitionError(
                f"constraint coefficients {coef.tolist()} must be integers "
                "(strict comparisons are turned into <= constant - 1)"
            )
        coef = coef.astype(np.int64)
        coef.setflags(write=False)
        object.__setattr__(self, "coefficients", coef)
        if self.comparison not in COMPARISONS:
            raise NetDefinitionError(
                f"comparison {self.comparison!r} is not one of {', '.join(COMPARISONS)}"
            )
        if isinstance(self.constant, bool) or not isinstance(self.constant, (int, np.integer)):
            raise NetDefinitionError(f"constraint constant {self.constant!r} must be an integer")
        object.__setattr__(self, "constant", int(self.constant))


ConstraintLike = MarkingConstraint | tuple[np.ndarray | Sequence[int], str, int]


class FeasibilityStatus(enum.StrEnum):
    """The outcome of :func:`state_equation_feasible`."""

    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    UNKNOWN = "unknown"


class LinearBoundStatus(enum.StrEnum):
    """The outcome of :func:`max_linear`."""

    BOUNDED = "bounded"
    UNBOUNDED = "unbounded"
    UNKNOWN = "unknown"


@dataclass(frozen=True)
class StateEquationResult:
    """Outcome of :func:`state_equation_feasible`.

    Attributes
    ----------
    status : FeasibilityStatus
        ``'infeasible'``: no integer x >= 0 gives a marking M = M0 + C x >= 0 meeting the
        constraints, which proves that no reachable marking meets them. ``'feasible'``: a
        solution exists (``x`` and ``marking`` hold it); this does not prove reachability.
        ``'unknown'``: the solver stopped on a limit or failed.
    firing_counts : np.ndarray or None
        x, shape (n_transitions,), int, for ``'feasible'``; None otherwise.
    marking : np.ndarray or None
        M = M0 + C x, shape (n_places,), int, for ``'feasible'``; None otherwise.
    subproblems : int
        Number of MILPs solved (``'!='`` constraints split each problem into two).
    message : str
        Solver message of the deciding subproblem.
    """

    status: FeasibilityStatus
    firing_counts: np.ndarray | None
    marking: np.ndarray | None
    subproblems: int
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``firing_counts`` and ``marking`` (lists of int, or null),
            ``subproblems``, ``message``.
        """
        def ints(vector: np.ndarray | None) -> list[int] | None:
            return None if vector is None else [int(v) for v in vector]

        return {"status": self.status.value, "firing_counts": ints(self.firing_counts),
                "marking": ints(self.marking), "subproblems": self.subproblems,
                "message": self.message}


@dataclass(frozen=True)
class LinearBoundResult:
    """Outcome of :func:`max_linear`.

    Attributes
    ----------
    status : LinearBoundStatus
        ``'bounded'``: ``bound`` is a sound upper bound of a . M over reachable markings.
        ``'unbounded'``: the state equation does not bound a . M (the net may still bound it).
        ``'unknown'``: the solver failed or stopped before it had any finite bound.
    bound : int or None
        The upper bound [tokens], for ``'bounded'``.
    is_optimal : bool
        Whether ``bound`` is the exact optimum of the (integer or relaxed) state equation,
        as opposed to the solver's dual bound at a time limit.
    integer : bool
        Whether x was required to be integer.
    message : str
        Solver message.
    """

    status: LinearBoundStatus
    bound: int | None
    is_optimal: bool
    integer: bool
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data (``bound`` is null unless ``status`` is bounded).

        Returns
        -------
        dict
            ``status``, ``bound``, ``is_optimal``, ``integer``, ``message``.
        """
        return {"status": self.status.value, "bound": self.bound,
                "is_optimal": self.is_optimal, "integer": self.integer,
                "message": self.message}


def _as_constraint(net: PetriNet, c: ConstraintLike, k: int) -> MarkingConstraint:
    if not isinstance(c, MarkingConstraint):
        try:
            coef, comparison, constant = c
        except (TypeError, ValueError):
            raise NetDefinitionError(
                f"constraint {k} is {c!r}; expected (coefficients, comparison, constant)"
            ) from None
        c = MarkingConstraint(np.asarray(coef), comparison, constant)
    if c.coefficients.shape != (net.n_places,):
        raise NetDefinitionError(
            f"constraint {k} has {c.coefficients.size} coefficients; the net has "
            f"{net.n_places} places"
        )
    return c


def _out_of_range(net: PetriNet, cons: Sequence[MarkingConstraint] = (),
                  coefficients: np.ndarray | None = None) -> str:
    """Why the solver is not trusted on these numbers ('' when it is)."""
    largest = net.magnitude
    for c in cons:
        largest = max(largest, abs(c.constant), int(np.abs(c.coefficients).max(initial=0)))
    if coefficients is not None and coefficients.size:
        largest = max(largest, int(np.abs(coefficients).max()))
    if largest <= LP_MAX_MAGNITUDE:
        return ""
    return (f"a number of {largest} tokens exceeds {LP_MAX_MAGNITUDE} (petrikit.limits."
            "LP_MAX_MAGNITUDE), past which the floating-point solver is not trusted")


def _options(time_limit: float | None) -> dict:
    if time_limit is None:
        return {}
    if time_limit <= 0:
        raise NetDefinitionError(f"time_limit is {time_limit} s; must be > 0")
    return {"time_limit": float(time_limit)}


def state_equation_feasible(
    net: PetriNet,
    constraints: Sequence[ConstraintLike],
    time_limit: float | None = 30.0,
    max_subproblems: int = 64,
) -> StateEquationResult:
    """Whether M = M0 + C x, x >= 0 integer, M >= 0 can meet linear constraints on M.

    Parameters
    ----------
    net : PetriNet
    constraints : sequence of MarkingConstraint or (coefficients, comparison, constant)
        ``coefficients`` is an integer np.ndarray of shape (n_places,); strict comparisons
        become ``<= constant - 1`` / ``>= constant + 1``, and each ``'!='`` splits the problem
        into a ``'<'`` and a ``'>'`` one (feasible iff one of them is).
    time_limit : float or None
        Solver time limit per subproblem [s] (default 30; None for none); hitting it gives
        ``'unknown'``.
    max_subproblems : int
        Limit on 2**(number of '!=' constraints).

    Returns
    -------
    StateEquationResult

    Raises
    ------
    NetDefinitionError
        On a malformed constraint, or too many ``'!='`` constraints.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> net = carry_feedback()
    >>> p0p1 = np.zeros(net.n_places, dtype=int)
    >>> p0p1[[net.place_index("P0"), net.place_index("P1")]] = 1
    >>> state_equation_feasible(net, [(p0p1, ">=", 2)]).status.value
    'infeasible'
    >>> state_equation_feasible(net, [(p0p1, "==", 1)]).status.value
    'feasible'
    """
    cons = [_as_constraint(net, c, k) for k, c in enumerate(constraints)]
    options = _options(time_limit)
    refused = _out_of_range(net, cons)
    if refused:
        return StateEquationResult(FeasibilityStatus.UNKNOWN, None, None, 0, refused)
    splits = [k for k, c in enumerate(cons) if c.comparison == "!="]
    if 2 ** len(splits) > max_subproblems:
        raise NetDefinitionError(
            f"{len(splits)} '!=' constraints need {2 ** len(splits)} subproblems; "
            f"max_subproblems is {max_subproblems}"
        )
    unknown_message = ""
    solved = 0
    for choice in itertools.product(("<", ">"), repeat=len(splits)):
        comparisons = [c.comparison for c in cons]
        for k, comparison in zip(splits, choice, strict=True):
            comparisons[k] = comparison
        solved += 1
        status, x, message = _solve_one(net, cons, comparisons, options)
        if status == "feasible":
            marking = net.initial_marking + net.incidence @ x
            return StateEquationResult(FeasibilityStatus.FEASIBLE, x, marking, solved, message)
        if status == "unknown":
            unknown_message = message
    if unknown_message:
        return StateEquationResult(FeasibilityStatus.UNKNOWN, None, None, solved,
                                   unknown_message)
    return StateEquationResult(FeasibilityStatus.INFEASIBLE, None, None, solved,
                               "no integer solution")


def _solve_one(
    net: PetriNet, cons: list[MarkingConstraint], comparisons: list[str], options: dict
) -> tuple[str, np.ndarray | None, str]:
    """One MILP without '!=': ('feasible', x, msg), ('infeasible', None, msg) or 'unknown'."""
    incidence = net.incidence.astype(float)
    m0 = net.initial_marking.astype(float)
    rows, lo, hi = [incidence], [-m0], [np.full(net.n_places, np.inf)]
    for c, comparison in zip(cons, comparisons, strict=True):
        a = c.coefficients.astype(float)
        rhs = c.constant - float(a @ m0)
        low, high = {
            "<=": (-np.inf, rhs), "<": (-np.inf, rhs - 1),
            ">=": (rhs, np.inf), ">": (rhs + 1, np.inf), "==": (rhs, rhs),
        }[comparison]
        rows.append((a @ incidence)[None, :])
        lo.append(np.array([low]))
        hi.append(np.array([high]))
    n_t = net.n_transitions
    if n_t == 0:
        # Only M0 satisfies the state equation.
        x = np.zeros(0, dtype=np.int64)
        ok = all(_holds(c, comp, net.initial_marking) for c, comp in zip(cons, comparisons,
                                                                          strict=True))
        return ("feasible", x, "no transitions") if ok else ("infeasible", None, "M0 fails")
    from scipy.optimize import LinearConstraint, milp

    res = milp(
        c=np.ones(n_t),
        constraints=LinearConstraint(np.vstack(rows), np.concatenate(lo), np.concatenate(hi)),
        integrality=np.ones(n_t),
        bounds=(0, np.inf),
        options=options,
    )
    if res.status == 2:
        return "infeasible", None, res.message
    if res.status == 0 and res.x is not None:
        x = np.rint(res.x).astype(np.int64)
        marking = net.initial_marking + net.incidence @ x
        if (x >= 0).all() and (marking >= 0).all() and all(
            _holds(c, comp, marking) for c, comp in zip(cons, comparisons, strict=True)
        ):
            return "feasible", x, res.message
        return "unknown", None, "solver solution failed the exact check"
    return "unknown", None, res.message


def _holds(c: MarkingConstraint, comparison: str, marking: np.ndarray) -> bool:
    value = int(c.coefficients @ marking)
    return {
        "<=": value <= c.constant, "<": value < c.constant, ">=": value >= c.constant,
        ">": value > c.constant, "==": value == c.constant, "!=": value != c.constant,
    }[comparison]


def max_linear(
    net: PetriNet,
    coefficients: np.ndarray | Sequence[int],
    integer: bool = True,
    time_limit: float | None = 30.0,
) -> LinearBoundResult:
    """Upper bound of a . M over the state equation M = M0 + C x >= 0, x >= 0.

    The LP relaxation is solved first: if it is unbounded, so is the integer problem (x = 0
    is always feasible, and a feasible MILP with rational data and an unbounded relaxation is
    unbounded). Otherwise, with ``integer=True``, the MILP tightens the bound; on a time limit
    its dual bound (still sound) is used.

    Parameters
    ----------
    net : PetriNet
    coefficients : np.ndarray, shape (n_places,), int
        Weights a of the token sum a . M; may be negative.
    integer : bool
        Require integer x (tighter, slower).
    time_limit : float or None
        Solver time limit [s] per solve (default 30; None for none). On a MILP time limit the
        solver's dual bound is returned (``is_optimal=False``).

    Returns
    -------
    LinearBoundResult

    Examples
    --------
    >>> from petrikit.models import carry_feedback, carry_no_feedback
    >>> a = np.zeros(10, dtype=int); a[0] = 1
    >>> max_linear(carry_feedback(), a).bound
    1
    >>> max_linear(carry_no_feedback(), a[:9]).status.value
    'unbounded'
    """
    a = np.asarray(coefficients)
    if a.shape != (net.n_places,):
        raise NetDefinitionError(
            f"coefficients have shape {a.shape}; the net has {net.n_places} places"
        )
    if a.size and not np.all(np.equal(np.mod(a, 1), 0)):
        raise NetDefinitionError(f"coefficients {a.tolist()} must be integers")
    refused = _out_of_range(net, coefficients=a.astype(np.float64))
    if refused:
        return LinearBoundResult(LinearBoundStatus.UNKNOWN, None, False, integer, refused)
    a = a.astype(float)
    options = _options(time_limit)
    base = float(a @ net.initial_marking)
    if net.n_transitions == 0:
        return LinearBoundResult(LinearBoundStatus.BOUNDED, int(round(base)), True, integer,
                                 "no transitions")
    incidence = net.incidence.astype(float)
    objective = -(a @ incidence)
    m0 = net.initial_marking.astype(float)
    lp_opts = {"time_limit": options["time_limit"]} if options else {}
    # scipy.optimize costs 0.4 s to import: only the commands that solve a program pay it.
    from scipy.optimize import LinearConstraint, linprog, milp

    lp = linprog(c=objective, A_ub=-incidence, b_ub=m0, bounds=(0, None), method="highs",
                 options=lp_opts)
    if lp.status in (2, 3):
        # x = 0 is feasible, so HiGHS's "infeasible or unbounded" can only mean unbounded.
        return LinearBoundResult(LinearBoundStatus.UNBOUNDED, None, True, integer, lp.message)
    if lp.status != 0:
        return LinearBoundResult(LinearBoundStatus.UNKNOWN, None, False, integer, lp.message)
    lp_bound = int(math.floor(base - lp.fun + _TOL))
    if not integer:
        return LinearBoundResult(LinearBoundStatus.BOUNDED, lp_bound, True, False, lp.message)
    res = milp(
        c=objective,
        constraints=LinearConstraint(incidence, -m0, np.full(net.n_places, np.inf)),
        integrality=np.ones(net.n_transitions),
        bounds=(0, np.inf),
        options=options,
    )
    if res.status == 0:
        return LinearBoundResult(
            LinearBoundStatus.BOUNDED, min(lp_bound, int(math.floor(base - res.fun + _TOL))),
            True, True, res.message,
        )
    dual = getattr(res, "mip_dual_bound", None)
    if dual is not None and np.isfinite(dual):
        return LinearBoundResult(
            LinearBoundStatus.BOUNDED, min(lp_bound, int(math.floor(base - dual + _TOL))),
            False, True, res.message,
        )
    # The relaxation's bound stays sound when the MILP gives nothing better.
    return LinearBoundResult(LinearBoundStatus.BOUNDED, lp_bound, False, True, res.message)
