"""Back-to-back: the generated C, the generated Python and the reference controller (issue 10 §2).

The reference is the pipeline of :mod:`eventplan.controller.law` (``arm_state ->
event_reference | reference | hold -> task_acceleration -> arm_torque``) on the
:mod:`verification.robot` model; the generated controllers are
:class:`eventplan.controller.generated.GeneratedController` over the C and the Python
printed from one description. For one input (an arm, a step, q, qd):

- the C and the Python agree bit for bit: every output (torques, task acceleration,
  twist, tool point, s, reference, flags) is the same double;
- each agrees with the reference to ``1e-12`` relative, in the max norm with a floor:
  ``|x_gen - x_ref|_inf <= 1e-12 max(|x_ref|_inf, 1)`` for the torques [N m] and for the
  task-space acceleration ``u`` [m/s², rad/s²] (u is compared too because saturation would
  hide a difference in the torque).

The inputs are the carry task's real steps (:func:`carry_steps`: each arm's Cartesian
steps, planned with :func:`~eventplan.controller.paths.plan_arm_path` from pose to pose with
the event's limits, gains and bias) and configurations near them: the analytic inverse
kinematics of poses along the path (:func:`path_configurations`), plus a perturbation.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from eventplan.controller.generated import GeneratedController
from eventplan.controller.law import (
    Reference,
    arm_state,
    arm_torque,
    event_reference,
    hold_acceleration,
    task_acceleration,
    time_reference,
)
from eventplan.controller.paths import ArmPath, plan_arm_path
from eventplan.task.model import Bias, Gains, Motion, TaskModel
from trajgen.profile import Profile
from trajgen.serialise import json_number
from verification.robot import IKStatus, Puma560, ikine_a

__all__ = ["RELATIVE_TOLERANCE", "BackToBackResult", "CarryStep", "Comparison", "Status",
           "back_to_back", "carry_steps", "compare", "path_configurations", "reference_step"]

#: Agreement required between a generated controller and the reference (relative, max norm).
RELATIVE_TOLERANCE = 1e-12


@dataclass(frozen=True, eq=False)
class CarryStep:
    """One arm's Cartesian step of a task, as the runner plans it.

    Attributes
    ----------
    transition : str
        The event.
    arm : int
        The arm's index.
    path : ArmPath
        The planned path.
    gains : Gains
    bias : Bias
    """

    transition: str
    arm: int
    path: ArmPath
    gains: Gains
    bias: Bias


def carry_steps(task: TaskModel) -> tuple[CarryStep, ...]:
    """Every Cartesian step of a task, each arm starting from its idle pose.

    Parameters
    ----------
    task : TaskModel
        The task (the workpiece at its start position stands for the vision's location).

    Returns
    -------
    tuple of CarryStep
        In event order.
    """
    names = [arm.name for arm in task.arms]
    location = np.asarray(task.workpiece.start_m, dtype=float)
    at = {arm.name: task.poses[task.idle[arm.name]] for arm in task.arms}
    steps = []
    for transition, row in task.events.items():
        for step in row.steps:
            if step.motion is not Motion.CARTESIAN:
                continue
            for arm, target in zip(step.arms, step.targets, strict=True):
                start, goal = at[arm], task.poses[target]
                path = plan_arm_path(
                    arm, start.transform(location if start.from_vision else None),
                    goal.transform(location if goal.from_vision else None), row.limits)
                at[arm] = goal
                if path is not None:
                    steps.append(CarryStep(transition, names.index(arm), path, row.gains,
                                           row.bias))
    return tuple(steps)


def path_configurations(model: Puma560, path: ArmPath, ik_config: str, n: int = 11,
                        overshoot: float = 0.05) -> np.ndarray:
    """Joint angles of poses along a path (analytic inverse kinematics).

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm (tool included).
    path : ArmPath
        The path.
    ik_config : str
        The arm's configuration flags.
    n : int
        Number of poses, evenly in s over ``[-overshoot L, (1 + overshoot) L]``: the tool
        point on the segment's line (past its ends too), the orientation held at the ends.
    overshoot : float
        Fraction of L before the start and past the goal.

    Returns
    -------
    np.ndarray, shape (m, 6), rad
        The solutions found (m <= n).
    """
    out = []
    for s in np.linspace(-overshoot * path.s_f, (1.0 + overshoot) * path.s_f, n):
        position, rotation = path.pose_at(float(s))
        if path.segment is not None:
            # on the segment's line past both ends too (pose_at holds the ends): an arm pushed
            # behind its start or past its goal, where the reference clips and the arm does not
            position = path.p0_m + float(s) * path.segment.direction_cosines
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = rotation, position
        solution = ikine_a(model, T, ik_config)
        if solution.status is IKStatus.OK:
            out.append(solution.q)
    return np.array(out).reshape(-1, 6)


def reference_step(model: Puma560, step: CarryStep, q_rad: np.ndarray, qd_rad_s: np.ndarray,
                   mode: str = "event", ref: Reference | None = None,
                   hold_pose: np.ndarray | None = None, time_profile: Profile | None = None,
                   t_s: float = 0.0) -> tuple[np.ndarray, bool, np.ndarray]:
    """The reference pipeline of :mod:`eventplan.controller.law` for one input.

    Parameters
    ----------
    model : Puma560
        The controller's model (payload included when one is held).
    step : CarryStep
        The step.
    q_rad, qd_rad_s : np.ndarray, shape (6,)
        Measured joint angles [rad] and rates [rad/s].
    mode : {"event", "reference", "hold", "time"}
        The source of the reference.
    ref : Reference, optional
        The given reference (mode "reference").
    hold_pose : np.ndarray, shape (4, 4), optional
        The pose held (mode "hold").
    time_profile : Profile, optional
        The path's length planned in time (mode "time").
    t_s : float
        Time since the step started [s] (mode "time").

    Returns
    -------
    tau_n_m : np.ndarray, shape (6,), N m
    saturated : bool
    u : np.ndarray, shape (6,)
        The task-space acceleration [m/s², rad/s²].
    """
    state = arm_state(model, q_rad, qd_rad_s)
    if mode == "hold":
        assert hold_pose is not None
        u = hold_acceleration(hold_pose, state, step.gains)
    else:
        if mode == "event":
            s = step.path.measure(state.position_m, state.rotation)
            ref = event_reference(step.path, s, step.bias)
        elif mode == "time":
            assert time_profile is not None
            ref = time_reference(t_s, time_profile)
        assert ref is not None
        u = task_acceleration(step.path, ref, state, step.gains, event_based=mode != "time")
    tau, saturated = arm_torque(model, state, u)
    return tau, saturated, u


@dataclass(frozen=True)
class Comparison:
    """One input through the C, the Python and the reference.

    Attributes
    ----------
    bit_exact : bool
        Every output of the C equals the Python's.
    tau_error, u_error : float
        The larger of the two generated controllers' relative errors against the reference
        (max norm, floor 1) on the torques and on the task acceleration.
    flags : int
        The step's flags (the same in C and Python when ``bit_exact``).
    """

    bit_exact: bool
    tau_error: float
    u_error: float
    flags: int


def _relative(x: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(x - ref)) / max(float(np.max(np.abs(ref))), 1.0))


def compare(c: GeneratedController, py: GeneratedController, model: Puma560, step: CarryStep,
            q_rad: np.ndarray, qd_rad_s: np.ndarray, mode: str = "event",
            ref: Reference | None = None, hold_pose: np.ndarray | None = None,
            time_profile: Profile | None = None, t_s: float = 0.0) -> Comparison:
    """Run one input through both generated controllers and the reference.

    Parameters
    ----------
    c, py : GeneratedController
        The generated C and the generated Python, for the same arms.
    model : Puma560
        The reference's model of ``step.arm`` (payload as set in both controllers).
    step : CarryStep
        The step.
    q_rad, qd_rad_s : np.ndarray, shape (6,)
        Measured joint angles [rad] and rates [rad/s].
    mode : {"event", "reference", "hold", "time"}
        The source of the reference.
    ref : Reference, optional
        Mode "reference".
    hold_pose : np.ndarray, shape (4, 4), optional
        Mode "hold".
    time_profile : Profile, optional
        Mode "time": the path's length planned in time.
    t_s : float
        Mode "time": time since the step started [s].

    Returns
    -------
    Comparison
    """
    outputs = []
    for ctl in (c, py):
        if mode == "event":
            ctl.event_torque(step.arm, step.path, step.gains, step.bias, q_rad, qd_rad_s)
        elif mode == "reference":
            assert ref is not None
            ctl.reference_torque(step.arm, step.path, ref, step.gains, q_rad, qd_rad_s)
        elif mode == "time":
            assert time_profile is not None
            ctl.time_torque(step.arm, step.path, time_profile, t_s, step.gains, q_rad, qd_rad_s)
        else:
            assert hold_pose is not None
            ctl.hold_torque(step.arm, hold_pose, step.gains, q_rad, qd_rad_s)
        outputs.append(ctl.output())
    tau_ref, _, u_ref = reference_step(model, step, q_rad, qd_rad_s, mode, ref, hold_pose,
                                       time_profile, t_s)
    errors = [(_relative(np.array(o["tau"]), tau_ref), _relative(np.array(o["u"]), u_ref))
              for o in outputs]
    return Comparison(bit_exact=outputs[0] == outputs[1],
                      tau_error=max(e[0] for e in errors), u_error=max(e[1] for e in errors),
                      flags=int(outputs[0]["flags"]))


class Status(StrEnum):
    """``pass``: every input bit-exact between C and Python and within the tolerance."""

    PASS = "pass"
    FAIL = "fail"


@dataclass(frozen=True)
class BackToBackResult:
    """The ``back_to_back`` check's verdict and figures.

    Attributes
    ----------
    status : Status
    examples : int
        Inputs compared.
    mismatches : int
        Inputs where the C and the Python differ in any bit.
    max_tau_error, max_u_error : float
        Largest relative error against the reference (max norm, floor 1).
    tolerance : float
        :data:`RELATIVE_TOLERANCE`.
    """

    status: Status
    examples: int
    mismatches: int
    max_tau_error: float
    max_u_error: float
    tolerance: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data.

        Returns
        -------
        dict
            The fields by name.
        """
        return {"status": str(self.status), "examples": self.examples,
                "mismatches": self.mismatches,
                "max_tau_error": json_number(self.max_tau_error),
                "max_u_error": json_number(self.max_u_error),
                "tolerance": json_number(self.tolerance)}


def back_to_back(task: TaskModel, models: list[Puma560], c: GeneratedController,
                 py: GeneratedController, examples: int = 200, seed: int = 0,
                 noise_rad: float = 0.01, qd_max_rad_s: float = 0.5) -> BackToBackResult:
    """The ``back_to_back`` check over seeded inputs near the task's steps.

    Parameters
    ----------
    task : TaskModel
        The task.
    models : list of Puma560
        The reference's models of the arms (without payload, as set in the controllers).
    c, py : GeneratedController
        The generated C and Python.
    examples : int
        Inputs to compare.
    seed : int
        Seed of the inputs.
    noise_rad : float
        Standard deviation of the perturbation of q [rad].
    qd_max_rad_s : float
        Joint rates uniform in ``[-qd_max, qd_max]`` [rad/s].

    Returns
    -------
    BackToBackResult
    """
    rng = np.random.default_rng(seed)
    steps = carry_steps(task)
    configs = [path_configurations(models[s.arm], s.path, task.arms[s.arm].ik_config)
               for s in steps]
    mismatches, tau_error, u_error = 0, 0.0, 0.0
    for n in range(examples):
        k = n % len(steps)
        if not len(configs[k]):
            continue
        q = configs[k][rng.integers(len(configs[k]))] + rng.normal(0.0, noise_rad, 6)
        qd = rng.uniform(-qd_max_rad_s, qd_max_rad_s, 6)
        result = compare(c, py, models[steps[k].arm], steps[k], q, qd)
        mismatches += not result.bit_exact
        tau_error = max(tau_error, result.tau_error)
        u_error = max(u_error, result.u_error)
    ok = mismatches == 0 and max(tau_error, u_error) <= RELATIVE_TOLERANCE
    return BackToBackResult(Status.PASS if ok else Status.FAIL, examples, mismatches, tau_error,
                            u_error, RELATIVE_TOLERANCE)
