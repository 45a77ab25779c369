"""The ``wp`` gate (issue 10 §2): Frama-C WP proves the ACSL contracts of the generated
supervisor with the provers CVC4 and Z3 (through Why3), with run-time-error guards added
(``-wp-rte``); it passes when every goal is proved.

The contracts are printed by :mod:`codegen.c_printer`: ``fire`` changes the marking only
when the transition was enabled, one behaviour per transition keeps every P-invariant of
the net and the bound (1-safety for a 1-safe net), ``initial`` sets M0.

Why3 finds its provers through a configuration file. Each run owns one: ``why3 config
detect`` writes it into the run's folder and ``WHY3CONFIG`` points Frama-C at it, so the
check works on a machine where only the Debian packages were installed (no
``~/.why3.conf``), and a user's own configuration is neither needed nor changed.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from codegen.build import write_unit
from codegen.c_printer import CSources
from verification.codecheck._run import check_limit, existing_files, require_tool, run_tool
from verification.errors import CheckInputError, ToolError

__all__ = ["PROVERS", "WpGoal", "WpResult", "check_supervisor_wp", "run_wp", "why3_config"]

#: The provers of the gate (Alt-Ergo is not installable here: issue 10 §4).
PROVERS = ("cvc4", "z3")
_CHECK = "wp"
# Why3's name of each prover in its configuration file.
_WHY3_NAMES = {"cvc4": "CVC4", "z3": "Z3"}
_PROVED = re.compile(r"^\[wp\] Proved goals:\s+(\d+) / (\d+)", re.MULTILINE)


@dataclass(frozen=True)
class WpGoal:
    """One property WP made goals of (a loop invariant has two: established, preserved).

    Attributes
    ----------
    function : str
        The C function.
    name : str
        WP's name of the property (``ep_carry_feedback_fire_fires_t1_ensures_stays_bounded``).
    goals, proved : int
        Its goals, and how many were proved.
    """

    function: str
    name: str
    goals: int
    proved: int

    @property
    def is_proved(self) -> bool:
        """Whether every goal of the property was proved."""
        return self.proved == self.goals


@dataclass(frozen=True)
class WpResult:
    """The verdict of a WP run.

    Attributes
    ----------
    passed : bool
        At least one goal, and every goal proved.
    proved, total : int
        Goals proved, and goals in all (WP's "Proved goals: proved / total").
    properties : tuple of WpGoal
        Every property WP made goals of, with its counts.
    by_prover : dict of str to int
        Goals proved by each prover (``qed`` is WP's own simplifier).
    provers : tuple of str
        The provers asked.
    goal_timeout_s : float
        Each prover's time limit per goal [s].
    functions : tuple of str
        The functions proved; empty: all of them.
    sources : tuple of str
        The C files.
    seconds : float
        Wall time [s].
    """

    passed: bool
    proved: int
    total: int
    properties: tuple[WpGoal, ...]
    by_prover: dict[str, int]
    provers: tuple[str, ...]
    goal_timeout_s: float
    functions: tuple[str, ...]
    sources: tuple[str, ...]
    seconds: float

    @property
    def unproved(self) -> tuple[WpGoal, ...]:
        """The properties with a goal not proved."""
        return tuple(g for g in self.properties if not g.is_proved)

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready values.

        Returns
        -------
        dict
            Every field but the list of properties; the unproved ones as
            ``function: name (proved/goals)``.
        """
        return {"passed": self.passed, "proved": self.proved, "total": self.total,
                "unproved": [f"{g.function}: {g.name} ({g.proved}/{g.goals})"
                             for g in self.unproved],
                "by_prover": dict(self.by_prover), "provers": list(self.provers),
                "goal_timeout_s": self.goal_timeout_s, "functions": list(self.functions),
                "sources": list(self.sources), "seconds": round(self.seconds, 3)}


def why3_config(folder: Path, provers: Sequence[str] = PROVERS, *,
                timeout_s: float = 30.0) -> Path:
    """Write a Why3 configuration that knows the provers, by ``why3 config detect``.

    Parameters
    ----------
    folder : Path
        Where ``why3.conf`` goes (created if missing).
    provers : sequence of str
        The provers it must have found (``"cvc4"``, ``"z3"``).
    timeout_s : float
        Wall-time limit of the detection [s].

    Returns
    -------
    Path
        The configuration file (for ``WHY3CONFIG``).

    Raises
    ------
    ToolError
        why3 or a prover is missing (the message names the apt-get command), or the
        detection did not find a prover (a version Why3 does not support).
    """
    why3 = require_tool("why3", _CHECK)
    for prover in provers:
        require_tool(prover, _CHECK)
    folder.mkdir(parents=True, exist_ok=True)
    config = folder / "why3.conf"
    run = run_tool([why3, "config", "detect", "-C", str(config)], check=_CHECK,
                   timeout_s=check_limit("timeout_s", timeout_s), cwd=folder)
    text = config.read_text() if config.is_file() else ""
    found = set(re.findall(r'^name\s*=\s*"([^"]+)"', text, re.MULTILINE))
    for prover in provers:
        if _WHY3_NAMES.get(prover, prover) not in found:
            tail = " | ".join((run.stdout + run.stderr).strip().splitlines()[-3:])
            raise ToolError(f"why3 config detect found no {prover} usable by Why3 "
                            f"(found {sorted(found) or 'none'}): {tail}")
    return config


def _goals(report: Path) -> tuple[list[WpGoal], dict[str, int]]:
    data = json.loads(report.read_text())
    goals = [WpGoal(function, name, int(entry["wp:main"]["total"]),
                    int(entry["wp:main"].get("valid", 0)))
             for function, properties in data.get("wp:functions", {}).items()
             # "wp:section" repeats the function's totals
             for name, entry in properties.items()
             if not name.startswith("wp:") and "wp:main" in entry]
    by_prover = {prover: int(entry.get("valid", 0))
                 for prover, entry in data.get("wp:global", {}).items() if prover != "wp:main"}
    return goals, by_prover


def run_wp(sources: Sequence[Path | str], include_dirs: Sequence[Path | str] = (), *,
           provers: Sequence[str] = PROVERS, goal_timeout_s: float = 10.0,
           functions: Sequence[str] = (), timeout_s: float = 300.0,
           workdir: Path | None = None) -> WpResult:
    """Prove the ACSL contracts of C sources with WP (``-wp -wp-rte``).

    Parameters
    ----------
    sources : sequence of Path or str
        The C files.
    include_dirs : sequence of Path or str
        Folders searched for headers; by default the sources' folders.
    provers : sequence of str
        Why3 provers tried on each goal.
    goal_timeout_s : float
        Each prover's limit per goal [s] (``-wp-timeout``).
    functions : sequence of str
        Prove these functions only (``-wp-fct``); empty: every function. The result names
        them, so a partial proof is never read as the whole.
    timeout_s : float
        Wall-time limit of the whole run [s].
    workdir : Path, optional
        Where the Why3 configuration, WP's session and report go (kept); by default a
        temporary folder.

    Returns
    -------
    WpResult
        Passed when WP made goals and proved every one.

    Raises
    ------
    ToolError
        frama-c, why3 or a prover is missing (the message names the apt-get command), WP
        stopped with an error (a contract it cannot parse), or the run went past
        ``timeout_s``.
    CheckInputError
        A source is missing, a limit is not a positive number, or no prover is given.
    """
    limit = check_limit("timeout_s", timeout_s)
    per_goal = check_limit("goal_timeout_s", goal_timeout_s)
    if not provers:
        raise CheckInputError("provers is empty: WP needs at least one prover")
    files = existing_files("C source", sources)
    frama_c = require_tool("frama-c", _CHECK)
    folders = [Path(d).resolve() for d in include_dirs] or sorted({f.parent for f in files})
    cpp = " ".join(f"-I{d}" for d in folders)
    if any(c.isspace() for c in cpp):
        raise CheckInputError(f"include folder in {folders}: a path with white space cannot "
                              f"be passed to frama-c's preprocessor")
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="wp_") as tmp:
        folder = Path(workdir) if workdir is not None else Path(tmp)
        config = why3_config(folder, provers)
        report = folder / "wp-report.json"
        selection = ["-wp-fct", ",".join(functions)] if functions else []
        # One prover process per core; the gate is sized for two (issue 10 §2).
        par = max(2, os.cpu_count() or 2)
        run = run_tool([frama_c, "-wp", "-wp-rte", "-wp-prover", ",".join(provers),
                        "-wp-timeout", f"{per_goal:g}", "-wp-par", str(par),
                        "-wp-no-warn-memory-model", "-wp-session", str(folder / "wp-session"),
                        *selection, "-wp-report-json", str(report),
                        f"-cpp-extra-args={cpp}", *map(str, files)],
                       check=_CHECK, timeout_s=limit, cwd=folder,
                       env={"WHY3CONFIG": str(config)})
        output = run.stdout + run.stderr
        summary = _PROVED.search(output)
        if run.returncode != 0 or summary is None or not report.is_file():
            tail = " | ".join(output.strip().splitlines()[-4:]) or "no output"
            raise ToolError(f"frama-c -wp on {', '.join(f.name for f in files)} ended without "
                            f"a proof summary (exit {run.returncode}): {tail}")
        goals, by_prover = _goals(report)
    proved, total = int(summary.group(1)), int(summary.group(2))
    if sum(g.goals for g in goals) != total:
        raise ToolError(f"WP's report lists {sum(g.goals for g in goals)} goals but its "
                        f"summary says {total}: the report cannot be read")
    return WpResult(passed=total > 0 and proved == total, proved=proved, total=total,
                    properties=tuple(goals), by_prover=by_prover,
                    provers=tuple(provers), goal_timeout_s=per_goal,
                    functions=tuple(functions), sources=tuple(map(str, files)),
                    seconds=time.perf_counter() - started)


def check_supervisor_wp(sources: CSources, folder: Path, *, goal_timeout_s: float = 10.0,
                        functions: Sequence[str] = (), timeout_s: float = 300.0) -> WpResult:
    """Write a printed supervisor into a folder and prove its contracts with WP.

    Parameters
    ----------
    sources : CSources
        The printed supervisor.
    folder : Path
        Where the files, the Why3 configuration and the report go (created if missing).
    goal_timeout_s : float
        Each prover's limit per goal [s].
    functions : sequence of str
        Prove these functions only; empty: all three.
    timeout_s : float
        Wall-time limit [s].

    Returns
    -------
    WpResult
        WP's verdict on the supervisor.
    """
    source = write_unit(sources, folder)
    return run_wp([source], [folder], goal_timeout_s=goal_timeout_s, functions=functions,
                  timeout_s=timeout_s, workdir=folder)
