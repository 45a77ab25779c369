"""The ``compile`` gate (issue 10 §2): the generated C under the strict flags, gcc's static
analyzer and cppcheck, with zero findings.

Three tools, each run on every source file:

- ``gcc`` with :data:`codegen.build.C_FLAGS` (``-Werror``: every warning is a finding);
- ``gcc -fanalyzer`` (only the analyzer's own ``-Wanalyzer-*`` diagnostics are counted
  there, so a plain warning is not counted twice);
- ``cppcheck --enable=warning,style,portability``, without ``--inline-suppr``: a
  suppression comment in the generated code has no effect.

A tool that exits non-zero without a diagnostic the parser recognises still counts one
finding (its last lines): a failure is never read as a pass.
"""

from __future__ import annotations

import re
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from codegen.build import C_FLAGS
from verification.codecheck._run import check_limit, existing_files, require_tool, run_tool
from verification.errors import CheckInputError

__all__ = ["ANALYZER_FLAGS", "CPPCHECK_FLAGS", "TOOLS", "CompileResult", "ToolFindings",
           "compile_check"]

#: The gate's tools, in the order they run.
TOOLS = ("gcc", "gcc -fanalyzer", "cppcheck")

#: The static analyzer's run: the dialect of C_FLAGS, the analyzer, plain diagnostics.
ANALYZER_FLAGS = ("-std=c99", "-O2", "-fanalyzer", "-fdiagnostics-plain-output")
#: cppcheck's checks; ``--inline-suppr`` is deliberately absent.
CPPCHECK_FLAGS = ("--enable=warning,style,portability", "--error-exitcode=1", "--std=c99",
                  "--language=c", "--quiet",
                  "--template={file}:{line}:{column}: {severity}: {message} [{id}]")
_CHECK = "compile"
# file:line:col: severity: message
_DIAGNOSTIC = re.compile(r"^(?P<where>[^:\n]+:\d+:\d+): (?P<severity>warning|error|style|"
                         r"performance|portability|information): (?P<message>.*)$",
                         re.MULTILINE)


@dataclass(frozen=True)
class ToolFindings:
    """What one tool said about the sources.

    Attributes
    ----------
    tool : str
        ``"gcc"``, ``"gcc -fanalyzer"`` or ``"cppcheck"``.
    findings : tuple of str
        One line per finding, ``file:line:col: severity: message``.
    seconds : float
        Wall time of its runs [s].
    """

    tool: str
    findings: tuple[str, ...]
    seconds: float

    @property
    def count(self) -> int:
        """Number of findings."""
        return len(self.findings)


@dataclass(frozen=True)
class CompileResult:
    """The verdict of the ``compile`` gate.

    Attributes
    ----------
    passed : bool
        True when no tool has a finding.
    sources : tuple of str
        The files checked.
    tools : tuple of ToolFindings
        gcc with the strict flags, gcc's analyzer, cppcheck, in that order.
    seconds : float
        Wall time of the whole gate [s].
    """

    passed: bool
    sources: tuple[str, ...]
    tools: tuple[ToolFindings, ...]
    seconds: float

    @property
    def counts(self) -> dict[str, int]:
        """Findings per tool."""
        return {t.tool: t.count for t in self.tools}

    @property
    def findings_text(self) -> str:
        """Every finding, one per line, prefixed by its tool."""
        return "\n".join(f"[{t.tool}] {line}" for t in self.tools for line in t.findings)

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready values.

        Returns
        -------
        dict
            ``passed``, ``sources``, ``counts``, ``findings`` (per tool) and ``seconds``.
        """
        return {"passed": self.passed, "sources": list(self.sources), "counts": self.counts,
                "findings": {t.tool: list(t.findings) for t in self.tools},
                "seconds": {t.tool: round(t.seconds, 3) for t in self.tools}
                | {"total": round(self.seconds, 3)}}


def _diagnostics(output: str, only: str | None = None) -> list[str]:
    found = [f"{m['where']}: {m['severity']}: {m['message']}"
             for m in _DIAGNOSTIC.finditer(output)]
    return [line for line in found if only is None or only in line]


def _failure(tool: str, source: Path, returncode: int, output: str) -> str:
    tail = " | ".join(output.strip().splitlines()[-3:]) or "no output"
    return f"{source}: error: {tool} exited with status {returncode}: {tail}"


def _run_gcc(gcc: str, flags: Sequence[str], sources: tuple[Path, ...], include: list[str],
             folder: Path, timeout_s: float, only: str | None, tool: str) -> ToolFindings:
    findings: list[str] = []
    seconds = 0.0
    for k, source in enumerate(sources):
        run = run_tool([gcc, *flags, *include, "-c", str(source), "-o", str(folder / f"{k}.o")],
                       check=_CHECK, timeout_s=timeout_s, cwd=folder)
        seconds += run.seconds
        found = _diagnostics(run.stderr, only)
        if run.returncode != 0 and not found:
            found = [_failure(tool, source, run.returncode, run.stderr)]
        findings += found
    return ToolFindings(tool, tuple(findings), seconds)


def compile_check(sources: Sequence[Path | str], include_dirs: Sequence[Path | str] = (), *,
                  timeout_s: float = 60.0, tools: Sequence[str] = TOOLS) -> CompileResult:
    """Run the three tools of the ``compile`` gate on C sources.

    Parameters
    ----------
    sources : sequence of Path or str
        The ``.c`` files (each compiled on its own, as a translation unit).
    include_dirs : sequence of Path or str
        Folders searched for their headers (``-I``); by default the sources' folders.
    timeout_s : float
        Wall-time limit of each tool run [s].
    tools : sequence of str
        Which of :data:`TOOLS` (all by default; the mutants check runs the strict gcc as
        the mutant's build, and the two analyzers here).

    Returns
    -------
    CompileResult
        Passed when no tool run has a finding; ``tools`` holds the ones run.

    Raises
    ------
    ToolError
        gcc or cppcheck is missing (the message names the apt-get command), or a run went
        past ``timeout_s``.
    CheckInputError
        A source is missing, ``timeout_s`` is not a positive number, or a tool is not one
        of :data:`TOOLS`.
    """
    limit = check_limit("timeout_s", timeout_s)
    unknown = [t for t in tools if t not in TOOLS]
    if unknown or not tools:
        raise CheckInputError(f"tools {list(tools)}: each should be one of {', '.join(TOOLS)}")
    files = existing_files("C source", sources)
    gcc = require_tool("gcc", _CHECK)
    cppcheck = require_tool("cppcheck", _CHECK) if "cppcheck" in tools else ""
    folders = [Path(d).resolve() for d in include_dirs] or sorted({f.parent for f in files})
    include = [f"-I{d}" for d in folders]
    ran: list[ToolFindings] = []
    with tempfile.TemporaryDirectory(prefix="compile_check_") as tmp:
        folder = Path(tmp)
        if "gcc" in tools:
            ran.append(_run_gcc(gcc, C_FLAGS, files, include, folder, limit, None, "gcc"))
        if "gcc -fanalyzer" in tools:
            ran.append(_run_gcc(gcc, ANALYZER_FLAGS, files, include, folder, limit,
                                "[-Wanalyzer-", "gcc -fanalyzer"))
        if "cppcheck" in tools:
            run = run_tool([cppcheck, *CPPCHECK_FLAGS, *include, *map(str, files)],
                           check=_CHECK, timeout_s=limit, cwd=folder)
            found = _diagnostics(run.stdout + run.stderr)
            if run.returncode != 0 and not found:
                found = [_failure("cppcheck", files[0], run.returncode,
                                  run.stdout + run.stderr)]
            ran.append(ToolFindings("cppcheck", tuple(found), run.seconds))
    return CompileResult(passed=all(t.count == 0 for t in ran),
                         sources=tuple(map(str, files)), tools=tuple(ran),
                         seconds=sum(t.seconds for t in ran))
