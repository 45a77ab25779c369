"""The explorer's Python path for small state spaces and the compiled kernel agree exactly.

``explore`` runs in Python up to ``SMALL_STATES`` states (or ``SMALL_TESTS``) and hands
over to the numba kernel beyond; the kernels of Tarjan's algorithm run interpreted on small
graphs. Whichever path runs, and wherever the hand-over falls, the graph is the same: same
state numbers, parents, edges, statistics and status.
"""

from __future__ import annotations

import contextlib
import subprocess
import sys
from collections.abc import Iterator

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from petrikit.analysis import _kernels as k
from petrikit.analysis import reachability as r
from petrikit.analysis.liveness import components
from petrikit.analysis.reachability import ExplorationLimits, ReachabilityGraph, explore
from petrikit.net import PetriNet
from tests.petrikit.strategies import nets


@contextlib.contextmanager
def _python_up_to(states: int, tests: int = 10**12) -> Iterator[None]:
    saved = r.SMALL_STATES, r.SMALL_TESTS
    r.SMALL_STATES, r.SMALL_TESTS = states, tests
    try:
        yield
    finally:
        r.SMALL_STATES, r.SMALL_TESTS = saved


def _explore(net: PetriNet, limits: ExplorationLimits, python_states: int) -> ReachabilityGraph:
    with _python_up_to(python_states):
        return explore(net, limits)


def _assert_same(a: ReachabilityGraph, b: ReachabilityGraph) -> None:
    assert (a.status, a.n_states, a.n_expanded, a.n_edges, a.n_dead, a.first_dead,
            a.bytes_used) == (b.status, b.n_states, b.n_expanded, b.n_edges, b.n_dead,
                              b.first_dead, b.bytes_used)
    assert a.markings.dtype == b.markings.dtype
    np.testing.assert_array_equal(a.markings, b.markings)
    np.testing.assert_array_equal(a.parent, b.parent)
    np.testing.assert_array_equal(a.fired, b.fired)
    assert a.has_edges == b.has_edges
    if a.has_edges:
        np.testing.assert_array_equal(a.edge_offsets, b.edge_offsets)
        np.testing.assert_array_equal(a.edge_targets, b.edge_targets)
        np.testing.assert_array_equal(a.edge_labels, b.edge_labels)


limits_strategy = st.builds(
    ExplorationLimits,
    max_states=st.integers(1, 3000),
    store_edges=st.booleans(),
)


@given(net=nets(max_places=5, max_transitions=5), limits=limits_strategy,
       handover=st.integers(0, 60), tests=st.integers(0, 200))
def test_python_compiled_and_mixed_explorations_are_the_same_graph(net, limits, handover,
                                                                   tests):
    python = _explore(net, limits, 10**9)
    _assert_same(python, _explore(net, limits, 0))  # the kernel from the first state on
    _assert_same(python, _explore(net, limits, handover))  # Python first, then the kernel
    with _python_up_to(10**9, tests):  # handed over after a number of enabled tests
        _assert_same(python, explore(net, limits))


@given(net=nets(max_places=4, max_transitions=4, max_weight=60, max_tokens=250),
       limits=limits_strategy)
def test_tokens_past_the_first_dtype_hand_over_and_agree(net, limits):
    # Up to 250 tokens and weights up to 60: successors overflow uint8, which the Python path
    # hands to the kernel to widen the store.
    _assert_same(_explore(net, limits, 10**9), _explore(net, limits, 0))


@given(net=nets(max_places=5, max_transitions=5))
def test_interpreted_and_compiled_components_agree(net):
    graph = explore(net, ExplorationLimits(max_states=2000))
    if not graph.is_complete:
        return
    saved = k.SMALL_STATES
    try:
        k.SMALL_STATES = 10**9
        interpreted = components(graph)
        k.SMALL_STATES = -1
        compiled = components(graph)
    finally:
        k.SMALL_STATES = saved
    np.testing.assert_array_equal(interpreted.component, compiled.component)
    np.testing.assert_array_equal(interpreted.is_bottom, compiled.is_bottom)
    np.testing.assert_array_equal(interpreted.live_count, compiled.live_count)
    assert interpreted.n_components == compiled.n_components


def test_a_large_state_space_is_handed_to_the_kernel_where_python_stopped():
    from petrikit.models import carry_no_feedback

    limits = ExplorationLimits(max_states=20_000)
    with _python_up_to(5000):
        mixed = explore(carry_no_feedback(), limits)
    assert mixed.n_states == 20_000  # the kernel went on past the Python path's 5000
    _assert_same(mixed, _explore(carry_no_feedback(), limits, 0))


def test_a_small_net_is_explored_and_decided_without_numba():
    code = ("import sys\n"
            "from petrikit.models import carry_feedback\n"
            "from petrikit.analysis.reachability import explore\n"
            "from petrikit.analysis.liveness import liveness\n"
            "g = explore(carry_feedback())\n"
            "print(g.n_states, g.n_edges, liveness(g).is_live.to_json(), 'numba' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=120)
    assert done.stdout.split() == ["26", "48", "True", "False"]


@contextlib.contextmanager
def _byte_store() -> Iterator[None]:
    saved = r._initial_dtype
    r._initial_dtype = lambda net: np.uint8
    try:
        yield
    finally:
        r._initial_dtype = saved


def _assert_same_but_memory(bits: ReachabilityGraph, byte: ReachabilityGraph) -> None:
    # The same graph; only the store's size differs (one bit per place against one byte).
    assert bits.bytes_used <= byte.bytes_used
    object.__setattr__(bits, "bytes_used", byte.bytes_used)
    _assert_same(bits, byte)


@given(net=nets(max_places=5, max_transitions=6, max_weight=1, max_tokens=1),
       limits=limits_strategy, handover=st.integers(0, 60))
def test_a_store_of_one_bit_per_place_gives_the_byte_store_graph(net, limits, handover):
    # Arcs of weight 1 and a 1-safe M0 start with one bit per place; a place that gets a
    # second token widens the store to bytes where the kernel or the Python path stands.
    assert r._initial_dtype(net) is np.bool_
    with _byte_store():
        byte = _explore(net, limits, 0)
    _assert_same_but_memory(_explore(net, limits, 0), byte)
    _assert_same_but_memory(_explore(net, limits, handover), byte)
    _assert_same_but_memory(_explore(net, limits, 10**9), byte)


def _spread(net: PetriNet, positions: list[int], n_places: int) -> PetriNet:
    """``net`` with its places at ``positions`` among ``n_places`` (the rest unconnected)."""
    from petrikit.net import NetBuilder

    at = dict(enumerate(positions))
    tokens = {at[p]: int(net.initial_marking[p]) for p in range(net.n_places)}
    builder = NetBuilder("wide")
    for p in range(n_places):
        builder.place(f"p{p}", tokens=tokens.get(p, 0))
    for t in range(net.n_transitions):
        builder.transition(
            f"t{t}",
            inputs={f"p{at[p]}": int(net.pre[p, t]) for p in np.flatnonzero(net.pre[:, t])},
            outputs={f"p{at[p]}": int(net.post[p, t]) for p in np.flatnonzero(net.post[:, t])})
    return builder.build()


@st.composite
def wide_nets(draw: st.DrawFn) -> PetriNet:
    """Small random nets with unit arcs, their places spread over 65-200 places."""
    net = draw(nets(max_places=6, max_transitions=6, max_weight=1, max_tokens=1))
    n_places = draw(st.integers(65, 200))
    positions = draw(st.lists(st.integers(0, n_places - 1), min_size=net.n_places,
                              max_size=net.n_places, unique=True))
    return _spread(net, positions, n_places)


@settings(max_examples=40)  # each example draws and explores a net of up to 200 places
@given(net=wide_nets())
def test_bits_of_markings_wider_than_one_word(net):
    # More than 64 places: every marking is two to four words of bits.
    limits = ExplorationLimits(max_states=1000)
    with _byte_store():
        byte = _explore(net, limits, 0)
    _assert_same_but_memory(_explore(net, limits, 0), byte)


def test_a_safe_net_is_stored_one_bit_per_place():
    from petrikit.models import carry_feedback

    net = carry_feedback()
    assert r._initial_dtype(net) is np.bool_
    graph = _explore(net, ExplorationLimits(), 0)
    with _byte_store():
        byte = _explore(net, ExplorationLimits(), 0)
    assert graph.markings.dtype == np.uint8
    # 8 bytes a state for the bits of up to 64 places, against a byte per place, padded.
    assert byte.bytes_used - graph.bytes_used == 4096 * (r._row_width(net.n_places, np.dtype(
        np.uint8)) - 8)
    _assert_same_but_memory(graph, byte)


def test_numba_starts_without_importing_scipy_linalg():
    # numba's BLAS probe would import scipy.linalg (0.3 s of CPU); the kernels use no BLAS.
    code = ("import sys\n"
            "from petrikit.models import carry_no_feedback\n"
            "from petrikit.analysis.reachability import ExplorationLimits, explore\n"
            "g = explore(carry_no_feedback(), ExplorationLimits(max_states=20_000))\n"
            "print(g.n_states, 'numba' in sys.modules, 'scipy.linalg' in sys.modules,\n"
            "      'scipy.linalg.cython_blas' in sys.modules)\n"
            "import scipy.linalg.cython_blas\n"  # still importable afterwards
            "print(scipy.linalg.cython_blas.__name__)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=300)
    assert done.stdout.split() == ["20000", "True", "False", "False",
                                   "scipy.linalg.cython_blas"]
