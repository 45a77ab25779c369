"""The one error style of every ``eventplan`` subcommand.

A user's mistake (bad input, a limit broken, a file that cannot be written) ends in one line
``error: <what, where, which rule>`` on stderr and exit code 1; bad usage is click's exit 2;
a genuine bug stays a traceback, so it is never mistaken for an input error.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any, NoReturn

import click

from petrikit.errors import PetriKitError
from trajgen.errors import TrajgenError
from verification.errors import VerificationError

__all__ = ["EXIT_INPUT_ERROR", "InputError", "fail", "fail_cleanly"]

EXIT_INPUT_ERROR = 1


class InputError(Exception):
    """An error in what the user gave the application (a file, an option's value)."""


# The packages' roots: everything they raise on purpose is an answer for the user.
USER_ERRORS: tuple[type[BaseException], ...] = (InputError, PetriKitError, TrajgenError,
                                                VerificationError)


def fail(message: str) -> NoReturn:
    """Print ``error: message`` on stderr and exit with code 1.

    Parameters
    ----------
    message : str
        One line: what is wrong, where, and which rule it breaks.
    """
    click.echo(f"error: {message}", err=True)
    sys.exit(EXIT_INPUT_ERROR)


def fail_cleanly(command: Callable[..., Any]) -> Callable[..., Any]:
    """Turn the errors a user can cause into one line on stderr and exit code 1.

    Put it under the click decorators (``@click.command`` ... ``@fail_cleanly``).

    Parameters
    ----------
    command : callable
        A click command's function.

    Returns
    -------
    callable
        The same function, which ends in :func:`fail` on an :class:`InputError`, a
        package's own error (``PetriKitError``, ``TrajgenError``,
        ``VerificationError``), an ``OSError`` or
        ``MemoryError``; any other exception (a bug) stays a traceback.
    """

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except USER_ERRORS as err:
            fail(str(err))
        except OSError as err:
            where = f"{err.filename}: " if err.filename else ""
            fail(f"{where}{err.strerror or err}")
        except MemoryError:
            fail("out of memory")

    return wrapper
