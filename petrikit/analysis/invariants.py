"""Place and transition semiflows by the Farkas algorithm, in exact integers.

A P-semiflow is a vector y >= 0, y != 0, with y^T C = 0 (so y.M = y.M0 on every reachable
marking M: a place invariant); a T-semiflow is x >= 0, x != 0, with C x = 0 (a firing count
vector that reproduces the marking). The Farkas algorithm computes the minimal-support ones,
which generate all others with non-negative rational combinations.

The elimination works on Python ints (no overflow), normalises every row by its gcd, and keeps
only rows of minimal support after each column, which makes the result exactly the set of
minimal (canonical) semiflows. Its intermediate row count can grow exponentially, so an
explicit ``max_rows`` ends it with a partial result whose semiflows are genuine but possibly
incomplete. See docs/structural_analysis.md.
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrikit.analysis.structural import is_conservative_lp, is_consistent_lp
from petrikit.errors import NetDefinitionError
from petrikit.net import PetriNet
from petrikit.verdict import Verdict

__all__ = [
    "InvariantResult",
    "InvariantStatus",
    "SemiflowSet",
    "SemiflowStatus",
    "farkas_semiflows",
    "invariant_analysis",
    "p_semiflows",
    "t_semiflows",
]



class SemiflowStatus(enum.StrEnum):
    """How a Farkas elimination ended."""

    COMPLETE = "complete"
    PARTIAL_MAX_ROWS = "partial_max_rows"
    PARTIAL_MAX_SECONDS = "partial_max_seconds"


class InvariantStatus(enum.StrEnum):
    """Whether both semiflow sets of an invariant analysis are complete."""

    COMPLETE = "complete"
    PARTIAL = "partial"


COMPLETE = SemiflowStatus.COMPLETE
PARTIAL_ROWS = SemiflowStatus.PARTIAL_MAX_ROWS
PARTIAL_TIME = SemiflowStatus.PARTIAL_MAX_SECONDS
# Entries below 2**30 keep every pairwise combination inside int64.
_SAFE_MAGNITUDE = 2**30


@dataclass(frozen=True)
class SemiflowSet:
    """The minimal semiflows of one kind (P or T) found by :func:`farkas_semiflows`.

    Attributes
    ----------
    status : SemiflowStatus
        ``COMPLETE``: every minimal semiflow is listed. ``PARTIAL_MAX_ROWS`` or
        ``PARTIAL_MAX_SECONDS``: a limit ended the elimination; the listed vectors are
        genuine semiflows, but others may exist.
    kind : str
        ``'P'`` (vectors over places) or ``'T'`` (vectors over transitions).
    ids : tuple of str
        The node ids the vector entries refer to (place ids for P, transition ids for T).
    vectors : tuple of tuple of int
        The semiflows, each with non-negative integer entries of gcd 1, in a canonical order.
    max_rows_seen : int
        Largest number of rows the elimination held at once (when the limit stopped it: the
        candidate count of the refused step).
    seconds : float
        Wall time spent [s].
    """

    status: SemiflowStatus
    kind: str
    ids: tuple[str, ...]
    vectors: tuple[tuple[int, ...], ...]
    max_rows_seen: int
    seconds: float

    @property
    def is_complete(self) -> bool:
        """Whether every minimal semiflow is listed."""
        return self.status == COMPLETE

    def to_dict(self) -> dict[str, Any]:
        """The semiflow set as JSON-ready data.

        Returns
        -------
        dict
            ``status``, ``kind``, ``semiflows`` (each ``{id: weight}`` over its support),
            ``max_rows_seen``, ``seconds``.
        """
        return {"status": self.status.value, "kind": self.kind, "semiflows": self.as_dicts(),
                "max_rows_seen": self.max_rows_seen, "seconds": self.seconds}

    def supports(self) -> tuple[frozenset[str], ...]:
        """The support (ids with a non-zero entry) of each semiflow.

        Returns
        -------
        tuple of frozenset of str
        """
        return tuple(
            frozenset(self.ids[i] for i, v in enumerate(vec) if v) for vec in self.vectors
        )

    def covered(self) -> frozenset[str]:
        """Ids that lie in the support of at least one listed semiflow.

        Returns
        -------
        frozenset of str
        """
        out: set[str] = set()
        for support in self.supports():
            out |= support
        return frozenset(out)

    def as_dicts(self) -> list[dict[str, int]]:
        """Each semiflow as ``{id: weight}`` over its support, for JSON output.

        Returns
        -------
        list of dict of str to int
        """
        return [{self.ids[i]: v for i, v in enumerate(vec) if v} for vec in self.vectors]

    def format(self) -> list[str]:
        """Each semiflow as text, e.g. ``'P0 + P1'`` or ``'2*p + q'``.

        Returns
        -------
        list of str
        """
        lines = []
        for vec in self.vectors:
            terms = [
                (self.ids[i] if v == 1 else f"{v}*{self.ids[i]}") for i, v in enumerate(vec) if v
            ]
            lines.append(" + ".join(terms))
        return lines


@dataclass(frozen=True)
class InvariantResult:
    """P- and T-semiflows of a net and what follows from them.

    Attributes
    ----------
    status : InvariantStatus
        ``COMPLETE`` when both semiflow sets are complete, otherwise ``PARTIAL``.
    p_semiflows, t_semiflows : SemiflowSet
        The minimal semiflows.
    invariant_values : tuple of int
        y . M0 for each P-semiflow y (the constant of the invariant y . M = y . M0).
    is_conservative : Verdict
        Whether a P-semiflow with every entry positive exists (every place covered). When the
        P-semiflow set is partial and does not cover every place, decided by the LP of
        :func:`petrikit.analysis.structural.is_conservative_lp`; UNKNOWN if that LP fails.
    is_consistent : Verdict
        Whether a T-semiflow with every entry positive exists; decided like
        ``is_conservative`` (by :func:`petrikit.analysis.structural.is_consistent_lp` when the
        T-semiflow set is partial).
    covered_places : frozenset of str
        Places in the support of some P-semiflow (structurally bounded places).
    uncovered_places : tuple of str
        Places no listed P-semiflow covers, in net order.
    structural_bounds : dict
        Place id -> min over P-semiflows y with y_p > 0 of floor(y . M0 / y_p) [tokens]; None
        (unknown) where no listed semiflow covers the place. A sound upper bound on every reachable
        marking, valid also for partial semiflow sets.
    """

    status: InvariantStatus
    p_semiflows: SemiflowSet
    t_semiflows: SemiflowSet
    invariant_values: tuple[int, ...]
    is_conservative: Verdict
    is_consistent: Verdict
    covered_places: frozenset[str]
    uncovered_places: tuple[str, ...]
    structural_bounds: dict[str, int | None]

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data (the ``invariants`` entry of ``verify --json``).

        Returns
        -------
        dict
            ``status``, ``p_semiflows`` and ``t_semiflows`` (each a list of ``{id: weight}``
            over its support), ``p_invariant_values``, ``conservative`` and ``consistent``
            (true, false or null).
        """
        return {
            "status": self.status.value,
            "p_semiflows": self.p_semiflows.as_dicts(),
            "p_invariant_values": list(self.invariant_values),
            "t_semiflows": self.t_semiflows.as_dicts(),
            "conservative": self.is_conservative.to_json(),
            "consistent": self.is_consistent.to_json(),
        }


def _dedup_columns(matrix: np.ndarray) -> np.ndarray:
    """Drop zero columns and columns equal to another up to a positive or negative factor.

    Such columns impose the same constraint y^T c = 0, so the semiflows do not change.
    """
    kept: dict[tuple[int, ...], int] = {}
    order = []
    for j in range(matrix.shape[1]):
        col = [int(v) for v in matrix[:, j]]
        if not any(col):
            continue
        g = 0
        for v in col:
            g = math.gcd(g, v)
        first = next(v for v in col if v)
        sign = 1 if first > 0 else -1
        key = tuple(sign * v // g for v in col)
        if key not in kept:
            kept[key] = j
            order.append(j)
    return matrix[:, order] if order else matrix[:, :0]


def farkas_semiflows(
    matrix: np.ndarray,
    ids: tuple[str, ...] | None = None,
    kind: str = "P",
    max_rows: int = 20_000,
    max_seconds: float | None = None,
) -> SemiflowSet:
    """Minimal-support non-negative integer solutions y of y^T A = 0 (Farkas algorithm).

    Rows of ``A`` are the unknowns: pass the incidence matrix C for P-semiflows and C^T for
    T-semiflows. The algorithm eliminates one column of A at a time, combining every pair of
    rows of opposite sign in it into a row with zero there, dividing by the gcd and discarding
    rows whose support contains another row's support (minimal-support elimination).

    Parameters
    ----------
    matrix : np.ndarray, shape (n_rows, n_cols), int
        The matrix A.
    ids : tuple of str, optional
        Names of the rows; default ``'0'``, ``'1'``, ...
    kind : str
        Label stored in the result (``'P'`` or ``'T'``).
    max_rows : int
        Largest number of rows one elimination step may produce, counted before pruning
        (pairs of opposite sign plus untouched rows); beyond it the elimination stops before
        that column with status ``'partial_max_rows'``.
    max_seconds : float, optional
        Wall-time limit [s]; when hit the status is ``'partial_max_seconds'``.

    Returns
    -------
    SemiflowSet

    Raises
    ------
    NetDefinitionError
        If the matrix is not 2-D integer, or a limit is not positive.

    Examples
    --------
    >>> c = np.array([[-1, 1], [1, -1]])
    >>> farkas_semiflows(c).vectors
    ((1, 1),)
    """
    a = np.asarray(matrix)
    if a.ndim != 2 or not np.issubdtype(a.dtype, np.integer):
        raise NetDefinitionError(
            f"Farkas matrix must be a 2-D integer array; got shape {a.shape}, dtype {a.dtype}"
        )
    if max_rows < 1:
        raise NetDefinitionError(f"max_rows is {max_rows}; must be >= 1")
    if max_seconds is not None and max_seconds <= 0:
        raise NetDefinitionError(f"max_seconds is {max_seconds}; must be > 0")
    n, _ = a.shape
    ids = tuple(ids) if ids is not None else tuple(str(i) for i in range(n))
    if len(ids) != n:
        raise NetDefinitionError(f"{len(ids)} ids given for a matrix with {n} rows")
    start = time.perf_counter()
    a = _dedup_columns(a)
    m = a.shape[1]
    # Rows of [D | Y]: D = y^T A on the columns not yet eliminated, Y = y itself. int64 while
    # products cannot overflow, Python ints (object arrays) beyond (see _SAFE_MAGNITUDE).
    d_rows = np.array(a, dtype=np.int64).reshape(n, m)
    y_rows = np.eye(n, dtype=np.int64)
    supports: list[int] = [1 << i for i in range(n)]
    alive = np.ones(m, dtype=bool)
    status = COMPLETE
    max_seen = n
    while alive.any():
        if max_seconds is not None and time.perf_counter() - start > max_seconds:
            status = PARTIAL_TIME
            break
        sub = d_rows[:, alive]
        pos_count = (sub > 0).sum(axis=0)
        neg_count = (sub < 0).sum(axis=0)
        # Heuristic: eliminate the column that adds the fewest rows.
        cost = pos_count * neg_count - pos_count - neg_count
        j = int(np.flatnonzero(alive)[int(np.argmin(cost))])
        col = d_rows[:, j]
        zero_idx = np.flatnonzero(col == 0)
        pos_idx = np.flatnonzero(col > 0)
        neg_idx = np.flatnonzero(col < 0)
        keep_s = [supports[i] for i in zero_idx]
        if len(pos_idx) * len(neg_idx) + len(zero_idx) > max_rows:
            status = PARTIAL_ROWS
            max_seen = max(max_seen, len(pos_idx) * len(neg_idx) + len(zero_idx))
            break
        if d_rows.dtype != object and max(
            int(np.abs(d_rows).max(initial=0)), int(np.abs(y_rows).max(initial=0))
        ) > _SAFE_MAGNITUDE:
            d_rows, y_rows = d_rows.astype(object), y_rows.astype(object)
        pairs_p: list[int] = []
        pairs_n: list[int] = []
        new_s: list[int] = []
        seen: set[int] = set(keep_s)
        for ip in pos_idx:
            sp = supports[ip]
            for i_n in neg_idx:
                s = sp | supports[i_n]
                if s in seen:
                    # Equal support to a kept or earlier row: the same extreme ray or none.
                    continue
                seen.add(s)
                pairs_p.append(int(ip))
                pairs_n.append(int(i_n))
                new_s.append(s)
        # Minimal-support filter (double-description adjacency): a combination survives iff
        # no other row of the new matrix has a support contained in its support.
        order = sorted(range(len(new_s)), key=lambda k: new_s[k].bit_count())
        # Supports indexed by their lowest element: a support contained in s has its lowest
        # element in s, so only those buckets need a subset test.
        index: dict[int, list[int]] = {}
        for ks in keep_s:
            index.setdefault((ks & -ks).bit_length(), []).append(ks)
        accepted: list[int] = []
        accepted_s: list[int] = []
        for k in order:
            s = new_s[k]
            if _contains_indexed(s, index):
                continue
            accepted.append(k)
            accepted_s.append(s)
            index.setdefault((s & -s).bit_length(), []).append(s)
        if accepted:
            rows_p = np.array([pairs_p[k] for k in accepted])
            rows_n = np.array([pairs_n[k] for k in accepted])
            a_p = col[rows_p]
            a_n = -col[rows_n]
            g = np.gcd(a_p, a_n)
            f_p = (a_n // g)[:, None]
            f_n = (a_p // g)[:, None]
            new_d = f_p * d_rows[rows_p] + f_n * d_rows[rows_n]
            new_y = f_p * y_rows[rows_p] + f_n * y_rows[rows_n]
            g_rows = np.gcd.reduce(new_y, axis=1)[:, None]
            new_d = new_d // g_rows
            new_y = new_y // g_rows
            d_rows = np.concatenate([d_rows[zero_idx], new_d])
            y_rows = np.concatenate([y_rows[zero_idx], new_y])
        else:
            d_rows = d_rows[zero_idx]
            y_rows = y_rows[zero_idx]
        supports = keep_s + accepted_s
        alive[j] = False
        max_seen = max(max_seen, len(supports))
    finished = ~np.any(d_rows[:, alive] != 0, axis=1) if len(supports) else np.zeros(0, bool)
    done = [tuple(int(v) for v in y_rows[i]) for i in np.flatnonzero(finished)]
    if status != COMPLETE:
        # Rows finished early may not be minimal among all; keep the minimal-support ones.
        done = _minimal_only(done)
    vectors = tuple(sorted(set(done), key=lambda v: (sum(1 for x in v if x), v[::-1])))
    return SemiflowSet(
        status=status,
        kind=kind,
        ids=ids,
        vectors=vectors,
        max_rows_seen=max_seen,
        seconds=time.perf_counter() - start,
    )


def _contains_indexed(s: int, index: dict[int, list[int]]) -> bool:
    """Whether some indexed support (all different from s) is a subset of s."""
    rest = s
    while rest:
        low = rest & -rest
        for other in index.get(low.bit_length(), ()):
            if other & s == other:
                return True
        rest ^= low
    return False


def _minimal_only(vectors: list[tuple[int, ...]]) -> list[tuple[int, ...]]:
    supports = [sum(1 << i for i, v in enumerate(vec) if v) for vec in vectors]
    out = []
    for k, s in enumerate(supports):
        if not any(o != s and o & s == o for o in supports):
            out.append(vectors[k])
    return out


def p_semiflows(
    net: PetriNet, max_rows: int = 20_000, max_seconds: float | None = None
) -> SemiflowSet:
    """Minimal P-semiflows y >= 0 with y^T C = 0 (place invariants y . M = y . M0).

    Parameters
    ----------
    net : PetriNet
    max_rows : int
        Limit on intermediate rows of the Farkas elimination.
    max_seconds : float, optional
        Wall-time limit [s].

    Returns
    -------
    SemiflowSet
        Vectors over ``net.place_ids``.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> p_semiflows(carry_feedback()).format()
    ['P1 + P0', 'P2 + P6 + P8 + P9', 'P3 + P4 + P5 + P6 + P7']
    """
    return farkas_semiflows(net.incidence, net.place_ids, "P", max_rows, max_seconds)


def t_semiflows(
    net: PetriNet, max_rows: int = 20_000, max_seconds: float | None = None
) -> SemiflowSet:
    """Minimal T-semiflows x >= 0 with C x = 0 (firing count vectors of cycles).

    Parameters
    ----------
    net : PetriNet
    max_rows : int
        Limit on intermediate rows of the Farkas elimination.
    max_seconds : float, optional
        Wall-time limit [s].

    Returns
    -------
    SemiflowSet
        Vectors over ``net.transition_ids``.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> t_semiflows(carry_feedback()).format()
    ['t1 + t2 + t3 + t4 + t5 + t6 + t7 + t0']
    """
    return farkas_semiflows(net.incidence.T, net.transition_ids, "T", max_rows, max_seconds)


def structural_place_bounds(net: PetriNet, semiflows: SemiflowSet) -> dict[str, int | None]:
    """Per-place bound min_y floor(y . M0 / y_p) over P-semiflows covering p [tokens].

    Sound for any set of genuine P-semiflows: y . M = y . M0 and y >= 0 give
    y_p M(p) <= y . M0 on every reachable marking.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> net = carry_feedback()
    >>> max(structural_place_bounds(net, p_semiflows(net)).values())
    1
    """
    if semiflows.kind != "P" or semiflows.ids != net.place_ids:
        raise NetDefinitionError("structural bounds need P-semiflows over this net's places")
    m0 = [int(v) for v in net.initial_marking]
    bounds: dict[str, int | None] = dict.fromkeys(net.place_ids)
    for vec in semiflows.vectors:
        total = sum(v * m for v, m in zip(vec, m0, strict=True))
        for i, v in enumerate(vec):
            if v:
                b = total // v
                cur = bounds[net.place_ids[i]]
                if cur is None or b < cur:
                    bounds[net.place_ids[i]] = b
    return bounds


def invariant_analysis(
    net: PetriNet, max_rows: int = 20_000, max_seconds: float | None = None
) -> InvariantResult:
    """P- and T-semiflows, conservativeness, consistency and structural bounds.

    Parameters
    ----------
    net : PetriNet
    max_rows : int
        Limit on intermediate rows of each Farkas elimination.
    max_seconds : float, optional
        Wall-time limit [s] for each of the two eliminations.

    Returns
    -------
    InvariantResult

    Examples
    --------
    >>> from petrikit.models import carry_feedback, carry_printed
    >>> r = invariant_analysis(carry_feedback())
    >>> r.status.value, r.is_conservative.value, r.is_consistent.value
    ('complete', 'true', 'true')
    >>> invariant_analysis(carry_printed()).is_consistent
    <Verdict.FALSE: 'false'>
    """
    ps = p_semiflows(net, max_rows, max_seconds)
    ts = t_semiflows(net, max_rows, max_seconds)
    m0 = [int(v) for v in net.initial_marking]
    values = tuple(sum(v * m for v, m in zip(vec, m0, strict=True)) for vec in ps.vectors)
    covered = ps.covered()
    covered_t = ts.covered()
    # A partial set that does not cover everything cannot decide; the LP can (exactly).
    if len(covered) == net.n_places:
        conservative = Verdict.TRUE
    elif ps.is_complete:
        conservative = Verdict.FALSE
    else:
        conservative = is_conservative_lp(net).holds
    if len(covered_t) == net.n_transitions:
        consistent = Verdict.TRUE
    elif ts.is_complete:
        consistent = Verdict.FALSE
    else:
        consistent = is_consistent_lp(net).holds
    complete = ps.is_complete and ts.is_complete
    return InvariantResult(
        status=InvariantStatus.COMPLETE if complete else InvariantStatus.PARTIAL,
        p_semiflows=ps,
        t_semiflows=ts,
        invariant_values=values,
        is_conservative=conservative,
        is_consistent=consistent,
        covered_places=covered,
        uncovered_places=tuple(p for p in net.place_ids if p not in covered),
        structural_bounds=structural_place_bounds(net, ps),
    )
