"""PyBullet, imported without its build banner (issue 13 §4: nothing but a command's output).

``import pybullet`` prints ``pybullet build time: ...`` from C, past Python's ``sys.stderr``;
the one way to keep it off a command's output is to point the process's file descriptors
1 and 2 at ``/dev/null`` while the extension loads. Every module of ``verification.sim``
imports PyBullet from here, so that happens once, in one place.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from types import ModuleType


def _flush_c_stdio() -> None:
    # not on POSIX: there is no C runtime to flush
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).fflush(None)


def _import_quietly() -> ModuleType:
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    for stream in (sys.stdout, sys.stderr):
        if stream is not None:
            stream.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # a descriptor is closed: nothing to protect
        import pybullet

        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        import pybullet
    finally:
        _flush_c_stdio()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)
    return pybullet


pybullet = _import_quietly()

__all__ = ["pybullet"]
