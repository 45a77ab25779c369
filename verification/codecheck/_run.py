"""What the compile, Eva and WP checks share: finding a tool, running it under a time limit,
and checking the files handed to a check.

A missing tool is a :class:`~verification.errors.ToolError` that names the tool and the
Debian package that provides it (issue 10 §4); a tool that runs past its limit is one too.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from verification.errors import CheckInputError, ToolError

#: The Debian package of every tool these checks run.
DEBIAN_PACKAGES = {"gcc": "gcc", "cppcheck": "cppcheck", "frama-c": "frama-c-base",
                   "why3": "why3", "cvc4": "cvc4", "z3": "z3"}


@dataclass(frozen=True)
class ToolRun:
    """One finished run of an external tool.

    Attributes
    ----------
    command : tuple of str
        The command line.
    returncode : int
        Its exit status.
    stdout, stderr : str
        What it printed.
    seconds : float
        Wall time [s].
    """

    command: tuple[str, ...]
    returncode: int
    stdout: str
    stderr: str
    seconds: float


def require_tool(name: str, check: str) -> str:
    """The path of a tool on ``PATH``.

    Parameters
    ----------
    name : str
        The executable (a key of :data:`DEBIAN_PACKAGES`).
    check : str
        The check that needs it (named in the message).

    Returns
    -------
    str
        Its absolute path.

    Raises
    ------
    ToolError
        It is not on ``PATH``; the message names it and the ``apt-get`` command.
    """
    path = shutil.which(name)
    if path is None:
        package = DEBIAN_PACKAGES.get(name, name)
        raise ToolError(f"{name}: not found on PATH; the {check} check needs it "
                        f"(install it with `apt-get install -y {package}`)")
    return path


def run_tool(command: Sequence[str], *, check: str, timeout_s: float, cwd: Path | None = None,
             env: Mapping[str, str] | None = None) -> ToolRun:
    """Run a tool to completion within a time limit; a non-zero exit is the caller's to judge.

    Parameters
    ----------
    command : sequence of str
        The command line (its first element, the tool, already found by :func:`require_tool`).
    check : str
        The check running it (named in the message).
    timeout_s : float
        Wall-time limit [s].
    cwd : Path, optional
        Working directory.
    env : mapping, optional
        Variables added to the environment.

    Returns
    -------
    ToolRun
        Its exit status and output.

    Raises
    ------
    ToolError
        It ran past ``timeout_s``.
    """
    started = time.perf_counter()
    try:
        done = subprocess.run(list(command), cwd=cwd, capture_output=True, text=True,
                              timeout=timeout_s, check=False,
                              env=None if env is None else {**os.environ, **env})
    except subprocess.TimeoutExpired:
        raise ToolError(f"{Path(command[0]).name} ran past the {check} check's time limit of "
                        f"{timeout_s:g} s") from None
    return ToolRun(tuple(command), done.returncode, done.stdout, done.stderr,
                   time.perf_counter() - started)


def check_limit(name: str, value: float) -> float:
    """A time limit as a float, if it is finite and positive.

    Parameters
    ----------
    name : str
        The parameter's name (named in the message).
    value : float
        Its value [s].

    Returns
    -------
    float
        The value.

    Raises
    ------
    CheckInputError
        It is not a finite positive number.
    """
    seconds = float(value)
    if not 0 < seconds < float("inf"):
        raise CheckInputError(f"{name} is {value!r}: it should be a finite number of seconds > 0")
    return seconds


def existing_files(what: str, paths: Sequence[Path | str]) -> tuple[Path, ...]:
    """The paths, each checked to be an existing file.

    Parameters
    ----------
    what : str
        What they are (named in the message), e.g. ``"C source"``.
    paths : sequence of Path or str
        The files.

    Returns
    -------
    tuple of Path
        The same files, absolute.

    Raises
    ------
    CheckInputError
        One is missing or is not a file, or there is none.
    """
    if not paths:
        raise CheckInputError(f"no {what} given: nothing to check")
    out = []
    for path in map(Path, paths):
        if not path.is_file():
            raise CheckInputError(f"{what} {path}: no such file")
        out.append(path.resolve())
    return tuple(out)
