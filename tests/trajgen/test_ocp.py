"""trajgen.ocp: CasADi/ipopt reproduces the closed form, and converges as it should."""

from __future__ import annotations

import math

import numpy as np
import pytest

from trajgen.errors import LimitError, OcpError
from trajgen.ocp import (
    CostEpsilon,
    distinct_switch_points,
    extract_switch_points,
    grid_convergence,
    regularisation_convergence,
    solve_ocp,
)
from trajgen.profile import plan_profile
from trajgen.regularisation import StartSpeed

CASES = {
    "A": (10.0, 2.0, 1.0, 1.0),
    "B": (10.0, 1.0, 1.0, 1.0),
    "C": (5.0, 2.0, 1.0, 1.0),
    "D": (2.0, 2.0, 1.0, 1.0),
    "A, scaled": (3.7, 0.8, 2.5, 40.0),
}


def test_switch_extraction_keeps_the_integral_of_u():
    u = np.array([1, 1, 0.5, 0, 0, -1, -1, -0.25, 0, 1.0])
    assert extract_switch_points(u, 0.5) == pytest.approx((1.25, 2.5, 3.625, 4.5))
    # A switch smeared over two intervals: + for 2.6 intervals, then -.
    u = np.array([1, 1, 0.2, -0.8, -1, -1.0])
    assert extract_switch_points(u, 1.0) == pytest.approx((2.7,))


def test_distinct_switch_points_merge_empty_arcs():
    assert distinct_switch_points(plan_profile(5.0, 2.0, 1.0, 1.0)) == (1.0, 1.5, 3.5, 4.0)
    assert len(distinct_switch_points(plan_profile(10.0, 2.0, 1.0, 1.0))) == 6


@pytest.mark.casadi
@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("kind", ["w0", "epsilon"])
def test_ocp_reproduces_the_closed_form(name, kind):
    length, v_max, a_max, u_max = CASES[name]
    reg = StartSpeed(1e-2 * v_max**2) if kind == "w0" else CostEpsilon(1e-2 * v_max**2)
    result = solve_ocp(length, v_max, a_max, u_max, regularisation=reg, n_intervals=200)
    h = length / 200
    assert len(result.switch_points) == len(result.closed_form_switch_points)
    assert result.max_switch_deviation < h
    assert result.max_w_deviation < 1e-2
    assert result.max_a_deviation * a_max < 2 * u_max * h   # a jumps by u h across a switch
    if kind == "w0":
        assert result.cost == pytest.approx(result.closed_form.duration_s, rel=1e-4)
    else:
        assert math.isinf(result.closed_form.duration_s)   # compared with the pure profile


@pytest.mark.casadi
@pytest.mark.parametrize("name", ["A", "B", "A, scaled"])
def test_grid_refinement_converges(name):
    table = grid_convergence(*CASES[name], regularisation=StartSpeed(1e-2 * CASES[name][1]**2),
                             grids=(50, 100, 200, 400, 800))
    dev, h, cost = table.column("switch_dev"), table.column("h"), table.column("cost_rel_error")
    assert np.all(dev[1:] < h[1:])                 # within one grid step from N = 100 on
    assert dev[-1] < 0.1 * dev[0] and cost[-1] < 0.1 * cost[0]
    assert table.column("w_dev")[-1] < table.column("w_dev")[0]
    assert "switch_dev" in table.to_text().splitlines()[0]


@pytest.mark.casadi
def test_vanishing_start_speed_converges_to_the_pure_profile():
    length = CASES["A"][0]
    table = regularisation_convergence(*CASES["A"], fractions=(1e-1, 1e-2, 1e-3, 1e-4),
                                       n_intervals=400)
    dev = table.column("switch_dev_pure")
    assert dev[0] > dev[1] > dev[2]                 # shrinks with w0 ...
    assert dev[3] <= 2 * length / 400               # ... down to the grid's resolution
    assert np.all(np.diff(table.column("w_dev_pure")) < 0)


@pytest.mark.casadi
def test_cost_epsilon_does_not_move_the_switching_points():
    length = CASES["B"][0]
    table = regularisation_convergence(*CASES["B"], fractions=(1e-1, 1e-2, 1e-3), kind="epsilon",
                                       n_intervals=400)
    assert np.all(table.column("switch_dev_pure") <= 2 * length / 400)


@pytest.mark.casadi
def test_a_failed_solve_raises():
    with pytest.raises(OcpError, match="ipopt: Maximum_Iterations_Exceeded"):
        solve_ocp(*CASES["A"], regularisation=StartSpeed(0.04), max_iterations=2)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"regularisation": StartSpeed(0.04), "n_intervals": 4},
     "grid intervals n_intervals = 4 should be an integer of at least 8"),
    ({"regularisation": 0.1}, "regularisation = 0.1 should be a StartSpeed or a CostEpsilon"),
])
def test_invalid_arguments(kwargs, message):
    with pytest.raises(LimitError, match=message):
        solve_ocp(*CASES["A"], **kwargs)


def test_cost_epsilon_validates():
    with pytest.raises(LimitError, match="cost regularisation eps = -1.0"):
        CostEpsilon(-1)


def test_the_time_limit_is_validated():
    with pytest.raises(LimitError, match=r"time limit max_seconds = 0.0 \[s\] should be"):
        solve_ocp(*CASES["A"], regularisation=StartSpeed(0.04), max_seconds=0.0)


def test_convergence_table_to_dict_is_json_ready():
    import json

    from trajgen.ocp import ConvergenceTable

    table = ConvergenceTable(("N", "cost_rel_error"), ((25, math.nan), (50, 1e-3)))
    data = table.to_dict()
    assert json.loads(json.dumps(data, allow_nan=False)) == data
    assert data == {"columns": ["N", "cost_rel_error"], "rows": [[25, None], [50, 1e-3]]}
