"""Real-time factor of the two-arm plant under a 1 kHz computed-torque loop.

Run: ``.venv/bin/python benchmarks/bench_sim.py [--seconds S] [--repeats R] [--json]``.

Both arms track a joint-space sinusoid around their idle poses with the computed-torque
law ``tau = ID(q, qd, qdd_ref + k_v e_dot + k_p e)``; the inverse dynamics ID is, in the
same run and the same world, (a) the toolkit's numpy/numba RNE (``Puma560.rne``) and (b)
PyBullet's own ``calculateInverseDynamics`` (plus ``Jm G^2 qdd``, which PyBullet does not
model). The loop includes reading the joint states, saturating and sending the torques,
the plant's rotor-inertia term (``WorldConfig.rotor_inertia``, one mass matrix per arm and
step), stepping PyBullet (1 ms, 50 solver iterations) and the world's per-step contact
query; the step log is off. ``--rotor none`` leaves the rotor term out of the plant. The
process is pinned to one core where the OS allows it. Target (issue 4): at least 10x real
time with numpy dynamics.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from verification.robot.control import computed_torque, joint_pd_torque
from verification.sim.config import WorldConfig
from verification.sim.scenarios import controller_model
from verification.sim.world import TwoArmWorld

K_P, K_V = 900.0, 60.0
AMPLITUDE = np.array([0.3, 0.2, 0.2, 0.5, 0.4, 0.5])  # rad
OMEGA = 2.0 * np.pi * 0.5  # rad/s


def reference(q0: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    return q0 + AMPLITUDE * s, AMPLITUDE * OMEGA * c, -AMPLITUDE * OMEGA**2 * s


def run(dynamics: str, seconds: float, rotor: str = "reflected") -> dict:
    """One timed run; returns wall time, real-time factor and the tracking error."""
    with TwoArmWorld(WorldConfig(rotor_inertia=rotor)) as world:
        dt = world.config.dt_s
        n = int(round(seconds / dt))
        q0 = [np.asarray(q, dtype=float) for q in world.config.idle_poses]
        zero = np.zeros(6)
        models = [controller_model(world.config, i) for i in range(2)]
        joint_pd_torque(models[0], q0[0], zero, q0[0], zero, zero, K_P, K_V)  # warm-up
        for i in range(2):  # start on the reference (position and rate)
            q_ref, qd_ref, _ = reference(q0[i], 0.0)
            world.arms[i].reset(q_ref, qd_ref)
        max_err = 0.0
        t0 = time.perf_counter()
        for k in range(n):
            t = k * dt
            taus = []
            for i in range(2):
                q, qd = world.state(i, noisy=False)
                q_ref, qd_ref, qdd_ref = reference(q0[i], t)
                qdd_cmd = qdd_ref + K_V * (qd_ref - qd) + K_P * (q_ref - q)
                if dynamics == "numpy":
                    taus.append(computed_torque(models[i], q, qd, qdd_cmd))
                else:  # PyBullet knows the rigid links only: add the rotors' Jm G^2 qdd
                    taus.append(world.arms[i].inverse_dynamics(q, qd, qdd_cmd)
                                + models[i].jm_g2 * qdd_cmd)
                max_err = max(max_err, float(np.abs(q_ref - q).max()))
            world.step(taus)
        wall = time.perf_counter() - t0
    return {"dynamics": dynamics, "simulated_s": n * dt, "wall_s": wall,
            "real_time_factor": n * dt / wall, "us_per_step": wall / n * 1e6,
            "max_tracking_error_rad": max_err}


def time_call(fn, repeats: int = 20000) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - t0) / repeats * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated time per run [s]")
    parser.add_argument("--repeats", type=int, default=3, help="runs per variant (best kept)")
    parser.add_argument("--rotor", choices=("reflected", "none"), default="reflected",
                        help="the plant's rotor inertia (WorldConfig.rotor_inertia)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    pinned = None
    if hasattr(os, "sched_setaffinity"):
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        pinned = cpu
    best = {}
    for _ in range(args.repeats):
        for dyn in ("numpy", "pybullet"):
            r = run(dyn, args.seconds, args.rotor)
            if dyn not in best or r["wall_s"] < best[dyn]["wall_s"]:
                best[dyn] = r
    with TwoArmWorld() as world:
        model = controller_model(world.config, 0)
        q = np.asarray(world.config.idle_poses[0])
        qd = np.full(6, 0.3)
        calls = {
            "numpy_rne_us": time_call(lambda: model.rne(q, qd, qd)),
            "pybullet_id_us": time_call(lambda: world.arms[0].inverse_dynamics(q, qd, qd)),
            "numpy_inertia_us": time_call(lambda: model.inertia(q)),
            "pybullet_mass_matrix_us": time_call(lambda: world.arms[0].mass_matrix(q)),
        }
    ratio = best["numpy"]["real_time_factor"] / best["pybullet"]["real_time_factor"]
    out = {"pinned_cpu": pinned, "rotor_inertia": args.rotor, "runs": best, "calls": calls,
           "ratio_numpy_over_pybullet": ratio}
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"two PUMA 560s, computed torque at 1 kHz, {args.seconds:g} s simulated, "
          f"best of {args.repeats}, pinned to CPU {pinned}, rotor inertia {args.rotor}")
    print(f"{'inverse dynamics in the loop':32} {'RTF':>8} {'us/step':>9} {'max err [rad]':>14}")
    for name, label in (("numpy", "numpy RNE (verification.robot)"),
                        ("pybullet", "PyBullet calculateInverseDynamics")):
        r = best[name]
        print(f"{label:32} {r['real_time_factor']:8.2f} {r['us_per_step']:9.1f} "
              f"{r['max_tracking_error_rad']:14.2e}")
    print(f"{'ratio numpy / PyBullet':32} {ratio:8.2f}")
    print("single calls [us]: " + ", ".join(f"{k} {v:.1f}" for k, v in calls.items()))


if __name__ == "__main__":
    main()
