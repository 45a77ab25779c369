"""What every MCC examination shares: one net's analyses, computed at most once, and the
answer line they produce.

:mod:`petrikit.mcc.examinations` (the global properties) and
:mod:`petrikit.mcc.formula_answers` (the formula examinations) both build on this module,
and neither imports the other's internals.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from petrikit.analysis.bounds import StateSpaceBounds, state_space_bounds
from petrikit.analysis.liveness import LivenessResult, liveness
from petrikit.analysis.properties import Evidence
from petrikit.analysis.reachability import (
    ExplorationLimits,
    Progress,
    ReachabilityGraph,
    explore,
)
from petrikit.analysis.simulation import WalkSample
from petrikit.analysis.structural import LPBoundsResult
from petrikit.errors import PetriKitError
from petrikit.limits import DIRECTED_WALK_SHARE, share_of
from petrikit.net import PetriNet

if TYPE_CHECKING:
    from petrikit.symbolic.engine import EngineChoice


class ExaminationError(PetriKitError, ValueError):
    """An unknown examination or a missing examination file."""


@dataclass(frozen=True)
class Answer:
    """One answer line of an examination.

    Attributes
    ----------
    examination : str
    key : str
        The formula id, the examination name for global properties, or the StateSpace
        figure (``STATES``, ``TRANSITIONS``, ``MAX_TOKEN_IN_PLACE``,
        ``MAX_TOKEN_PER_MARKING``).
    value : bool, int or None
        None when the limits did not allow a decision.
    techniques : tuple of str
        How the answer was obtained.
    reason : str
        Why there is no value, where one is known (an unreadable formula); else empty.
    competes : bool
        False for an examination petrikit does not take part in (LTL, CTL): its line is the
        contest's ``DO_NOT_COMPETE``.
    """

    examination: str
    key: str
    value: bool | int | None
    techniques: tuple[str, ...] = ()
    reason: str = ""
    competes: bool = True

    def line(self) -> str:
        """The answer in the contest's output format.

        Returns
        -------
        str
            ``FORMULA <key> TRUE TECHNIQUES ...``, ``STATE_SPACE <key> <n> TECHNIQUES ...``
            or ``... CANNOT_COMPUTE``.
        """
        techniques = " ".join(self.techniques)
        if not self.competes:
            return "DO_NOT_COMPETE"
        if self.examination == "StateSpace":
            if self.value is None:
                return f"STATE_SPACE {self.key} CANNOT_COMPUTE"
            return f"STATE_SPACE {self.key} {self.value} TECHNIQUES {techniques}"
        if self.value is None:
            return f"FORMULA {self.key} CANNOT_COMPUTE"
        if isinstance(self.value, bool):
            word = "TRUE" if self.value else "FALSE"
        else:
            word = str(int(self.value))
        return f"FORMULA {self.key} {word} TECHNIQUES {techniques}"

    def to_dict(self) -> dict[str, Any]:
        """The answer as JSON-ready data (``petrikit mcc --json`` prints a list of these).

        Returns
        -------
        dict
            ``examination``, ``key``, ``value`` (true, false, an integer, or null where the
            contest line says CANNOT_COMPUTE or DO_NOT_COMPETE), ``techniques`` (a list of
            str), ``reason`` (why there is no value, or null) and ``competes``.
        """
        return {"examination": self.examination, "key": self.key, "value": self.value,
                "techniques": list(self.techniques), "reason": self.reason or None,
                "competes": self.competes}


@dataclass
class ModelContext:
    """One net and the analyses shared by all its examinations, computed at most once."""

    net: PetriNet
    model_dir: Path | None = None
    limits: ExplorationLimits = field(default_factory=ExplorationLimits)
    progress: Callable[[Progress], None] | None = None
    walk_count: int = 400
    walk_depth: int = 2000
    # Shared by every formula evaluated on ``graph.markings`` (see formula.evaluate).
    formula_cache: dict[Any, np.ndarray] = field(default_factory=dict)
    engine: str = "explicit"
    """``explicit``, ``symbolic`` or ``auto`` (:mod:`petrikit.symbolic.engine`)."""
    # The symbolic engine's formula BDDs, built once per set.
    symbolic_cache: dict[str, Any] = field(default_factory=dict)

    @cached_property
    def engine_choice(self) -> EngineChoice:
        """The engine that answers, with the symbolic set when it is symbolic.

        Returns
        -------
        EngineChoice
        """
        from petrikit.symbolic.engine import choose_engine  # CUDD loads only when asked

        return choose_engine(self.net, self.engine, self.limits, keep_complete_probe=True)

    @property
    def uses_symbolic(self) -> bool:
        """Whether the symbolic engine answers (``engine_choice`` says why)."""
        return self.engine_choice.engine == "symbolic"

    @property
    def directed_seconds(self) -> float:
        """Budget of the distance-guided search, per undecided formula [s]."""
        return share_of(self.limits.max_seconds, DIRECTED_WALK_SHARE)

    @cached_property
    def graph(self) -> ReachabilityGraph:
        """The reachability graph, complete or stopped by the limits.

        Returns
        -------
        ReachabilityGraph
        """
        return explore(self.net, self.limits, self.progress)

    @cached_property
    def bounds(self) -> StateSpaceBounds:
        """Token maxima over the explored markings.

        Returns
        -------
        StateSpaceBounds
        """
        return state_space_bounds(self.graph)

    @cached_property
    def liveness(self) -> LivenessResult:
        """Liveness verdicts of the explored graph.

        Returns
        -------
        LivenessResult
        """
        return liveness(self.graph)

    @cached_property
    def evidence(self) -> Evidence:
        """The exploration as evidence for the shared decision procedures.

        Returns
        -------
        Evidence
        """
        return Evidence(self.net, self.graph, self.limits, None, self.walk_count,
                        self.walk_depth)

    @property
    def walks(self) -> WalkSample:
        """Random and deadlock-directed walks, for witnesses beyond the explored part.

        Returns
        -------
        WalkSample
        """
        return self.evidence.walks

    @cached_property
    def walks_reach_deadlock(self) -> bool:
        """Whether some random walk ended in a dead marking (shared by two examinations).

        Returns
        -------
        bool
        """
        return bool(len(self.walks.dead_rows()))

    @property
    def complete(self) -> bool:
        """Whether the explicit state space is complete."""
        return self.graph.is_complete

    def samples(self) -> list[np.ndarray]:
        """Marking sets known to be reachable: the explored part, then the walks.

        Returns
        -------
        list of np.ndarray, each of shape (n, n_places)
        """
        found = [self.graph.markings]
        if not self.complete:
            found.append(self.walks.markings)
        return found

    @property
    def lp_bounds(self) -> LPBoundsResult:
        """Per-place upper bounds from the state-equation LP, within a share of the limits.

        Returns
        -------
        LPBoundsResult
            Its status says whether every place was bounded in time.
        """
        return self.evidence.lp_bounds


EXPLICIT = ("EXPLICIT",)
PARTIAL = ("EXPLICIT_PARTIAL", "RANDOM_WALK")


