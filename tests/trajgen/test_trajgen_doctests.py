"""Run the docstring examples of every trajgen module."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import trajgen

MODULES = sorted(m.name for m in pkgutil.walk_packages(trajgen.__path__, prefix="trajgen."))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {name}"
