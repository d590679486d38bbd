"""The report notebooks' helpers moved into the library: the power flow of the floating
turbine (:func:`tora.fowt.power_flow`), the study helpers (:mod:`tora.studies`), the log-log
slope and the colour maps (:mod:`tora.analysis`).

Every expected value is derived by hand: closed-form means of sinusoids, the host's energy
balance from its equation of motion, counts of hand-made study grids, exact power laws,
matplotlib's "nearest" cell edges.
"""

from __future__ import annotations

import copy
import math

import matplotlib
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm, to_rgba
from matplotlib.figure import Figure

import tora
from tora import fowt
from tora.analysis import (
    DIVERGED_COLOUR,
    NO_VALUE_COLOUR,
    heatmap,
    heatmap_legend,
    loglog_slope,
    lognorm,
)
from tora.host import energy
from tora.result import Result
from tora.studies import horizon, pick, points, shrink

# --- power_flow: mean powers of sinusoids ----------------------------------------------------
W = 2 * math.pi * 0.8  # rad/s
PERIODS = 12  # whole periods after T_SKIP
SAMPLES = 400  # per period
V0, F0, PHI = 0.03, 2.5, 0.7  # host velocity (m/s), force (N), phase of F ahead of X' (rad)
A, ALPHA = 0.004, 1.1  # cart amplitude (m) and phase (rad)
K_TMD, C_X = 80.0, 1.5  # N/m, N s/m


def _sinusoid_run(t_skip: float = fowt.T_SKIP) -> tuple[Result, tora.Config]:
    """A hand-made run: X' = V0 cos(w t), F = F0 cos(w t + phi), x1 = A cos(w t + alpha) and
    x2 = x1'; before t_skip the signals are junk (left out). The window after t_skip holds
    PERIODS whole periods, end excluded, so sample means equal the periods' means exactly."""
    dt = 2 * math.pi / W / SAMPLES
    n_skip = 137
    t = t_skip + dt * np.arange(-n_skip, PERIODS * SAMPLES)
    s = W * (t - t_skip)
    junk = t < t_skip
    sig = {
        "X_dot": V0 * np.cos(s),
        "F": F0 * np.cos(s + PHI),
        "x1": A * np.cos(s + ALPHA),
        "x2": -A * W * np.sin(s + ALPHA),
    }
    for v in sig.values():
        v[junk] = 1e3  # would dominate every mean if it were kept
    cfg = tora.Config().replace(host={"k_tmd": K_TMD, "c_x": C_X})
    return Result(t, sig, {"config": cfg.to_dict()}), cfg


def test_power_flow_of_sinusoids_is_half_amplitude_product_cos_phase():
    res, cfg = _sinusoid_run()
    pf = fowt.power_flow(res, cfg)
    # <F0 cos(s + phi) V0 cos(s)> = F0 V0 cos(phi) / 2
    assert pf.wave == pytest.approx(0.5 * F0 * V0 * math.cos(PHI), rel=1e-12)
    # -<(k A cos(s + a) - c A w sin(s + a)) V0 cos(s)> = -k A V0 cos(a) / 2 + c A w V0 sin(a) / 2
    cart = -0.5 * K_TMD * A * V0 * math.cos(ALPHA) + 0.5 * C_X * A * W * V0 * math.sin(ALPHA)
    assert pf.cart == pytest.approx(cart, rel=1e-12)
    assert pf.stroke_rms == pytest.approx(A / math.sqrt(2), rel=1e-12)
    wave, c, x1 = pf  # unpacks as the notebook's (wave, cart, stroke) tuple
    assert (wave, c, x1) == (pf.wave, pf.cart, pf.stroke_rms)


def test_power_flow_reads_the_runs_config_and_its_window():
    res, cfg = _sinusoid_run(t_skip=3.0)
    assert fowt.power_flow(res, t_skip=3.0) == fowt.power_flow(res, cfg, t_skip=3.0)
    # without the TMD spring the cart spring is the TORA's k_x: the spring term changes
    plain = tora.Config().replace(host={"c_x": C_X})
    cart = -0.5 * plain.plant.k_x * A * V0 * math.cos(ALPHA) + 0.5 * C_X * A * W * V0 * math.sin(
        ALPHA
    )
    assert fowt.power_flow(res, plain, t_skip=3.0).cart == pytest.approx(cart, rel=1e-12)


T_RUN = 30.0  # s: a run of fowt-tmd with a 10 s window after T_SKIP
QUADRATURE = 2e-3  # sample means of N = 5001 samples against the integrals: ~1 / N, x10


@pytest.fixture(scope="module")
def tmd_run():
    return tora.run_scenario("fowt-tmd", t_final=T_RUN)


def test_power_flow_closes_the_energy_balance_of_a_tmd_run(tmd_run):
    """M_h X'' = F - K_h X - c_h X' + k x1 + c_x x2 gives, over the window of duration D,
    Delta(M_h X'^2 / 2 + K_h X^2 / 2) = D (wave - cart - c_h <X'^2>), and the cart's rows
    Delta(rest of tora.host.energy) = D (cart - c_x <x2^2>)."""
    res = tmd_run
    cfg = tora.Config.from_dict(res.meta["config"])
    h = cfg.host
    pf = fowt.power_flow(res)
    keep = res.t >= fowt.T_SKIP
    i0, i1 = np.flatnonzero(keep)[[0, -1]]
    D = res.t[i1] - res.t[i0]
    V, x2 = res["X_dot"][keep], res["x2"][keep]
    c_h = 2 * h.zeta_h * math.sqrt(h.K_h * h.M_h)
    host_loss, cart_loss = c_h * np.mean(V**2), h.c_x * np.mean(x2**2)

    def host_energy(i):
        return 0.5 * h.M_h * res["X_dot"][i] ** 2 + 0.5 * h.K_h * res["X"][i] ** 2

    q = np.stack([res[k] for k in ("x1", "x2", "x3", "x4", "X", "X_dot")], axis=-1)
    total = energy(q[[i0, i1]], cfg)
    gross = D * (abs(pf.wave) + abs(pf.cart) + host_loss + cart_loss)
    d_host = host_energy(i1) - host_energy(i0)
    assert abs(d_host - D * (pf.wave - pf.cart - host_loss)) <= QUADRATURE * gross
    d_total = total[1] - total[0]
    assert abs(d_total - D * (pf.wave - host_loss - cart_loss)) <= QUADRATURE * gross
    assert abs((d_total - d_host) - D * (pf.cart - cart_loss)) <= QUADRATURE * gross
    assert 0 < pf.cart < pf.wave  # the TMD takes power from the host, not all of it


# --- the study helpers -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("n", "factor", "expected"),
    [
        (9, 4, [0, 4, 8]),  # ceil(9 / 4) = 3 of 0..8
        (10, 4, [0, 4, 9]),  # 3 of 0..9: 4.5 rounds to even
        (5, 10, [0, 4]),  # ceil(5 / 10) = 1, but the two ends stay
        (2, 5, [0, 1]),
        (1, 3, [0]),
        (6, 1, [0, 1, 2, 3, 4, 5]),
        (7, 3, [0, 3, 6]),  # ceil(7 / 3) = 3 of 0..6
        (11, 2, [0, 2, 4, 6, 8, 10]),  # ceil(11 / 2) = 6 of 0..10
    ],
)
def test_pick_keeps_evenly_spaced_indices_and_both_ends(n, factor, expected):
    assert pick(n, factor).tolist() == expected


def test_pick_rejects_empty_axes_and_factors_below_one():
    with pytest.raises(ValueError, match="pick"):
        pick(0, 2)
    with pytest.raises(ValueError, match="pick"):
        pick(4, 0)


X1 = [0.1 * (i + 1) for i in range(9)]
AX = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
ATH = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
GRID = {
    "scenario": "dosmc-single",
    "set": {"sim.t_final": 5.0},
    "grid": {
        "initial.x1": X1,
        "law": ["single", "lqr", "smc"],
        "amplitude": {"disturbance.amplitude_x": AX, "disturbance.amplitude_theta": ATH},
    },
}


def test_shrink_a_grid_and_a_linked_grid():
    before = copy.deepcopy(GRID)
    small = shrink(GRID, 2)
    # ceil(9 / 2) = 5 of 9: indices 0, 2, 4, 6, 8; ceil(6 / 2) = 3 of 6: 0, 2.5 -> 2, 5
    assert small["grid"]["initial.x1"] == [X1[i] for i in (0, 2, 4, 6, 8)]
    assert small["grid"]["law"] == ["single", "lqr", "smc"]  # the law axis is kept whole
    assert small["grid"]["amplitude"] == {
        "disturbance.amplitude_x": [0.1, 0.3, 0.6],
        "disturbance.amplitude_theta": [1.0, 3.0, 6.0],
    }
    assert small["set"] == GRID["set"] and small["scenario"] == GRID["scenario"]
    assert GRID == before  # the argument is left alone
    assert shrink(GRID, 1) == GRID and shrink(GRID, 1) is not GRID
    assert points(GRID) == 9 * 3 * 6
    assert points(small) == 5 * 3 * 3


def test_shrink_and_count_a_random_design():
    study = {
        "scenario": "dosmc-single",
        "law": ["single", "lqr"],
        "random": {"n": 95, "seed": 3, "plant.m_e": {"uniform": [0.08, 0.11]}},
    }
    small = shrink(study, 10)
    assert small["random"] == {"n": 10, "seed": 3, "plant.m_e": {"uniform": [0.08, 0.11]}}
    assert study["random"]["n"] == 95
    assert points(study) == 2 * 95
    assert points(small) == 2 * 10
    assert points({"scenario": "lqr"}) == 1  # no design: the one run


def test_horizon_of_a_study():
    assert horizon(GRID) == 5.0  # [set]
    # none set: the scenario's own, the paper's 20 s on the ground, 100 s on the turbine
    # (docs: studies/fowt-*.toml, "the scenarios' horizon")
    assert horizon({"scenario": "dosmc-single", "grid": {"initial.x1": X1}}) == 20.0
    assert horizon({"scenario": "fowt-tmd", "grid": {"waves.Hs": [1.0, 2.0]}}) == 100.0
    swept = {"scenario": "lqr", "grid": {"sim.t_final": [2.0, 7.5, 3.0]}}
    assert horizon(swept) == 7.5  # the longest run
    drawn = {"scenario": "lqr", "random": {"n": 3, "sim.t_final": {"uniform": [1.0, 2.0]}}}
    with pytest.raises(ValueError, match="no single horizon"):
        horizon(drawn)


# --- loglog_slope ----------------------------------------------------------------------------
PERIOD = np.array([1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2])  # s: notebook 07's periods
T_MIN = 1e-3


@pytest.mark.parametrize("p", [1.0, 2.0, 0.37, -1.5])
def test_the_slope_of_a_power_law_is_its_exponent(p):
    c = 3.2e-4
    assert loglog_slope(PERIOD, c * PERIOD**p) == pytest.approx(p, abs=1e-12)


def test_the_slope_is_fitted_from_x_min_on():
    y = 5.0 * PERIOD**2.0
    y[PERIOD < T_MIN] = [7.0, 1e-9, 3.0]  # not a power law below T_MIN
    assert loglog_slope(PERIOD, y, x_min=T_MIN) == pytest.approx(2.0, abs=1e-12)
    assert abs(loglog_slope(PERIOD, y) - 2.0) > 0.1  # all points: not the exponent


def test_diverged_points_are_skipped_or_void_the_slope():
    y = 0.7 * PERIOD**1.0
    div = np.zeros(PERIOD.size, bool)
    div[5] = True
    y[5] = np.nan  # a diverged run has no value
    assert loglog_slope(PERIOD, y, x_min=T_MIN, diverged=div) == pytest.approx(1.0, abs=1e-12)
    assert loglog_slope(PERIOD, y, x_min=T_MIN, diverged=div, skip_diverged=False) is None
    early = np.zeros(PERIOD.size, bool)
    early[0] = True  # below x_min: does not count
    y0 = 0.7 * PERIOD
    got = loglog_slope(PERIOD, y0, x_min=T_MIN, diverged=early, skip_diverged=False)
    assert got == pytest.approx(1.0, abs=1e-12)
    most = PERIOD >= 2e-3  # one point left in range: no line
    assert loglog_slope(PERIOD, y0, x_min=T_MIN, diverged=most) is None


def test_the_slope_refuses_what_has_no_logarithm():
    y = PERIOD.copy()
    y[-1] = 0.0
    with pytest.raises(ValueError, match="y <= 0"):
        loglog_slope(PERIOD, y)
    with pytest.raises(ValueError, match="shapes"):
        loglog_slope(PERIOD, PERIOD[:-1])


# --- lognorm and heatmap -----------------------------------------------------------------------
def test_lognorm_spans_the_positive_finite_values():
    a = np.array([[0.0, -1.0, np.nan], [np.inf, 1e-6, 1e-2]])
    b = [10.0, -np.inf]
    n = lognorm(a, b)
    assert isinstance(n, LogNorm) and (n.vmin, n.vmax) == (1e-6, 10.0)


@pytest.mark.parametrize(("decades", "vmin"), [(3, 1e-2), (2.5, 10 / 10**2.5), (10, 1e-6)])
def test_lognorm_clips_at_decades_below_the_largest(decades, vmin):
    n = lognorm([1e-6, 1e-2, 10.0, np.nan], decades=decades)
    assert n.vmax == 10.0 and n.vmin == pytest.approx(vmin, rel=1e-15)


def test_lognorm_without_a_positive_value_is_an_error():
    with pytest.raises(ValueError, match="no positive finite value"):
        lognorm([0.0, -2.0, np.nan])


def test_heatmap_draws_one_mesh_over_the_grid_cells():
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    x = np.array([0.0, 1.0, 3.0])
    y = np.array([10.0, 20.0])
    z = np.array([[1.0, 2.0, np.nan], [4.0, 5.0, 6.0]])
    div = np.zeros(z.shape, bool)
    div[1, 2] = True
    norm = LogNorm(1.0, 6.0)
    mesh = heatmap(ax, x, y, z, norm=norm, cmap="magma_r", diverged=div, title="a map")
    fig.canvas.draw()
    assert list(ax.collections) == [mesh] and not ax.images
    assert isinstance(mesh, matplotlib.collections.QuadMesh)
    # "nearest": edges half way between the values, the ends as far again outside
    edges = mesh.get_coordinates()
    assert edges.shape == (3, 4, 2)
    np.testing.assert_allclose(edges[0, :, 0], [-0.5, 0.5, 2.0, 4.0])
    np.testing.assert_allclose(edges[:, 0, 1], [5.0, 15.0, 25.0])
    assert mesh.norm is norm
    assert np.ma.getmaskarray(mesh.get_array()).reshape(z.shape).tolist() == [
        [False, False, True],
        [False, False, False],
    ]
    assert mesh.cmap.get_bad().tolist() == list(to_rgba(NO_VALUE_COLOUR))
    assert mesh.cmap.name == "magma_r"
    (cross,) = ax.lines
    assert cross.get_xdata().tolist() == [3.0] and cross.get_ydata().tolist() == [20.0]
    assert cross.get_marker() == "x" and to_rgba(cross.get_color()) == to_rgba(DIVERGED_COLOUR)
    assert ax.get_title() == "a map"
    assert matplotlib.colormaps["magma_r"].get_bad().tolist() != list(to_rgba(NO_VALUE_COLOUR))


def test_heatmap_without_diverged_points_draws_no_cross():
    fig = Figure()
    ax = fig.add_subplot()
    heatmap(ax, [1.0, 2.0], [1.0, 2.0], np.ones((2, 2)), diverged=np.zeros((2, 2), bool))
    assert not ax.lines and len(ax.collections) == 1


def test_heatmap_legend_names_the_grey_cell_and_the_cross():
    patch, cross = heatmap_legend()
    assert to_rgba(patch.get_facecolor()) == to_rgba(NO_VALUE_COLOUR)
    assert cross.get_marker() == "x" and cross.get_linestyle() == "None"
    assert [patch.get_label(), cross.get_label()] == [
        "no value (not settled, or stopped)",
        "diverged (stopped early)",
    ]
