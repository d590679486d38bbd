"""The coupled host-TORA model of the floating-wind study (tora.host) and its kernel."""

import math

import numpy as np
import pytest

import tora
from tora import host
from tora.bridge import initial_state, pack
from tora.kernel import simulate_batch
from tora.plant import eq1_accelerations
from tora.registry import get_law


def _run(cfg, structure, F, law="none", t_final=2.0, x0=None):
    lw = get_law(law)
    sim = cfg.sim.__class__(**{**cfg.sim.to_dict(), "t_final": t_final})
    cfg = cfg.replace(sim=sim.to_dict(), disturbance={"amplitude_x": 0.0, "amplitude_theta": 0.0})
    if x0 is not None:
        cfg = cfg.replace(initial=dict(zip(("x1", "x2", "x3", "x4"), x0, strict=True)))
    p_law = lw.vector(cfg)
    X0 = initial_state(cfg, lw, p_law, structure)
    return cfg, simulate_batch(
        lw, X0, pack(cfg, structure), p_law, cfg.sim, structure=structure, F=F
    )


def test_free_undamped_coupled_system_conserves_energy():
    cfg = tora.Config().replace(host={"zeta_h": 0.0})
    n = 2 * cfg.sim.__class__(t_final=2.0).n_steps + 1
    cfg, out = _run(cfg, "host", np.zeros(n), x0=(0.05, 0.0, 1.0, 2.0))
    X = out.X[0]
    q = np.column_stack([X[:, 0], X[:, 1], X[:, 2], X[:, 3], X[:, -2], X[:, -1]])
    H = host.energy(q, cfg)
    assert np.ptp(q[:, 4]) > 1e-4  # the host really moves
    assert np.max(np.abs(H - H[0])) / H[0] < 1e-7


def test_power_balance_under_a_force():
    """dH/dt = F X' + u theta' - c_h X'^2 - c_x x'^2 along a forced, damped run."""
    cfg = tora.Config().replace(host={"zeta_h": 0.02, "c_x": 0.5})
    t_final, dt = 1.0, cfg.sim.dt
    n = round(t_final / dt)
    ti = np.arange(2 * n + 1) * dt / 2
    F = 3.0 * np.sin(2 * math.pi * 1.7 * ti)
    cfg = cfg.replace(sim={"dt_out": dt})
    cfg, out = _run(cfg, "host", F, t_final=t_final, x0=(0.02, 0.0, 0.5, 1.0))
    X = out.X[0]
    q = np.column_stack([X[:, 0], X[:, 1], X[:, 2], X[:, 3], X[:, -2], X[:, -1]])
    H = host.energy(q, cfg)
    dH = np.gradient(H, out.t, edge_order=2)
    P = host.power_balance(q, np.zeros(len(out.t)), F[::2], cfg)
    np.testing.assert_allclose(dH[2:-2], P[2:-2], atol=1e-5 * np.max(np.abs(P)))


def test_infinite_host_mass_gives_back_eq_1():
    """As M_h -> infinity the TORA rows are exactly eq. (1) (X'' -> 0)."""
    cfg = tora.Config().replace(host={"M_h": 1e30, "K_h": 1.0})
    p = host.core_vector(cfg)
    rng = np.random.default_rng(2)
    for _ in range(50):
        x = rng.uniform([-0.2, -2, -3, -20], [0.2, 2, 3, 20])
        u = rng.uniform(-0.5, 0.5)
        ddX, ddx, ddth = host.accelerations(0.0, 0.0, *x, u, 5.0, p, False, False)
        np.testing.assert_allclose([ddx, ddth], eq1_accelerations(x, u, cfg.plant), rtol=1e-9)
        assert abs(ddX) < 1e-25


def test_lagrange_equations_against_the_mass_matrix():
    """The closed form of tora.host.accelerations solves the 3x3 system of Lagrange's equations."""
    cfg = tora.Config().replace(host={"c_x": 0.3})
    pl, h = cfg.plant, cfg.host
    p = host.core_vector(cfg)
    c_h = host.host_damping(h.M_h, h.K_h, h.zeta_h)
    rng = np.random.default_rng(5)
    for _ in range(30):
        Xh, Vh, x1, x2, x3, x4, u, F = rng.normal(size=8) * [0.01, 0.1, 0.05, 0.5, 1, 5, 0.1, 3]
        m, c, j = pl.M_x + pl.m_e, pl.m_e * pl.l * math.cos(x3), pl.m_e * pl.l**2 + pl.I
        M = np.array([[h.M_h + m, m, c], [m, m, c], [c, c, j]])
        s = pl.m_e * pl.l * math.sin(x3) * x4**2
        f = np.array([F - h.K_h * Xh - c_h * Vh + s, -pl.k_x * x1 - 0.3 * x2 + s, u])
        got = host.accelerations(Xh, Vh, x1, x2, x3, x4, u, F, p, False, False)
        np.testing.assert_allclose(got, np.linalg.solve(M, f), rtol=1e-10, atol=1e-12)


def test_linearize_equals_the_analytic_jacobian():
    import control as ct

    cfg = tora.Config()
    pl, h = cfg.plant, cfg.host
    lin = ct.linearize(host.nlsys(cfg), np.zeros(6), np.zeros(2))
    m, c, j = pl.M_x + pl.m_e, pl.m_e * pl.l, pl.m_e * pl.l**2 + pl.I
    c_h = host.host_damping(h.M_h, h.K_h, h.zeta_h)
    # at rest: M q'' = -Kq - Cq' + B (u, F) with q = (X, x, theta)
    M = np.array([[h.M_h + m, m, c], [m, m, c], [c, c, j]])
    K = np.diag([h.K_h, pl.k_x, 0.0])
    C = np.diag([c_h, 0.0, 0.0])
    Minv = np.linalg.inv(M)
    A = np.zeros((6, 6))
    pos = {1: 0, 2: 2, 0: 4}  # q = (X, x, theta) -> the model's states x1, x2, x3, x4, X, X'

    for qi in range(3):
        A[pos[qi], pos[qi] + 1] = 1.0
        for qk in range(3):
            A[pos[qi] + 1, pos[qk]] = -(Minv @ K)[qi, qk]
            A[pos[qi] + 1, pos[qk] + 1] = -(Minv @ C)[qi, qk]
    B = np.zeros((6, 2))
    for qi in range(3):
        B[pos[qi] + 1] = Minv[qi] @ np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]])
    np.testing.assert_allclose(lin.A, A, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(lin.B, B, rtol=1e-5, atol=1e-6)


def test_locked_structures():
    cfg = tora.Config().replace(host={"zeta_h": 0.0})
    n = 2 * cfg.sim.__class__(t_final=2.0).n_steps + 1
    F = np.zeros(n)
    _, out = _run(cfg, "host-locked", F, x0=(0.0, 0.0, 0.0, 0.0))
    assert np.all(out.X[0, :, :4] == 0.0)
    h, pl = cfg.host, cfg.plant
    # a locked TORA and a host released from X = 1 mm oscillate at sqrt(K_h / (M_h + m))
    lw = get_law("none")
    X0 = initial_state(cfg, lw, lw.vector(cfg), "host-locked")
    X0[-2] = 1e-3
    sim = cfg.sim.__class__(t_final=2.0)
    P = pack(cfg, "host-locked")
    out = simulate_batch(lw, X0, P, lw.vector(cfg), sim, structure="host-locked", F=F)
    Xh = out.X[0, :, -2]
    w = math.sqrt(h.K_h / (h.M_h + pl.M_x + pl.m_e))
    np.testing.assert_allclose(Xh, 1e-3 * np.cos(w * out.t), atol=1e-9)
    # the TMD structure keeps the rotor still whatever the torque
    F_half = np.zeros(2 * sim.__class__(t_final=0.5).n_steps + 1)
    _, out = _run(cfg, "host-tmd", F_half, law="single", t_final=0.5, x0=(0.05, 0.0, 0.3, 0.0))
    assert np.all(out.X[0, :, 2] == 0.3) and np.all(out.X[0, :, 3] == 0.0)


def test_host_force_table_is_required():
    cfg = tora.Config()
    lw = get_law("none")
    X0 = initial_state(cfg, lw, lw.vector(cfg), "host")
    with pytest.raises(tora.ConfigError, match=r"its inputs .* need"):
        simulate_batch(lw, X0, pack(cfg, "host"), lw.vector(cfg), cfg.sim, structure="host")
