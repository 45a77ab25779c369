"""The root of the verification package's exception tree.

Each subpackage (``robot``, ``sim``, ``stability``) roots its own errors here, so a caller can
catch every deliberate error of the package with one ``except VerificationError``.
"""

from __future__ import annotations


class VerificationError(Exception):
    """Root of every error the verification package raises on purpose."""


class ToolError(VerificationError, RuntimeError):
    """An external tool a check runs (``spin``, ``gcc``, ...) is missing, failed, or ran past
    its time limit; the message names the tool and, when it is missing, how to install it."""


class CheckInputError(VerificationError, ValueError):
    """What a code check was handed is unusable: a missing source file, a time limit that is
    not a positive number; the message names the input and the rule broken."""
