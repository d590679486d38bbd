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
# # Baselines: LQR, conventional SMC, integral SMC (claim P9)
#
# Sec. VI claims that conventional SMC cannot handle the mismatched disturbance, that
# integral SMC settles slowly and overshoots, and that the proposed law fixes both. The
# paper shows no baseline; these are ours, each run on the same initial state, disturbance
# and 20 s horizon as `dosmc-single`, and each also without the disturbance (`-nodist`).
#
# **Design rules** (the docstring of `tora.params.Baselines` is the reference):
#
# - **LQR**: `ct.lqr` on the linearisation at `x = 0` with Bryson's rule,
#   `Q = diag(1/x_max^2)`, `R = 1/u_max^2`: `x1_max = x1(0) = 0.1 m`, `x2_max = 1 m/s`,
#   `x3_max = pi/2` (the rotor may swing up to where the cart becomes uncontrollable,
#   notebook 02), `x4_max = 10 rad/s`, `u_max = 0.15 N m` = the proposed law's peak torque
#   (0.143 N m) rounded up. Fairness: the baseline gets the same torque budget and the same
#   linear model the paper linearises; its peak torque is reported next to the others'.
# - **Conventional SMC**: the hierarchical linear surface
#   `S = alpha (lambda_x x1 + x2) + lambda_theta x3 + x4` placed by Ackermann's formula for
#   sliding surfaces so that the sliding motion has the three slowest LQR poles, the
#   reaching rate `k` = the fourth (fastest, real) LQR pole, and the law
#   `u = -(drift + k S + G sgn S) / gain` (equivalent control on the nonlinear plant).
#   Without the switching term its linearised loop *is* the LQR loop (tested), so the
#   comparison isolates how each treats the disturbance. `G` = 1.5 x the bound of the
#   disturbance's contribution to `S'`, the textbook condition for reaching and sliding.
# - **Integral SMC**: the same surface and nominal loop with the integral sliding variable
#   `S_I = S + int k S dt`, `S_I(0) = 0` (no reaching phase), switching on `S_I`.
#
# None of these gains was adjusted after seeing a P9 verdict.

# %%
import json

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display

import tora
from tora import linear
from tora.compare import COLUMNS, DEFAULT_NAMES, comparison_table, p9_verdicts
from tora.runs import Runs

cfg = tora.Config()
shared = Runs(cfg)  # every scenario runs once for the table, the plots and P9
plt.rcParams["figure.dpi"] = 80
lqr = linear.lqr_design(cfg)
smc = linear.smc_closed_loop(cfg)


def cplx(ps):
    return ", ".join(f"{p.real:.4g} {p.imag:+.4g}j" for p in ps)


print("LQR gain K =", np.array2string(lqr["K"], precision=5))
print("LQR closed-loop poles:", cplx(lqr["poles"]), "zeta", np.round(lqr["zeta"], 4))
print("SMC surface c =", np.array2string(smc["c"], precision=5), "(x1, x2, x3, x4)")
print("SMC sliding poles:", cplx(smc["sliding_poles"]))
print("SMC nominal loop poles:", cplx(smc["nominal_poles"]))
print("design rule:", json.dumps(linear.smc_surface_design(cfg)))

# %% [markdown]
# The cart mode of the LQR (and so of the SMC sliding motion) is lightly damped
# (`zeta` about 0.02): with 0.15 N m the rotor can remove the cart's energy only slowly,
# because the coupling `m_e l / sqrt((M_x + m_e)(m_e l^2 + I))` is weak. A heavier cart
# weight damps it faster but needs several times the torque (e.g. `x1_max = 0.02 m`:
# 0.67 N m peak); we kept the equal-budget rule.
#
# ## The comparison table
#
# One function (`tora.compare.comparison_table`, also `tora compare`) builds it.

# %%
rows = comparison_table(DEFAULT_NAMES, runs=shared)


def cell(v, spec):
    return "-" if v is None else format(v, spec)


head = "| scenario | " + " | ".join(f"{h} ({u})" for h, u, _ in COLUMNS.values()) + " |"
display(Markdown(
    head + "\n|" + " --- |" * (len(COLUMNS) + 1) + "\n"
    + "\n".join(
        f"| {r['scenario']} | "
        + (" | ".join(cell(r[k], spec) for k, (_, _, spec) in COLUMNS.items())
           if not r["diverged"] else f"diverged at {r['diverged_at']:.3f} s: {r['reason']}")
        + " |"
        for r in rows
    )
))  # fmt: skip

# %% [markdown]
# `ts`: 2 % settling time (`-`: not inside the band at the end of the horizon); `res`: max
# `|.|` over the last 2 s; `exc`: peak `|.|` / initial offset - 1 (swing beyond the start);
# `chatter`: total variation of `u` per second.
#
# ## States, torque and chattering, side by side

# %%
names = ("dosmc-single", "lqr", "smc", "ismc")
runs = {n: shared.result(n) for n in names}
fig, ax = plt.subplots(4, len(names), figsize=(15, 9), sharex="row", sharey="row")
for j, n in enumerate(names):
    r = runs[n]
    ax[0, j].plot(r.t, r.x1)
    ax[0, j].set(title=n, ylabel="x1 (m)" if j == 0 else None)
    ax[1, j].plot(r.t, r.x3)
    ax[1, j].set(ylabel="theta (rad)" if j == 0 else None)
    ax[2, j].plot(r.t, r.u, lw=0.6)
    ax[2, j].set(ylabel="u (N m)" if j == 0 else None)
    zoom = (r.t >= 15.0) & (r.t <= 15.5)
    ax[3, j].plot(r.t[zoom], r.u[zoom], lw=0.8)
    ax[3, j].set(xlabel="t (s)", ylabel="u, 15-15.5 s (N m)" if j == 0 else None)
for a in ax[:3].ravel():
    a.set_xlim(0, 20)
plt.tight_layout()
plt.show()

# %% [markdown]
# ## Measured verdicts of P9
#
# The measurable forms are in the docstring of `tora.compare.p9_verdicts` (fixed before
# measuring).

# %%
verdicts = p9_verdicts(runs=shared)
display(Markdown(
    "| claim | paper | measurable form | verdict | reason |\n| --- | --- | --- | --- | --- |\n"
    + "\n".join(
        f"| {v['claim']} | {v['text']} | {v['metric']} | **{v['verdict']}** | {v['reason']} |"
        for v in verdicts
    )
))  # fmt: skip

# %% [markdown]
# Reading: without the disturbance every baseline settles (LQR and SMC in about 16 s for
# `x1`, 20 s for `theta`: the cart mode's damping is light); with it none of them settles
# into the 2 % band, and neither does the proposed law. The disturbance observer's benefit
# is in `theta`: its residual is about 30 times smaller than the SMC's and 18 times smaller
# than the LQR's, at a similar peak torque but with more chattering (the switching gain
# `G_T = 100`). In `x1` every law, including the proposed one, keeps a residual of about
# 0.009-0.010 m: the cart's mismatched disturbance enters `x1' = x2 + w_x` directly and no
# law removes it (the ordering of these four `x1` residuals changes with the horizon).
#
# Caveats on P9.2: "slow" holds for every law with the disturbance, the proposed one
# included, so it does not single out integral SMC; and the rotor's swing beyond its
# initial angle (`exc theta` 4.5-5.8) is common to all four laws: the rotor must swing to
# pump energy out of the cart. The integral SMC behaves like the conventional SMC here:
# it only removes the reaching phase, and the mismatched disturbance acts on the sliding
# motion itself.
