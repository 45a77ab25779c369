"""Run the docstring examples of every petrikit module."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import petrikit

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(petrikit.__path__, prefix="petrikit.")
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {name}"
