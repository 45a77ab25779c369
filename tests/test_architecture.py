"""The layering of ARCHITECTURE.md and docs/conventions.md, checked on the source by ``ast``.

Nothing here imports the packages: the imports are read from the files, so the test is fast
and sees every import, including the function-local ones that a lazy import hides.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("petrikit", "trajgen", "codegen", "verification", "eventplan")

# package -> the first-party packages (or subpackages) it may import, besides itself.
ALLOWED: dict[str, frozenset[str]] = {
    "petrikit": frozenset(),
    "trajgen": frozenset(),
    "verification": frozenset({"petrikit", "trajgen"}),
    "codegen": frozenset({"petrikit", "trajgen", "verification.robot"}),
    # the gates on generated code sit above codegen (layer 4 of ARCHITECTURE.md)
    "verification.codecheck": frozenset({"petrikit", "trajgen", "verification.robot",
                                         "codegen"}),
    "eventplan": frozenset({"petrikit", "trajgen", "verification", "codegen"}),
}
# Third-party modules a package must never import.
FORBIDDEN_THIRD_PARTY: dict[str, frozenset[str]] = {
    "petrikit": frozenset({"pybullet", "casadi", "control"}),
    "trajgen": frozenset({"pybullet", "control"}),
    "codegen": frozenset({"pybullet"}),
    "verification.robot": frozenset({"pybullet"}),
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO_ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _sources() -> dict[str, tuple[Path, ast.Module]]:
    sources = {}
    for package in PACKAGES:
        for path in sorted((REPO_ROOT / package).rglob("*.py")):
            sources[_module_name(path)] = (path, ast.parse(path.read_text(), filename=str(path)))
    return sources


def _type_only(tree: ast.Module) -> set[int]:
    """ids of the import nodes under ``if TYPE_CHECKING:`` (never executed at run time)."""
    nodes = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING"):
            nodes.update(id(child) for stmt in node.body for child in ast.walk(stmt))
    return nodes


def _imports(module: str, path: Path, tree: ast.Module, *, run_time_only: bool = False
             ) -> list[tuple[str, int]]:
    """Absolute names imported anywhere in the module, with their line numbers."""
    found = []
    is_package = path.name == "__init__.py"
    skip = _type_only(tree) if run_time_only else set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base[: len(base) - node.level + (1 if is_package else 0)]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            found.append((name, node.lineno))
            # `from pkg import sub` may import a submodule: record it too.
            found += [(f"{name}.{alias.name}", node.lineno) for alias in node.names]
    return found


def _owner(name: str) -> str | None:
    """The layer a module belongs to (verification.robot and .codecheck are layers)."""
    for layer in ("verification.robot", "verification.codecheck"):
        if name == layer or name.startswith(f"{layer}."):
            return layer
    top = name.split(".")[0]
    return top if top in PACKAGES else None


def _may_import(importer: str, imported: str) -> bool:
    source_layer, target_layer = _owner(importer), _owner(imported)
    if target_layer is None:
        return True
    source_package = importer.split(".")[0]
    if imported.split(".")[0] == source_package:
        # Inside one package: only the robot model is kept free of the rest of verification.
        # (its exception root, verification.errors, aside).
        return not (source_layer == "verification.robot" and target_layer != source_layer
                    and imported not in ("verification.errors", "verification"))
    allowed = ALLOWED.get(source_layer or "", ALLOWED[source_package])
    return target_layer in allowed or imported.split(".")[0] in allowed


SOURCES = _sources()


def _resolve(name: str) -> str:
    """The nearest first-party module a name denotes (``pkg.mod.func`` -> ``pkg.mod``)."""
    if _owner(name) is None:
        return name
    while name and name not in SOURCES:
        name = name.rpartition(".")[0]
    return name


def test_every_package_is_read():
    assert {name.split(".")[0] for name in SOURCES} == set(PACKAGES)
    assert "eventplan.cli" in SOURCES and "verification.robot.model" in SOURCES


def test_imports_point_down_only():
    problems = []
    for module, (path, tree) in SOURCES.items():
        for name, line in _imports(module, path, tree):
            name = _resolve(name)
            if not _may_import(module, name):
                problems.append(f"{path.relative_to(REPO_ROOT)}:{line}: {module} imports {name}")
            layer = _owner(module)
            banned = FORBIDDEN_THIRD_PARTY.get(layer or "", frozenset()) | \
                FORBIDDEN_THIRD_PARTY.get(module.split(".")[0], frozenset())
            if name.split(".")[0] in banned:
                problems.append(f"{path.relative_to(REPO_ROOT)}:{line}: {module} imports {name}")
    assert not problems, "\n".join(problems)


def test_no_import_cycle_between_modules():
    """Run-time imports only: ``if TYPE_CHECKING:`` imports never execute."""
    graph = nx.DiGraph()
    for module, (path, tree) in SOURCES.items():
        graph.add_node(module)
        for name, _ in _imports(module, path, tree, run_time_only=True):
            name = _resolve(name)
            # A submodule importing names from its own package's __init__ is not counted:
            # the __init__ is already running when its submodules load.
            if _owner(name) and name != module and not module.startswith(name + "."):
                graph.add_edge(module, name)
    cycles = [c for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(sorted(c)) for c in cycles)


@pytest.mark.parametrize(("importer", "imported", "allowed"), [
    ("petrikit.verify", "trajgen.profile", False),
    ("trajgen.paths", "verification.robot.model", False),
    ("verification.stability.report", "trajgen.profile", True),
    ("verification.robot.model", "verification.sim.world", False),
    ("codegen.printer", "verification.robot.model", True),
    ("codegen.printer", "verification.sim.world", False),
    ("codegen.printer", "eventplan.cli", False),
    ("verification.sim.world", "eventplan.cli", False),
    ("eventplan.cli", "verification.sim.world", True),
    ("verification.robot.errors", "verification.errors", True),
    ("verification.robot.model", "verification.stability.report", False),
])
def test_the_rules_themselves(importer, imported, allowed):
    assert _may_import(importer, imported) is allowed
