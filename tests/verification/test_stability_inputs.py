"""Inputs are validated once, at the edge, into frozen values (docs/conventions.md)."""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil

import pytest

import verification.stability as stability
from verification.stability import InvalidParameterError
from verification.stability.inputs import BiasGains, Gains, Sampling
from verification.stability.report import DEFAULTS, analyse


def test_frozen_values_validate_and_cannot_change():
    gains = Gains(25, 10)
    assert (gains.k_p, gains.k_v) == (25.0, 10.0) and isinstance(gains.k_p, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        gains.k_v = -1.0  # type: ignore[misc]
    with pytest.raises(InvalidParameterError, match=r"k_v = -1.0 \[1/s\]"):
        Gains(1.0, -1.0)
    with pytest.raises(InvalidParameterError, match=r"k2 = inf \[1/m\]"):
        BiasGains(0.1, 1.0, float("inf"))
    with pytest.raises(InvalidParameterError, match=r"period = 0.0 \[s\]"):
        Sampling(0.0, 1)
    with pytest.raises(InvalidParameterError, match="delay 1.5 samples"):
        Sampling(0.001, 1.5)  # type: ignore[arg-type]


def test_analyse_checks_each_input_once(monkeypatch):
    """Following k_v through analyse: one check (it was eight before issue 8)."""
    names: list[str] = []
    modules = [importlib.import_module(m.name) for m in
               pkgutil.walk_packages(stability.__path__, prefix="verification.stability.")]
    for module in modules:
        original = getattr(module, "check_nonnegative", None)
        if original is None:
            continue

        def spy(name, *args, _original=original, **kwargs):
            names.append(name)
            return _original(name, *args, **kwargs)

        monkeypatch.setattr(module, "check_nonnegative", spy)
    report = analyse(DEFAULTS["k_p"], DEFAULTS["k_v"])
    assert str(report.status) == "stable"
    assert names.count("k_v") == 1 and names.count("k_p") == 1
    assert sorted(names) == sorted(["mass", "k_p", "k_v", "k0", "k1", "k2"])
