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
# # The floating wind turbine: does the paper's controller damp it?
#
# The paper's title and its Fig. 1 put the TORA in the nacelle of a floating wind turbine
# as an active vibration damper, but its simulations regulate only the TORA's own states,
# on the ground. This chapter builds the missing half and measures it (docs/fowt.md). The
# model, the sea states and two of the controllers are **ours**:
#
# * **the host**: one fore-aft mode of the turbine (modal mass `M_h`, stiffness `K_h`,
#   damping ratio `zeta_h`) carrying the TORA, whose states stay relative to the nacelle (`tora/host.py`,
#   equations from Lagrange in its docstring). Defaults: the NREL 5 MW tower's first
#   fore-aft mode, Froude-scaled to the TORA's size, mass ratio `mu = (M_x + m_e) / M_h`;
# * **the waves**: a seeded JONSWAP sea (full-scale `Hs`, `Tp`, Froude-scaled), whose
#   elevation drives the host as a force `F = gain K_h eta` (`[waves]`; a frequency-
#   independent excitation, no hydrodynamics);
# * **the controllers**, all with the same moving mass and (active ones) the same torque
#   budget: `fowt-locked` (the TORA locked, the reference), `fowt-tmd` (a passive tuned
#   mass damper of the same mass, Den Hartog's tuning), `fowt-dosmc` (**the paper's** single
#   law (27) with its observer, unchanged), and ours: `fowt-lqr` (LQR on the linearised
#   coupled model, weighting the host) and `fowt-absorber` (the rotor's torque makes the
#   cart move like Den Hartog's absorber, from the TORA's own measurements).
#
# This is a one-mode model, not FAST: it says what the controllers do to a lightly damped
# mode excited through its spectrum, not what they would do to a full turbine.

# %%
import math

import matplotlib.pyplot as plt
from IPython.display import Markdown, display
from scipy import signal

import tora
from tora import fowt
from tora.claims import CHECKS
from tora.fatigue import WOHLER_STEEL
from tora.params import Config
from tora.runs import Runs
from tora.scenarios import run_scenario
from tora.sweep import sweep
from tora.verdicts import load_claims
from tora.waves import model_sea_state

plt.rcParams["figure.dpi"] = 80
cfg = tora.Config()
NAMES = ["fowt-locked", "fowt-tmd", "fowt-dosmc", "fowt-lqr", "fowt-absorber"]
LABEL = {
    "fowt-locked": "locked (reference)",
    "fowt-tmd": "passive TMD (Den Hartog)",
    "fowt-dosmc": "paper's DO-SMC (27)",
    "fowt-lqr": "LQR on coupled model (ours)",
    "fowt-absorber": "virtual absorber (ours)",
}

# %% [markdown]
# ## 1. The host and Den Hartog's tuning
#
# A damped absorber of mass ratio `mu` on an undamped host has two fixed points in
# `|X / X_static|` whatever its damping. Tuning the absorber to `f_opt = 1/(1 + mu)` times
# the host's frequency makes them equally high, `sqrt(1 + 2/mu)`, and the damping ratio
# `zeta_opt = sqrt(3 mu / (8 (1 + mu)^3))` (of `c_c = 2 m omega_h`) puts the response's
# maxima at them (Den Hartog, *Mechanical Vibrations*, 1956). The
# peak below is measured by `ct.frequency_response` of the linearised coupled model with
# the rotor locked, the cart tuned that way and the host's own damping set to 0
# (`tora analyze --json`, `application.den_hartog`).

# %%
dh = fowt.den_hartog_check(cfg)
Hs_m, Tp_m = model_sea_state(cfg)
w_tora = math.sqrt(cfg.plant.k_x / (cfg.plant.M_x + cfg.plant.m_e))
display(
    Markdown(
        "| quantity | value |\n|---|---|\n"
        f"| host frequency | {dh['host_frequency_hz']:.3f} Hz (model scale) |\n"
        f"| host / TORA frequency `sqrt(k_x / (M_x + m_e))` | "
        f"{2 * math.pi * dh['host_frequency_hz'] / w_tora:.3f} |\n"
        f"| mass ratio `mu` | {dh['mu']:.3f} |\n"
        f"| `f_opt`, `zeta_opt` | {dh['f_opt']:.4f}, {dh['zeta_opt']:.4f} |\n"
        f"| TMD spring `k_tmd`, damper `c_x` | {dh['k_tmd']:.1f} N/m, {dh['c_x']:.2f} N s/m |\n"
        f"| peak `|X/X_static|`: measured, Den Hartog | {dh['peak_amplification']:.3f}, "
        f"{dh['peak_amplification_theory']:.3f} "
        f"({100 * (dh['peak_amplification'] / dh['peak_amplification_theory'] - 1):+.2f} %) |\n"
        f"| default sea state (full scale) | Hs = {cfg.waves.Hs:g} m, Tp = {cfg.waves.Tp:g} s |\n"
        f"| at model scale 1:{cfg.waves.scale:g} | Hs = {Hs_m * 1000:.1f} mm, "
        f"Tp = {Tp_m:.3f} s (peak {1 / Tp_m:.3f} Hz) |"
    )
)

# %% [markdown]
# ## 2. One sea state, five controllers
#
# Each run lasts the scenarios' horizon from rest; the metrics leave out the first
# `tora.fowt.T_SKIP` seconds (the start-up transient). `host_reduction` is the fraction of
# the locked host's RMS displacement removed; `del_host` is the damage-equivalent load of
# the host's restoring force `K_h X` (rainflow counting, Wöhler exponent m = 4 for a steel
# tower, one equivalent cycle per second of model time, which is about 0.18 per second at
# full scale: the absolute DEL is not a turbine's, the ratios between controllers are
# independent of that choice).

# %%
runs = Runs(cfg)
rows = {n: runs.metrics(n) for n in NAMES}
ref = rows["fowt-locked"]
head = (
    "| controller | host RMS [mm] | reduction | DEL [N] | DEL reduction | acc. RMS [m/s²] "
    "| stroke peak [mm] | torque peak / RMS [N m] | actuator energy [J] |\n" + "|---" * 9 + "|"
)
lines = [head]
for n, m in rows.items():
    lines.append(
        f"| {LABEL[n]} (`{n}`) | {1000 * m['host_rms']:.3f} | {100 * m['host_reduction']:.1f} % "
        f"| {m['del_host']:.1f} | {100 * (1 - m['del_host'] / ref['del_host']):.1f} % "
        f"| {m['host_acc_rms']:.3f} | {1000 * m['stroke_peak']:.1f} "
        f"| {m['torque_peak']:.3f} / {m['torque_rms']:.3f} | {m['actuator_energy']:.2f} |"
    )
display(Markdown("\n".join(lines)))

# %%
fig, axes = plt.subplots(2, 1, figsize=(9, 6.5))
for n in NAMES:
    r = runs.result(n)
    keep = r.t >= r.t[-1] - 10.0
    axes[0].plot(r.t[keep], 1000 * r["X"][keep], lw=0.9, label=LABEL[n])
    f, pxx = signal.welch(r["X"][r.t >= fowt.T_SKIP], fs=1 / (r.t[1] - r.t[0]), nperseg=8192)
    axes[1].semilogy(f, pxx, lw=0.9, label=LABEL[n])
axes[0].set(xlabel="t [s]", ylabel="X [mm]", title="Host displacement, last 10 s")
axes[1].set(
    xlim=(0, 4),
    ylim=(1e-12, None),
    xlabel="frequency [Hz]",
    ylabel="PSD of X [m²/Hz]",
    title="Power spectral density of the host displacement",
)
axes[1].axvline(dh["host_frequency_hz"], color="k", lw=0.5, ls=":")
axes[1].axvline(1 / Tp_m, color="b", lw=0.5, ls=":")
axes[0].legend(fontsize=8, ncol=2)
fig.tight_layout()
plt.show()

# %% [markdown]
# One record is one draw of random phases. Claim P10 below averages seeds 1-8; the absorber's
# guard (docs/fowt.md) was chosen on those eight records too, so the spread here is measured
# on eight others, seeds 9-16 (each controller meets the same records; the reduction is
# taken seed by seed against the locked run).

# %%
SEEDS = list(range(9, 17))
by_seed = {n: sweep({"scenario": n, "grid": {"waves.seed": SEEDS}}, progress=False) for n in NAMES}
red_seed = {n: 1 - by_seed[n]["host_rms"] / by_seed["fowt-locked"]["host_rms"] for n in NAMES[1:]}
display(
    Markdown(
        "| controller | host RMS reduction, seeds "
        f"{SEEDS[0]}-{SEEDS[-1]}: mean ± std (min, max) |\n|---|---|\n"
        + "\n".join(
            f"| {LABEL[n]} | {100 * float(r.mean()):.1f} ± {100 * float(r.std()):.1f} % "
            f"({100 * float(r.min()):.1f}, {100 * float(r.max()):.1f}) |"
            for n, r in red_seed.items()
        )
    )
)

# %% [markdown]
# ## 3. The measured answer (claim P10), and the mechanism
#
# A mass in the nacelle damps the host only by taking energy from it: the host feels the
# cart's spring and damper, `k x1 + c_x x2` (`tora/host.py`), and the mean power the cart
# takes from the host is `-<(k x1 + c_x x2) X'>`. The table compares it with the wave's
# mean power into the host, `<F X'>`, for the five controllers and two more references: the
# TORA free with no torque (`fowt-dosmc` with the law `none`), and the cart on its own spring
# `k_x` without a damper, the rotor locked (`fowt-tmd` with `k_tmd = k_x`, `c_x = 0`).

# %%
p10 = next(c for c in load_claims()[0] if c["id"] == "P10")
measured, verdict, reason = CHECKS[p10["check"]](p10, runs)
EXTRA = {
    "TORA free, no torque": ("fowt-dosmc", {"law": "none"}),
    "cart on k_x, no damper": ("fowt-tmd", {"host": {"k_tmd": cfg.plant.k_x, "c_x": 0.0}}),
}

# fowt.power_flow: mean powers after the start-up (W), the wave's into the host and the
# cart's out of it (the run's own spring and damper), and the cart's RMS stroke (m)
flows = {LABEL[n]: (fowt.power_flow(runs.result(n)), rows[n]["host_reduction"]) for n in NAMES}
for label, (n, over) in EXTRA.items():
    law = over.get("law")
    tables = {k: v for k, v in over.items() if k != "law"}
    res = run_scenario(n, cfg, law=law, **tables)
    m = fowt.metrics(res, Config.from_dict(res.meta["config"]), ref["host_rms"])
    flows[label] = (fowt.power_flow(res), m["host_reduction"])
display(
    Markdown(
        "| seed 1 | host RMS reduction | wave power in [mW] | taken by the cart [mW] | share "
        "| cart RMS stroke [mm] |\n|---|---|---|---|---|---|\n"
        + "\n".join(
            f"| {label} | {100 * red:.1f} % | {1000 * w:.3f} | {1000 * c:.3f} | "
            f"{100 * c / w:.0f} % | {1000 * x1:.1f} |"
            for label, ((w, c, x1), red) in flows.items()
        )
    )
)

# %%
(w_t, c_t, x_t), _ = flows[LABEL["fowt-tmd"]]
(w_d, c_d, x_d), _ = flows[LABEL["fowt-dosmc"]]
free = flows["TORA free, no torque"][1]
bare = flows["cart on k_x, no damper"][1]
dosmc = rows["fowt-dosmc"]
display(
    Markdown(
        f"**P10: {verdict}.** {reason}.\n\n"
        f"**Why.** The TMD's damper takes {100 * c_t / w_t:.0f} % of the power the waves put "
        f"into the host, with an RMS stroke of {1000 * x_t:.1f} mm. The paper's law moves its "
        f"cart more ({1000 * x_d:.1f} mm RMS) but takes only {100 * c_d / w_d:.0f} %: its "
        "objective is the TORA's own states `x1, theta -> 0`, so it fights the relative motion "
        "instead of phasing it to absorb, and its observer is tuned to the paper's 2 rad/s "
        f"sinusoid, {2 * math.pi * dh['host_frequency_hz'] / cfg.observer.omega:.1f} "
        "times below the host's frequency. It still does better than the two passive "
        f"references it could be mistaken for: the free TORA without torque "
        f"({100 * free:+.1f} %) and the cart on its own undamped spring ({100 * bare:+.1f} %); "
        f"the torque it spends for that is RMS {dosmc['torque_rms']:.3f} N m, "
        f"{dosmc['actuator_energy']:.1f} J of actuator work, where the TMD needs none. "
        "Our virtual absorber, given the same mass and torque budget, asks the rotor to make "
        "the cart move as Den Hartog's absorber does and gets "
        f"{100 * rows['fowt-absorber']['host_reduction']:.1f} % on this record; our LQR, a "
        "linear design clipped at the budget, gets "
        f"{100 * rows['fowt-lqr']['host_reduction']:.1f} %."
    )
)

# %% [markdown]
# ## 4. Sea states: Hs x Tp
#
# The same five controllers on a grid of full-scale sea states, made by the sweep engine
# (`tora.sweep`), each point a shorter horizon (stated below) than the scenarios'. The
# force is linear in `Hs`, so the passive runs' reductions do not depend on it; the active
# laws' do, through the torque budget and the rotor's swing.

# %%
HS = [1.0, 2.0, 4.0, 6.0]
TP = [4.0, 6.0, 8.0, 11.0]
T_SWEEP = 60.0
study = {"set": {"sim.t_final": T_SWEEP}, "grid": {"waves.Hs": HS, "waves.Tp": TP}}
maps = {n: sweep({"scenario": n, **study}, progress=False) for n in NAMES}
ref_rms = maps["fowt-locked"]["host_rms"]
reduction = {n: 1 - maps[n]["host_rms"] / ref_rms for n in NAMES[1:]}

fig, axes = plt.subplots(1, 4, figsize=(13, 3.4), sharey=True)
for ax, n in zip(axes, NAMES[1:], strict=True):
    r = reduction[n].transpose("waves.Hs", "waves.Tp").values
    im = ax.imshow(100 * r, origin="lower", cmap="RdBu", vmin=-100, vmax=100, aspect="auto")
    for i in range(len(HS)):
        for j in range(len(TP)):
            ax.text(j, i, f"{100 * r[i, j]:.0f}", ha="center", va="center", fontsize=8)
    ax.set(
        xticks=range(len(TP)), xticklabels=[f"{t:g}" for t in TP], xlabel="Tp [s]", title=LABEL[n]
    )
axes[0].set(yticks=range(len(HS)), yticklabels=[f"{h:g}" for h in HS], ylabel="Hs [m]")
fig.colorbar(im, ax=axes, label="host RMS reduction [%]", shrink=0.8)
fig.suptitle("Host RMS reduction against the locked TORA, by full-scale sea state")
plt.show()

# %%
fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
for n in NAMES[1:]:
    ds = maps[n].sel({"waves.Tp": cfg.waves.Tp}, method="nearest")
    axes[0].plot(HS, 1000 * ds["stroke_peak"].values, "o-", label=LABEL[n])
    axes[1].plot(HS, ds["torque_peak"].values, "o-", label=LABEL[n])
axes[0].set(
    xlabel="Hs [m]", ylabel="peak |x1| [mm]", title=f"Stroke needed, Tp = {cfg.waves.Tp:g} s"
)
axes[1].set(
    xlabel="Hs [m]", ylabel="peak |u| [N m]", title=f"Torque needed, Tp = {cfg.waves.Tp:g} s"
)
axes[1].axhline(cfg.baselines.lqr_u_max, color="k", lw=0.5, ls=":")
axes[0].legend(fontsize=8)
fig.tight_layout()
plt.show()

# %%
best = {n: float(reduction[n].max()) for n in NAMES[1:]}
worst = {n: float(reduction[n].min()) for n in NAMES[1:]}
tol = p10["tolerance"]
matches = {n: int((reduction[n] >= reduction["fowt-tmd"] - tol).sum()) for n in NAMES[2:]}
harms = {n: int((reduction[n] < 0).sum()) for n in NAMES[2:]}
calm = {n: float(reduction[n].sel({"waves.Hs": HS[0]}).mean()) for n in NAMES[1:]}
rough = {n: float(reduction[n].sel({"waves.Hs": HS[-1]}).mean()) for n in NAMES[1:]}
spun = int(((reduction["fowt-lqr"] < 0) & (maps["fowt-lqr"]["peak_theta"] > math.pi)).sum())
at_budget = {
    n: int((maps[n]["torque_peak"] >= 0.999 * cfg.baselines.lqr_u_max).sum()) for n in NAMES[2:]
}
diverged = {n: int(maps[n]["diverged"].sum()) for n in NAMES}
n_pts = len(HS) * len(TP)
display(
    Markdown(
        f"Over the {n_pts} sea states ({T_SWEEP:g} s each) the TMD removes "
        f"{100 * worst['fowt-tmd']:.0f} to {100 * best['fowt-tmd']:.0f} % of the locked host's "
        f"RMS. The paper's law removes {100 * worst['fowt-dosmc']:.0f} to "
        f"{100 * best['fowt-dosmc']:.0f} % and matches the TMD (within {100 * tol:.0f} points) "
        f"at {matches['fowt-dosmc']} of them. Our LQR ranges {100 * worst['fowt-lqr']:.0f} to "
        f"{100 * best['fowt-lqr']:.0f} % (matches or beats the TMD at {matches['fowt-lqr']}, "
        f"worse than locked at {harms['fowt-lqr']}), our absorber "
        f"{100 * worst['fowt-absorber']:.0f} to {100 * best['fowt-absorber']:.0f} % (matches "
        f"or beats at {matches['fowt-absorber']}, worse than locked at "
        f"{harms['fowt-absorber']}). Mean reductions at Hs = {HS[0]:g} m and at {HS[-1]:g} m: "
        + ", ".join(f"{LABEL[n]} {100 * calm[n]:.0f} and {100 * rough[n]:.0f} %" for n in NAMES[1:])
        + ". Sea states where the peak torque reaches the budget: "
        + ", ".join(f"{LABEL[n]} {k} of {n_pts}" for n, k in at_budget.items())
        + ". Runs that stopped: "
        + ", ".join(f"`{n}` {k}" for n, k in diverged.items())
        + "."
    )
)

# %% [markdown]
# ## 5. Against the literature
#
# Stewart & Lackner ("Offshore wind turbine load reduction employing optimal passive tuned
# mass damping systems", IEEE TCST 21(4), 2013) tuned passive TMDs on limited-degree-of-
# freedom models of four floating and fixed platforms and found tower fatigue damage
# reductions of up to about 20 % in FAST. Hu & He (J. Sound Vib. 410, 2017) controlled a
# stroke-limited active hybrid mass damper on a barge turbine with LQR and report larger
# reductions than the passive damper, at the cost of actuator power and stroke.

# %%
m_w = WOHLER_STEEL  # the Wöhler exponent of del_host: damage scales as DEL^m
SL_DAMAGE = 0.20  # Stewart & Lackner 2013: tower fatigue damage reduction, "up to 20 %"
damage = 1 - (1 - measured["del_reduction_tmd"]) ** m_w
display(
    Markdown(
        f"Here the passive TMD cuts the host's DEL by "
        f"{100 * measured['del_reduction_tmd']:.0f} % at the default sea state (mean of "
        f"{len(p10['seeds'])} seeds), so its fatigue damage (DEL to the power m = {m_w:g}) by "
        f"{100 * damage:.0f} %, against the up to about {100 * SL_DAMAGE:.0f} % of tower fatigue "
        "damage that Stewart & Lackner found in FAST (which is a DEL reduction of only "
        f"{100 * (1 - (1 - SL_DAMAGE) ** (1 / m_w)):.0f} %). Ours is far larger, for "
        "reasons the model makes plain: one lightly damped mode "
        f"({100 * cfg.host.zeta_h:g} % structural damping, no aerodynamic damping from an "
        "operating rotor, no platform modes, no wind) excited directly by the waves, and a "
        f"mass ratio of {100 * dh['mu']:.0f} %, at the top of the 1-5 % usual for TMDs. The "
        "ranking of the controllers is what this model can say; the size of the reductions "
        "is not a turbine's. Hu & He's active damper beats the passive one with an LQR "
        "designed for its stroke limit. Ours is a plain LQR clipped at the torque budget: it "
        f"beats the TMD in the smallest seas ({100 * calm['fowt-lqr']:.0f} % against "
        f"{100 * calm['fowt-tmd']:.0f} %) and is worse than the locked TORA at "
        f"{harms['fowt-lqr']} of the {n_pts} sea states; at {spun} of those its rotor turned "
        "over (peak |theta| > pi), outside the linearisation it was designed on. This TORA's "
        "eccentric rotor "
        f"({1000 * cfg.plant.m_e:.0f} g at {1000 * cfg.plant.l:.1f} mm) is a weak actuator for "
        "a host of this size."
    )
)
