"""Every result of verification.stability serialises by one ``to_dict()`` (docs/conventions.md)."""

from __future__ import annotations

import json
import math

import numpy as np

from trajgen.profile import plan_profile
from verification.stability.continuous import analyse_continuous
from verification.stability.path_tracking import (
    analyse_event_based,
    goal_linearisation,
    lyapunov_certificate,
)
from verification.stability.report import DEFAULTS, analyse, recommend_gains
from verification.stability.sampled import analyse_sampled
from verification.stability.simulate import simulate_along_path, simulate_pd_error
from verification.stability.stall import (
    stall_force_event_based,
    stall_force_time_based,
    trapezoidal_time_plan,
)
from verification.stability.status import Stability
from verification.stability.synchronised import simulate_synchronised

PROFILE = plan_profile(0.5, 0.5, 1.0, 16.0)


def _json(result) -> dict:
    data = result.to_dict()
    assert json.loads(json.dumps(data, allow_nan=False)) == data   # JSON-ready, no NaN/inf
    return data


def test_every_result_has_a_json_ready_to_dict():
    plan = trapezoidal_time_plan(0.5, 0.5, 1.0)
    results = [
        analyse_continuous(25.0, 10.0),
        analyse_continuous(0.0, 0.0),               # NaN metrics become null
        analyse_sampled(25.0, 10.0, 0.001, 1),
        analyse_sampled(1e6, 10.0, 0.001, 1),       # unstable: margins undefined
        goal_linearisation(16.0, 10.0, 0.1, 1.0, 10.0),
        lyapunov_certificate(PROFILE, 10.0, 0.1, 1.0, 10.0),   # global: level "inf"
        analyse_event_based(PROFILE, 10.0, 0.1, 1.0, 10.0),
        stall_force_event_based(PROFILE, np.array([0.1, 0.25]), 10.0, 0.1, 1.0, 10.0, 26.0),
        plan,
        stall_force_time_based(plan, 0.5, np.array([0.5, 1.5]), 25.0, 10.0, 26.0),
        simulate_pd_error(100.0, 20.0, 0.001, 1, 1.0, 0.0, 50),
        simulate_along_path(PROFILE, 10.0, 0.1, 1.0, 10.0, 0.001, 1, 0.0, 0.0, 0.05),
        simulate_synchronised([0.6, 0.3], 0.15, 0.3, 16.0, 263.5, 32.46, 0.1, 1.0, 10.0,
                              0.002, 0.1),
        recommend_gains(PROFILE, 0.1, 1.0, 10.0, 0.001, 1),
        analyse(DEFAULTS["k_p"], DEFAULTS["k_v"]),
    ]
    for result in results:
        _json(result)
    assert _json(results[5])["level"] == "inf"
    assert _json(results[1])["rise_time"] is None
    assert _json(results[0])["status"] == "stable" == Stability.STABLE


def test_the_report_is_made_of_its_parts():
    report = analyse(DEFAULTS["k_p"], DEFAULTS["k_v"])
    data = _json(report)
    assert data["continuous"] == report.continuous.to_dict()
    assert data["discrete"] == report.discrete.to_dict()
    assert data["event_based"] == {"profile_case": "A", **report.event_based.to_dict()}
    assert data["stall"]["force_bound_event_based"] == report.stall_event_based.force_bound_n
    assert math.isclose(data["inputs"]["k_v"], DEFAULTS["k_v"])
