"""Sampled control with a zero-order hold, and seeded measurement noise."""

import numpy as np
import pytest

import tora
from tora.noise import gaussian
from tora.observer import observers
from tora.plant import eq1_accelerations
from tora.scenarios import prepare

T = 0.01  # s, control period of these tests


def test_sampled_lqr_matches_an_independent_zoh_loop():
    """Sampled LQR: u_k = -K x(t_k) held over [t_k, t_k + T), plant by RK4 on eq. (1)."""
    t_final, dt = 1.0, 1e-4
    res = tora.run_scenario("lqr-nodist", control_period=T, t_final=t_final)
    K = prepare("lqr-nodist").p_law[:4]
    plant = tora.Config().plant
    x = np.array([0.1, 0.0, np.pi / 12, 0.0])

    def f(x, u):
        a = eq1_accelerations(x, u, plant)
        return np.array([x[1], a[0], x[3], a[1]])

    xs, us = [x.copy()], []
    per = round(T / dt)
    for k in range(round(t_final / dt)):
        if k % per == 0:
            u = -K @ x
        if k % 10 == 0:
            us.append(u)
        k1 = f(x, u)
        k2 = f(x + dt / 2 * k1, u)
        k3 = f(x + dt / 2 * k2, u)
        k4 = f(x + dt * k3, u)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if (k + 1) % 10 == 0:
            xs.append(x.copy())
    xs = np.array(xs)
    for i, name in enumerate(("x1", "x2", "x3", "x4")):
        np.testing.assert_allclose(res[name], xs[:, i], rtol=0, atol=1e-10, err_msg=name)
    np.testing.assert_allclose(res.u[:-1], us, rtol=0, atol=1e-12)
    assert np.all(np.diff(res.u[: per // 10]) == 0)  # held between samples


def test_observer_is_discretised_by_forward_euler():
    """z_{k+1} = z_k + T (A xi_hat_k - K (C xi_hat_k + x2_k)), eq. (29) at the samples."""
    res = tora.run_scenario("dosmc-single", control_period=T, dt_out=T, t_final=1.0)
    obs = observers()[0]
    z = np.stack([res.z_x1, res.z_x2], axis=1)
    xi_hat = z + np.outer(res.x1, obs.K)
    w_hat = xi_hat @ obs.C
    dz = xi_hat @ obs.A.T - np.outer(w_hat + res.x2, obs.K)
    np.testing.assert_allclose(z[1:], z[:-1] + T * dz[:-1], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(res.w_hat_x, w_hat, rtol=1e-12, atol=1e-14)


def test_zero_order_hold_converges_to_continuous_control_at_first_order():
    """A ZOH acts like a delay of T/2: the deviation from continuous control halves with T."""
    cont = tora.run_scenario("lqr-nodist", t_final=2.0)
    errs = [
        np.max(np.abs(tora.run_scenario("lqr-nodist", t_final=2.0, control_period=T).x3 - cont.x3))
        for T in (1e-4, 2e-4, 4e-4, 8e-4)
    ]
    ratios = np.array(errs[1:]) / np.array(errs[:-1])
    assert np.all((ratios > 1.7) & (ratios < 2.3)), ratios


def test_control_period_must_be_a_multiple_of_dt():
    with pytest.raises(tora.ConfigError, match=r"\[sim\] control_period = 0.00015"):
        tora.run_scenario("lqr-nodist", control_period=1.5e-4)


NOISE = {"std_x1": 1e-3, "std_x2": 0.0, "std_x3": 2e-3, "std_x4": 0.0, "seed": 7}


def test_noise_generator_is_standard_normal():
    g = np.array([[gaussian(3, k, c) for c in range(4)] for k in range(20000)])
    assert abs(g.mean()) < 4 / np.sqrt(g.size)
    assert g.std() == pytest.approx(1.0, abs=0.02)
    assert abs(np.corrcoef(g[:-1, 0], g[1:, 0])[0, 1]) < 0.03  # independent samples
    assert abs(np.corrcoef(g[:, 0], g[:, 2])[0, 1]) < 0.03  # independent channels
    assert gaussian(3, 5, 1) == gaussian(3, 5, 1) and gaussian(3, 5, 1) != gaussian(4, 5, 1)


def test_noise_reaches_the_law_with_its_standard_deviation():
    """Under sampled LQR, u_k + K x_k = -K n_k: recover the noise and measure it."""
    res = tora.run_scenario(
        "lqr-nodist", noise={**NOISE, "std_x3": 0.0}, control_period=T, dt_out=T, t_final=20.0
    )
    K = prepare("lqr-nodist").p_law[:4]
    x = np.stack([res.x1, res.x2, res.x3, res.x4], axis=1)
    n1 = -(res.u + x @ K) / K[0]
    assert n1.std() == pytest.approx(1e-3, rel=0.05)
    assert abs(n1.mean()) < 4e-3 / np.sqrt(n1.size)


def test_noisy_run_is_the_same_alone_in_a_batch_and_on_any_thread_count():
    cfg = tora.Config().replace(noise=NOISE)
    alone = tora.run_scenario("dosmc-single", cfg, t_final=1.0)
    x0 = [[0.05, 0, 0.2, 0], list(cfg.initial.as_tuple()), [-0.1, 0, 0.1, 0]]
    for threads in (1, 2):
        batch = tora.run_batch("dosmc-single", x0=x0, config=cfg, t_final=1.0, threads=threads)
        np.testing.assert_array_equal(batch[1].x1, alone.x1)
        np.testing.assert_array_equal(batch[1].u, alone.u)
    other = tora.run_scenario("dosmc-single", cfg.replace(noise={"seed": 8}), t_final=1.0)
    assert np.max(np.abs(other.u - alone.u)) > 1e-3
    quiet = tora.run_scenario("dosmc-single", t_final=1.0)
    assert np.max(np.abs(quiet.u - alone.u)) > 1e-3


def test_zero_noise_is_bit_identical_to_no_noise():
    a = tora.run_scenario("dosmc-single", t_final=1.0, noise={"seed": 99})
    b = tora.run_scenario("dosmc-single", t_final=1.0)
    np.testing.assert_array_equal(a.u, b.u)
