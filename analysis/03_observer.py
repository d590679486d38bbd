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
# # The disturbance observer's error dynamics
#
# Both observer instances (29) (cart, `k1, k2` on `x1`) and (30) (rotor, `k3, k4` on `x3`)
# in Chen's general form: the estimation error obeys `e' = (A - K C) e`, whatever the plant
# does, so it is a linear system that python-control analyses exactly. The characteristic
# polynomial is `s^2 + k1 s + omega (omega + k2)` (tested). Config: `[disturbance] frequency`
# is the true frequency, `[observer] omega` the one the exosystem assumes.

# %%
import math

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display

import tora
from tora import linear
from tora.metrics import metrics, residual
from tora.observer import observers
from tora.scenarios import run_batch

cfg = tora.Config()
plt.rcParams["figure.dpi"] = 80
rows = linear.observer_analysis(cfg)
display(Markdown(
    "| instance | poles | wn (rad/s) | zeta | 2 % time, envelope (s) | 2 % time, response (s) |"
    "\n| --- | --- | --- | --- | --- | --- |\n"
    + "\n".join(
        f"| {r['axis']} | {', '.join(f'{re:.3g} {im:+.3g}j' for re, im in r['poles'])} | "
        f"{r['wn'][0]:.3f} | {r['zeta'][0]:.3f} | {r['t2_envelope']:.3f} | {r['t2_response']:.3f} |"
        for r in rows
    )
))  # fmt: skip

# %% [markdown]
# "Envelope" is `ln(50) / min |Re p|`; "response" is the 2 % settling time of the predicted
# error from the actual initial error (`z(0) = 0`, so `e(0) = xi(0) - K y(0)`), the same
# measure as the simulation's `settling_time_ew_*`.
#
# ## What the observer passes: `w -> w_hat`
#
# `H(s) = C (sI - (A - K C))^-1 K`; `H(j omega) = 1` at the exosystem's frequency
# (internal model), so the estimate is exact there in steady state, and only there.

# %%
w = np.logspace(-1, 2, 400)
fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
for obs in observers(cfg):
    resp = ct.frequency_response(obs.disturbance_to_estimate(), w)
    h = np.ravel(resp.complex)
    ax[0].semilogx(w, 20 * np.log10(np.abs(h)), label=f"{obs.name}: K = {obs.K}")
    ax[1].semilogx(w, np.degrees(np.angle(h)))
for axis in ax:
    for f in (1.0, 2.0, 3.0):
        axis.axvline(f, color="k", lw=0.5, ls=":")
ax[0].set(ylabel="|H| (dB)", title="disturbance to estimate")
ax[0].legend()
ax[1].set(xlabel="frequency (rad/s)", ylabel="phase (deg)")
plt.tight_layout()
plt.show()

# %%
display(Markdown(
    "| instance | |H| at 1 | |H| at 2 | |H| at 3 rad/s | phase at 1 / 2 / 3 (deg) |\n| --- | --- | --- | --- | --- |\n"
    + "\n".join(
        f"| {r['axis']} | {r['H']['1']['mag']:.4f} | {r['H']['2']['mag']:.4f} | {r['H']['3']['mag']:.4f} | "
        f"{r['H']['1']['phase_deg']:.2f} / {r['H']['2']['phase_deg']:.2f} / {r['H']['3']['phase_deg']:.2f} |"
        for r in rows
    )
))  # fmt: skip

# %% [markdown]
# ## Linear prediction against the nonlinear simulation (`dosmc-single`)

# %%
res = tora.run_scenario("dosmc-single", cfg)
fig, ax = plt.subplots(2, 2, figsize=(11, 5), sharex=True)
for j, axis in enumerate(("x", "theta")):
    sim = res[f"w_{axis}"] - res[f"w_hat_{axis}"]
    lin = linear.estimation_error_linear(cfg, axis, res.t)
    ax[0, j].plot(res.t, sim, label="simulated")
    ax[0, j].plot(res.t, lin, "--", label="linear prediction")
    ax[0, j].set(title=f"e_w{axis}", xlim=(0, 5))
    ax[0, j].legend()
    ax[1, j].plot(res.t, sim - lin)
    ax[1, j].set(xlabel="t (s)", ylabel="simulated - linear")
    print(f"{axis}: max |e_w| {np.max(np.abs(sim)):.3g}, max |simulated - linear| "
          f"{np.max(np.abs(sim - lin)):.2g}")  # fmt: skip
plt.tight_layout()
plt.show()
m = metrics(res)
print(
    f"simulated 2 % times: {m['settling_time_ew_x']:.3f} s (x), {m['settling_time_ew_theta']:.3f} s (theta)"
)

# %% [markdown]
# They coincide to about `1e-7`, the interpolation error of `ct.forced_response` on the
# 1 ms output grid: the observer is exactly Chen's, and the closed loop does not affect it.
#
# ## A disturbance at another frequency
#
# The true disturbance at 1 or 3 rad/s while the exosystem assumes 2 rad/s: the error no
# longer vanishes; its steady amplitude is `a |1 - H(j w)|` (frequency response), checked
# against the simulation (max `|e_w|` over the last two periods of the 20 s run).

# %%
freqs = (1.0, 3.0)
cfgs = [cfg.replace(disturbance={"frequency": f}) for f in freqs]
runs = run_batch("dosmc-single", configs=cfgs)
lines = []
fig, ax = plt.subplots(1, 2, figsize=(11, 3.2))
for c, r in zip(cfgs, runs, strict=True):
    f = c.disturbance.frequency
    for j, axis in enumerate(("x", "theta")):
        err = r[f"w_{axis}"] - r[f"w_hat_{axis}"]
        pred = linear.mismatch_error_amplitude(c, axis, f)
        meas = residual(r.t, err, window=4 * math.pi / f)
        lines.append(f"| {f:g} | {axis} | {pred:.6f} | {meas:.6f} | {meas / pred - 1:+.1e} |")
        ax[j].plot(r.t, err, label=f"{f:g} rad/s")
        ax[j].axhline(pred, color="k", lw=0.5, ls=":")
        ax[j].set(title=f"e_w{axis}, exosystem at {c.observer.omega:g} rad/s", xlabel="t (s)")
        ax[j].legend()
plt.tight_layout()
plt.show()
display(Markdown(
    "| true frequency (rad/s) | instance | predicted amplitude | simulated | relative difference |\n"
    "| --- | --- | --- | --- | --- |\n" + "\n".join(lines)
))  # fmt: skip
m1, m3 = (metrics(r) for r in runs)
print(f"dosmc-single residual theta: {m1['residual_theta']:.3g} rad at 1 rad/s, "
      f"{m3['residual_theta']:.3g} rad at 3 rad/s")  # fmt: skip
