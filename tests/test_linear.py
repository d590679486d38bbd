"""Linear analysis (issue 4): linearisation, observer error dynamics, sliding dynamics, LQR."""

import json
import math

import numpy as np
import pytest

import tora
from tora import linear
from tora.metrics import residual
from tora.scenarios import run_batch


@pytest.mark.parametrize("theta", [0.0, math.pi / 4, math.pi / 2])
def test_linearize_matches_analytic_jacobian(paper, theta):
    lin = linear.linearize(paper, theta)
    A, B = linear.torque_channel(lin)
    A_an, B_an = linear.jacobian_eq2(paper, theta)
    # finite differences of ct.linearize: ~1e-8 relative to the largest entry
    np.testing.assert_allclose(A, A_an, rtol=1e-6, atol=1e-6 * np.abs(A_an).max())
    np.testing.assert_allclose(B, B_an, rtol=1e-6, atol=1e-6 * np.abs(B_an).max())
    # the disturbances enter the position equations (3), (4)
    np.testing.assert_allclose(np.asarray(lin.B)[:, 1:], [[1, 0], [0, 0], [0, 1], [0, 0]])


def test_controllability_lost_at_right_angle(paper):
    ranks = {
        round(r["theta"], 4): r["ctrb"]["rank"] for r in linear.controllability_vs_angle(paper)
    }
    assert ranks == {0.0: 4, round(math.pi / 4, 4): 4, round(math.pi / 2, 4): 2}


def test_observability_by_output(paper):
    A, _ = linear.torque_channel(linear.linearize(paper))
    obs = linear.observability(A)
    assert obs["x3"] == 4 and obs["x1,x3"] == 4  # the rotor angle sees the cart
    assert obs["x1"] == 2 and obs["x2"] == 2  # the cart alone does not see the rotor


@pytest.mark.parametrize("table", [{}, {"k1": 3.0, "k2": 7.0, "k3": 1.5, "k4": 0.5, "omega": 1.5}])
def test_observer_poles_are_roots_of_characteristic_polynomial(table):
    cfg = tora.Config().replace(observer=table)
    o = cfg.observer
    rows = {r["axis"]: r for r in linear.observer_analysis(cfg)}
    for axis, (ka, kb) in (("x", (o.k1, o.k2)), ("theta", (o.k3, o.k4))):
        expected = np.roots([1.0, ka, o.omega * (o.omega + kb)])
        got = np.array([complex(re, im) for re, im in rows[axis]["poles"]])
        np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), atol=1e-9)


def test_observer_passes_the_exosystem_frequency_exactly(paper):
    for row in linear.observer_analysis(paper):
        assert row["H"]["2"]["mag"] == pytest.approx(1.0, abs=1e-9)
        assert abs(row["H"]["2"]["phase_deg"]) < 1e-6
        assert row["H"]["1"]["mag"] != pytest.approx(1.0, abs=0.01)


def test_linear_and_simulated_estimation_errors_coincide(paper):
    res = tora.run_scenario("dosmc-single", paper, t_final=6.0)
    for axis in ("x", "theta"):
        sim = res[f"w_{axis}"] - res[f"w_hat_{axis}"]
        lin = linear.estimation_error_linear(paper, axis, res.t)
        assert np.max(np.abs(sim)) > 0.05  # a real transient is compared
        assert np.max(np.abs(sim - lin)) < 1e-5


def test_frequency_mismatch_error_amplitude_confirmed_by_simulation(paper):
    cfgs = [paper.replace(disturbance={"frequency": f}) for f in (1.0, 3.0)]
    results = run_batch("dosmc-single", configs=cfgs, threads=2)
    for cfg, res in zip(cfgs, results, strict=True):
        assert isinstance(res, tora.Result)
        f = cfg.disturbance.frequency
        for axis in ("x", "theta"):
            predicted = linear.mismatch_error_amplitude(cfg, axis, f)
            err = res[f"w_{axis}"] - res[f"w_hat_{axis}"]
            measured = residual(res.t, err, window=2 * 2 * math.pi / f)  # two full periods
            assert predicted > 0.05
            assert measured == pytest.approx(predicted, rel=1e-3)


def test_sliding_dynamics_poles(paper):
    s = paper.smc
    for axis, (ca, cb, cc, gamma) in (
        ("x", (s.c1, s.c2, s.c3, s.gamma_x)),
        ("theta", (s.c4, s.c5, s.c6, s.gamma_theta)),
    ):
        for kappa in (0.0, 1.0):
            poles = linear.sliding_dynamics(paper, axis, kappa).poles()
            expected = np.roots([cb + kappa / gamma, ca, cc])
            np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(expected))


def test_sliding_prediction_of_cart_settling_matches_simulation(paper):
    """The cart's reduced dynamics predict the simulated dosmc-separate settling time."""
    res = tora.run_scenario("dosmc-separate", paper)
    sim = tora.metrics.settling_time(res.t, res.x1)
    pred = {r["kappa"]: r for r in linear.sliding_prediction(paper, 1.0) if r["state"] == "x1"}
    assert sim is not None
    assert pred[1.0]["settling_with_observer_error"] == pytest.approx(sim, abs=0.5)


def test_lqr_closed_loop_is_stable(paper):
    d = linear.lqr_design(paper)
    assert np.all(np.real(d["poles"]) < 0)
    A, B = d["A"], d["B"]
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(A - B @ d["K"][None, :])), np.sort_complex(d["poles"])
    )


def test_analyze_is_json(paper):
    a = linear.analyze(paper)
    text = json.dumps(a, allow_nan=False)
    back = json.loads(text)
    assert back["plant"]["ctrb"]["rank"] == 4
    assert len(back["observers"]) == 2 and len(back["lqr"]["K"]) == 4
    assert len(back["lqr"]["closed_loop_poles"]) == 4
