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
# # The paper's figures
#
# Fig. 1 and Fig. 2 are drawn by code from the plant parameters; Fig. 3 (a)-(f) is simulated
# by `tora` with the paper's parameters (Sec. V). The readings of the paper that the figures
# rely on (`docs/readings.md`, section "Readings") are stated next to the figures they affect.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import HTML, Markdown, display

import tora
from tora import figures
from tora.laws import pow_even, pow_odd
from tora.metrics import metrics
from tora.scenarios import LEVANT_GAINS

cfg = tora.Config()
plant = cfg.plant
plt.rcParams["figure.dpi"] = 80

# %% [markdown]
# ## Fig. 1
#
# A schematic (not to scale) of a spar-buoy floating wind turbine; the nacelle's interior is
# enlarged to show the TORA as an active mass damper, drawn by the same function as Fig. 2.

# %%
fig = figures.fig1(plant)
plt.show()
display(Markdown(f"**{figures.CAPTIONS['fig1']}**"))

# %% [markdown]
# ## Fig. 2
#
# Top view of the horizontal plane (no gravity, Sec. II), drawn to scale in millimetres from
# the plant parameters: the eccentricity $\ell$ is drawn at its value, the rotor's radius of
# gyration $\sqrt{I/m_e}$ is the dotted circle. The paper gives no cart dimensions: the cart
# and the wall gap are sized from $\ell$ (`tora.figures.geometry`). The proof mass sits at
# $(x + \ell \sin\theta,\ \ell\cos\theta)$, the kinematics behind eq. (1).

# %%
fig = figures.fig2(plant, theta=math.radians(35), x1=0.04)
plt.show()
g = figures.geometry(plant)
display(
    Markdown(
        f"**{figures.CAPTIONS['fig2']}** (drawn at $x$ = 40 mm, $\\theta$ = 35°; "
        f"$\\ell$ = {1000 * plant.l:.1f} mm, $\\sqrt{{I/m_e}}$ = "
        f"{1000 * g['gyration_radius']:.1f} mm.)"
    )
)

# %% [markdown]
# ## Readings behind Fig. 3
#
# These readings of `docs/readings.md` define what Fig. 3 shows; each is checked further down.
#
# * **Separate laws (reading 4).** The TORA has one input, the torque. Fig. 3 (a), (b) are read
#   as the decomposition (3), (4) with each subsystem driven by its own law: $u_x$ (11) in the
#   cart equation and $u_\theta$ (22) in the rotor equation, **an idealised, fully actuated
#   plant that does not exist**. What the real one-input plant does under $u_x$ alone and
#   under $u_\theta$ alone is shown below.
# * **Differentiator (reading 1).** Levant's differentiator (10), (23) is applied to the observer
#   output $\hat w$ (the paper's sign argument uses the unknown true $w$); its second state
#   $z_1$ is the derivative estimate $\xi_{\hat w}$ used in (11), (22), (27). The paper's gains
#   $g_0..g_3 = 0.001$ are reproduced as given; their outputs are shown below, with a variant
#   whose gains meet Levant's condition.
# * **Powers (reading 3).** With odd $s = 111$, $t = 109$: $v^{s/t} = \mathrm{sign}(v)|v|^{s/t}$
#   and $v^{s/t-1} = |v|^{(s-t)/t} \ge 0$.
# * **Disturbance (reading 5).** $w_x = w_\theta = 0.5\sin(2t + 1)$, in the position equations.
# * **Step and horizon (readings 7, 8).** Fixed-step RK4, exact $\mathrm{sign}$, 20 s horizon;
#   the step is checked by halving it (below).

# %%
display(
    Markdown(
        f"Step $dt$ = {cfg.sim.dt:g} s, output every {cfg.sim.dt_out:g} s, horizon "
        f"{cfg.sim.t_final:g} s, boundary layer {cfg.sim.boundary_layer:g} "
        f"({'exact sign' if cfg.sim.boundary_layer == 0 else 'saturation'}); "
        f"disturbance {cfg.disturbance.amplitude_x:g} sin({cfg.disturbance.frequency:g} t + "
        f"{cfg.disturbance.phase_x:g}); config hash `{cfg.hash()}`."
    )
)

# %% [markdown]
# ## Fig. 3
#
# (a), (b): scenario `dosmc-separate` (the idealised two-input plant, reading 4); (c), (d):
# `dosmc-single` (the real plant, law (27)); (e), (f): both.

# %%
sep = tora.run_scenario("dosmc-separate", cfg)
single = tora.run_scenario("dosmc-single", cfg)
fig = figures.fig3(sep, single)
plt.show()
display(Markdown(f"**{figures.CAPTIONS['fig3']}**"))

# %%
m_sep, m_single = metrics(sep), metrics(single)
keys = [
    "settling_time_x1",
    "settling_time_theta",
    "residual_x1",
    "residual_theta",
    "peak_u",
    "residual_sigma_T",
    "residual_ew_x",
    "residual_ew_theta",
    "settling_time_ew_x",
    "settling_time_ew_theta",
]


def _f(v):
    return "—" if v is None else f"{v:.4g}"


rows = [f"| {k} | {_f(m_sep.get(k))} | {_f(m_single.get(k))} |" for k in keys]
display(
    Markdown(
        "Metrics of the two runs (`tora.metrics.metrics`; times in s, 2 % band; residual = "
        "max |s| over the last 2 s; `peak_u` of the separate run is not defined, see "
        "`peak_u_x`, `peak_u_theta` = "
        f"{_f(m_sep.get('peak_u_x'))}, {_f(m_sep.get('peak_u_theta'))} N m):\n\n"
        "| metric | dosmc-separate | dosmc-single |\n|---|---|---|\n" + "\n".join(rows)
    )
)

# %% [markdown]
# ## Animation: the TORA under the single law (27)
#
# The Fig. 2 drawing moving along the `dosmc-single` trajectory, in real time (200 frames over
# the 20 s horizon, an animated GIF embedded in the page).

# %%
gif = figures.animation_gif(single, plant, n_frames=200)
display(HTML(figures.animation_html(gif, alt="TORA under dosmc-single")))
display(Markdown(f"Animation: {len(gif) / 1e3:.0f} kB, 200 frames, 10 frames per second."))

# %% [markdown]
# ## Reading 4: the real plant under $u_x$ alone and under $u_\theta$ alone
#
# The real TORA has one torque: applying the cart law (11) or the rotor law (22) to both
# equations (scenarios `ux-only`, `utheta-only`). A run that stops (diverges or meets a
# singular law) is a result: it is plotted up to where it stopped and the reason is given.

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for ax, name in zip(axes, ("ux-only", "utheta-only"), strict=True):
    try:
        res = tora.run_scenario(name, cfg)
        note = f"ran the full {res.t[-1]:g} s"
    except tora.SimulationError as exc:
        res = exc.result
        note = f"stopped at t = {exc.t:.4g} s: {exc.reason}"
    ax.plot(res.t, res.x1, label=r"$x_1$ (m)", color=figures.CART)
    ax.plot(res.t, res.x3, label=r"$\theta$ (rad)", color=figures.ROTOR)
    ax.set_title(f"{name}: {note}", fontsize=9)
    ax.set_xlabel("t (s)")
    ax.legend(fontsize=8)
    display(Markdown(f"* `{name}` ({tora.SCENARIOS[name].title}): {note}."))
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Reading 1: what the differentiator outputs
#
# $z_0$ tracks $\hat w$, $z_1 = \xi_{\hat w}$ is the derivative estimate used by the laws.
# With the paper's gains $g = 0.001$ the condition of Levant's differentiator (the sign gain
# must exceed a bound $L$ on $|\ddot{\hat w}|$, about $0.5 \cdot 2^2 = 2$ here) is not met, so
# $\xi$ stays near zero and the switching gain does the work. The variant uses Levant's
# recommended gains $g_1 = 1.1 L$, $g_0 = 1.5\sqrt{L}$ with $L = 2$: the registered scenario
# `dosmc-single-levant`.

# %%
levant = LEVANT_GAINS
variant = tora.run_scenario("dosmc-single-levant", cfg)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), sharey=True)
for ax, res, label in (
    (axes[0], single, "paper's gains 0.001"),
    (axes[1], variant, f"Levant gains g0 = {levant['g0']:.2f}, g1 = {levant['g1']:.2f}"),
):
    dw = np.gradient(res.w_hat_x, res.t)
    ax.plot(res.t, dw, color="k", lw=2, alpha=0.3, label=r"$d\hat w_x/dt$ (numerical)")
    ax.plot(res.t, res.xi_x, color=figures.CART, label=r"$\xi_{\hat w_x} = z_1$")
    ax.plot(res.t, res.xi_theta, color=figures.ROTOR, ls="--", label=r"$\xi_{\hat w_\theta}$")
    ax.set_title(f"dosmc-single, {label}", fontsize=9)
    ax.set_xlabel("t (s)")
    ax.set_ylim(-3, 3)
    ax.legend(fontsize=8)
fig.tight_layout()
plt.show()
m_var = metrics(variant)
rows = [f"| {k} | {_f(m_single.get(k))} | {_f(m_var.get(k))} |" for k in keys[:6]]
display(
    Markdown(
        "| metric | paper's gains | Levant gains |\n|---|---|---|\n"
        + "\n".join(rows)
        + f"\n\nmax $|\\xi_{{\\hat w_x}}|$ after 5 s: {np.max(np.abs(single.xi_x[single.t >= 5])):.3g}"
        f" (paper's gains) vs {np.max(np.abs(variant.xi_x[variant.t >= 5])):.3g} (Levant gains);"
        f" max $|d\\hat w_x/dt|$ after 5 s: "
        f"{np.max(np.abs(np.gradient(single.w_hat_x, single.t)[single.t >= 5])):.3g}; "
        f"max $|z_0 - \\hat w_x|$ after 5 s: "
        f"{np.max(np.abs((single.d_x0 - single.w_hat_x)[single.t >= 5])):.3g} (paper's gains) vs "
        f"{np.max(np.abs((variant.d_x0 - variant.w_hat_x)[variant.t >= 5])):.3g} (Levant gains)."
    )
)

# %% [markdown]
# ## Reading 3: the fractional powers
#
# The surfaces use $v^{s/t}$ (odd root, sign kept) and their derivatives $v^{s/t-1}$ (even
# numerator, never negative), as `tora.laws.pow_odd` and `tora.laws.pow_even` compute them.

# %%
s, t = cfg.smc.s_x, cfg.smc.t_x
v = np.linspace(-1.5, 1.5, 301)
fig, ax = plt.subplots(figsize=(6, 3.2))
ax.plot(v, [pow_odd(x, s, t) for x in v], label=rf"$v^{{{s:g}/{t:g}}}$")
ax.plot(v, [pow_even(x, s, t) for x in v], label=rf"$v^{{{s:g}/{t:g}-1}}$")
ax.axhline(0, color="k", lw=0.5)
ax.set_xlabel("v")
ax.legend()
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Reading 6: super-twisting (31) against the sign law (27)
#
# The paper gives no $G_{T1}$, $G_{T2}$. With the paper's differentiator gains $\xi \approx 0$,
# so the whole $J \dot{\hat w}$ term stays in $\dot\sigma_T$ as a perturbation; its derivative
# is bounded by $L \approx (J_x + J_\theta)\, a\, \omega^2$ near the equilibrium, where
# $J_x \to c_2$, $J_\theta \to c_5$ (the power term $|v|^{(s-t)/t}$ vanishes). Levant's rule
# $G_{T2} = 1.1 L$, $G_{T1} = 1.5\sqrt{L}$ then gives the values below, rounded up in the
# config. Chattering is the total variation of $u$ per second (`tora.metrics.chattering`) on the
# 1 ms output grid; claim P8 in the claims section gives the verdict.

# %%
st = tora.run_scenario("dosmc-supertwisting", cfg)
m_st = metrics(st)
L_st = (cfg.smc.c2 + cfg.smc.c5) * cfg.disturbance.amplitude_x * cfg.disturbance.frequency**2
display(
    Markdown(
        f"$L \\approx$ ({cfg.smc.c2:g} + {cfg.smc.c5:g}) $\\cdot$ {cfg.disturbance.amplitude_x:g}"
        f" $\\cdot$ {cfg.disturbance.frequency:g}$^2$ = {L_st:.3g}: Levant's rule gives "
        f"$G_{{T2}}$ = {1.1 * L_st:.3g}, $G_{{T1}}$ = {1.5 * math.sqrt(L_st):.3g}; the config uses "
        f"$G_{{T2}}$ = {cfg.smc.G_T2:g}, $G_{{T1}}$ = {cfg.smc.G_T1:g} (sign law: $G_T$ = "
        f"{cfg.smc.G_T:g}).\n\n"
        "| metric | sign law (27) | super-twisting (31) |\n|---|---|---|\n"
        + "\n".join(
            f"| {k} | {_f(m_single.get(k))} | {_f(m_st.get(k))} |"
            for k in ("chattering_u", "rms_u", "peak_u", "residual_x1", "residual_theta")
        )
    )
)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for ax, (t0, t1) in zip(axes, ((0.0, 20.0), (10.0, 10.2)), strict=True):
    for res, label, color in ((single, "(27) sign", "k"), (st, "(31) super-twisting", "C1")):
        keep = (res.t >= t0) & (res.t <= t1)
        ax.plot(res.t[keep], res["u"][keep], color=color, lw=0.8, label=label)
    ax.set_title(f"torque u, {t0:g} s to {t1:g} s", fontsize=9)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("u (N m)")
    ax.legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Reading 7: the step
#
# Fig. 3's runs repeated with half the step; each metric must agree within the tolerance of
# `tora/claims.toml` (`[tolerances]`, fixed before measuring).

# %%
from tora.claims import load_claims, tolerance_class, within

_, tolerances = load_claims()


lines = []
for name, base in (("dosmc-separate", m_sep), ("dosmc-single", m_single)):
    half = metrics(tora.run_scenario(name, cfg, dt=cfg.sim.dt / 2))
    for key in sorted(base):
        cls = tolerance_class(key)
        if cls is None or not isinstance(base[key], float | None):
            continue
        ok = within(half[key], base[key], tolerances[cls])
        lines.append(
            f"| {name} | {key} | {_f(base[key])} | {_f(half[key])} | {cls} | "
            f"{'yes' if ok else '**no**'} |"
        )
n_bad = sum("**no**" in ln for ln in lines)
display(
    Markdown(
        f"dt = {cfg.sim.dt:g} s against dt/2 = {cfg.sim.dt / 2:g} s: {len(lines) - n_bad} of "
        f"{len(lines)} metrics within tolerance.\n\n"
        "| scenario | metric | dt | dt/2 | tolerance | within |\n|---|---|---|---|---|---|\n"
        + "\n".join(lines)
    )
)
