"""Continuous eq. 5: poles, damping, margins, checked against formulas and simulation."""

from __future__ import annotations

import math
import re
import warnings

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

from verification.stability import InvalidParameterError
from verification.stability.continuous import analyse_continuous, closed_loop_poles, loop_transfer

gains = st.one_of(st.just(0.0), st.floats(0.05, 400.0))


def _simulate(k_p: float, k_v: float, t_end: float) -> np.ndarray:
    """Integrate e'' = -k_p e - k_v e' from (1, 0) to t_end: ODE steps, then the exact flow."""
    a = np.array([[0.0, 1.0], [-k_p, -k_v]])
    head = min(t_end, 2.0)
    sol = scipy.integrate.solve_ivp(
        lambda t, x: a @ x, (0.0, head), [1.0, 0.0], method="LSODA", rtol=1e-10, atol=1e-13
    )
    return scipy.linalg.expm(a * (t_end - head)) @ sol.y[:, -1]


@given(gains, gains)
def test_verdict_matches_simulation(k_p, k_v):
    result = analyse_continuous(k_p, k_v)
    poles = np.asarray(result.poles)
    assert np.allclose(np.polyval([1.0, k_v, k_p], poles), 0.0, atol=1e-6 * (1 + k_p))
    if result.is_stable:
        decay = -float(np.max(poles.real))
        final = _simulate(k_p, k_v, 25.0 / decay)
        assert np.max(np.abs(final)) < 1e-6 * max(1.0, math.sqrt(k_p))
    else:
        # With k_p = 0 or k_v = 0 the error never dies out (a pole at 0 or on the jw axis).
        assert result.status == "marginal"
        final = _simulate(k_p, k_v, 50.0)
        if k_p == 0.0:  # a pole at 0: the error settles at a non-zero value (here 1)
            assert final[0] == pytest.approx(1.0, abs=1e-6)
        else:  # poles on the jw axis: the energy is conserved
            energy = 0.5 * final[1] ** 2 + 0.5 * k_p * final[0] ** 2
            assert energy == pytest.approx(0.5 * k_p, rel=1e-5)


@given(st.floats(0.01, 400.0), st.floats(0.01, 100.0))
def test_margins_match_python_control_and_closed_form(k_p, k_v):
    result = analyse_continuous(k_p, k_v)
    assert result.gain_margin == math.inf
    w = result.crossover_rad_s
    assert abs(complex(k_v * 1j * w + k_p) / (1j * w) ** 2) == pytest.approx(1.0, rel=1e-9)
    closed_form = math.degrees(math.atan2(k_v * w, k_p))
    assert result.phase_margin_deg == pytest.approx(closed_form, abs=1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, *_ = control.stability_margins(loop_transfer(k_p, k_v))
    assert pm == pytest.approx(closed_form, abs=1e-3)


@pytest.mark.parametrize(
    ("k_p", "k_v", "damping"), [(100.0, 20.0, 1.0), (100.0, 2.0, 0.1), (4.0, 8.0, 2.0)]
)
def test_natural_frequency_damping_and_step(k_p, k_v, damping):
    result = analyse_continuous(k_p, k_v)
    assert result.natural_frequency_rad_s == pytest.approx(math.sqrt(k_p))
    assert result.damping == pytest.approx(damping)
    t = np.linspace(0.0, 10.0 * result.settling_time_s, 20001)
    _, y = control.step_response(control.tf([k_v, k_p], [1.0, k_v, k_p]), t)
    settled = np.flatnonzero(np.abs(y - 1.0) > 0.02)
    assert t[settled[-1] + 1] == pytest.approx(result.settling_time_s, rel=0.02)
    assert 100.0 * (np.max(y) - 1.0) == pytest.approx(result.overshoot_percent, abs=0.1)


def test_bad_gains_are_refused():
    message = "k_v = -1.0 [1/s] should be a finite number larger than"
    with pytest.raises(InvalidParameterError, match=re.escape(message)):
        closed_loop_poles(1.0, -1.0)
    with pytest.raises(ValueError, match=re.escape("k_p = inf [1/s^2] should be a finite number")):
        analyse_continuous(math.inf, 1.0)
