# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The profile in every case, the divergence at rest, and the regularisations
#
# `trajgen.profile.plan_profile` for the four cases of eq. 4 ($\alpha = a_m/u_m$,
# $\rho = u_m w_m / (2 a_m^2)$): u, a, w, v against s, and v against t. Without a
# regularisation the time is infinite (the robot never leaves $s_0$), so the time plots
# use a start/stop speed $w_0 = 10^{-3} w_m$.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np

from trajgen.jerk import plan_jerk_limited
from trajgen.plotting import profile_curves
from trajgen.profile import plan_profile
from trajgen.regularisation import StartSpeed, Truncation, VelocityBias

EXAMPLES = {
    "A: a_max and w_max": (10.0, 2.0, 1.0, 1.0),
    "B: w_max only": (10.0, 1.0, 1.0, 1.0),
    "C: a_max only": (5.0, 2.0, 1.0, 1.0),
    "D: neither": (2.0, 2.0, 1.0, 1.0),
}
fig, axes = plt.subplots(5, 4, figsize=(14, 11), sharex="col", layout="constrained")
for j, (name, lim) in enumerate(EXAMPLES.items()):
    p = plan_profile(*lim, regularisation=StartSpeed(1e-3 * lim[1] ** 2))
    c = profile_curves(p)
    for i, key in enumerate(("u", "a", "w", "v")):
        axes[i, j].plot(c["s"], c[key], drawstyle="steps-post" if key == "u" else "default")
        axes[i, j].set_ylabel(key)
    axes[3, j].set_xlabel("s [m]")
    axes[4, j].remove()
    ax = fig.add_subplot(5, 4, 17 + j)
    ax.plot(c["t"], c["v"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("v [m/s]")
    axes[0, j].set_title(f"case {name}\nduration {p.duration_s:.3f} s")
plt.show()

# %% [markdown]
# ## The divergence at rest
# Near $s_0$, $w = u_m (s - s_0)^2$, so $v = \sqrt{u_m}(s - s_0)$ and
# $t(s) = \ln((s - s_0)/\delta)/\sqrt{u_m} + \dots$: every decade of $\delta$ adds
# $2 \ln 10/\sqrt{u_m}$ to the duration. The pure s-domain robot never starts.

# %%
deltas = np.logspace(-1, -12, 12)
durations = [plan_profile(*EXAMPLES["A: a_max and w_max"],
                          regularisation=Truncation(x)).duration_s for x in deltas]
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.semilogx(deltas, durations, "o-")
ax.set_xlabel("truncation delta [m]")
ax.set_ylabel("duration [s]")
ax.invert_xaxis()
plt.show()
print("step per decade:", np.round(np.diff(durations), 6), "expected",
      round(2 * math.log(10), 6))

# %% [markdown]
# ## The three regularisations
# - **w0**: start and stop at $v_0 = \sqrt{w_0}$ (the profile itself changes);
# - **delta**: time only $[s_0 + \delta, s_f - \delta]$ (the profile is unchanged);
# - **bias**: $ds/dt = \sqrt{w(s)} + b$ (the profile is unchanged, the robot is pushed along,
#   as the bias of eq. 7 does).
#
# Each gives a finite duration that grows as the regularisation vanishes: like
# $\ln(1/w_0)$, $\ln(1/\delta)$ and $\ln(1/b)$.

# %%
values = np.logspace(-1, -8, 15)
lim = EXAMPLES["A: a_max and w_max"]
w_max = lim[1] ** 2
rows = {
    "w0 = x w_max": [plan_profile(*lim, regularisation=StartSpeed(x * w_max)).duration_s
                     for x in values],
    "delta = x L": [plan_profile(*lim, regularisation=Truncation(x * lim[0] * 0.49)).duration_s
                    for x in values],
    "b = x v_max": [plan_profile(*lim, regularisation=VelocityBias(x * lim[1])).duration_s
                    for x in values],
}
fig, ax = plt.subplots(figsize=(6, 3.5))
for name, ys in rows.items():
    ax.semilogx(values, ys, label=name)
ax.set_xlabel("x")
ax.set_ylabel("duration [s]")
ax.invert_xaxis()
ax.legend()
plt.show()

# %% [markdown]
# v against t under each regularisation, for the same profile:

# %%
fig, ax = plt.subplots(figsize=(7, 3.5))
for name, reg in (("w0 = 1e-3 w_max", StartSpeed(1e-3 * w_max)),
                  ("delta = 1e-3 m", Truncation(1e-3)), ("b = 0.02 m/s", VelocityBias(0.02))):
    p = plan_profile(*lim, regularisation=reg)
    c = profile_curves(p)
    ok = np.isfinite(c["t"])
    bias = reg.bias if isinstance(reg, VelocityBias) else 0.0
    ax.plot(c["t"][ok], c["v"][ok] + bias, label=f"{name}: {p.duration_s:.3f} s")
ax.set_xlabel("t [s]")
ax.set_ylabel("ds/dt [m/s]")
ax.legend()
plt.show()

# %% [markdown]
# ## The jerk-limited bound reaches rest in finite time
# With $|u| \le j_m/\sqrt{w}$ (a constant jerk limit, here $j_m = u_m v_m$) no
# regularisation is needed: near rest $w \sim s^{4/3}$.

# %%
length, v_max, a_max, u_max = lim
jp = plan_jerk_limited(length, v_max, a_max, u_max * v_max)
c = profile_curves(jp)
fig, axes = plt.subplots(1, 2, figsize=(10, 3.5), layout="constrained")
axes[0].loglog(c["s"][1:200], c["w"][1:200], label="w(s)")
axes[0].loglog(c["s"][1:200], c["w"][5] * (c["s"][1:200] / c["s"][5]) ** (4 / 3), "--",
               label="slope 4/3")
axes[0].set_xlabel("s [m]")
axes[0].legend()
axes[1].plot(c["t"], c["v"])
axes[1].set_xlabel("t [s]")
axes[1].set_ylabel("v [m/s]")
axes[1].set_title(f"case {jp.case}, duration {jp.duration_s:.4f} s")
plt.show()
