"""Building and loading the generated supervisor: the C through cffi (API mode), the Python
by import, both behind one small interface, and the bisimulation check against petrikit.

:func:`build_c` writes the header and the source, compiles them with :data:`C_FLAGS`
(warnings are errors) into a CPython extension and imports it; :func:`load_python` imports
the printed module. :func:`explore_generated` drives either one's ``fire`` from the initial
marking by breadth-first search: the reachability graph *of the generated code*, to be
compared with petrikit's graph of the net (issue 10 §2, ``bisimulation``).
"""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from codegen.errors import CodegenError

if TYPE_CHECKING:
    from codegen.c_printer import CSources

__all__ = ["C_FLAGS", "GeneratedGraph", "PrintedUnit", "Supervisor", "build_c", "build_unit",
           "explore_generated", "load_python", "write_unit"]

#: The flags issue 10 §1 names; -Werror turns every warning into a failed build.
C_FLAGS = ("-std=c99", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-Wconversion",
           "-Wshadow", "-pedantic", "-Werror")


class Supervisor(Protocol):
    """What both generated supervisors offer, over a marking the caller owns."""

    n_transitions: int

    def initial(self) -> Any:
        """A new marking, set to the initial one.

        Returns
        -------
        object
            The marking (a cffi struct pointer, or a list).
        """

    def fire(self, marking: Any, t: int) -> int:
        """Fire transition t in place.

        Parameters
        ----------
        marking : object
            A marking of this supervisor.
        t : int
            The transition's index.

        Returns
        -------
        int
            0 fired, 1 not enabled, 2 bad transition, 3 a count would pass 255.
        """

    def enabled(self, marking: Any, t: int) -> bool:
        """Whether transition t is enabled at a marking (False for a bad t).

        Parameters
        ----------
        marking : object
            A marking of this supervisor.
        t : int
            The transition's index.

        Returns
        -------
        bool
        """

    def marking(self, tokens: Any) -> Any:
        """A new marking with these counts.

        Parameters
        ----------
        tokens : sequence of int
            One count per place, each in [0, 255].

        Returns
        -------
        object
            The marking.
        """

    def tokens(self, marking: Any) -> tuple[int, ...]:
        """The marking's counts.

        Parameters
        ----------
        marking : object
            A marking of this supervisor.

        Returns
        -------
        tuple of int
            One count per place.
        """

    def copy(self, marking: Any) -> Any:
        """An independent copy of a marking.

        Parameters
        ----------
        marking : object
            A marking of this supervisor.

        Returns
        -------
        object
            The copy.
        """


@dataclass
class _CSupervisor:
    ffi: Any
    lib: Any
    prefix: str
    n_places: int
    n_transitions: int

    def initial(self) -> Any:
        m = self.ffi.new(f"{self.prefix}_marking *")
        getattr(self.lib, f"{self.prefix}_initial")(m)
        return m

    def fire(self, marking: Any, t: int) -> int:
        return int(getattr(self.lib, f"{self.prefix}_fire")(marking, t))

    def enabled(self, marking: Any, t: int) -> bool:
        return bool(getattr(self.lib, f"{self.prefix}_enabled")(marking, t))

    def marking(self, tokens: Any) -> Any:
        m = self.ffi.new(f"{self.prefix}_marking *")
        for p, count in enumerate(tokens):
            m.tokens[p] = int(count)
        return m

    def tokens(self, marking: Any) -> tuple[int, ...]:
        return tuple(int(marking.tokens[p]) for p in range(self.n_places))

    def copy(self, marking: Any) -> Any:
        m = self.ffi.new(f"{self.prefix}_marking *")
        self.ffi.memmove(m, marking, self.ffi.sizeof(f"{self.prefix}_marking"))
        return m


@dataclass
class _PySupervisor:
    module: Any
    n_transitions: int

    def initial(self) -> Any:
        return self.module.initial()

    def fire(self, marking: Any, t: int) -> int:
        return int(self.module.fire(marking, t))

    def enabled(self, marking: Any, t: int) -> bool:
        return bool(self.module.enabled(marking, t))

    def marking(self, tokens: Any) -> Any:
        return [int(count) for count in tokens]

    def tokens(self, marking: Any) -> tuple[int, ...]:
        return tuple(marking)

    def copy(self, marking: Any) -> Any:
        return list(marking)


class PrintedUnit(Protocol):
    """What :func:`build_unit` needs of a printed C unit (``CSources`` and the controller's)."""

    @property
    def prefix(self) -> str:
        """The identifier prefix; the source is written to ``<prefix>.c``."""

    @property
    def header_name(self) -> str:
        """The header's file name."""

    @property
    def header(self) -> str:
        """The header's text."""

    @property
    def source(self) -> str:
        """The source's text."""

    @property
    def cdef(self) -> str:
        """The declarations as cffi reads them."""


def write_unit(sources: PrintedUnit, folder: Path) -> Path:
    """Write a printed C unit's header and source into a folder (created if missing).

    Parameters
    ----------
    sources : PrintedUnit
        The printed unit.
    folder : Path

    Returns
    -------
    Path
        The source's path, ``<folder>/<prefix>.c``.
    """
    folder.mkdir(parents=True, exist_ok=True)
    (folder / sources.header_name).write_text(sources.header)
    source = folder / f"{sources.prefix}.c"
    source.write_text(sources.source)
    return source


def build_unit(sources: PrintedUnit, folder: Path, *, wrapper_source: str = "",
               wrapper_cdef: str = "", module: str | None = None) -> tuple[Any, Any]:
    """Write, compile (cffi API mode, :data:`C_FLAGS`) and load any printed C unit.

    Parameters
    ----------
    sources : PrintedUnit
        The printed header and source, their prefix and the cffi declarations.
    folder : Path
        Where the files and the built extension go (created if missing).
    wrapper_source, wrapper_cdef : str, optional
        Extra C compiled into cffi's wrapper (not under the strict flags) and its
        declarations: a benchmark's loop that calls the generated step in C.
    module : str, optional
        The extension's name (default ``_<prefix>_cffi``).

    Returns
    -------
    ffi, lib
        The extension's ``ffi`` and ``lib``.

    Raises
    ------
    CodegenError
        The compiler refused the code (the message holds its first lines).
    """
    import cffi
    from cffi import VerificationError

    source = write_unit(sources, folder)
    # The gate is on the generated code alone: it is compiled with the strict flags into an
    # object; cffi's own wrapper (which -Wconversion -pedantic would not pass) links it.
    obj = folder / f"{sources.prefix}.o"
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        raise CodegenError("no C compiler: install gcc (apt-get install gcc)")
    done = subprocess.run([compiler, *C_FLAGS, "-fPIC", "-c", str(source), "-o", str(obj)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        first = "\n".join(done.stderr.splitlines()[:8])
        raise CodegenError(f"the generated C does not build with {' '.join(C_FLAGS)}:\n{first}")
    ffi = cffi.FFI()
    ffi.cdef(sources.cdef + wrapper_cdef)
    module = module or f"_{sources.prefix}_cffi"
    ffi.set_source(module, f'#include "{sources.header_name}"\n{wrapper_source}',
                   include_dirs=[str(folder)], extra_objects=[str(obj)],
                   extra_compile_args=["-O2", "-ffp-contract=off"], libraries=["m"])
    try:
        library = ffi.compile(tmpdir=str(folder), verbose=False)
    except VerificationError as err:
        first = "\n".join(str(err).splitlines()[:6])
        raise CodegenError(f"the cffi wrapper does not build: {first}") from None
    spec = importlib.util.spec_from_file_location(module, library)
    if spec is None or spec.loader is None:
        raise CodegenError(f"cannot load the built extension {library}")
    extension = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(extension)
    return extension.ffi, extension.lib


def build_c(sources: CSources, folder: Path) -> Supervisor:
    """Write, compile (cffi API mode, :data:`C_FLAGS`) and load the generated supervisor.

    Parameters
    ----------
    sources : CSources
        The printed header and source.
    folder : Path
        Where the files and the built extension go (created if missing).

    Returns
    -------
    Supervisor
        The compiled supervisor.

    Raises
    ------
    CodegenError
        The compiler refused the code (the message holds its first lines).
    """
    ffi, lib = build_unit(sources, folder)
    return _CSupervisor(ffi, lib, sources.prefix, sources.n_places, sources.n_transitions)


def load_python(source: str, path: Path) -> Supervisor:
    """Write and import the generated Python module.

    Parameters
    ----------
    source : str
        The printed module.
    path : Path
        Its file (the folder is created if missing).

    Returns
    -------
    Supervisor
        The Python supervisor.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(source)
    name = f"_generated_{path.stem}_{abs(hash(str(path)))}"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return _PySupervisor(module, len(module.TRANSITIONS))


@dataclass(frozen=True)
class GeneratedGraph:
    """The reachability graph of generated code.

    Attributes
    ----------
    markings : tuple of tuple of int
        Every marking reached, in breadth-first order.
    edges : frozenset of (tuple, int, tuple)
        ``(marking, transition index, marking)`` for every firing that returned 0.
    complete : bool
        False when ``max_states`` stopped the search.
    """

    markings: tuple[tuple[int, ...], ...]
    edges: frozenset[tuple[tuple[int, ...], int, tuple[int, ...]]]
    complete: bool


def explore_generated(supervisor: Supervisor, max_states: int = 100_000) -> GeneratedGraph:
    """Drive the generated ``fire`` from the initial marking, breadth first.

    Parameters
    ----------
    supervisor : Supervisor
        A generated supervisor.
    max_states : int
        Where to stop.

    Returns
    -------
    GeneratedGraph
        Its markings and labelled edges.
    """
    start = supervisor.initial()
    seen = {supervisor.tokens(start): start}
    order = [supervisor.tokens(start)]
    queue = deque([start])
    edges = set()
    while queue:
        marking = queue.popleft()
        source = supervisor.tokens(marking)
        for t in range(supervisor.n_transitions):
            m = supervisor.copy(marking)
            if supervisor.fire(m, t) != 0:
                continue
            target = supervisor.tokens(m)
            edges.add((source, t, target))
            if target not in seen:
                if len(seen) >= max_states:
                    return GeneratedGraph(tuple(order), frozenset(edges), False)
                seen[target] = m
                order.append(target)
                queue.append(m)
    return GeneratedGraph(tuple(order), frozenset(edges), True)
