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
# # The CasADi check of eq. 4
#
# `trajgen.ocp` solves the regularised s-domain problem by multiple shooting in s (u
# piecewise constant, exact dynamics on each interval, Simpson's rule for the time) with
# ipopt, from a neutral start, and reads the switching points off the numerical control.
# Two regularisations: a start/stop speed $w_0$ (boundary), or $\int ds/\sqrt{w + \epsilon}$
# (cost). The pure problem has an infinite cost and cannot be solved as it stands.

# %%
import matplotlib.pyplot as plt
import numpy as np

from trajgen.ocp import grid_convergence, regularisation_convergence, solve_ocp
from trajgen.profile import evaluate
from trajgen.regularisation import StartSpeed

CASES = {"A": (10.0, 2.0, 1.0, 1.0), "B": (10.0, 1.0, 1.0, 1.0), "C": (5.0, 2.0, 1.0, 1.0),
         "D": (2.0, 2.0, 1.0, 1.0)}
fig, axes = plt.subplots(2, 4, figsize=(14, 6), layout="constrained")
for j, (case, lim) in enumerate(CASES.items()):
    result = solve_ocp(*lim, regularisation=StartSpeed(1e-2 * lim[1] ** 2), n_intervals=200)
    s = np.linspace(0.0, lim[0], 2001)
    exact = evaluate(result.closed_form, s)
    axes[0, j].step(result.s[:-1], result.u, where="post", label="CasADi")
    axes[0, j].plot(s, exact.u, "--", label="closed form")
    axes[0, j].set_title(f"case {case}: switch deviation {result.max_switch_deviation:.1e} m")
    axes[1, j].plot(result.s, result.w, label="CasADi")
    axes[1, j].plot(s, exact.w, "--", label="closed form")
    axes[0, j].set_ylabel("u")
    axes[1, j].set_ylabel("w")
    axes[1, j].set_xlabel("s [m]")
    print(case, "numerical", np.round(result.switch_points, 4))
    print(case, "closed   ", np.round(result.closed_form_switch_points, 4))
axes[0, 0].legend()
plt.show()

# %% [markdown]
# ## As the regularisation vanishes
# With $w_0 \to 0$ the solution converges to the pure closed form (down to the grid's
# resolution, $L/N = 0.025$ m here). With the cost regularisation the switching points do
# not depend on $\epsilon$ at all: the switching structure is fixed by the constraints.

# %%
lim = CASES["A"]
table_w0 = regularisation_convergence(*lim, fractions=(1e-1, 1e-2, 1e-3, 1e-4), kind="w0")
print("w0 = fraction * w_max\n" + table_w0.to_text())
table_eps = regularisation_convergence(*lim, fractions=(1e-1, 1e-2, 1e-3), kind="epsilon")
print("\neps = fraction * w_max\n" + table_eps.to_text())

# %% [markdown]
# ## As the grid is refined
# Switching points within a grid step, and the cost against the closed-form duration.

# %%
table_grid = grid_convergence(*lim, regularisation=StartSpeed(1e-2 * lim[1] ** 2),
                              grids=(25, 50, 100, 200, 400, 800))
print(table_grid.to_text())
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.loglog(table_grid.column("N"), table_grid.column("switch_dev"), "o-", label="switch [m]")
ax.loglog(table_grid.column("N"), table_grid.column("cost_rel_error"), "s-",
          label="cost (relative)")
ax.loglog(table_grid.column("N"), table_grid.column("h"), ":", label="grid step h [m]")
ax.set_xlabel("N")
ax.legend()
plt.show()

# %% [markdown]
# ## Speed
# One ipopt solve against one closed-form plan:

# %%
import timeit

from trajgen.profile import plan_profile

reg = StartSpeed(1e-2 * lim[1] ** 2)
t_ocp = min(timeit.repeat(lambda: solve_ocp(*lim, regularisation=reg), number=1, repeat=3))
t_cf = min(timeit.repeat(lambda: plan_profile(*lim, regularisation=reg), number=10000,
                         repeat=3)) / 10000
print(f"CasADi {t_ocp * 1e3:.1f} ms, closed form {t_cf * 1e6:.2f} us: "
      f"{t_ocp / t_cf:.0f}x faster")
