"""The status enums of :mod:`verification.stability` results (``StrEnum``: JSON as the value)."""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Region", "RunStatus", "Stability", "StallStatus", "SyncStatus"]


class Stability(StrEnum):
    """A stability verdict: ``stable``, ``marginal`` (on the boundary) or ``unstable``."""

    STABLE = "stable"
    MARGINAL = "marginal"
    UNSTABLE = "unstable"


class Region(StrEnum):
    """What a Lyapunov certificate covers: ``global``, ``local`` or ``none``."""

    GLOBAL = "global"
    LOCAL = "local"
    NONE = "none"


class RunStatus(StrEnum):
    """How a sampled simulation ended: ``finished``, or ``diverged`` (stopped early)."""

    FINISHED = "finished"
    DIVERGED = "diverged"


class SyncStatus(StrEnum):
    """A synchronised run: ``resumed`` (every robot reached its goal) or ``unfinished``."""

    RESUMED = "resumed"
    UNFINISHED = "unfinished"


class StallStatus(StrEnum):
    """A blocked arm under eq. 5: force ``limited``, still ``growing``, or at a ``plateau``."""

    LIMITED = "limited"
    GROWING = "growing"
    PLATEAU = "plateau"
