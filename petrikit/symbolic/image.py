"""The reachable set as a BDD: a chaining fixpoint within explicit limits.

Chaining (Roig, Cortadella and Pastor, 1995) fires the transitions one after the other
inside each sweep, each on the set the previous one grew, instead of one breadth-first image
of the whole relation: a sweep then follows whole firing sequences, so the sweeps are few
(Philosophers needs a handful, where breadth-first search needs one step per depth).
Transitions are taken bottom-up by the top level of their support, as saturation does.
Limits (seconds, live BDD nodes, CUDD memory) are checked after every image; a limit ends
the fixpoint with the reached part and a reason, never an exception.
"""

from __future__ import annotations

import enum
import time
import warnings
from dataclasses import dataclass

from petrikit.analysis.invariants import p_semiflows
from petrikit.errors import LimitError
from petrikit.limits import DEFAULT_MAX_BYTES, DEFAULT_MAX_SECONDS, INVARIANTS_SHARE, share_of
from petrikit.net import PetriNet
from petrikit.symbolic.encoding import encode
from petrikit.symbolic.order import place_order
from petrikit.symbolic.relation import BDD, SymbolicNet

DEFAULT_MAX_NODES = 50_000_000
"""Most BDD nodes a symbolic computation may hold (about 1.6 GB in CUDD)."""

COUNTER_PERIOD_S = 0.05
"""Least time between two reads of CUDD's node and memory counters [s]."""


class SymbolicStatus(enum.StrEnum):
    """How a symbolic fixpoint ended."""

    COMPLETE = "complete"
    TIME_LIMIT = "time_limit"
    NODE_LIMIT = "node_limit"
    MEMORY_LIMIT = "memory_limit"

    @property
    def is_complete(self) -> bool:
        """Whether the fixpoint was reached."""
        return self is SymbolicStatus.COMPLETE


@dataclass(frozen=True)
class SymbolicLimits:
    """Bounds on a symbolic computation.

    Parameters
    ----------
    max_seconds : float
        Wall-clock budget [s], > 0.
    max_nodes : int
        Most live BDD nodes, >= 1.
    max_bytes : int
        Most memory CUDD may hold [bytes], > 0.

    Raises
    ------
    LimitError
        If a limit is out of range.
    """

    max_seconds: float = DEFAULT_MAX_SECONDS
    max_nodes: int = DEFAULT_MAX_NODES
    max_bytes: int = DEFAULT_MAX_BYTES

    def __post_init__(self) -> None:
        if not self.max_seconds > 0:
            raise LimitError(f"max_seconds {self.max_seconds} must be > 0")
        if self.max_nodes < 1:
            raise LimitError(f"max_nodes {self.max_nodes} must be >= 1")
        if self.max_bytes <= 0:
            raise LimitError(f"max_bytes {self.max_bytes} must be positive")


class LimitReached(Exception):
    """Raised inside a symbolic loop when a limit is met; carries status and reason."""

    def __init__(self, status: SymbolicStatus, reason: str) -> None:
        super().__init__(reason)
        self.status = status
        self.reason = reason


@dataclass
class Budget:
    """A running check of :class:`SymbolicLimits` against one manager.

    Attributes
    ----------
    sym : SymbolicNet
    limits : SymbolicLimits
    deadline : float
        ``time.perf_counter()`` value past which the time limit is met.
    peak_nodes : int
    """

    sym: SymbolicNet
    limits: SymbolicLimits
    deadline: float
    peak_nodes: int = 0
    what: str = "the reachable set"
    next_counters: float = 0.0

    @classmethod
    def start(cls, sym: SymbolicNet, limits: SymbolicLimits, seconds: float | None = None,
              what: str = "the reachable set") -> Budget:
        """A budget starting now, of ``seconds`` (default: ``limits.max_seconds``).

        Parameters
        ----------
        sym : SymbolicNet
            The encoded net (its BDD manager's node count is watched).
        limits : SymbolicLimits
            Time, node and memory limits.
        seconds : float, optional
            Wall-clock budget [s]; by default ``limits.max_seconds``.
        what : str
            What is being computed (named in the reason of a stop).

        Returns
        -------
        Budget
        """
        span = limits.max_seconds if seconds is None else seconds
        return cls(sym, limits, time.perf_counter() + span, 0, what)

    def check(self) -> None:
        """Raise :class:`LimitReached` if a limit is met.

        The clock is read at every call; CUDD's node and memory counters, which cost a
        scan of its tables, at most every :data:`COUNTER_PERIOD_S`.

        Raises
        ------
        LimitReached
        """
        now = time.perf_counter()
        if now > self.deadline:
            raise LimitReached(SymbolicStatus.TIME_LIMIT,
                               f"{self.what}: the time limit was reached")
        if now < self.next_counters:
            return
        self.next_counters = now + COUNTER_PERIOD_S
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # dd's note that 'mem' is now in bytes
            stats = self.sym.bdd.statistics(exact_node_count=False)
        nodes, memory = int(stats["n_nodes"]), int(stats["mem"])
        self.peak_nodes = max(self.peak_nodes, nodes)
        if nodes > self.limits.max_nodes:
            raise LimitReached(SymbolicStatus.NODE_LIMIT,
                               f"{self.what}: {nodes} BDD nodes exceed the limit of "
                               f"{self.limits.max_nodes}")
        if memory > self.limits.max_bytes:
            raise LimitReached(SymbolicStatus.MEMORY_LIMIT,
                               f"{self.what}: CUDD holds {memory} bytes, over the limit of "
                               f"{self.limits.max_bytes}")


@dataclass(frozen=True)
class SymbolicReachability:
    """The reachable markings of a net as one BDD over current bits.

    Attributes
    ----------
    sym : SymbolicNet
        The encoding, order, manager and relations.
    reached : BDD
        Every reachable marking when ``status`` is complete, else a subset of them.
    status : SymbolicStatus
    reason : str
        Why the fixpoint stopped early; empty when complete.
    sweeps : int
        Chaining sweeps made.
    seconds : float
        Wall time, encoding and relations included [s].
    peak_nodes : int
        Most live BDD nodes seen at a check.
    """

    sym: SymbolicNet
    reached: BDD
    status: SymbolicStatus
    reason: str
    sweeps: int
    seconds: float
    peak_nodes: int

    @property
    def is_complete(self) -> bool:
        """Whether ``reached`` is the whole reachable set."""
        return self.status.is_complete


def symbolic_net(net: PetriNet, max_seconds: float = DEFAULT_MAX_SECONDS) -> SymbolicNet:
    """Encode ``net`` and order its variables (bounds within a share of ``max_seconds``).

    Parameters
    ----------
    net : PetriNet
    max_seconds : float
        The run's budget [s]; the semiflows get :data:`~petrikit.limits.INVARIANTS_SHARE`.

    Returns
    -------
    SymbolicNet

    Raises
    ------
    SymbolicError
        If a place has no structural bound.
    """
    budget = share_of(max_seconds, INVARIANTS_SHARE)
    semiflows = p_semiflows(net, max_seconds=budget / 2)
    encoding = encode(net, budget, semiflows)
    supports = [[i for i, v in enumerate(vec) if v] for vec in semiflows.vectors]
    # Very large invariants pull everything to the middle; transitions carry the locality.
    supports = [s for s in supports if len(s) <= max(8, net.n_places // 4)]
    return SymbolicNet(net, encoding, place_order(net, supports))


def chaining_fixpoint(sym: SymbolicNet, initial: BDD, budget: Budget,
                      backward: bool = False, within: BDD | None = None,
                      holder: list[BDD] | None = None) -> tuple[BDD, int]:
    """The least fixpoint of ``initial`` under every relation (or its inverse), by chaining.

    Parameters
    ----------
    sym : SymbolicNet
    initial : BDD
    budget : Budget
        Checked after every image.
    backward : bool
        Pre-images instead of images (the markings that can reach ``initial``).
    within : BDD, optional
        Keep only these markings at every step (a backward search inside the reachable set).
    holder : list, optional
        ``holder[0]`` is kept equal to the set reached so far, so that a caller that
        catches :class:`LimitReached` still has the partial set.

    Returns
    -------
    reached : BDD
    sweeps : int

    Raises
    ------
    LimitReached
        With the limit's status.
    """
    relations = sorted(sym.relations, key=lambda r: -r.top_level)
    # Backward inside a set: each relation restricted to it once (see SymbolicNet.preimage).
    restricted = ([rel.relation & within for rel in relations]
                  if backward and within is not None else [None] * len(relations))
    holder = holder if holder is not None else [initial]
    holder[0] = initial
    # Per transition, the part of the set it has already been fired from: each image
    # only takes the markings added since (exact, and much smaller late in the search).
    done = [sym.bdd.false] * len(relations)
    sweeps = 0
    while True:
        sweeps += 1
        before = holder[0]
        for i, rel in enumerate(relations):
            reached = holder[0]
            todo = reached & ~done[i]
            done[i] = reached
            if todo == sym.bdd.false:
                continue
            new = (sym.preimage(todo, rel, restricted[i]) if backward
                   else sym.image(todo, rel)) & ~reached
            if within is not None:
                new &= within
            if new != sym.bdd.false:
                holder[0] = reached | new
            budget.check()
        if holder[0] == before:
            return holder[0], sweeps


def reachable_set(net: PetriNet, limits: SymbolicLimits | None = None,
                  sym: SymbolicNet | None = None) -> SymbolicReachability:
    """The reachable markings of a bounded net as a BDD.

    Parameters
    ----------
    net : PetriNet
    limits : SymbolicLimits, optional
        Default: :class:`SymbolicLimits` (the defaults of :mod:`petrikit.limits`).
    sym : SymbolicNet, optional
        An encoding already built for ``net``.

    Returns
    -------
    SymbolicReachability
        Complete, or stopped by a limit with the reached part and the reason.

    Raises
    ------
    SymbolicError
        If a place has no structural bound.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> from petrikit.symbolic.answers import count_states
    >>> space = reachable_set(carry_feedback())
    >>> space.status.value, count_states(space)
    ('complete', 26)
    """
    limits = limits or SymbolicLimits()
    started = time.perf_counter()
    sym = sym or symbolic_net(net, limits.max_seconds)
    budget = Budget.start(sym, limits, limits.max_seconds - (time.perf_counter() - started))
    holder = [sym.marking(net.initial_marking)]
    status, reason, sweeps = SymbolicStatus.COMPLETE, "", 0
    try:
        sym.relations  # noqa: B018  (built inside the budget: a huge net can exceed it)
        budget.check()
        _, sweeps = chaining_fixpoint(sym, holder[0], budget, holder=holder)
    except LimitReached as limit:
        status, reason = limit.status, limit.reason
    return SymbolicReachability(sym, holder[0], status, reason, sweeps,
                                time.perf_counter() - started, budget.peak_nodes)
