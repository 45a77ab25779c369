"""Seeded mutants of generated C, and the kill matrix of the checks run on them (issue 10 §2).

A mutant is the printed source with one small change at one site of the *code* (comments,
ACSL annotations included, are never touched, so a contract still describes the original):

- ``table_entry``: one cell of a ``static const`` table changed (an unsigned weight 0 ↔ 1,
  or a floating-point constant scaled by 1 + 1e-3);
- ``comparison_flip``: ``<`` ↔ ``<=``, ``>`` ↔ ``>=`` — except at a clamp, where the flip is
  equivalent by construction and is not made (:func:`equivalent_comparisons` lists those
  sites): ``A op B ? A : B`` (either branch order) and ``if (A op B) { A = B; }`` give the
  same value when A equals B, whichever way the comparison breaks the tie;
- ``sign_change``: a binary ``+`` ↔ ``-``;
- ``clamp_removed``: a call of one of the clamp helpers the printer uses replaced by its
  first argument.

Sites are picked deterministically and spread over the file (at most ``per_operator`` of each
kind, evenly spaced), so a report names the same mutants on every run. :func:`kill_matrix`
runs a set of named checks on every mutant and counts what each check kills; a mutant no
check kills is a survivor, listed by name (some survivors are equivalent mutants: a
comparison on a count that the net never reaches, for instance).
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from verification.codecheck._run import check_limit

__all__ = ["KillMatrix", "Mutant", "MutantOutcome", "c_mutants", "code_mask",
           "equivalent_comparisons", "kill_matrix", "matrix_of", "run_mutant"]

OPERATORS = ("table_entry", "comparison_flip", "sign_change", "clamp_removed")

_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.DOTALL)
_PREPROCESSOR = re.compile(r"^[ \t]*#[^\n]*", re.MULTILINE)
_TABLE = re.compile(r"static\s+const\s+[A-Za-z_ ]+\s+\w+(\[[^\]]*\])+\s*=\s*\{", re.MULTILINE)
_UNSIGNED_CELL = re.compile(r"\b([01])u\b")
_FLOAT_CELL = re.compile(r"(?<![\w.])(-?\d+\.\d*(?:[eE][-+]?\d+)?)(?![\w.])")
_COMPARISON = re.compile(r"(?<![<>=!-])(<=|>=|<|>)(?![<>=])")
# a variable, a number, or a parenthesised number (the printers write ``(-1.0)``)
_OPERAND = (r"[A-Za-z_][\w\[\]\.>-]*|-?\d+\.?\d*(?:[eE][-+]?\d+)?"
            r"|\(-?\d+\.?\d*(?:[eE][-+]?\d+)?\)")
_SIGN = re.compile(r"(?<=[\w)\]]) ([+-]) (?=[\w(])")


@dataclass(frozen=True)
class Mutant:
    """One seeded change of a generated source.

    Attributes
    ----------
    name : str
        ``<operator>@<file>:<line>:<column>`` plus what changed.
    operator : str
        One of :data:`OPERATORS`.
    file_name : str
        The mutated file's name.
    line : int
        The changed line (1-based).
    original, replacement : str
        The text at the site before and after.
    source : str
        The whole mutated source.
    """

    name: str
    operator: str
    file_name: str
    line: int
    original: str
    replacement: str
    source: str


def code_mask(source: str) -> list[bool]:
    """Which characters are code: False inside comments (ACSL too) and preprocessor lines.

    Parameters
    ----------
    source : str
        C text.

    Returns
    -------
    list of bool
        One flag per character.
    """
    mask = [True] * len(source)
    for pattern in (_COMMENT, _PREPROCESSOR):
        for match in pattern.finditer(source):
            mask[match.start():match.end()] = [False] * (match.end() - match.start())
    return mask


def _table_spans(source: str) -> list[tuple[int, int]]:
    spans = []
    for match in _TABLE.finditer(source):
        depth, i = 1, match.end()
        while i < len(source) and depth:
            depth += {"{": 1, "}": -1}.get(source[i], 0)
            i += 1
        spans.append((match.end(), i - 1))
    return spans


def _spread(sites: list[Any], count: int) -> list[Any]:
    if len(sites) <= count:
        return sites
    step = len(sites) / count
    return [sites[int(k * step)] for k in range(count)]


def _sites(source: str, operator: str, clamp_functions: Sequence[str]
           ) -> list[tuple[int, int, str]]:
    """(start, end, replacement) of every site of one operator in the code."""
    mask = code_mask(source)
    tables = _table_spans(source)

    def in_table(i: int) -> bool:
        return any(a <= i < b for a, b in tables)

    found: list[tuple[int, int, str]] = []
    if operator == "table_entry":
        for a, b in tables:
            for m in _UNSIGNED_CELL.finditer(source, a, b):
                if mask[m.start()]:
                    found.append((m.start(), m.end(), "1u" if m.group(1) == "0" else "0u"))
            for m in _FLOAT_CELL.finditer(source, a, b):
                value = float(m.group(1))
                if mask[m.start()] and value != 0.0:
                    found.append((m.start(), m.end(), repr(value * (1.0 + 1e-3))))
    elif operator == "comparison_flip":
        flip = {"<": "<=", "<=": "<", ">": ">=", ">=": ">"}
        for m in _COMPARISON.finditer(source):
            if mask[m.start()] and not in_table(m.start()) and not _at_clamp(source, m):
                found.append((m.start(), m.end(), flip[m.group(1)]))
    elif operator == "sign_change":
        for m in _SIGN.finditer(source):
            if mask[m.start(1)] and not in_table(m.start()):
                found.append((m.start(1), m.end(1), "-" if m.group(1) == "+" else "+"))
    elif operator == "clamp_removed":
        for name in clamp_functions:
            for m in re.finditer(rf"\b{re.escape(name)}\(", source):
                if not mask[m.start()]:
                    continue
                end = _call_end(source, m.end())
                first = _first_argument(source[m.end():end])
                if end > 0 and first is not None:
                    found.append((m.start(), end + 1, f"({first})"))
    else:
        raise ValueError(f"mutation operator {operator!r} should be one of {OPERATORS}")
    return found


def _at_clamp(source: str, match: re.Match[str]) -> bool:
    """Whether a comparison A op B selects between A and B (a clamp): flipping its
    strictness changes nothing, since both sides are equal at the tie."""
    before = re.search(rf"({_OPERAND})\s*$", source[:match.start()])
    after = re.match(rf"\s*({_OPERAND})", source[match.end():])
    if before is None or after is None:
        return False
    a, b = re.escape(before.group(1)), re.escape(after.group(1))
    rest = source[match.end() + after.end():]
    ternary = re.match(rf"\s*\)?\s*\?\s*\(?\s*({a}|{b})\s*\)?\s*:\s*\(?\s*({a}|{b})\s*\)?",
                       rest)
    if ternary and {ternary.group(1), ternary.group(2)} == {before.group(1), after.group(1)}:
        return True
    return re.match(rf"\s*\)\s*\{{\s*{a}\s*=\s*{b}\s*;\s*\}}", rest) is not None


def equivalent_comparisons(source: str, file_name: str) -> tuple[str, ...]:
    """The comparisons ``comparison_flip`` leaves alone because they sit at a clamp.

    Parameters
    ----------
    source : str
        C text.
    file_name : str
        For the names.

    Returns
    -------
    tuple of str
        ``<file>:<line>:<column> <the line>`` per site.
    """
    mask = code_mask(source)
    sites = []
    for m in _COMPARISON.finditer(source):
        if mask[m.start()] and _at_clamp(source, m):
            line = source.count("\n", 0, m.start()) + 1
            column = m.start() - source.rfind("\n", 0, m.start())
            text = source.splitlines()[line - 1].strip()
            sites.append(f"{file_name}:{line}:{column} {text}")
    return tuple(sites)


def _call_end(source: str, start: int) -> int:
    depth = 1
    for i in range(start, len(source)):
        depth += {"(": 1, ")": -1}.get(source[i], 0)
        if depth == 0:
            return i
    return -1


def _first_argument(arguments: str) -> str | None:
    depth = 0
    for i, ch in enumerate(arguments):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if ch == "," and depth == 0:
            return arguments[:i].strip()
    return None


def c_mutants(source: str, file_name: str, *, per_operator: int = 4,
              operators: Sequence[str] = OPERATORS,
              clamp_functions: Sequence[str] = ()) -> tuple[Mutant, ...]:
    """The seeded mutants of one C source.

    Parameters
    ----------
    source : str
        The generated C text.
    file_name : str
        Its file name (for the mutants' names).
    per_operator : int
        At most this many sites of each operator, evenly spread over the file.
    operators : sequence of str
        Which of :data:`OPERATORS`.
    clamp_functions : sequence of str
        Names of the clamp helpers whose calls ``clamp_removed`` replaces by their first
        argument.

    Returns
    -------
    tuple of Mutant
        In operator order, then by position; each differs from ``source`` at one site.

    Examples
    --------
    >>> text = "static const unsigned char t[2] = {0u, 1u};\\nint f(int a) { return a < 2; }\\n"
    >>> [m.name for m in c_mutants(text, "x.c", per_operator=1)]
    ['table_entry@x.c:1:36 (0u -> 1u)', 'comparison_flip@x.c:2:25 (< -> <=)']
    """
    if per_operator < 1:
        raise ValueError(f"per_operator = {per_operator} should be at least 1")
    mutants = []
    for operator in operators:
        for start, end, replacement in _spread(_sites(source, operator, clamp_functions),
                                               per_operator):
            original = source[start:end]
            line = source.count("\n", 0, start) + 1
            column = start - source.rfind("\n", 0, start)
            shown = original if len(original) <= 40 else original[:37] + "..."
            mutants.append(Mutant(
                name=f"{operator}@{file_name}:{line}:{column} ({shown} -> {replacement})",
                operator=operator, file_name=file_name, line=line, original=original,
                replacement=replacement, source=source[:start] + replacement + source[end:]))
    return tuple(mutants)


@dataclass(frozen=True)
class MutantOutcome:
    """What every check said of one mutant.

    Attributes
    ----------
    mutant : str
        The mutant's name.
    killed_by : tuple of str
        The checks that failed on it.
    not_run : tuple of str
        The checks skipped for it (``run_only_on_survivors`` ones, once another killed it).
    """

    mutant: str
    killed_by: tuple[str, ...]
    not_run: tuple[str, ...]


@dataclass(frozen=True)
class KillMatrix:
    """The checks against the mutants.

    Attributes
    ----------
    passed : bool
        Every mutant killed by some check.
    outcomes : tuple of MutantOutcome
    kills : dict of str to int
        Per check, the mutants it killed.
    runs : dict of str to int
        Per check, the mutants it was run on.
    survivors : tuple of str
        The mutants no check killed.
    seconds : float
    timed_out : int
        Mutants the time limit left (partly) unchecked; they count as survivors.
    """

    passed: bool
    outcomes: tuple[MutantOutcome, ...]
    kills: dict[str, int]
    runs: dict[str, int]
    survivors: tuple[str, ...]
    seconds: float
    timed_out: int = 0

    @property
    def kill_rate(self) -> float:
        """Killed mutants over all mutants (1.0 with none)."""
        n = len(self.outcomes)
        return 1.0 if n == 0 else (n - len(self.survivors)) / n

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``eventplan verify-code --json``, key ``mutants``).

        Returns
        -------
        dict
            JSON-ready values.
        """
        return {"passed": self.passed, "mutants": len(self.outcomes),
                "killed": len(self.outcomes) - len(self.survivors),
                "kill_rate": self.kill_rate, "kills_by_check": dict(self.kills),
                "run_by_check": dict(self.runs), "survivors": list(self.survivors),
                "timed_out": self.timed_out,
                "outcomes": [{"mutant": o.mutant, "killed_by": list(o.killed_by),
                              "not_run": list(o.not_run)} for o in self.outcomes],
                "seconds": self.seconds}


def run_mutant(mutant: Mutant, checks: Mapping[str, Callable[[Mutant], bool]], *,
               first_kill: bool = False, run_only_on_survivors: Sequence[str] = (),
               deadline: float = float("inf")) -> tuple[MutantOutcome, tuple[str, ...], bool]:
    """Run the checks on one mutant, in the mapping's order.

    Parameters
    ----------
    mutant : Mutant
    checks : mapping of str to callable
        As :func:`kill_matrix`'s.
    first_kill : bool
        Stop at the first check that kills the mutant (the rest are ``not_run``): with the
        checks ordered cheapest first, a killed mutant costs its cheapest killer only.
    run_only_on_survivors : sequence of str
        Checks skipped once another has killed the mutant.
    deadline : float
        ``time.perf_counter()`` past which no further check starts.

    Returns
    -------
    outcome : MutantOutcome
    ran : tuple of str
        The checks run on it.
    cut : bool
        The deadline stopped it before any check killed it.
    """
    killed: list[str] = []
    skipped: list[str] = []
    ran: list[str] = []
    cut = False
    for name, check in checks.items():
        late = time.perf_counter() > deadline
        cut |= late and not killed
        if late or (killed and (first_kill or name in run_only_on_survivors)):
            skipped.append(name)
            continue
        ran.append(name)
        if not check(mutant):
            killed.append(name)
    return MutantOutcome(mutant.name, tuple(killed), tuple(skipped)), tuple(ran), cut


def matrix_of(outcomes: Sequence[tuple[MutantOutcome, tuple[str, ...], bool]],
              check_names: Sequence[str], seconds: float) -> KillMatrix:
    """The kill matrix of mutants run one by one (:func:`run_mutant`'s results).

    Parameters
    ----------
    outcomes : sequence of (MutantOutcome, tuple of str, bool)
        Per mutant, in the order to report.
    check_names : sequence of str
        Every check, in order.
    seconds : float
        Wall time of the whole run [s].

    Returns
    -------
    KillMatrix
    """
    kills = dict.fromkeys(check_names, 0)
    runs = dict.fromkeys(check_names, 0)
    for outcome, ran, _ in outcomes:
        for name in ran:
            runs[name] += 1
        for name in outcome.killed_by:
            kills[name] += 1
    survivors = tuple(o.mutant for o, _, _ in outcomes if not o.killed_by)
    return KillMatrix(passed=not survivors, outcomes=tuple(o for o, _, _ in outcomes),
                      kills=kills, runs=runs, survivors=survivors, seconds=seconds,
                      timed_out=sum(cut for _, _, cut in outcomes))


def kill_matrix(mutants: Sequence[Mutant],
                checks: Mapping[str, Callable[[Mutant], bool]], *,
                run_only_on_survivors: Sequence[str] = (), first_kill: bool = False,
                timeout_s: float = 600.0) -> KillMatrix:
    """Run every check on every mutant.

    Parameters
    ----------
    mutants : sequence of Mutant
    checks : mapping of str to callable
        Check name to a function that returns True when the check *passes* on the mutant
        (the mutant survives it); a check that does not apply to a mutant's file returns
        True. Run in the mapping's order.
    run_only_on_survivors : sequence of str
        Expensive checks run only on mutants that the others left alive (the report says
        for how many mutants each check ran).
    first_kill : bool
        A mutant is killed at its first failing check: the later ones are not run on it
        (``not_run``), so ``kills`` counts each killed mutant once, for its first killer.
    timeout_s : float
        Wall-time limit for the whole matrix [s]; past it the remaining mutants are
        reported with every check in ``not_run`` (and count as survivors).

    Returns
    -------
    KillMatrix
    """
    check_limit("timeout_s", timeout_s)
    started = time.perf_counter()
    outcomes = [run_mutant(m, checks, first_kill=first_kill,
                           run_only_on_survivors=run_only_on_survivors,
                           deadline=started + timeout_s) for m in mutants]
    return matrix_of(outcomes, list(checks), time.perf_counter() - started)
