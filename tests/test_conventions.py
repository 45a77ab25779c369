"""Meta-tests of docs/conventions.md on the public API, read by ``ast`` (nothing imported).

Public: a top-level function or class, not underscored, of a module that is not underscored,
in one of the five packages; where a module has ``__all__``, only the names it lists.
Each public function (and each public method of a public class) has a numpydoc docstring
with a ``Parameters`` section naming every parameter, and ``Returns`` (or ``Yields``) when it
returns a value; each public parameter and dataclass field follows the unit naming rule.
Click commands (decorated with ``@click...``) are documented by their ``--help`` instead.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
# Violations that predate the rule, one per line; the list may only shrink: a new violation
# fails, and so does a listed one that has been fixed (delete its line).
BACKLOG = Path(__file__).with_name("conventions_backlog.txt")
PACKAGES = ("petrikit", "trajgen", "codegen", "verification", "eventplan")

# The last word of a name that holds a physical quantity; such a name must end in its SI unit
# (`length_m`, `period_s`, `force_n`) unless it is one of SPEC's symbols (`v_max`, `k_p`, ...),
# whose units the docstring states. docs/conventions.md, "Units in names".
QUANTITY_WORDS = frozenset({
    "length", "duration", "period", "distance", "force", "torque", "mass", "angle",
    "timeout", "dt", "time", "speed", "velocity", "acceleration", "jerk",
    "position", "frequency",
})


def _modules() -> Iterator[tuple[str, ast.Module]]:
    for package in PACKAGES:
        for path in sorted((REPO_ROOT / package).rglob("*.py")):
            rel = path.relative_to(REPO_ROOT)
            if any(part.startswith("_") and part != "__init__.py" for part in rel.parts):
                continue
            yield str(rel), ast.parse(path.read_text(), filename=str(rel))


def _all_names(tree: ast.Module) -> set[str] | None:
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            return {elt.value for elt in node.value.elts  # type: ignore[attr-defined]
                    if isinstance(elt, ast.Constant)}
    return None


def _is_click(node: ast.FunctionDef | ast.ClassDef) -> bool:
    return any("click" in ast.unparse(d) or ast.unparse(d).endswith(".command")
               or ".command(" in ast.unparse(d) for d in node.decorator_list)


def _public_definitions() -> Iterator[tuple[str, ast.FunctionDef | ast.ClassDef, str]]:
    for rel, tree in _modules():
        exported = _all_names(tree)
        for node in tree.body:
            if not isinstance(node, ast.FunctionDef | ast.ClassDef):
                continue
            if node.name.startswith("_") or (exported is not None and node.name not in exported):
                continue
            if _is_click(node):
                continue
            yield rel, node, node.name
            if isinstance(node, ast.ClassDef):
                for item in node.body:
                    if (isinstance(item, ast.FunctionDef) and not item.name.startswith("_")
                            and not any(ast.unparse(d) in ("property", "overload")
                                        or ast.unparse(d).endswith(".setter")
                                        for d in item.decorator_list)):
                        yield rel, item, f"{node.name}.{item.name}"


def _parameters(func: ast.FunctionDef) -> list[str]:
    args = func.args
    names = [a.arg for a in (*args.posonlyargs, *args.args, *args.kwonlyargs)]
    return [n for n in names if n not in ("self", "cls")]


def _returns_value(func: ast.FunctionDef) -> bool:
    if func.returns is not None:
        return ast.unparse(func.returns) not in ("None", "NoReturn")
    return any(isinstance(n, ast.Return) and n.value is not None for n in ast.walk(func))


def _documented(doc: str, section: str) -> str | None:
    """The body of a numpydoc section, or None when the section is missing."""
    match = re.search(rf"^\s*{section}\n\s*-{{3,}}\n(.*?)(?=^\s*\w[\w ]*\n\s*-{{3,}}\n|\Z)",
                      doc, flags=re.M | re.S)
    return match.group(1) if match else None


def _docstring_problems(func: ast.FunctionDef, name: str) -> list[str]:
    doc = ast.get_docstring(func)
    if not doc:
        return [f"{name}: no docstring"]
    problems = []
    params = _parameters(func)
    if params:
        section = _documented(doc, "Parameters")
        if section is None:
            problems.append(f"{name}: no Parameters section")
        else:
            # numpydoc allows "a, b : float" for parameters that share a type.
            listed = set()
            for line in section.splitlines():
                head = re.match(r"^\s{0,4}(\*{0,2}[\w, *]+?)\s*(:|$)", line)
                if head and not line.startswith("        "):
                    listed.update(p.strip().lstrip("*") for p in head.group(1).split(","))
            missing = [p for p in params if p not in listed]
            if missing:
                problems.append(f"{name}: parameters not documented: {', '.join(missing)}")
    if _returns_value(func) and _documented(doc, "Returns") is None \
            and _documented(doc, "Yields") is None and not name.endswith("__init__"):
        problems.append(f"{name}: no Returns section")
    return problems


def _unit_problem(name: str) -> bool:
    return name.rsplit("_", 1)[-1] in QUANTITY_WORDS


def test_public_functions_have_numpydoc_docstrings():
    problems = []
    for rel, node, name in _public_definitions():
        if isinstance(node, ast.FunctionDef):
            problems += [f"{rel}: {p}" for p in _docstring_problems(node, name)]
        elif not ast.get_docstring(node):
            problems.append(f"{rel}: {name}: no docstring")
    _check_against_backlog(problems)


def _backlog() -> set[str]:
    lines = BACKLOG.read_text().splitlines() if BACKLOG.exists() else []
    return {line for line in lines if line and not line.startswith("#")}


def _check_against_backlog(problems: list[str]) -> None:
    backlog = _backlog()
    new = [p for p in problems if p not in backlog]
    assert not new, "new convention violations:\n" + "\n".join(new)


def test_backlog_lists_only_open_violations():
    problems = set()
    for rel, node, name in _public_definitions():
        if isinstance(node, ast.FunctionDef):
            problems.update(f"{rel}: {p}" for p in _docstring_problems(node, name))
            problems.update(f"{rel}: {name}({p})" for p in _parameters(node) if _unit_problem(p))
        else:
            if not ast.get_docstring(node):
                problems.add(f"{rel}: {name}: no docstring")
            problems.update(f"{rel}: {name}.{item.target.id}" for item in node.body
                            if isinstance(item, ast.AnnAssign)
                            and isinstance(item.target, ast.Name)
                            and _unit_problem(item.target.id))
    fixed = sorted(_backlog() - problems)
    assert not fixed, "fixed, delete from the backlog:\n" + "\n".join(fixed)


def test_public_names_carry_their_units():
    problems = []
    for rel, node, name in _public_definitions():
        if isinstance(node, ast.FunctionDef):
            problems += [f"{rel}: {name}({p})" for p in _parameters(node) if _unit_problem(p)]
        else:
            for item in node.body:
                if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name) \
                        and _unit_problem(item.target.id):
                    problems.append(f"{rel}: {name}.{item.target.id}")
    _check_against_backlog(problems)


@pytest.mark.parametrize("word", ["length", "period"])
def test_the_unit_rule_catches_a_bare_quantity(word):
    assert _unit_problem(word) and _unit_problem(f"path_{word}")
    assert not _unit_problem(f"{word}_m") and not _unit_problem("v_max")
