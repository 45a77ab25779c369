"""Run the docstring examples of every verification.robot and verification.sim module."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import verification.robot
import verification.sim

MODULES = sorted(
    m.name for pkg in (verification.robot, verification.sim)
    for m in pkgutil.walk_packages(pkg.__path__, prefix=pkg.__name__ + ".")
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {name}"
