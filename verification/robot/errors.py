"""The exception tree of :mod:`verification.robot`, rooted in :class:`RobotError`."""

from __future__ import annotations

from verification.errors import VerificationError


class RobotError(VerificationError):
    """Root of every error raised by :mod:`verification.robot`."""


class ParameterError(RobotError, ValueError):
    """A parameter file or a model parameter is missing, malformed or physically invalid."""


class ShapeError(RobotError, ValueError):
    """An array argument has the wrong shape (the message names the argument and both shapes)."""


class UnreachablePoseError(RobotError, ValueError):
    """An inverse-kinematics target lies outside the workspace of the requested configuration."""


class SingularConfigurationError(RobotError, ValueError):
    """A quantity is undefined at the given configuration (the Jacobian is singular)."""
