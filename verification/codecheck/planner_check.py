"""The generated profile planner against ``trajgen.profile.plan_profile`` (issue 10 §2).

Agreement is checked table by table: every entry within 1e-12 of the table's scale (the
largest finite |entry| of trajgen's table; for arc starts and lengths max(|s0|, L), since
trajgen's arc 4 length is s4 - s3, rounded at the magnitude of s0). The case must be the
same, except on a threshold, where the two sides' rounding may pick either neighbour: there
the tables must still agree (the cases meet continuously, ``trajgen.derivation.continuity``).
Where trajgen's rest-to-rest profile holds an infinity (the divergent clock), the generated
one holds 0 and its ``divergent`` flag.

:func:`check_planner` runs a generated planner (the C through cffi, or the Python) on
:data:`FIXED_PROBLEMS` — one problem per case A–D, from rest, from a start speed and from
v_max itself — and
reports every mismatch; the property tests in ``tests/codegen`` draw many more.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from trajgen.profile import Profile, plan_profile
from trajgen.regularisation import StartSpeed

__all__ = ["FIXED_PROBLEMS", "TABLES", "TOLERANCE", "PlannerCheckResult", "check_planner",
           "mismatches", "on_threshold", "reference"]

TOLERANCE = 1e-12
TABLES = ("arc_starts", "arc_lengths", "arc_levels", "arc_w", "arc_a", "arc_t", "arc_times")
#: (L [m], v_max [m/s], a_max [m/s²], u_max [1/s²]): cases A, B, C, D.
FIXED_PROBLEMS = ((0.8, 0.5, 1.0, 20.0), (2.0, 0.5, 1.0, 2.0), (0.2, 0.5, 1.0, 20.0),
                  (0.1, 0.5, 1.0, 20.0))
#: The start speeds squared tried with each problem [m²/s²] (0: rest to rest), besides the
#: start at v_max itself (w0 = v_max², a cruise: the edge of the accepted range).
START_W = (0.0, 0.01)

Plan = Callable[..., tuple[int, dict[str, Any]]]


def reference(length_m: float, v_max: float, a_max: float, u_max: float, s0: float,
              w0: float) -> Profile:
    """trajgen's profile for the generated planner's inputs.

    Parameters
    ----------
    length_m, v_max, a_max, u_max : float
        L [m] and the limits [m/s, m/s², 1/s²].
    s0 : float
        Path start [m].
    w0 : float
        Start speed squared [m²/s²]; 0 for rest to rest.

    Returns
    -------
    Profile
    """
    reg = StartSpeed(w0) if w0 > 0.0 else None
    return plan_profile(length_m, v_max, a_max, u_max, s0=s0, regularisation=reg)


def on_threshold(inputs: tuple[float, ...], tol: float = 1e-12) -> bool:
    """Whether the inputs lie within ``tol`` (relative) of a threshold between two cases.

    Parameters
    ----------
    inputs : tuple of float
        ``(L, v_max, a_max, u_max, s0, w0)``.
    tol : float
        Relative distance.

    Returns
    -------
    bool
    """
    length, v_max, a_max, u_max, _, w0 = inputs
    rise = v_max * v_max - w0
    alpha = a_max / u_max
    pairs = [(u_max * rise, 2.0 * a_max * a_max), (length, rise / a_max + 2.0 * alpha),
             (length, 4.0 * alpha), (length, 4.0 * math.sqrt(rise / (2.0 * u_max)))]
    return any(abs(x - y) <= tol * max(abs(x), abs(y)) for x, y in pairs)


def mismatches(record: dict[str, Any], ref: Profile, inputs: tuple[float, ...],
               tol: float = TOLERANCE) -> list[str]:
    """Every way a generated profile differs from trajgen's (empty when they agree).

    Parameters
    ----------
    record : dict
        The generated planner's struct (``CPlanner.plan`` or the Python's ``plan_profile``).
    ref : Profile
        trajgen's profile for the same inputs (:func:`reference`).
    inputs : tuple of float
        ``(L, v_max, a_max, u_max, s0, w0)``.
    tol : float
        Relative tolerance.

    Returns
    -------
    list of str
        One line per difference.
    """
    out = []
    if record["case"] != str(ref.case) and not on_threshold(inputs):
        out.append(f"case {record['case']} against trajgen's {ref.case}")
    if record["divergent"] != (str(ref.status) == "divergent"):
        out.append(f"divergent {record['divergent']} against status {ref.status}")
    length, s0 = inputs[0], inputs[4]
    for name in TABLES:
        ours, theirs = record[name], getattr(ref, name)
        finite = [abs(x) for x in theirs if math.isfinite(x)]
        scale = max(abs(s0), length) if name in ("arc_starts", "arc_lengths") else \
            max(finite, default=0.0)
        for k, (x, y) in enumerate(zip(ours, theirs, strict=True)):
            if math.isinf(y):           # divergent: the generated code holds 0 and the flag
                if not (x == 0.0 and record["divergent"]):
                    out.append(f"{name}[{k}] = {x!r}, trajgen {y!r}")
            elif not math.isfinite(x):
                out.append(f"{name}[{k}] = {x!r}, trajgen {y!r}")
            elif abs(x - y) > tol * scale:
                out.append(f"{name}[{k}] = {x!r}, trajgen {y!r} (scale {scale:.3g})")
    for name in ("a_peak", "w_peak", "duration_s"):
        x, y = record[name], getattr(ref, name)
        if math.isinf(y) and x == 0.0 and record["divergent"]:
            continue
        if not (x == y or abs(x - y) <= tol * abs(y)):
            out.append(f"{name} = {x!r}, trajgen {y!r}")
    return out


@dataclass(frozen=True)
class PlannerCheckResult:
    """A generated planner on the fixed problems.

    Attributes
    ----------
    passed : bool
        Every problem planned (code 0) and agreeing with trajgen.
    problems : int
        Problems run.
    failed : tuple of str
        One line per failing problem: its inputs and its first difference.
    seconds : float
    """

    passed: bool
    problems: int
    failed: tuple[str, ...]
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """The JSON form.

        Returns
        -------
        dict
            JSON-ready values.
        """
        return {"passed": self.passed, "problems": self.problems, "failed": list(self.failed),
                "tolerance": TOLERANCE, "seconds": self.seconds}


def check_planner(plan: Plan) -> PlannerCheckResult:
    """Run a generated planner on :data:`FIXED_PROBLEMS` from rest and from a start speed.

    Parameters
    ----------
    plan : callable
        ``plan(L, v_max, a_max, u_max, s0, w0) -> (code, record)``.

    Returns
    -------
    PlannerCheckResult
    """
    started = time.perf_counter()
    failed = []
    count = 0
    for problem in FIXED_PROBLEMS:
        for w0 in (*START_W, problem[1] ** 2):
            inputs = (*problem, 0.0, w0)
            count += 1
            code, record = plan(*inputs)
            if code != 0:
                failed.append(f"{inputs}: error code {code}")
                continue
            found = mismatches(record, reference(*inputs), inputs)
            if found:
                failed.append(f"{inputs}: {found[0]}" + (f" (+{len(found) - 1} more)"
                                                         if len(found) > 1 else ""))
    return PlannerCheckResult(passed=not failed, problems=count, failed=tuple(failed),
                              seconds=time.perf_counter() - started)
