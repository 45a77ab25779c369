"""The trajgen exception tree: one root, leaves subclassing builtins."""

from __future__ import annotations


class TrajgenError(Exception):
    """Root of every error trajgen raises on purpose."""


class LimitError(TrajgenError, ValueError):
    """A limit, a length or a regularisation parameter breaks its rule.

    The message names the quantity, its value and the rule broken, for example
    ``maximum acceleration a_max = -1.0 [m/s^2] should be a finite number larger than zero``.
    """


class PathError(TrajgenError, ValueError):
    """A path is degenerate (zero length) or does not match the profile it is given."""


class SyncError(TrajgenError, ValueError):
    """An action set or a progress vector for the common action reference is ill-formed."""


class OcpError(TrajgenError, RuntimeError):
    """The CasADi optimal-control check could not produce an answer.

    Parameters
    ----------
    message : str
        What failed.
    return_status : str
        Ipopt's return status (``"Infeasible_Problem_Detected"``, ...), or ``""``.
    """

    def __init__(self, message: str, return_status: str = "") -> None:
        self.return_status = return_status
        super().__init__(message if not return_status else f"{message} (ipopt: {return_status})")
