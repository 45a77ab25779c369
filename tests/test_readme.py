"""The README's examples, run as written and compared with the output it shows.

Every ```console block is a shell session: a line ``$ command`` is run (by bash, in one
temporary folder shared by all blocks, in order, so that a file one example writes is there
for the next), and the lines after it, up to the next ``$`` line, are its expected stdout.
In expected output a line ``...`` stands for any number of lines, and ``...`` inside a
line stands for any text. ``../shared`` in a command
means the shared folder beside the repository. Every ```python block is then run in the
same folder.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REPO_ROOT, shared_path

README = REPO_ROOT / "README.md"
BIN = Path(sys.executable).parent


def _blocks(kind: str) -> list[str]:
    return re.findall(rf"^```{kind}\n(.*?)^```", README.read_text(), flags=re.M | re.S)


def _sessions() -> list[tuple[str, list[str]]]:
    examples: list[tuple[str, list[str]]] = []
    for block in _blocks("console"):
        for line in block.splitlines():
            if line.startswith("$ "):
                examples.append((line[2:].split("  #")[0].strip(), []))
            elif examples:
                examples[-1][1].append(line)
    return examples


def matches(expected: list[str], actual: list[str]) -> bool:
    """Whether the actual lines fit the expected ones (``...`` elisions as documented)."""
    if not expected:
        return not actual
    head, rest = expected[0], expected[1:]
    if head == "...":
        return any(matches(rest, actual[k:]) for k in range(len(actual) + 1))
    if not actual:
        return False
    pattern = ".*".join(re.escape(part) for part in head.split("..."))
    fits = re.fullmatch(pattern, actual[0]) is not None
    return fits and matches(rest, actual[1:])


def test_the_matcher_itself():
    assert matches(["a", "...", "d"], ["a", "b", "c", "d"])
    assert matches(["a b ..."], ["a b c"])
    assert not matches(["a", "d"], ["a", "b", "d"])
    assert not matches(["a"], ["a", "extra"])
    assert not matches(["a x ..."], ["a y"])
    assert matches(["a ... = 2; ..."], ["a b c = 2; d"])
    assert not matches(["a ... = 2"], ["a b = 3"])


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("readme")


@pytest.mark.slow
def test_readme_console_examples(workdir):
    shared = shared_path()
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
    examples = _sessions()
    assert len(examples) >= 5, "the README's console examples were not found"
    failures = []
    for command, expected in examples:
        run = subprocess.run(["bash", "-c", command.replace("../shared", str(shared))],
                             cwd=workdir, env=env, capture_output=True, text=True, timeout=300)
        actual = run.stdout.rstrip("\n").splitlines()
        if run.returncode != 0 or not matches(expected, actual):
            failures.append(f"$ {command}\n(exit {run.returncode})\n--- expected\n"
                            + "\n".join(expected) + "\n--- got\n" + run.stdout + run.stderr)
    assert not failures, "\n\n".join(failures)


@pytest.mark.slow
def test_readme_python_examples(workdir):
    blocks = _blocks("python")
    assert blocks, "the README's python examples were not found"
    if not (workdir / "net.pnml").exists():  # the console examples write it; alone, write it
        subprocess.run([str(BIN / "petrikit"), "export-model", "carry-feedback"],
                       stdout=(workdir / "net.pnml").open("w"), check=True)
    for block in blocks:
        run = subprocess.run([sys.executable, "-c", block], cwd=workdir, capture_output=True,
                             text=True, timeout=300)
        assert run.returncode == 0, f"{block}\n{run.stderr}"
