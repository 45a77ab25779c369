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
# # Eq. 4, derived step by step
#
# The s-domain minimum-time problem of SPEC §2.2: state $x = [w, a]$ with $w = v^2$,
# control $u = da/ds$, $dw/ds = 2a$, $da/ds = u$, $|u| \le u_m$, $|a| \le a_m$,
# $0 \le w \le w_m$, cost $\int ds/\sqrt{w}$, $x(s_0) = x(s_f) = [w_0, 0]$.
# Everything below comes from `trajgen.derivation` (sympy); nothing is typed in by hand.

# %%
import sympy as sp

from trajgen import derivation as d

sp.init_printing()
d.hamiltonian()

# %% [markdown]
# ## Costates and the switching function
# $d\lambda/ds = -\partial H/\partial x$. $H$ is linear in $u$, so $u$ is bang-bang in the
# sign of $\lambda_a$.

# %%
d.costate_equations(), d.switching_function()

# %% [markdown]
# ## No singular arc, and at most two switches between constraints
# A singular arc needs $\lambda_a \equiv 0$, hence $\lambda_w \equiv 0$, hence
# $w^{-3/2}/2 = 0$: no solution. And $\lambda_a'' = -w^{-3/2} < 0$: off the state constraints
# $\lambda_a$ is strictly concave, so $u$ runs at most $+u_m, -u_m, +u_m$.

# %%
d.singular_arc_condition(), d.switching_function_curvature()

# %% [markdown]
# ## The zero-u arcs are boundary arcs
# $|a| \le a_m$ is a first-order state constraint ($u = 0$ on it); $w \le w_m$ is of second
# order ($a = 0$ and $u = 0$ on it).

# %%
d.boundary_arc_controls()

# %% [markdown]
# ## Every case
# The seven arcs $[+u_m | 0 | -u_m | 0 | -u_m | 0 | +u_m]$ with lengths
# $[r, h, r, c, r, h, r]$, integrated from $x(s_0)$, and each case's defining equations
# solved for $r, h, c$; the terminal conditions then hold identically.

# %%
{case: (d.case_arc_lengths(case), d.terminal_residuals(case), d.peaks(case))
 for case in d.CASES}

# %% [markdown]
# ## Thresholds and continuity
# Each case turns into its neighbour where one of its arcs shrinks to zero; there the two
# solutions coincide.

# %%
d.thresholds(), d.continuity()

# %% [markdown]
# ## Time on each arc
# $t = \int ds/\sqrt{w}$ in closed form ($w_0 > 0$). Arc 1 is
# $\operatorname{asinh}(\cdot / \sqrt{w_0})/\sqrt{u_m}$, which diverges as $w_0 \to 0$.

# %%
times_a = d.case_arc_times("A")
sp.Matrix(times_a)

# %%
sp.limit(times_a[0], d.w0, 0, "+")

# %% [markdown]
# ## Why the robot never leaves rest, and why eq. 7's bias exists
# From $a(s_0) = 0$ and $u \le u_m$: $w \le u_m (s - s_0)^2$, so the time from $s_0$ is at
# least $\ln(r/\delta)/\sqrt{u_m} \to \infty$.

# %%
d.divergence_at_start()

# %% [markdown]
# ## u is a jerk bound proportional to speed
# jerk $= da/dt = (da/ds)(ds/dt) = u v$. A constant jerk limit is therefore
# $|u| \le j_m/\sqrt{w}$, unbounded at rest: near $s_0$, $w \sim (s - s_0)^{4/3}$ and the
# time $(6 (s - s_0)/j_m)^{1/3}$ is finite (`trajgen.jerk`).

# %%
d.jerk_identity(), d.jerk_bound_start()

# %% [markdown]
# ## The symbolic arcs equal the numeric planner

# %%
import numpy as np

from trajgen.profile import arc_parameters

symbols = (d.L, d.w_max, d.a_max, d.u_max, d.w0)
rng = np.random.default_rng(0)
worst = 0.0
for _ in range(200):
    length, v, a, u = 10.0 ** rng.uniform([-2, -1, -1, -2], [2, 1, 1, 2])
    case, r, h, c = arc_parameters(length, v * v, a, u)
    exact = [float(e.subs(dict(zip(symbols, (length, v * v, a, u, 0.0), strict=True))))
             for e in (d.case_arc_lengths(case)[k] for k in (d.r, d.h, d.c))]
    worst = max(worst, float(np.max(np.abs(np.array(exact) - [r, h, c]))) / length)
print(f"largest |symbolic - numeric| / L over 200 random limits: {worst:.2e}")
assert worst < 1e-12
