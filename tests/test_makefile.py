"""The README's two commands install what they need (``make demo`` failed on a fresh machine
because its step 4, ``verify-code``, ran without frama-c)."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from tests.conftest import REPO_ROOT
from verification.codecheck._run import DEBIAN_PACKAGES
from verification.codecheck.spin import _INSTALL as SPIN_INSTALL


def _dry_run(target: str) -> str:
    """The recipe ``make -n TARGET`` prints (the install line is read from it, so the test
    does not depend on which tools this machine has)."""
    if shutil.which("make") is None:
        pytest.fail("make is not on PATH: the README's commands need it")
    run = subprocess.run(["make", "-n", "-s", target], cwd=REPO_ROOT, capture_output=True,
                         text=True, timeout=60, check=False)
    assert run.returncode == 0, run.stderr
    return run.stdout


def _prerequisites(target: str) -> list[str]:
    text = (REPO_ROOT / "Makefile").read_text()
    found = re.search(rf"^{re.escape(target)}:(.*)$", text, re.MULTILINE)
    assert found is not None, f"no {target} rule in the Makefile"
    return found.group(1).split()


def _packages_installed_by(target: str) -> set[str]:
    recipe = _dry_run(target)
    found = re.search(r"apt-get install -y -qq ([^>]*)>", recipe)
    assert found is not None, f"make -n {target} installs nothing:\n{recipe}"
    return set(found.group(1).split())


def test_demo_installs_the_gate_tools() -> None:
    assert "gate-tools" in _prerequisites("demo")
    needed = {pkg for tool, pkg in DEBIAN_PACKAGES.items() if tool != "gcc"}
    needed |= {command.split()[-1] for tool, command in SPIN_INSTALL.items() if tool != "gcc"}
    assert needed <= _packages_installed_by("gate-tools")


def test_test_installs_the_gate_tools_and_the_browser() -> None:
    assert "code-tools" in _prerequisites("test")
    assert _packages_installed_by("gate-tools") | {"chromium-headless-shell"} <= (
        _packages_installed_by("code-tools"))
