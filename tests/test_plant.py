import math

import numpy as np
import pytest

import tora
from tora.bridge import pack
from tora.plant import energy, eq1_accelerations, eq2_terms, nlsys


def test_eq1_and_eq2_agree_on_random_states(paper):
    rng = np.random.default_rng(1)
    p = pack(paper)
    for _ in range(200):
        x = rng.uniform([-0.5, -3, -2 * np.pi, -30], [0.5, 3, 2 * np.pi, 30])
        u = rng.uniform(-1, 1)
        f1, b1, f2, b2 = eq2_terms(*x, p, 0)
        acc = eq1_accelerations(x, u, paper.plant)
        np.testing.assert_allclose([f1 + b1 * u, f2 + b2 * u], acc, rtol=1e-10, atol=1e-9)


def test_unforced_plant_conserves_energy(paper):
    res = tora.run_scenario("open-loop")
    assert res.meta["dt"] == 1e-4 and res.t[-1] == pytest.approx(20.0)
    H = energy(np.stack([res.x1, res.x2, res.x3, res.x4], axis=-1), paper.plant)
    assert np.max(np.abs(H - H[0])) / H[0] < 1e-6
    # the run is not trivial: the rotor really moves and the spring really works
    assert np.ptp(res.x3) > 1.0 and np.ptp(res.x1) > 0.1


def test_energy_changes_under_a_torque(paper):
    res = tora.run_scenario("open-loop-disturbed", t_final=2.0)
    H = energy(np.stack([res.x1, res.x2, res.x3, res.x4], axis=-1), paper.plant)
    assert np.max(np.abs(H - H[0])) / H[0] > 1e-3  # the disturbance is not a no-op


def test_linearize_matches_analytic_jacobian(paper):
    import control as ct

    from tora.linear import jacobian_eq2

    lin = ct.linearize(nlsys(paper), np.zeros(4), np.zeros(3))
    A, B_u = jacobian_eq2(paper)
    B = np.zeros((4, 3))
    B[:, :1] = B_u
    B[0, 1] = B[2, 2] = 1.0  # w_x enters x1', w_theta enters x3' (eqs. 3, 4)
    np.testing.assert_allclose(lin.A, A, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(lin.B, B, rtol=1e-6, atol=1e-6)


def test_linear_oscillation_frequency(paper):
    import control as ct

    lin = ct.linearize(nlsys(paper), np.zeros(4), np.zeros(3))
    wn = np.max(np.abs(np.linalg.eigvals(lin.A)))
    pl = paper.plant
    assert wn == pytest.approx(math.sqrt(pl.k_x * (pl.m_e * pl.l**2 + pl.I) / pl.D0), rel=1e-6)
    assert wn == pytest.approx(11.54, abs=0.01)
