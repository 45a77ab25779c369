# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Stability of the time-based and the non-time-based control laws
#
# A walk through `verification.stability` (docs/stability.md): after feedback linearisation
# each task-space axis is a double integrator; we analyse eq. 5 (PD on a time plan) in
# continuous time and as it runs (sampled, held, delayed), then eq. 6-7 (the same law indexed
# by the travelled length, with the bias) along the path, the blocked arm, and the common
# action reference of SPEC §2.4.

# %%
import matplotlib.pyplot as plt
import numpy as np
import sympy as sp

from trajgen.profile import evaluate, plan_profile, speed_slope
from verification.stability import DEFAULTS, SYNC_DEFAULTS, analyse, jury_conditions
from verification.stability.path_tracking import (
    analyse_event_based,
    goal_linearisation,
    kv_min,
    lyapunov_certificate,
)
from verification.stability.sampled import discrete_poles, is_stable_eigen, stability_boundary
from verification.stability.simulate import simulate_along_path
from verification.stability.stall import (
    stall_force_event_based,
    stall_force_time_based,
    trapezoidal_time_plan,
)
from verification.stability.synchronised import simulate_synchronised

K_P, K_V = DEFAULTS["k_p"], DEFAULTS["k_v"]
T, D = DEFAULTS["period_s"], int(DEFAULTS["delay"])
K0, K1, K2 = DEFAULTS["k0"], DEFAULTS["k1"], DEFAULTS["k2"]

# %% [markdown]
# ## 1. Eq. 5 in continuous time
# $\ddot e + k_v \dot e + k_p e = 0$: stable iff $k_p, k_v > 0$; $\omega_n = \sqrt{k_p}$,
# $\zeta = k_v / (2\sqrt{k_p})$; loop $L(s) = (k_v s + k_p)/s^2$, whose phase
# $-180° + \arctan(k_v\omega/k_p)$ never reaches $-180°$: infinite gain margin.

# %%
report = analyse(K_P, K_V, T, D)
c = report.continuous
print(f"poles {c.poles}, omega_n {c.natural_frequency_rad_s:.2f} rad/s, zeta {c.damping:.3f}")
print(
    f"phase margin {c.phase_margin_deg:.1f} deg, rise {c.rise_time_s * 1e3:.1f} ms, "
    f"settling {c.settling_time_s * 1e3:.1f} ms, overshoot {c.overshoot_percent:.1f} %"
)

# %% [markdown]
# ## 2. As it runs: sampled with zero-order hold and d samples of delay
# Characteristic polynomial $p(z) = z^d (z-1)^2 + \alpha (z+1)/2 + \beta (z-1)$ with
# $\alpha = k_p T^2$, $\beta = k_v T$. Schur-Cohn conditions for $d = 0$ and $d = 1$:

# %%
for d in (0, 1):
    print(d, [sp.factor(expr) for expr in jury_conditions(d)])

# %% [markdown]
# The stable region in the $(k_p, k_v)$ plane for $T$ = 1 ms and several delays: the
# eigenvalue verdict on a grid (shaded) and the D-decomposition boundary (lines) agree.

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
kps = np.geomspace(1e0, 5e5, 90)
kvs = np.geomspace(1e-1, 3e3, 90)
for d, colour in zip((0, 1, 3), ("tab:blue", "tab:green", "tab:red"), strict=True):
    grid = np.array([[is_stable_eigen(p, v, T, d) for p in kps] for v in kvs])
    axes[0].contour(
        kps, kvs, grid.astype(float), levels=[0.5], colors=[colour], linestyles="dotted"
    )
    curve = stability_boundary(T, d)
    keep = (curve[:, 0] > 0) & (curve[:, 1] > 0)
    axes[0].plot(curve[keep, 0], curve[keep, 1], color=colour, label=f"d = {d}")
axes[0].plot([K_P], [K_V], "k*", ms=12, label="default gains")
axes[0].axhline(4.0, color="tab:orange", ls="--", lw=1, label="k_v condition")
axes[0].set(
    xscale="log",
    yscale="log",
    xlabel="k_p [1/s²]",
    ylabel="k_v [1/s]",
    title="sampled stable region, T = 1 ms",
)
axes[0].legend(fontsize=8)
# Pole map: the default gains, and the same loop with the gain scaled up to the margin.
theta = np.linspace(0, 2 * np.pi, 200)
axes[1].plot(np.cos(theta), np.sin(theta), "k-", lw=0.5)
for factor, marker in ((1.0, "o"), (report.discrete.gain_margin, "x")):
    z = discrete_poles(factor * K_P, factor * K_V, T, D)
    axes[1].plot(z.real, z.imag, marker, label=f"gain x {factor:.3g}")
axes[1].set(aspect="equal", xlabel="Re z", ylabel="Im z", title="closed-loop poles")
axes[1].legend(fontsize=8)
fig.tight_layout()
d_ = report.discrete
print(
    f"gain margin {d_.gain_margin:.2f}, phase margin {d_.phase_margin_deg:.1f} deg, "
    f"real/model inertia allowed in ({d_.inertia_ratio_min:.3f}, {d_.inertia_ratio_max})"
)

# %% [markdown]
# ## 3. Eq. 6-7 along the path
# With $s = n\cdot(X - P_0)$ the position term vanishes along the path and the law reads
# $\ddot s = a(s) + k_v (v_d(s) - \dot s) + b(s)$. Differentiating $e = v_d(s) - \dot s$:

# %%
t = sp.symbols("t")
s = sp.Function("s")(t)
v_d, b = sp.Function("v_d"), sp.Function("b")
k_v = sp.symbols("k_v", positive=True)
s_ddot = v_d(s) * sp.diff(v_d(s), s) + k_v * (v_d(s) - sp.diff(s, t)) + b(s)  # a = v_d v_d'
e_dot = sp.diff(v_d(s), t) - s_ddot
e = v_d(s) - sp.diff(s, t)
print(sp.simplify(e_dot - (-(k_v + sp.diff(v_d(s), s)) * e - b(s))))  # 0: SPEC's expression

# %% [markdown]
# $-v_d'(s)$ over the four profile cases: its largest value is $\sqrt{u_m}$, reached on the
# whole final arc, in every case.

# %%
fig, ax = plt.subplots(figsize=(7, 3.5))
for args in [
    (1.0, 0.5, 1.0, 16.0),
    (1.0, 0.1, 1.0, 16.0),
    (0.3, 0.5, 1.0, 16.0),
    (0.1, 0.5, 1.0, 16.0),
]:
    profile = plan_profile(*args)
    grid_s = np.linspace(0, profile.length_m, 4001)[1:-1]
    _, slope = speed_slope(profile, grid_s)
    ax.plot(grid_s / profile.length_m, -slope, label=f"case {profile.case}")
    print(profile.case, "max -v_d' =", float(np.max(-slope)), "sqrt(u_m) =", kv_min(profile))
ax.set(xlabel="s / L", ylabel="-v_d'(s) [1/s]", ylim=(-5, 5))
ax.legend(fontsize=8)

# %% [markdown]
# e along a profile: with $k_v$ above $\sqrt{u_m}$ an initial error dies out; below it, the
# error grows on the final arc (here 20 % too fast when entering it: the arm overshoots).

# %%
profile = plan_profile(0.5, 0.5, 1.0, 16.0)
fig, ax = plt.subplots(figsize=(7, 3.5))
s_entry = profile.arc_starts[6]
v_entry = float(speed_slope(profile, s_entry)[0])
for kv in (2.0, 6.0, 12.0):
    run = simulate_along_path(profile, kv, 0.0, 0.0, 0.0, T, D, s_entry, 1.2 * v_entry, 1.5)
    w = evaluate(profile, run.position_m).w
    ax.plot(run.time_s, np.sqrt(w) - run.velocity_m_s, label=f"k_v = {kv:g} (kv_min 4)")
ax.set(xlabel="t [s]", ylabel="e = v_d(s) - ds/dt [m/s]")
ax.legend(fontsize=8)

# %% [markdown]
# Goal with the bias: linearised on the approach side,
# $\ddot\sigma + k_v\dot\sigma + (k_v\sqrt{u_m} - u_m + k_0k_1k_2)\sigma = 0$: stable iff
# $k_v\sqrt{u_m} + k_0 k_1 k_2 > u_m$. The Lyapunov function
# $E = \dot s^2/2 + \Phi(s)$, $\Phi' = -(a + k_v v_d + b)$, has $\dot E = -k_v \dot s^2$.

# %%
for kv, k0, k2 in ((K_V, K0, K2), (2.0, 0.2, 50.0), (2.0, 0.0, 50.0)):
    g = goal_linearisation(16.0, kv, k0, 1.0, k2)
    cert = lyapunov_certificate(profile, kv, k0, 1.0, k2)
    print(
        f"k_v {kv:g}, k0 {k0:g}, k2 {k2:g}: goal condition {g.condition:.1f} ({g.status}), "
        f"Lyapunov region {cert.status}, spurious rest points {len(cert.spurious_equilibria)}"
    )
event = analyse_event_based(profile, K_V, K0, K1, K2)
print("default gains:", event.status, "kv_min", event.kv_min)

# %% [markdown]
# ## 4. Blocked arm: bounded force (eq. 6-7) against a growing force (eq. 5)

# %%
mass = DEFAULTS["mass_kg"]
plan = trapezoidal_time_plan(0.5, 0.5, 1.0)
t_b = 0.5 * plan.duration_s
held = np.linspace(t_b, t_b + 2.0, 400)
time_based = stall_force_time_based(plan, t_b, held, K_P, K_V, mass)
event_based = stall_force_event_based(profile, float(plan.evaluate(t_b)[0]), K_V, K0, K1, K2, mass)
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(held - t_b, time_based.force_n, label="eq. 5 (time-based)")
ax.axhline(float(event_based.force_n), color="tab:green", label="eq. 6-7 (event-based)")
ax.axhline(event_based.force_bound_n, color="tab:green", ls="--", label="bound a_m + k_v v_m + k0")
ax.set(xlabel="time held [s]", ylabel="contact force [N]", title=f"effective mass {mass:g} kg")
ax.legend(fontsize=8)

# %% [markdown]
# ## 5. Two robots on the common reference (min): stop together, restart together

# %%
# Synchronised events use their own, slower limits and stiffer gains (docs/stability.md §7).
S = SYNC_DEFAULTS
sync = simulate_synchronised(
    [0.6, 0.3], S["v_max"], S["a_max"], S["u_max"], S["k_p"], S["k_v"], S["k0"], S["k1"],
    S["k2"], 0.002, 10.0, blocked_robot=0, blocked=(3.0, 5.0),
)  # fmt: skip
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(sync.time_s, sync.speed_m_s[:, 0], label="robot 1 (blocked 3-5 s)")
ax.plot(sync.time_s, sync.speed_m_s[:, 1], label="robot 2")
ax.set(xlabel="t [s]", ylabel="speed along path [m/s]")
ax.legend(fontsize=8)
print(
    sync.status,
    "halted",
    sync.halted,
    "in",
    sync.halt_time_s,
    "s; reversals",
    sync.speed_reversals,
    "; slack",
    sync.max_slack,
    "m (bound",
    sync.slack_bound,
    "m)",
)
