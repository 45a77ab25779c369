"""Scenarios of the plant demo: a computed-torque hold with the stick pushed into arm 1.

This is scaffolding for the carry-task issue (SPEC §4), not the carry task itself: both
arms hold their idle poses under computed-torque control (the "feed-forward and feedback
linearisation" of SPEC §2.3, with a joint-space PD outer loop) while a stick presses on
arm 1's forearm, and the run reports the contact force, the joint errors and the
real-time factor.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, fields
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np

from trajgen.serialise import json_number, json_numbers, json_value
from verification.robot import Payload, Puma560, puma560
from verification.robot.control import joint_pd_torque
from verification.robot.urdf import COLLISION_RADII
from verification.sim.config import WorldConfig
from verification.sim.errors import SimConfigError
from verification.sim.world import StickPush, TwoArmWorld

__all__ = ["HoldResult", "HoldStatus", "controller_model", "run_hold", "stick_push_on_forearm"]

#: A hold whose joint error exceeds this has diverged (rad).
DIVERGED_ERROR_RAD = 0.5


def controller_model(config: WorldConfig, arm: int, payload: Payload | None = None) -> Puma560:
    """The controller's model of one arm of the world that ``config`` describes.

    The same arm as the plant (base, tool, inertia policy), with the motors' reflected
    inertia exactly when the plant has it (``config.rotor_inertia``), and the payload the
    arm holds (:meth:`TwoArmWorld.held_payload`). The world builds none of this: the plant
    does not own the controller's view of the arm (ARCHITECTURE.md).

    Parameters
    ----------
    config : WorldConfig
    arm : int
        0 (arm 1) or 1 (arm 2).
    payload : Payload, optional
        What the arm holds.

    Returns
    -------
    Puma560
    """
    if arm not in (0, 1):
        raise SimConfigError(f"arm index {arm} should be 0 (arm 1) or 1 (arm 2)")
    return puma560(tool=config.tool, base=config.bases[arm],
                   motor_inertia=config.rotor_inertia == "reflected",
                   inertia_policy=config.inertia_policy, payload=payload)


class HoldStatus(StrEnum):
    """How a hold scenario ended."""

    OK = "ok"
    DIVERGED = "diverged"


@dataclass(frozen=True)
class HoldResult:
    """Outcome of :func:`run_hold` (the data ``eventplan sim --json`` prints).

    Attributes
    ----------
    status : HoldStatus
        ``OK``, or ``DIVERGED`` if a joint error exceeded 0.5 rad.
    scenario : str
    duration_s, dt_s : float, s
    steps : int
    wall_s : float, s
        Wall-clock time of the stepping loop.
    real_time_factor : float
        Simulated time / wall time.
    max_joint_error_rad : list of float
        Per arm, max over the run and the joints of ``|q - q_idle|``.
    max_joint_error_free_rad : list of float
        The same, before the stick arrives.
    max_stick_force_n : float, N
        Largest filtered normal contact force on arm 1 (only the stick touches it here).
    peak_raw_stick_force_n : float, N
        The unfiltered peak of the stick's force on arm 1 (first-contact impulse included).
    max_torque_n_m : list of float
        Per arm, largest applied joint torque magnitude.
    saturated_steps : list of int
        Per arm, steps on which some command hit ``tau_max``.
    events : list of dict
    log_path : str or None
    """

    status: HoldStatus
    scenario: str
    duration_s: float
    dt_s: float
    steps: int
    wall_s: float
    real_time_factor: float
    max_joint_error_rad: list[float]
    max_joint_error_free_rad: list[float]
    max_stick_force_n: float
    peak_raw_stick_force_n: float
    max_torque_n_m: list[float]
    saturated_steps: list[int]
    events: list[dict] = field(default_factory=list)
    log_path: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (docs/conventions.md): what ``eventplan sim --json`` prints.

        Returns
        -------
        dict
            One entry per field; floats by :func:`trajgen.serialise.json_number` (an
            infinite real-time factor is ``"inf"``, never NaN).
        """
        data: dict[str, Any] = {f.name: getattr(self, f.name) for f in fields(self)}
        data["status"] = str(self.status)
        for name in ("duration_s", "dt_s", "wall_s", "real_time_factor", "max_stick_force_n",
                     "peak_raw_stick_force_n"):
            data[name] = json_number(data[name])
        for name in ("max_joint_error_rad", "max_joint_error_free_rad", "max_torque_n_m"):
            data[name] = json_numbers(data[name])
        data["saturated_steps"] = [int(v) for v in self.saturated_steps]
        data["events"] = [json_value(event) for event in self.events]
        return data


def stick_push_on_forearm(world: TwoArmWorld, arm: int = 0, t_start_s: float = 1.0,
                          hold_s: float = 2.0, depth_m: float = 0.03) -> StickPush:
    """A horizontal push (along +y) into the middle of an arm's forearm.

    Parameters
    ----------
    world : TwoArmWorld
    arm : int
        0 (arm 1) or 1 (arm 2).
    t_start_s : float, s
        When the stick starts moving in.
    hold_s : float, s
        How long it stays pressed.
    depth_m : float, m
        How far beyond the forearm's surface the stick's hand aims.

    Returns
    -------
    StickPush
    """
    d = np.array([0.0, 1.0, 0.0])
    axis_point = world.link_point(arm, 3, 0.5)
    surface = axis_point - COLLISION_RADII["forearm"] * d
    return StickPush(tuple(surface), tuple(d), t_start_s, hold_s, depth_m)


def run_hold(duration_s: float = 5.0, *, config: WorldConfig | None = None,
             k_p: float = 900.0, k_v: float = 60.0, stick: bool = True,
             stick_start_s: float = 1.0, stick_hold_s: float = 2.0,
             log_path: str | Path | None = None, gui: bool = False) -> HoldResult:
    """Both arms hold their idle poses under computed torque; the stick pushes arm 1.

    Parameters
    ----------
    duration_s : float, s
    config : WorldConfig, optional
    k_p : float, 1/s^2
    k_v : float, 1/s
        Outer-loop gains (default: natural frequency 30 rad/s, critically damped).
    stick : bool
        Push the stick into arm 1's forearm from ``stick_start_s`` for ``stick_hold_s``.
    stick_start_s : float, s
        When the stick starts moving in.
    stick_hold_s : float, s
        How long it stays pressed.
    log_path : path, optional
        Save the step log there (compressed ``.npz``).
    gui : bool

    Returns
    -------
    HoldResult
    """
    if not 0 < duration_s <= 3600:
        raise SimConfigError(f"duration {duration_s} s should be in (0, 3600]")
    if not (0 < k_p < np.inf and 0 < k_v < np.inf):
        raise SimConfigError(f"gains k_p = {k_p}, k_v = {k_v} should be finite and > 0")
    config = config or WorldConfig()
    n_steps = int(round(duration_s / config.dt_s))
    with TwoArmWorld(config, gui=gui, log_steps=n_steps) as world:
        if stick:
            world.push_stick(stick_push_on_forearm(world, 0, stick_start_s, stick_hold_s))
        models = [controller_model(config, i) for i in range(2)]
        refs = [np.asarray(q, dtype=float) for q in config.idle_poses]
        zero = np.zeros(6)
        # load the compiled kernels before the clock starts (first call reads numba's cache)
        joint_pd_torque(models[0], refs[0], zero, refs[0], zero, zero, k_p, k_v)
        models[0].jacob0(refs[0])
        t0 = time.perf_counter()
        for _ in range(n_steps):
            taus = []
            for i in range(2):
                q, qd = world.state(i)
                taus.append(joint_pd_torque(models[i], q, qd, refs[i], zero, zero, k_p, k_v))
            world.step(taus)
        wall = time.perf_counter() - t0
        assert world.log is not None  # created above with n_steps >= 1
        data = world.log.arrays()
        events = list(world.log.events)
        saved = str(world.log.save(log_path)) if log_path is not None else None
    err = np.abs(data["q"] - np.array(refs)[None])
    free = data["t"] < stick_start_s if stick else np.ones(len(data["t"]), bool)
    stick_filtered = np.linalg.norm(data["contact_force_filtered"][:, 0].sum(axis=1), axis=1)
    max_err = err.max(axis=(0, 2))
    saturated = np.any(np.abs(data["tau_cmd"]) > np.abs(data["tau_applied"]) + 1e-12, axis=2)
    return HoldResult(
        status=HoldStatus.OK if max_err.max() < DIVERGED_ERROR_RAD else HoldStatus.DIVERGED,
        scenario="hold",
        duration_s=float(n_steps * config.dt_s), dt_s=config.dt_s, steps=n_steps,
        wall_s=wall,
        real_time_factor=float(n_steps * config.dt_s / wall) if wall > 0 else float("inf"),
        max_joint_error_rad=[float(v) for v in max_err],
        max_joint_error_free_rad=[float(v) for v in err[free].max(axis=(0, 2))]
        if free.any() else [0.0, 0.0],
        max_stick_force_n=float(stick_filtered.max()),
        peak_raw_stick_force_n=float(data["stick_force"][:, 0].max()),
        max_torque_n_m=[float(v) for v in np.abs(data["tau_applied"]).max(axis=(0, 2))],
        saturated_steps=[int(v) for v in saturated.sum(axis=0)],
        events=events, log_path=saved)
