"""Scenarios of the plant demo: a computed-torque hold with the stick pushed into arm 1.

This is scaffolding for the carry-task issue (SPEC §4), not the carry task itself: both
arms hold their idle poses under computed-torque control (the "feed-forward and feedback
linearisation" of SPEC §2.3, with a joint-space PD outer loop) while a stick presses on
arm 1's forearm, and the run reports the contact force, the joint errors and the
real-time factor.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from verification.robot import Puma560
from verification.robot.urdf import COLLISION_RADII
from verification.sim.config import WorldConfig
from verification.sim.errors import SimConfigError
from verification.sim.world import StickPush, TwoArmWorld


def computed_torque(model: Puma560, q: np.ndarray, qd: np.ndarray, q_ref: np.ndarray,
                    qd_ref: np.ndarray, qdd_ref: np.ndarray, k_p: float, k_v: float,
                    ) -> np.ndarray:
    """Computed-torque law ``tau = rne(q, qd, qdd_ref + k_v e_dot + k_p e)``.

    Parameters
    ----------
    model : Puma560
        The controller's model of the arm (payload included when grasped).
    q, qd : np.ndarray, shape (6,), rad and rad/s
        Measured state.
    q_ref, qd_ref, qdd_ref : np.ndarray, shape (6,), rad, rad/s, rad/s^2
        Reference.
    k_p : float, 1/s^2
    k_v : float, 1/s

    Returns
    -------
    np.ndarray, shape (6,), N m
    """
    return model.rne(q, qd, qdd_ref + k_v * (qd_ref - qd) + k_p * (q_ref - q))


@dataclass(frozen=True)
class HoldResult:
    """Outcome of :func:`run_hold` (the data ``eventplan sim --json`` prints).

    Attributes
    ----------
    status : str
        ``"ok"``, or ``"diverged"`` if a joint error exceeded 0.5 rad.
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

    status: str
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

    def to_dict(self) -> dict:
        """Plain JSON-ready data."""
        return asdict(self)


def stick_push_on_forearm(world: TwoArmWorld, arm: int = 0, t_start_s: float = 1.0,
                          hold_s: float = 2.0, depth_m: float = 0.03) -> StickPush:
    """A horizontal push (along +y) into the middle of an arm's forearm."""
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
    log_path : path, optional
        Save the step log there (compressed ``.npz``).
    gui : bool

    Returns
    -------
    HoldResult
    """
    if not 0 < duration_s <= 3600:
        raise SimConfigError(f"duration {duration_s} s should be in (0, 3600]")
    if k_p <= 0 or k_v <= 0:
        raise SimConfigError(f"gains k_p = {k_p}, k_v = {k_v} should be > 0")
    config = config or WorldConfig()
    n_steps = int(round(duration_s / config.dt_s))
    with TwoArmWorld(config, gui=gui, log_steps=n_steps) as world:
        if stick:
            world.push_stick(stick_push_on_forearm(world, 0, stick_start_s, stick_hold_s))
        refs = [np.asarray(q, dtype=float) for q in config.idle_poses]
        zero = np.zeros(6)
        # load the compiled kernels before the clock starts (first call reads numba's cache)
        computed_torque(world.models[0], refs[0], zero, refs[0], zero, zero, k_p, k_v)
        world.models[0].jacob0(refs[0])
        t0 = time.perf_counter()
        for _ in range(n_steps):
            taus = []
            for i in range(2):
                q, qd = world.state(i)
                taus.append(computed_torque(world.models[i], q, qd, refs[i], zero, zero,
                                            k_p, k_v))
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
        status="ok" if max_err.max() < 0.5 else "diverged", scenario="hold",
        duration_s=float(n_steps * config.dt_s), dt_s=config.dt_s, steps=n_steps,
        wall_s=wall, real_time_factor=float(n_steps * config.dt_s / wall),
        max_joint_error_rad=[float(v) for v in max_err],
        max_joint_error_free_rad=[float(v) for v in err[free].max(axis=(0, 2))]
        if free.any() else [0.0, 0.0],
        max_stick_force_n=float(stick_filtered.max()),
        peak_raw_stick_force_n=float(data["stick_force"][:, 0].max()),
        max_torque_n_m=[float(v) for v in np.abs(data["tau_applied"]).max(axis=(0, 2))],
        saturated_steps=[int(v) for v in saturated.sum(axis=0)],
        events=events, log_path=saved)
