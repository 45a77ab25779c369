"""The task model's one error: what is wrong, and where in the task file."""

from __future__ import annotations

from eventplan.cli_support import InputError

__all__ = ["TaskError"]


class TaskError(InputError, ValueError):
    """A task file that breaks a rule: the message names the file, the key and the rule."""
