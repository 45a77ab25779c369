"""Farkas P- and T-semiflows, conservativeness, consistency and structural bounds."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linprog

from petrikit.analysis.invariants import (
    farkas_semiflows,
    invariant_analysis,
    p_semiflows,
    structural_place_bounds,
    t_semiflows,
)
from petrikit.errors import NetDefinitionError
from petrikit.models import carry_feedback, carry_no_feedback, carry_printed
from petrikit.net import NetBuilder
from petrikit.verdict import Verdict
from tests.petrikit.strategies import brute_force_reachable, matrix_nets

# -- helpers written for these tests ----------------------------------------------------


def in_cone(vector, generators) -> bool:
    """Whether ``vector`` is a non-negative combination of ``generators`` (LP feasibility)."""
    if not generators:
        return not any(vector)
    g = np.array(generators, dtype=float).T
    res = linprog(np.zeros(g.shape[1]), A_eq=g, b_eq=np.array(vector, dtype=float),
                  bounds=(0, None), method="highs")
    return res.status == 0


def check_minimal_semiflows(matrix: np.ndarray, vectors) -> None:
    """Each vector: y >= 0, y^T A = 0, gcd 1, minimal support (rank |S| - 1); supports
    pairwise incomparable."""
    supports = []
    for y in vectors:
        y = np.array(y)
        assert (y >= 0).all() and y.any()
        assert not (y @ matrix).any()
        assert math.gcd(*[int(v) for v in y]) == 1
        s = np.flatnonzero(y)
        assert np.linalg.matrix_rank(matrix[s, :].astype(float)) == len(s) - 1
        supports.append(frozenset(s.tolist()))
    for a, b in itertools.combinations(supports, 2):
        assert not (a <= b or b <= a)


# -- the carry-task nets ----------------------------------------------------------------
def test_carry_feedback_invariants():
    net = carry_feedback()
    r = invariant_analysis(net)
    assert r.status == "complete"
    flows = dict(zip(r.p_semiflows.format(), r.invariant_values, strict=True))
    # P0 + P1 = 1 and each arm's cycle holds one token.
    assert flows == {"P1 + P0": 1, "P2 + P6 + P8 + P9": 1, "P3 + P4 + P5 + P6 + P7": 1}
    assert r.is_conservative is Verdict.TRUE and r.is_consistent is Verdict.TRUE
    assert r.uncovered_places == ()
    assert set(r.structural_bounds.values()) == {1}
    assert r.t_semiflows.as_dicts() == [dict.fromkeys(net.transition_ids, 1)]


def test_carry_printed_and_no_feedback():
    printed = invariant_analysis(carry_printed())
    assert printed.is_consistent is Verdict.FALSE and printed.t_semiflows.vectors == ()
    assert printed.is_conservative is Verdict.FALSE and printed.uncovered_places == ("P1",)
    assert printed.structural_bounds["P1"] is None
    open_net = invariant_analysis(carry_no_feedback())
    assert open_net.is_consistent is Verdict.TRUE  # t0 t1 ... t7 reproduces the marking
    assert open_net.is_conservative is Verdict.FALSE and "P1" in open_net.uncovered_places


# -- hand-made nets with known answers --------------------------------------------------
def test_weighted_semiflow_is_normalised():
    # t: 2 a -> 3 b and u: 3 b -> 2 a: invariant 3a + 2b, T-semiflow t + u.
    net = (NetBuilder("w").place("a", tokens=2).place("b")
           .transition("t", inputs={"a": 2}, outputs={"b": 3})
           .transition("u", inputs={"b": 3}, outputs={"a": 2}).build())
    assert p_semiflows(net).vectors == ((3, 2),)
    assert t_semiflows(net).vectors == ((1, 1),)
    assert structural_place_bounds(net, p_semiflows(net)) == {"a": 2, "b": 3}


def test_mutex_has_known_minimal_semiflows():
    # Two processes idle_i -> crit_i (taking the mutex m) -> idle_i (returning it).
    b = NetBuilder("mutex").place("m", tokens=1)
    for i in (1, 2):
        b.place(f"idle{i}", tokens=1).place(f"crit{i}")
        b.transition(f"enter{i}", {f"idle{i}": 1, "m": 1}, {f"crit{i}": 1})
        b.transition(f"leave{i}", {f"crit{i}": 1}, {f"idle{i}": 1, "m": 1})
    ps = p_semiflows(b.build())
    assert sorted(ps.format()) == sorted(["idle1 + crit1", "idle2 + crit2", "m + crit1 + crit2"])


def test_non_minimal_combinations_are_dropped():
    # Four places pairwise exchanging tokens along a cycle: only one semiflow (all ones);
    # with a chord, the cycle splits into two and their sum must not be listed.
    net = (NetBuilder("c").place("a", 1).place("b").place("c").place("d")
           .transition("ab", {"a": 1}, {"b": 1}).transition("ba", {"b": 1}, {"a": 1})
           .transition("cd", {"c": 1}, {"d": 1}).transition("dc", {"d": 1}, {"c": 1}).build())
    assert sorted(p_semiflows(net).format()) == ["a + b", "c + d"]
    assert sorted(t_semiflows(net).format()) == ["ab + ba", "cd + dc"]


def test_row_limit_gives_partial_but_genuine_semiflows():
    # A marked-graph ring with many parallel paths makes the elimination grow.
    b = NetBuilder("fan")
    for i in range(4):
        b.place(f"x{i}", 1).place(f"y{i}")
    for i in range(4):
        for k in range(4):
            b.transition(f"t{i}_{k}", {f"x{i}": 1}, {f"y{k}": 1})
            b.transition(f"u{i}_{k}", {f"y{i}": 1}, {f"x{k}": 1})
    net = b.build()
    full = t_semiflows(net)
    assert full.status == "complete"
    partial = t_semiflows(net, max_rows=100)
    assert partial.status == "partial_max_rows" and not partial.is_complete
    check_minimal_semiflows(net.incidence.T, partial.vectors)
    assert set(partial.vectors) <= set(full.vectors)
    assert len(partial.vectors) < len(full.vectors)
    timed = t_semiflows(net, max_seconds=1e-9)
    assert timed.status == "partial_max_seconds"
    result = invariant_analysis(net, max_rows=100)
    assert result.status == "partial"
    # Decided by LP although the partial T-semiflows do not cover every transition.
    result = invariant_analysis(net, max_rows=20)
    assert len(result.t_semiflows.covered()) < net.n_transitions
    assert result.t_semiflows.status == "partial_max_rows" and result.is_consistent is Verdict.TRUE


def test_bad_arguments_are_refused():
    with pytest.raises(NetDefinitionError, match="max_rows is 0"):
        farkas_semiflows(np.eye(2, dtype=int), max_rows=0)
    with pytest.raises(NetDefinitionError, match="2-D integer"):
        farkas_semiflows(np.eye(2))
    with pytest.raises(NetDefinitionError, match="3 ids"):
        farkas_semiflows(np.eye(2, dtype=int), ids=("a", "b", "c"))


def test_large_entries_switch_to_python_ints():
    # Chained weights 1000/999 and a closing arc of 999**5 -> 1000**5 force the single
    # semiflow y_i = 999**(5-i) 1000**i, far beyond safe int64 products; it must stay exact.
    b = NetBuilder("big")
    for i in range(6):
        b.place(f"p{i}")
    for i in range(5):
        b.transition(f"t{i}", {f"p{i}": 1000}, {f"p{i + 1}": 999})
    b.transition("back", {"p5": 999**5}, {"p0": 1000**5})
    net = b.build()
    ps = p_semiflows(net)
    check_minimal_semiflows(net.incidence, ps.vectors)
    assert ps.vectors == (tuple(999 ** (5 - i) * 1000**i for i in range(6)),)


# -- properties and exhaustive checks ---------------------------------------------------
@given(st.integers(1, 4), st.integers(1, 4), st.data())
def test_farkas_matches_exhaustive_enumeration(n_rows, n_cols, data):
    entries = st.integers(-2, 2)
    a = np.array(data.draw(st.lists(entries, min_size=n_rows * n_cols,
                                    max_size=n_rows * n_cols))).reshape(n_rows, n_cols)
    result = farkas_semiflows(a)
    assert result.is_complete
    check_minimal_semiflows(a, result.vectors)
    # Every semiflow with entries 0..4 lies in the cone of the minimal ones, and every
    # minimal-support semiflow found by enumeration is one of them.
    found = []
    for y in itertools.product(range(5), repeat=n_rows):
        if any(y) and not (np.array(y) @ a).any():
            assert in_cone(y, result.vectors), y
            found.append(y)
    supports = {frozenset(np.flatnonzero(v).tolist()) for v in result.vectors}
    for y in found:
        s = frozenset(np.flatnonzero(y).tolist())
        if not any(frozenset(np.flatnonzero(z).tolist()) < s for z in found):
            assert s in supports


@given(matrix_nets())
def test_place_invariants_hold_on_reachable_markings(net):
    r = invariant_analysis(net)
    assert r.status == "complete"
    check_minimal_semiflows(net.incidence, r.p_semiflows.vectors)
    check_minimal_semiflows(net.incidence.T, r.t_semiflows.vectors)
    reach, _ = brute_force_reachable(net)
    for m in reach:
        m = np.array(m)
        for y, value in zip(r.p_semiflows.vectors, r.invariant_values, strict=True):
            assert int(np.array(y) @ m) == value
        for i, p in enumerate(net.place_ids):
            bound = r.structural_bounds[p]
            assert bound is None or m[i] <= bound
    # Conservative iff the LP finds y >= 1 with y^T C = 0.
    lp = linprog(np.ones(net.n_places), A_eq=net.incidence.T.astype(float),
                 b_eq=np.zeros(net.n_transitions), bounds=(1, None), method="highs")
    assert r.is_conservative is Verdict.of(lp.status == 0)


# -- MCC nets (timing of the pre-pass) --------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("model", ["TokenRing-PT-010", "Peterson-PT-3", "Railroad-PT-010"])
def test_farkas_on_mcc_nets_ends_within_limits(model):
    import json
    import time
    from pathlib import Path

    from petrikit.pnml import read_pnml

    folder = Path(__file__).resolve().parents[2].parent / "shared" / "mcc" / model
    if not (folder / "model.pnml").exists():
        pytest.fail(f"{folder} is missing: the MCC models must be in ../shared/mcc",
                    pytrace=False)
    net = read_pnml(folder / "model.pnml")
    oracle = json.loads((folder / "oracle.json").read_text())
    start = time.perf_counter()
    r = invariant_analysis(net, max_seconds=20)
    seconds = time.perf_counter() - start
    assert seconds < 60, f"Farkas took {seconds:.1f} s on {model}"
    for vectors, matrix in ((r.p_semiflows.vectors, net.incidence.T),
                            (r.t_semiflows.vectors, net.incidence)):
        if vectors:
            v = np.array(vectors, dtype=object)
            # Exact products: int64 when the entries are small enough, Python ints otherwise.
            dtype = np.int64 if max(map(max, vectors)) < 2**31 else object
            assert not (matrix.astype(dtype) @ v.T.astype(dtype)).any()
    bounds = [b for b in r.structural_bounds.values() if b is not None]
    assert bounds and max(bounds) >= oracle["state_space"]["max_token_in_place"]
    if r.p_semiflows.is_complete:
        assert r.is_conservative is Verdict.of(len(r.uncovered_places) == 0)
