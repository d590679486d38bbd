import numpy as np
import pytest
from scipy.linalg import expm

import tora
from tora.bridge import pack
from tora.layout import N_CORE as N_STATE
from tora.layout import P_OBSX
from tora.observer import exo_observer_rhs, levant_rhs, observers


def test_general_form_expands_to_eq_29(paper):
    """Chen's form with A = [[0, 2], [-2, 0]], K = (k1, k2) is the matrix printed in (29)."""
    rng = np.random.default_rng(3)
    p = pack(paper)
    k1, k2 = paper.observer.k1, paper.observer.k2
    for _ in range(50):
        z1, z2, x1, x2 = rng.normal(size=4)
        X = np.zeros(N_STATE)
        X[4:6] = z1, z2
        dX = np.zeros(N_STATE)
        exo_observer_rhs(X, 4, x1, x2, p, P_OBSX, dX)
        eq29 = [
            2 * z2 - k1 * z1 + 2 * k2 * x1 - k1 * k1 * x1 - k1 * x2,
            -2 * z1 - k2 * z1 - 2 * k1 * x1 - k1 * k2 * x1 - k2 * x2,
        ]
        np.testing.assert_allclose(dX[4:6], eq29, rtol=1e-12, atol=1e-12)


def test_error_matrix_poles(paper):
    for obs, (ka, kb) in zip(observers(paper), ((5, 5), (8, 8)), strict=True):
        w = paper.observer.omega
        expected = np.roots([1, ka, w * (w + kb)])
        np.testing.assert_allclose(
            np.sort_complex(np.linalg.eigvals(obs.error_matrix())), np.sort_complex(expected)
        )


@pytest.mark.parametrize("scenario", ["dosmc-single", "dosmc-separate"])
def test_estimation_error_obeys_linear_error_dynamics(paper, scenario):
    """e = xi - xi_hat from the nonlinear closed loop equals expm((A - K C) t) e(0)."""
    res = tora.run_scenario(scenario, t_final=6.0)
    d = paper.disturbance
    phase = d.frequency * res.t
    for obs, y, a, ph in zip(
        observers(paper),
        (res.x1, res.x3),
        (d.amplitude_x, d.amplitude_theta),
        (d.phase_x, d.phase_theta),
        strict=True,
    ):
        xi = a * np.stack([np.sin(phase + ph), np.cos(phase + ph)], axis=-1)
        z = np.stack([res[f"z_{obs.name}1"], res[f"z_{obs.name}2"]], axis=-1)
        e = xi - (z + obs.K * y[:, None])
        F = obs.error_matrix()
        predicted = np.array([expm(F * t) @ e[0] for t in res.t[::100]])
        assert np.max(np.abs(e[0])) > 0.05  # a real initial error to decay
        np.testing.assert_allclose(e[::100], predicted, atol=1e-9)
        np.testing.assert_allclose(
            e[::100, 0], (res[f"w_{obs.name}"] - res[f"w_hat_{obs.name}"])[::100], atol=1e-12
        )


def _run_levant(f, df, g0, g1, T=10.0, dt=1e-4):
    d0, d1 = f(0.0), 0.0
    t, out = 0.0, []
    for _ in range(int(T / dt)):
        a0, a1 = levant_rhs(d0, d1, f(t), g0, g1)
        d0 += dt * a0
        d1 += dt * a1
        t += dt
        out.append((t, d1, df(t)))
    return np.array(out)


def test_levant_differentiator_converges_with_gains_meeting_its_condition():
    # f = 0.5 sin(2t + 1): |f''| <= 2 = L; lambda0 = 1.5 sqrt(L), lambda1 = 1.1 L
    out = _run_levant(
        lambda t: 0.5 * np.sin(2 * t + 1), lambda t: np.cos(2 * t + 1), 1.5 * np.sqrt(2), 2.2
    )
    late = out[:, 0] > 5
    assert np.max(np.abs(out[late, 1] - out[late, 2])) < 0.1


def test_levant_with_the_papers_gains_does_not_differentiate():
    out = _run_levant(lambda t: 0.5 * np.sin(2 * t + 1), lambda t: np.cos(2 * t + 1), 0.001, 0.001)
    assert np.max(np.abs(out[:, 1])) < 0.011  # d1' = -g1 sign: |d1| <= g1 t
    assert np.max(np.abs(out[:, 1] - out[:, 2])) > 0.9
