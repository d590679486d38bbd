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
# # Sliding dynamics of the separate laws
#
# On `sigma_x = 0` (5) the cart obeys `c1 x1 + c2 v + c3 int x1 + v^(s/t) / gamma_x = 0`
# with `v = x2 + w_hat_x`, and `x1' = v + e_w` (`e_w = w - w_hat`); likewise the rotor on
# `sigma_theta = 0` (21). This is linear except for the terminal power term.
#
# **Interpretation of the power term** (`s/t = 111/109`): its exact Jacobian at `v = 0` is
# 0 (`(s/t) |v|^(2/109) -> 0`), but only for astronomically small `|v|`: the local slope is
# 0.88 at `|v| = 1e-3` and 1.02 at `|v| = 1`. We therefore show two linearisations,
# `v^(s/t) ~ kappa v` with `kappa = 0` (exact Jacobian at 0) and `kappa = 1` (secant at
# `|v| = 1`, within 12 % of the slope over `1e-3 <= |v| <= 1`). It matters little for the
# cart (`c2 = 40` against `1/gamma_x = 1`) and moves the fast rotor pole (`c5 = 0.7`
# against `1/gamma_theta = 0.5`).
#
# Predictions start from `q = int pos = 0`, `pos(0)` (instant reaching), with `w_hat = w`
# (`e_w = 0`) or with the linear observer error (`tora.linear.estimation_error_linear`) as
# input; the simulation is `dosmc-separate` (idealised two-input plant, reading 4 of
# `docs/readings.md`).

# %%
import control as ct
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display
from scipy.integrate import cumulative_trapezoid

import tora
from tora import linear
from tora.metrics import metrics, settling_time

cfg = tora.Config()
plt.rcParams["figure.dpi"] = 80
res = tora.run_scenario("dosmc-separate", cfg)
m = metrics(res)
sim = {"x1": m["settling_time_x1"], "theta": m["settling_time_theta"]}

# the rotor reaches its surface only after ~0.1 s (sigma_theta(0) ~ 12, see below): a third
# prediction starts from the simulated state at that time
t_r = m["settling_time_sigma_theta"]
k_r = int(np.searchsorted(res.t, t_r))
q_theta = cumulative_trapezoid(res.x3, res.t, initial=0.0)
start = {"theta": (float(res.t[k_r]), float(q_theta[k_r]), float(res.x3[k_r]))}

lines = []
for kappa in (0.0, 1.0):
    reached = {r["state"]: r for r in linear.sliding_prediction(cfg, kappa, start)}
    for r in linear.sliding_prediction(cfg, kappa):
        p = ", ".join(f"{re:.3g} {im:+.3g}j" for re, im in r["poles"])
        late = (
            reached[r["state"]]["settling_with_observer_error"] if r["state"] == "theta" else None
        )
        lines.append(
            f"| {r['state']} | {kappa:g} | {p} | {r['t2_envelope']:.2f} | {r['settling_ideal']:.3f} | "
            f"{r['settling_with_observer_error']:.3f} | {'-' if late is None else f'{late:.3f}'} | "
            f"{sim[r['state']]:.3f} |"
        )
display(Markdown(
    "| state | kappa | sliding poles | envelope 2 % (s) | predicted, w_hat = w (s) | "
    "predicted, with e_w (s) | predicted from reaching (s) | simulated (s) |\n"
    "| --- | --- | --- | --- | --- | --- | --- | --- |\n" + "\n".join(lines)
))  # fmt: skip
print(f"sigma_theta(0) = {res.sigma_theta[0]:.3g}, reached (2 %) at {t_r:.3f} s; "
      f"sigma_x reached at {m['settling_time_sigma_x']:.3f} s")  # fmt: skip

# %% [markdown]
# The cart's settling time is predicted to within 0.15 s once the observer's initial error
# is included (`kappa = 1`: 7.157 s against 7.160 s simulated; `kappa = 0`: 7.033 s). The
# rotor's is not, from `t = 0`: its surface is reached only after about 0.1 s
# (`sigma_theta(0)` is large because `w_hat_theta(0) = k3 x3(0)` is 1.7 rad/s off), which
# is comparable with the fast sliding pole, and the slow mode's residue sits close to the
# 2 % band, so the 2 % time is ill-conditioned. Started from the simulated state at the
# reaching time, the same linear sliding dynamics predict 1.356 s (`kappa = 0`) and
# 1.360 s (`kappa = 1`) against 1.365 s simulated: the sliding phase itself is linear to
# this accuracy; the reaching phase is what the instant-reaching prediction misses. The
# trajectories:

# %%
fig, ax = plt.subplots(1, 2, figsize=(11, 3.4))
for j, (axis, state, xlim) in enumerate((("x", "x1", (0, 10)), ("theta", "x3", (0, 3)))):
    pos0 = cfg.initial.x1 if axis == "x" else cfg.initial.x3
    sys = linear.sliding_dynamics(cfg, axis, 1.0)
    e = linear.estimation_error_linear(cfg, axis, res.t)
    pred = ct.forced_response(sys, res.t, e, X0=[0.0, pos0]).outputs
    ax[j].plot(res.t, res[state], label="simulated dosmc-separate")
    ax[j].plot(res.t, np.ravel(pred), "--", label="linear sliding dynamics, with e_w")
    if axis == "theta":  # the same dynamics from the simulated state at the reaching time
        t0, q0, p0 = start["theta"]
        ts = res.t[res.t >= t0 - 1e-12]
        late = ct.forced_response(sys, ts, e[res.t >= t0 - 1e-12], X0=[q0, p0]).outputs
        ax[j].plot(ts, np.ravel(late), ":", label="the same, from the reaching time")
    band = 0.02 * abs(pos0)
    ax[j].axhspan(-band, band, color="0.9")
    ax[j].set(title=state, xlabel="t (s)", xlim=xlim)
    ax[j].legend()
    print(state, "simulated settling", settling_time(res.t, res[state]), "s")
plt.tight_layout()
plt.show()
