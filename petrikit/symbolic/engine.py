"""Which engine answers: explicit while the state space fits the limits, symbolic beyond.

``--engine explicit`` and ``--engine symbolic`` force one. ``auto`` takes the explicit
engine at once when the product of the structural place bounds (``prod(bound + 1)``, an
upper bound on the state count) fits the limits, without loading CUDD; otherwise it builds
the symbolic set within a share of the time budget (:data:`AUTO_PROBE_SHARE`), and its
exact state count is the estimate: when the explicit store would need more states than
``max_states`` or more bytes than ``max_bytes``, the symbolic set (already complete)
answers; otherwise, or when the probe did not finish, the explicit engine does, as before
(docs/symbolic.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from petrikit.analysis.reachability import ExplorationLimits
from petrikit.limits import INVARIANTS_SHARE, MAX_TOKENS, share_of
from petrikit.net import PetriNet
from petrikit.symbolic import ENGINES
from petrikit.symbolic.encoding import SymbolicError, place_bounds

if TYPE_CHECKING:
    from petrikit.symbolic.image import SymbolicLimits, SymbolicReachability

__all__ = ["ENGINES", "EngineChoice", "choose_engine", "explicit_bytes", "symbolic_limits"]

AUTO_PROBE_SHARE = 1 / 10
"""Share of ``max_seconds`` the ``auto`` engine gives the symbolic set before it decides."""

EXPLICIT_BYTES_PER_STATE = 80
"""Bytes per state of the explicit store besides the marking row: parent index, hash table
at a load of at most 1/4, and growth by doubling (an estimate, on the safe side)."""


@dataclass(frozen=True)
class EngineChoice:
    """The engine that answers and, for the symbolic one, its set.

    Attributes
    ----------
    engine : str
        ``"explicit"`` or ``"symbolic"``.
    space : SymbolicReachability or None
        The symbolic set (complete or stopped by a limit) when ``engine`` is symbolic; None
        where the net could not be encoded (``reason`` says why) or the engine is explicit.
    reason : str
        Why this engine (auto), or why the symbolic engine has no set.
    """

    engine: str
    space: SymbolicReachability | None
    reason: str = ""


def symbolic_limits(limits: ExplorationLimits, share: float = 1.0) -> SymbolicLimits:
    """The symbolic limits of a run: the same seconds (times ``share``) and bytes.

    Parameters
    ----------
    limits : ExplorationLimits
    share : float

    Returns
    -------
    SymbolicLimits
    """
    from petrikit.symbolic.image import SymbolicLimits

    return SymbolicLimits(max_seconds=share_of(limits.max_seconds, share),
                          max_bytes=limits.max_bytes)


def explicit_bytes(net: PetriNet, states: int, max_tokens: int) -> int:
    """Estimated bytes of the explicit store for ``states`` markings.

    Parameters
    ----------
    net : PetriNet
    states : int
    max_tokens : int
        Largest token count of a place, which sets the store's integer width [tokens]; past
        :data:`petrikit.limits.MAX_TOKENS` the explicit engine stops (``token_limit``), and
        the estimate is that of its widest store.

    Returns
    -------
    int
    """
    itemsize = next((size for size, top in ((1, 2**8), (2, 2**16), (4, 2**32))
                     if max_tokens < top), 8)
    row = -(-net.n_places * itemsize // 8) * 8
    return states * (row + EXPLICIT_BYTES_PER_STATE)


def choose_engine(net: PetriNet, engine: str, limits: ExplorationLimits,
                  keep_complete_probe: bool = False) -> EngineChoice:
    """Pick the engine for ``net``, building the symbolic set when it is needed.

    Parameters
    ----------
    net : PetriNet
    engine : str
        One of :data:`ENGINES`.
    limits : ExplorationLimits
        The run's limits.
    keep_complete_probe : bool
        With ``auto``: when the probe built the whole reachable set, answer from it even if
        the explicit engine would fit (``petrikit mcc`` answers every examination from the
        set, so exploring again only costs time: SwimmingPool-PT-03's set takes about half
        its explicit exploration). ``verify`` keeps the explicit graph, which its queries'
        traces and ``--dot`` read.

    Returns
    -------
    EngineChoice

    Raises
    ------
    ValueError
        For an engine not in :data:`ENGINES`.

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> choose_engine(carry_feedback(), "auto", ExplorationLimits()).engine
    'explicit'
    """
    if engine not in ENGINES:
        raise ValueError(f"engine '{engine}' is not one of {', '.join(ENGINES)}")
    if engine == "explicit":
        return EngineChoice("explicit", None, "asked for")
    if engine == "symbolic":
        from petrikit.symbolic.image import reachable_set  # CUDD: only from here on

        try:
            return EngineChoice("symbolic", reachable_set(net, symbolic_limits(limits)),
                                "asked for")
        except SymbolicError as err:
            return EngineChoice("symbolic", None, str(err))
    bounds, _, _ = place_bounds(net, share_of(limits.max_seconds, INVARIANTS_SHARE))
    known = [int(b) for b in bounds if b is not None]
    if len(known) == len(bounds):
        most = math.prod(b + 1 for b in known)
        if (most <= limits.max_states
                and explicit_bytes(net, most, max(known, default=0)) <= limits.max_bytes):
            return EngineChoice("explicit", None,
                                f"at most {most} states by the structural bounds")
    from petrikit.symbolic.answers import count_states
    from petrikit.symbolic.decisions import max_token_in_place
    from petrikit.symbolic.image import reachable_set

    try:
        probe = reachable_set(net, symbolic_limits(limits, AUTO_PROBE_SHARE))
    except SymbolicError as err:
        return EngineChoice("explicit", None, f"not symbolic: {err}")
    if not probe.is_complete:  # no estimate: the explicit engine, as before
        return EngineChoice("explicit", None,
                            f"the symbolic probe did not finish ({probe.reason})")
    states = count_states(probe)
    top = max_token_in_place(probe)
    if top > MAX_TOKENS:
        return EngineChoice("symbolic", probe,
                            f"a place reaches {top} tokens, past the explicit store's "
                            f"{MAX_TOKENS} (petrikit.limits.MAX_TOKENS)")
    need = explicit_bytes(net, states, top)
    if states > limits.max_states or need > limits.max_bytes:
        return EngineChoice("symbolic", probe,
                            f"{states} states (about {need} bytes explicitly) exceed the "
                            f"explicit limits ({limits.max_states} states, "
                            f"{limits.max_bytes} bytes)")
    if keep_complete_probe:
        return EngineChoice("symbolic", probe,
                            f"{states} states fit the explicit limits, but the symbolic set "
                            "is already complete")
    return EngineChoice("explicit", None, f"{states} states fit the explicit limits")
