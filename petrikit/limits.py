"""The default limits of every long petrikit computation, and how internal budgets derive.

One set of defaults, defined here and nowhere else: the library's
:class:`~petrikit.analysis.reachability.ExplorationLimits` and the ``petrikit`` command's
``--max-states``, ``--max-memory`` and ``--max-seconds`` options both take them.

A run is given one wall-clock budget, ``max_seconds``. The analyses that a run performs
besides the explicit exploration get a fixed *share* of it, never a number of seconds of
their own, so that ``--max-seconds 60`` makes every step ten times shorter than the
default 600 s:

=====================================  ========  ===========================
step                                   share     at the default 600 s
=====================================  ========  ===========================
Karp-Miller coverability (``verify``)  1/20      30 s (and as much again for
                                                 its pumping witnesses)
semiflows / invariants (``verify``)    1/10      60 s
LP place bounds (MCC ``OneSafe``)      1/10      60 s
distance-guided walk, per formula      1/30      20 s
minimal siphons (Commoner's theorem)   1/20      30 s
=====================================  ========  ===========================
"""

from __future__ import annotations

DEFAULT_MAX_STATES = 50_000_000
"""Largest number of markings an exploration stores."""

DEFAULT_MAX_MEMORY_MIB = 6144
"""Memory for the state store, hash table and edges [MiB]."""

DEFAULT_MAX_BYTES = DEFAULT_MAX_MEMORY_MIB * 2**20
""":data:`DEFAULT_MAX_MEMORY_MIB` in bytes."""

DEFAULT_MAX_SECONDS = 600.0
"""Wall-clock budget of one run [s]."""

COVERABILITY_SHARE = 1 / 20
"""Share of ``max_seconds`` for the coverability tree, and again for its witnesses."""

INVARIANTS_SHARE = 1 / 10
"""Share of ``max_seconds`` for the P- and T-semiflows."""

LP_BOUNDS_SHARE = 1 / 10
"""Share of ``max_seconds`` for the per-place LP bounds."""

UNBOUNDED_PREFIX_SHARE = 1 / 5000
"""Share of ``max_states`` explored of an unbounded net's infinite graph (10,000 states at
the default), for its nearest deadlock, its fired transitions and ``verify --dot``."""

DIRECTED_WALK_SHARE = 1 / 30
"""Share of ``max_seconds`` for the distance-guided witness search, per undecided formula."""

SIPHONS_SHARE = 1 / 20
"""Share of ``max_seconds`` for the minimal-siphon enumeration of Commoner's theorem."""


MAX_TOKENS = 2**62
"""Largest arc weight or initial token count a net accepts [tokens].

A larger value is refused where the net is made (:class:`~petrikit.net.PetriNet`, the PNML
reader), with the place or arc named. Reachable markings may grow past it: each analysis
says what it does there (docs/petrikit.md, "Large numbers").
"""

LP_MAX_MAGNITUDE = 10**6
"""Largest arc weight, initial token count or formula constant that the floating-point
solvers (structural LP, LP place bounds, state equation) are trusted with [tokens].

HiGHS works in doubles with tolerances of 1e-6 to 1e-9; below this magnitude they stay under
one token. Past it those analyses return their ``unknown`` status with a message that says
so, and the exact procedures (exploration, coverability in Python integers, Farkas
semiflows) decide alone.
"""


def share_of(max_seconds: float, share: float) -> float:
    """The budget of one internal step: ``share * max_seconds``.

    Parameters
    ----------
    max_seconds : float
        The run's wall-clock budget [s].
    share : float
        One of the ``*_SHARE`` constants of this module.

    Returns
    -------
    float
        The step's budget [s].

    Examples
    --------
    >>> share_of(DEFAULT_MAX_SECONDS, COVERABILITY_SHARE)
    30.0
    """
    return max_seconds * share
