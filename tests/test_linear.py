"""Linear analysis (issue 4): linearisation, observer error dynamics, sliding dynamics, LQR."""

import json
import math

import numpy as np
import pytest

import tora
from tora import linear
from tora.laws import surface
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


def _reduced_flow(paper, axis, kappa):
    """Jacobian of the reduced dynamics on ``sigma = 0`` (``w_hat = w``), from the surface
    function :func:`tora.laws.surface` itself by the implicit function theorem.

    ``pos' = v``, ``q' = pos`` (``q = int pos``) where ``v`` solves ``sigma(pos, v, 0, q) = 0``;
    ``dv/dpos = -(dsigma/dpos) / (dsigma/dv)``, ``dv/dq = -(dsigma/dq) / (dsigma/dv)``, all by
    central differences at the origin. The power term ``v^(s/t) / gamma`` becomes
    ``kappa v / gamma`` by evaluating the surface with ``s = t = 1`` (``kappa = 1``) or with
    ``gamma = inf`` (``kappa = 0``). States ``(q, pos)`` as in :func:`linear.sliding_dynamics`.
    """
    s = paper.smc
    ca, cb, cc, gamma = (
        (s.c1, s.c2, s.c3, s.gamma_x) if axis == "x" else (s.c4, s.c5, s.c6, s.gamma_theta)
    )
    g = gamma if kappa == 1.0 else math.inf

    def sig(pos, v, q):
        return surface(pos, v, 0.0, q, ca, cb, cc, g, 1, 1)

    h = 1e-6
    ds_dpos = (sig(h, 0.0, 0.0) - sig(-h, 0.0, 0.0)) / (2 * h)
    ds_dv = (sig(0.0, h, 0.0) - sig(0.0, -h, 0.0)) / (2 * h)
    ds_dq = (sig(0.0, 0.0, h) - sig(0.0, 0.0, -h)) / (2 * h)
    return np.array([[0.0, 1.0], [-ds_dq / ds_dv, -ds_dpos / ds_dv]])


# Poles of the sliding dynamics for the paper's gains, by hand. On sigma = 0 with w_hat = w
# and the power term linearised as kappa v / gamma, differentiating the surface once gives
# (cb + kappa / gamma) pos'' + ca pos' + cc pos = 0:
#   cart,  kappa = 0: 40 s^2 + 40 s + 40 = 0     ->  s = -1/2 +- j sqrt(3)/2
#   cart,  kappa = 1: 41 s^2 + 40 s + 40 = 0     ->  s = (-40 +- j sqrt(4960)) / 82
#   rotor, kappa = 0: 0.7 s^2 + 35 s + 35 = 0    ->  s = (-35 +- sqrt(1127)) / 1.4
#   rotor, kappa = 1: 1.2 s^2 + 35 s + 35 = 0    ->  s = (-35 +- sqrt(1057)) / 2.4  (gamma = 2)
SLIDING_POLES = {
    ("x", 0.0): [complex(-0.5, math.sqrt(3) / 2), complex(-0.5, -math.sqrt(3) / 2)],
    ("x", 1.0): [complex(-40, math.sqrt(4960)) / 82, complex(-40, -math.sqrt(4960)) / 82],
    ("theta", 0.0): [(-35 + math.sqrt(1127)) / 1.4, (-35 - math.sqrt(1127)) / 1.4],
    ("theta", 1.0): [(-35 + math.sqrt(1057)) / 2.4, (-35 - math.sqrt(1057)) / 2.4],
}


@pytest.mark.parametrize(("axis", "kappa"), list(SLIDING_POLES))
def test_sliding_dynamics_poles(paper, axis, kappa):
    """The linearised sliding dynamics against the hand-computed poles of the paper's gains,
    and its state matrix against the implicit-function Jacobian of the surface function."""
    s = paper.smc
    assert (s.c1, s.c2, s.c3, s.gamma_x) == (40, 40, 40, 1)  # the gains the hand poles use
    assert (s.c4, s.c5, s.c6, s.gamma_theta) == (35, 0.7, 35, 2)
    sys = linear.sliding_dynamics(paper, axis, kappa)
    np.testing.assert_allclose(
        np.sort_complex(sys.poles()), np.sort_complex(SLIDING_POLES[(axis, kappa)]), rtol=1e-12
    )
    # the surface is linear in pos, q and (with s = t = 1) v: the differences are exact to
    # rounding, ~1e-9 relative for the step 1e-6
    np.testing.assert_allclose(sys.A, _reduced_flow(paper, axis, kappa), rtol=1e-7, atol=1e-7)
    assert np.all(np.real(sys.poles()) < 0)


def test_sliding_prediction_of_cart_settling_matches_simulation(paper):
    """The cart's reduced dynamics predict the simulated dosmc-separate settling time."""
    res = tora.run_scenario("dosmc-separate", paper)
    sim = tora.metrics.settling_time(res.t, res.x1)
    pred = {r["kappa"]: r for r in linear.sliding_prediction(paper, 1.0) if r["state"] == "x1"}
    assert sim is not None
    assert pred[1.0]["settling_with_observer_error"] == pytest.approx(sim, abs=0.5)


def test_lqr_closed_loop_is_stable(paper):
    """The LQR design against a second solve: the Riccati equation on the analytic Jacobian.

    ``P`` solves ``A^T P + P A - P B R^-1 B^T P + Q = 0`` (scipy) with ``A, B`` of
    :func:`linear.jacobian_eq2` (by hand, not ``ct.linearize``) and Bryson's weights written
    out from ``[baselines]``; the optimal gain is ``K = R^-1 B^T P``. The design's ``K``
    must be that gain and its poles those of ``A - B K``, all stable.
    """
    from scipy.linalg import solve_continuous_are

    d = linear.lqr_design(paper)
    A, B = linear.jacobian_eq2(paper)
    b = paper.baselines
    xmax = np.array([b.lqr_x1_max, b.lqr_x2_max, b.lqr_x3_max, b.lqr_x4_max])
    Q, R = np.diag(1.0 / xmax**2), np.array([[1.0 / b.lqr_u_max**2]])
    P = solve_continuous_are(A, B, Q, R)
    assert np.all(np.linalg.eigvalsh(P) > 0)
    K = np.linalg.solve(R, B.T @ P).ravel()
    # ct.linearize differs from the analytic Jacobian by ~1e-8 relative (finite differences)
    np.testing.assert_allclose(d["K"], K, rtol=1e-6, atol=1e-9 * np.abs(K).max())
    residual = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T @ P) + Q
    assert np.max(np.abs(residual)) < 1e-9 * np.max(np.abs(Q))
    poles = np.linalg.eigvals(A - B @ K[None, :])
    assert np.all(np.real(poles) < 0)
    np.testing.assert_allclose(np.sort_complex(d["poles"]), np.sort_complex(poles), rtol=1e-6)


def test_analyze_is_json(paper):
    a = linear.analyze(paper)
    text = json.dumps(a, allow_nan=False)
    back = json.loads(text)
    assert back["plant"]["ctrb"]["rank"] == 4
    assert len(back["observers"]) == 2 and len(back["lqr"]["K"]) == 4
    assert len(back["lqr"]["closed_loop_poles"]) == 4
