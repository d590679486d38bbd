"""A structure defined outside the package, in this one file: two masses on springs with
the TORA on the second, a force on the first (tests/test_structures.py).

Coordinates: ``q1``, ``q2`` the absolute displacements of the masses ``M1`` (on the
ground spring ``K1``) and ``M2`` (on ``K2`` between the masses), the cart at ``x`` relative
to ``M2``, the rotor at ``theta``. With ``m = M_x + m_e``, ``c = m_e l cos(theta)``,
``j = m_e l^2 + I``:

    T = 1/2 M1 q1'^2 + 1/2 M2 q2'^2 + 1/2 m (q2' + x')^2 + c theta' (q2' + x') + 1/2 j theta'^2
    V = 1/2 K1 q1^2 + 1/2 K2 (q2 - q1)^2 + 1/2 k_x x^2

and Lagrange's equations, with the force ``F1`` on ``q1`` and the torque ``u`` on theta,
reduce to ``M1 q1'' = F1 - K1 q1 + K2 (q2 - q1)``, ``M2 q2'' = -K2 (q2 - q1) + k_x x`` and
the TORA's two rows with the inertial load ``q2''``. The energy ``T + V`` then changes at
the rate ``F1 q1' + u theta'`` (no dissipation).
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass

import numba
import numpy as np

import tora

NAME = "two-mass"
SCENARIO = "toy-two-mass"


@dataclass(frozen=True)
class Toy:
    """The two masses (kg), springs (N/m) and the force on the first (N, rad/s)."""

    M1: float = 4.0
    K1: float = 400.0
    M2: float = 2.0
    K2: float = 150.0
    F_amp: float = 0.5
    F_omega: float = 7.0


TOY = Toy()
P0 = tora.layout.P_STRUCTURE  # the structure's block in the parameter vector
PL = tora.layout.P_PLANT


@numba.njit(cache=False)
def toy_dynamics(t, X, o, u_c, u_r, w_x, w_th, F, f, P, dX, Y, g):
    M1, K1, M2, K2 = P[P0], P[P0 + 1], P[P0 + 2], P[P0 + 3]
    me, mx, kx, inertia, l = P[PL], P[PL + 1], P[PL + 2], P[PL + 3], P[PL + 4]
    q1, v1, q2, v2 = X[o], X[o + 1], X[o + 2], X[o + 3]
    x1, x2, th, om = X[0], X[1], X[2], X[3]
    a1 = (F[f] - K1 * q1 + K2 * (q2 - q1)) / M1
    a2 = (-K2 * (q2 - q1) + kx * x1) / M2
    m = mx + me
    c = me * l * math.cos(th)
    j = me * l * l + inertia
    r1 = -kx * x1 + me * l * math.sin(th) * om * om - m * a2
    r2 = u_r - c * a2
    den = m * j - c * c
    dX[0], dX[1] = x2 + w_x, (j * r1 - c * r2) / den
    dX[2], dX[3] = om + w_th, (m * r2 - c * r1) / den
    dX[o], dX[o + 1], dX[o + 2], dX[o + 3] = v1, a1, v2, a2
    Y[g] = F[f]


def forces(config: tora.Config) -> np.ndarray:
    """``F1 = F_amp sin(F_omega t)`` at ``t = i dt / 2``."""
    sim = config.sim
    t = np.arange(2 * sim.n_steps + 1) * (sim.dt / 2)
    return TOY.F_amp * np.sin(TOY.F_omega * t)


def energy(res: tora.Result) -> np.ndarray:
    """``T + V`` of the module docstring along a run (J)."""
    pl = tora.Config.from_dict(res.meta["config"]).plant
    s = res.signals
    q1, v1, q2, v2 = s["q1"], s["v1"], s["q2"], s["v2"]
    x1, x2, th, om = s["x1"], s["x2"], s["x3"], s["x4"]
    m = pl.M_x + pl.m_e
    c = pl.m_e * pl.l * np.cos(th)
    j = pl.m_e * pl.l**2 + pl.I
    T = 0.5 * TOY.M1 * v1**2 + 0.5 * TOY.M2 * v2**2 + 0.5 * m * (v2 + x2) ** 2
    T += c * om * (v2 + x2) + 0.5 * j * om**2
    V = 0.5 * TOY.K1 * q1**2 + 0.5 * TOY.K2 * (q2 - q1) ** 2 + 0.5 * pl.k_x * x1**2
    return T + V


def register() -> None:
    """Register the structure and a scenario on it (idempotent)."""
    tora.register_structure(
        NAME, toy_dynamics, replace=True,
        states=("q1", "v1", "q2", "v2"), signals=("F1",),
        units={"q1": "m", "v1": "m/s", "q2": "m", "v2": "m/s", "F1": "N"},
        params=("M1", "K1", "M2", "K2"), pack=lambda cfg: np.array(astuple(TOY)[:4]),
        inputs=("F1",), forces=forces, measured=("q2", "v2"),
        title="two masses on springs, the TORA on the second",
    )  # fmt: skip
    if SCENARIO not in tora.SCENARIOS:
        tora.scenarios.register(
            tora.scenarios.Scenario(
                SCENARIO,
                "toy: the TORA on the second of two masses",
                "none",
                disturbed=False,
                structure=NAME,
                tables={"sim": {"t_final": 2.0}, "initial": {"x1": 0.02, "x3": 0.1}},
            )
        )
