"""The exception tree of :mod:`verification.sim`, rooted in :class:`SimError`."""

from __future__ import annotations

from verification.errors import VerificationError


class SimError(VerificationError):
    """Root of every error raised by :mod:`verification.sim`."""


class SimConfigError(SimError, ValueError):
    """A world or scenario setting is invalid (the message names it, its value and the rule)."""


class SimStateError(SimError, RuntimeError):
    """An operation is not possible in the world's current state (e.g. grasp out of reach)."""
