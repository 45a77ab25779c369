"""The docs pages that cite the code: every module, file, name and task-file key they cite exists.

``docs/architecture.md``, ``docs/reconstruction.md`` and ``docs/results.md`` cite code in
inline code spans of four kinds:

- a file: ``eventplan/tasks/carry.toml``, ``tests/test_architecture.py`` (paths under the
  repository's own folders, or ``../shared/...``);
- a module or a name defined in one: ``trajgen.control``,
  ``eventplan.controller.sync.SYNC_LEAD_M``, ``verification.sim.config.StickConfig.max_force_n``,
  ``verification.stability.report.DEFAULTS["k0"]``;
- a key of the shipped task file: ``carry.toml: defaults.bias.k0``;
- either of the last two with the value the page states: ``... = 0.2``, compared with the
  code's literal or the TOML value, so that a default changed in the code and not in the page
  fails here.

Names are resolved statically (``ast`` for the sources, ``tomllib`` for the task), following
re-exports, so the test imports none of the packages and runs in well under a second.
``docs/index.md`` must link every page of ``docs/`` with a line saying what it holds, and the
commands of the results page (its ``$ ...`` lines) must name a subcommand, benchmark script or
make target that exists.
"""

from __future__ import annotations

import ast
import math
import operator
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
DOCS = REPO_ROOT / "docs"
TASK_FILE = REPO_ROOT / "eventplan" / "tasks" / "carry.toml"
# The pages whose citations are checked (the ones that describe the whole project).
CITING_PAGES = ("architecture.md", "reconstruction.md", "results.md")
PACKAGES = ("petrikit", "trajgen", "codegen", "verification", "eventplan", "benchmarks", "tests")
# A path citation must start with one of these: the repository's own folders and ../shared.
PATH_ROOTS = (*PACKAGES, "docs", "notebooks", "../shared")

SPAN = re.compile(r"`([^`\n]+)`")
TOML_KEY = re.compile(r"^carry\.toml: (?P<key>[\w.\[\]-]+)(?: = (?P<value>.+))?$")
DOTTED = re.compile(
    r"^(?P<name>(?:" + "|".join(PACKAGES) + r")(?:\.\w+)+)"
    r"(?:\[(?P<item>\"[^\"]+\")\])?(?:\(\))?(?: = (?P<value>.+))?$")
PATH = re.compile(r"^(?P<path>(?:\.\./)?[\w.-]+(?:/[\w.-]+)+/?)$")
LINK = re.compile(r"\]\((?P<target>[^)\s#]+)(?:#[^)]*)?\)")


@dataclass(frozen=True)
class Citation:
    """One inline code span of a page that cites code."""

    page: str
    line: int
    text: str

    def where(self) -> str:
        """``page:line: `text```, for the failure messages."""
        return f"docs/{self.page}:{self.line}: `{self.text}`"


def _prose_lines(page: str) -> list[tuple[int, str]]:
    """The page's lines outside fenced code blocks, numbered from 1."""
    lines, fenced = [], False
    for number, line in enumerate((DOCS / page).read_text().splitlines(), start=1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced:
            lines.append((number, line))
    return lines


def _fenced_lines(page: str) -> list[tuple[int, str]]:
    """The page's lines inside fenced code blocks."""
    lines, fenced = [], False
    for number, line in enumerate((DOCS / page).read_text().splitlines(), start=1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif fenced:
            lines.append((number, line))
    return lines


def _citations(page: str) -> list[Citation]:
    return [Citation(page, number, match.group(1).strip())
            for number, line in _prose_lines(page) for match in SPAN.finditer(line)]


# --- static resolution of dotted names ------------------------------------------------------

def _module_file(parts: list[str]) -> Path | None:
    base = REPO_ROOT.joinpath(*parts)
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def _definition(body: list[ast.stmt], name: str) -> ast.AST | None:
    """The statement of ``body`` that binds ``name`` (the last one, as at run time)."""
    found: ast.AST | None = None
    for node in body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            if node.name == name:
                found = node
        elif isinstance(node, ast.Assign):
            if any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
                found = node
        elif isinstance(node, ast.AnnAssign):
            if isinstance(node.target, ast.Name) and node.target.id == name:
                found = node
        elif isinstance(node, ast.ImportFrom) and any(
                (alias.asname or alias.name) == name for alias in node.names):
            found = node
    return found


def _imported_name(module: list[str], is_package: bool, node: ast.ImportFrom, name: str
                   ) -> list[str]:
    """The absolute dotted name that ``from ... import`` binds to ``name``."""
    original = next(a.name for a in node.names if (a.asname or a.name) == name)
    base = module[: len(module) - node.level + (1 if is_package else 0)] if node.level else []
    return base + (node.module.split(".") if node.module else []) + [original]


def _resolve(parts: list[str], depth: int = 0) -> tuple[ast.AST | None, str]:
    """The node a dotted name ends at (a module gives its ``ast.Module``), or why not.

    Returns
    -------
    (node, problem)
        ``problem`` is empty when the name resolves.
    """
    if depth > 10:
        return None, "re-exports loop"
    for split in range(len(parts), 0, -1):
        file = _module_file(parts[:split])
        if file is not None:
            break
    else:
        return None, f"no module {parts[0]!r} in the repository"
    tree = ast.parse(file.read_text(), filename=str(file))
    node: ast.AST = tree
    scope: list[ast.stmt] = tree.body
    owner = ".".join(parts[:split])
    for index, attr in enumerate(parts[split:], start=split):
        found = _definition(scope, attr)
        if found is None:
            return None, f"{owner} defines no {attr!r}"
        if isinstance(found, ast.ImportFrom):
            target = _imported_name(parts[:split], file.name == "__init__.py", found, attr)
            return _resolve(target + parts[index + 1:], depth + 1)
        node = found
        if isinstance(found, ast.ClassDef):
            scope, owner = found.body, f"{owner}.{attr}"
        elif index + 1 < len(parts):
            return None, f"{owner}.{attr} is not a class, so it has no {parts[index + 1]!r}"
    return node, ""


_ARITHMETIC = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
               ast.Div: operator.truediv, ast.Pow: operator.pow}


def _constant(node: ast.AST) -> Any:
    """A literal, or arithmetic over numeric literals (``10**5``, ``2 * 0.1``), evaluated."""
    if isinstance(node, ast.BinOp) and type(node.op) in _ARITHMETIC:
        left, right = _constant(node.left), _constant(node.right)
        if isinstance(left, int | float) and isinstance(right, int | float):
            return _ARITHMETIC[type(node.op)](left, right)
        raise ValueError("arithmetic over something other than numbers")
    return ast.literal_eval(node)


def _stated(text: str) -> Any:
    """The value a page states for a name of the code, as the code would write it."""
    return _constant(ast.parse(text, mode="eval").body)


def _code_value(node: ast.AST, item: str | None) -> Any:
    """The literal value an assignment (or one entry of a dict literal) holds."""
    if not isinstance(node, ast.Assign | ast.AnnAssign) or node.value is None:
        raise ValueError("it holds no value to compare (not an assignment with a value)")
    value = node.value
    if item is not None:
        if not isinstance(value, ast.Dict):
            raise ValueError("it is not a dict literal, so it has no item to compare")
        keys = {ast.literal_eval(k): v for k, v in zip(value.keys, value.values, strict=True)
                if k is not None}
        key = ast.literal_eval(item)
        if key not in keys:
            raise ValueError(f"it has no key {key!r}")
        value = keys[key]
    try:
        return _constant(value)
    except ValueError:
        raise ValueError(f"its value {ast.unparse(value)} is not a literal; cite it without "
                         "a value") from None


def _same(stated: Any, actual: Any) -> bool:
    if isinstance(stated, int | float) and isinstance(actual, int | float):
        return math.isclose(stated, actual, rel_tol=1e-9, abs_tol=0.0)
    if isinstance(stated, list | tuple) and isinstance(actual, list | tuple):
        return len(stated) == len(actual) and all(map(_same, stated, actual))
    return bool(stated == actual)


def _toml_value(key: str) -> Any:
    data: Any = tomllib.loads(TASK_FILE.read_text())
    for part in key.split("."):
        match = re.fullmatch(r"([\w-]+)((?:\[\d+\])*)", part)
        if match is None:
            raise KeyError(f"{part!r} is not a key")
        if not isinstance(data, dict) or match.group(1) not in data:
            raise KeyError(f"no key {match.group(1)!r}")
        data = data[match.group(1)]
        for index in re.findall(r"\[(\d+)\]", match.group(2)):
            if not isinstance(data, list) or int(index) >= len(data):
                raise KeyError(f"no entry [{index}] under {match.group(1)!r}")
            data = data[int(index)]
    return data


def check_citation(citation: Citation) -> str | None:
    """What is wrong with one citation (None: it resolves, or it is not a citation).

    Parameters
    ----------
    citation : Citation

    Returns
    -------
    str or None
        One line naming the page, the line, the citation and the problem.
    """
    text = citation.text
    if match := TOML_KEY.match(text):
        try:
            value = _toml_value(match.group("key"))
        except KeyError as error:
            return f"{citation.where()}: eventplan/tasks/carry.toml has {error.args[0]}"
        if match.group("value") is not None:
            # the stated value is written as TOML writes it (true, "text", [1.0, 2.0])
            stated = tomllib.loads(f"v = {match.group('value')}")["v"]
            if not _same(stated, value):
                return f"{citation.where()}: carry.toml holds {value!r}"
        return None
    if match := DOTTED.match(text):
        node, problem = _resolve(match.group("name").split("."))
        if node is None:
            return f"{citation.where()}: {problem}"
        if match.group("value") is not None or match.group("item") is not None:
            try:
                actual = _code_value(node, match.group("item"))
            except ValueError as error:
                return f"{citation.where()}: {error}"
            if match.group("value") is not None:
                stated = _stated(match.group("value"))
                if not _same(stated, actual):
                    return f"{citation.where()}: the code holds {actual!r}"
        return None
    if ((match := PATH.match(text)) and match.group("path").startswith(PATH_ROOTS)
            and not (REPO_ROOT / match.group("path")).exists()):
        return f"{citation.where()}: no such file or folder"
    return None


def _kind(text: str) -> str | None:
    if TOML_KEY.match(text):
        return "toml"
    if DOTTED.match(text):
        return "dotted"
    if (match := PATH.match(text)) and match.group("path").startswith(PATH_ROOTS):
        return "path"
    return None


@pytest.mark.parametrize("page", CITING_PAGES)
def test_every_cited_module_file_name_and_key_exists(page: str) -> None:
    problems = [p for c in _citations(page) if (p := check_citation(c)) is not None]
    assert not problems, "\n".join(problems)


# How many citations of each kind a page must at least hold: a parser that silently finds
# nothing would otherwise pass.
MIN_CITATIONS = {
    "architecture.md": {"dotted": 40, "path": 3},
    "reconstruction.md": {"dotted": 15, "toml": 10},
    "results.md": {"path": 5},
}


@pytest.mark.parametrize("page", CITING_PAGES)
def test_the_pages_cite_enough_to_be_checked(page: str) -> None:
    counts: dict[str, int] = {}
    for citation in _citations(page):
        kind = _kind(citation.text)
        if kind is not None:
            counts[kind] = counts.get(kind, 0) + 1
    for kind, least in MIN_CITATIONS[page].items():
        assert counts.get(kind, 0) >= least, (page, kind, counts)


def test_reconstruction_states_values_that_are_checked() -> None:
    stated = [c for c in _citations("reconstruction.md")
              if (m := TOML_KEY.match(c.text) or DOTTED.match(c.text)) and m.group("value")]
    assert len(stated) >= 15


@pytest.mark.parametrize("text, problem", [
    ("carry.toml: defaults.bias.k9", "has no key 'k9'"),
    ("carry.toml: defaults.bias.k0 = 0.3", "holds 0.2"),
    ("carry.toml: arms[5].name", "no entry [5]"),
    ("trajgen.kontrol", "trajgen defines no 'kontrol'"),
    ("trajgen.control.no_such_law", "defines no 'no_such_law'"),
    ("eventplan.controller.sync.SYNC_LEAD_M = 1e-3", "the code holds 0.0001"),
    ("verification.sim.config.StickConfig.max_force_n = 250.0", "the code holds 200.0"),
    ("verification.stability.report.DEFAULTS[\"k9\"]", "no key 'k9'"),
    ("verification.stability.report.DEFAULTS[\"k0\"] = 0.2", "the code holds 0.1"),
    ("eventplan/tasks/carri.toml", "no such file"),
    ("eventplan.experiment.runner.COMPLETION_ANGLE_RAD = 0.5", "not a literal"),
    ("eventplan.experiment.main_job.NET_MAX_STATES = 10**4", "the code holds 100000"),
])
def test_a_wrong_citation_is_reported(text: str, problem: str) -> None:
    message = check_citation(Citation("x.md", 1, text))
    assert message is not None and problem in message, message


@pytest.mark.parametrize("text", [
    "carry.toml: defaults.bias.k0 = 0.2",
    "carry.toml: arms[1].base_yaw_rad = 3.141592653589793",
    "carry.toml: task.net = \"carry-feedback\"",
    "carry.toml: events.t3.synchronised = true",
    "verification.stability.report.DEFAULTS[\"k0\"] = 0.1",
    "eventplan.experiment.main_job.NET_MAX_STATES = 100000",  # 10**5 in the code
    "verification.stability.analyse",           # re-exported by the package
    "trajgen.profile.Profile.to_dict",
    "petrikit.models",
    "eventplan/tasks/carry.toml",
    "report/index.html",                        # an output, not a source: not checked
])
def test_a_right_citation_passes(text: str) -> None:
    assert check_citation(Citation("x.md", 1, text)) is None


def test_every_link_of_the_pages_resolves() -> None:
    pages = [*CITING_PAGES, "index.md"]
    broken = [f"docs/{page}:{number}: {m.group('target')}"
              for page in pages for number, line in _prose_lines(page)
              for m in LINK.finditer(line)
              if "://" not in m.group("target")
              and not (DOCS / m.group("target")).resolve().exists()]
    assert not broken, "\n".join(broken)


def test_the_index_lists_every_page_with_one_line() -> None:
    pages = {p.name for p in DOCS.glob("*.md")} - {"index.md"}
    listed: dict[str, str] = {}
    for _, line in _prose_lines("index.md"):
        match = re.match(r"^- \[[^\]]+\]\((?P<page>[\w.-]+\.md)\)(?P<rest>.*)$", line)
        if match:
            listed[match.group("page")] = match.group("rest")
    assert sorted(pages - set(listed)) == [], "pages missing from docs/index.md"
    assert sorted(set(listed) - pages) == [], "docs/index.md lists pages that do not exist"
    silent = [page for page, rest in listed.items() if len(rest.strip(" :—-")) < 10]
    assert not silent, f"listed without a line saying what they hold: {silent}"


def _subcommands(cli: Path, registry: str | None) -> set[str]:
    """Subcommand names of a click CLI: the keys of a registry dict, or @main.command names."""
    tree = ast.parse(cli.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if registry and isinstance(node, ast.AnnAssign | ast.Assign) and isinstance(
                node.value, ast.Dict):
            targets = [node.target] if isinstance(node, ast.AnnAssign) else node.targets
            if any(isinstance(t, ast.Name) and t.id == registry for t in targets):
                names |= {ast.literal_eval(k) for k in node.value.keys if k is not None}
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "command" and node.args
                and isinstance(node.args[0], ast.Constant)):
            names.add(str(node.args[0].value))
    return names


def _make_targets() -> set[str]:
    return set(re.findall(r"^([\w-]+):", (REPO_ROOT / "Makefile").read_text(), re.MULTILINE))


def check_command(line: str) -> str | None:
    """What is wrong with one ``$ ...`` command line of the results page (None: nothing).

    Parameters
    ----------
    line : str
        The command, without the prompt.

    Returns
    -------
    str or None
    """
    words = line.split()
    if not words:
        return "empty command"
    if words[0] == "eventplan":
        known = _subcommands(REPO_ROOT / "eventplan" / "cli.py", "SUBCOMMANDS")
        return None if len(words) > 1 and words[1] in known else f"no eventplan {words[1:2]}"
    if words[0] == "petrikit":
        # cli.py holds most; a command whose body lives in its own module (batch_cli.py) too
        known = set().union(*(_subcommands(path, None)
                              for path in sorted((REPO_ROOT / "petrikit").glob("*cli.py"))))
        return None if len(words) > 1 and words[1] in known else f"no petrikit {words[1:2]}"
    if words[0] == "make":
        missing = [w for w in words[1:] if w not in _make_targets()]
        return f"no make target {missing}" if missing else None
    if words[0].endswith("python"):
        if words[1:3] == ["-m", "benchmarks"]:
            return None if (REPO_ROOT / "benchmarks" / "__main__.py").is_file() else "no -m"
        if words[1:3] == ["-m", "pytest"]:
            missing = [w for w in words[3:] if not w.startswith("-")
                       and not (REPO_ROOT / w.split("::")[0]).exists()]
            return f"no test file {missing}" if missing else None
        script = words[1] if len(words) > 1 else ""
        return None if (REPO_ROOT / script).is_file() else f"no script {script!r}"
    return None


def test_every_command_of_the_results_page_exists() -> None:
    commands = [(number, line.strip()[2:]) for number, line in _fenced_lines("results.md")
                if line.strip().startswith("$ ")]
    assert len(commands) >= 8
    problems = [f"docs/results.md:{n}: {c}: {p}" for n, c in commands
                if (p := check_command(c)) is not None]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("line, problem", [
    ("eventplan demoo", "no eventplan"),
    ("petrikit verifi net.pnml", "no petrikit"),
    ("make benchh", "no make target"),
    (".venv/bin/python benchmarks/bench_nothing.py", "no script"),
    (".venv/bin/python -m pytest tests/petrikit/test_nothing.py", "no test file"),
])
def test_a_wrong_command_is_reported(line: str, problem: str) -> None:
    message = check_command(line)
    assert message is not None and problem in message


def test_every_slot_names_the_command_that_fills_it() -> None:
    slots = [(n, line) for n, line in _prose_lines("results.md") if "**Slot" in line]
    assert slots, "the results page has no slot (the main job's and campaign's figures)"
    unnamed = [n for n, line in slots
               if not re.search(r"`(eventplan|petrikit|make|\.venv/bin/python) [^`]+`", line)]
    assert not unnamed, f"slots on lines {unnamed} name no command"
