"""Sliding surfaces and control laws: the paper's DO-SMC (5)-(31) and the baselines.

Each equation is one compiled function. :func:`control` dispatches on the law code of
:mod:`tora.layout` and is called by the simulator's closed-loop right-hand side.

Readings of NOTES.md used here: real odd-root powers (item 3), the derivative estimate
``xi`` is the differentiator's second state (item 1), the "separate" laws drive an
idealised two-input plant (item 4).
"""

from __future__ import annotations

import math

from .jit import njit
from .layout import (
    LAW_ISMC,
    LAW_LQR,
    LAW_NONE,
    LAW_SEPARATE,
    LAW_SINGLE,
    LAW_SMC,
    LAW_SUPERTWIST,
    LAW_UX,
    P_B1_MIN,
    P_BL,
    P_C1,
    P_C2,
    P_C3,
    P_C4,
    P_C5,
    P_C6,
    P_DEN_MIN,
    P_GAMTH,
    P_GAMX,
    P_GT,
    P_GT1,
    P_GT2,
    P_GTH,
    P_GX,
    P_LQR,
    P_SMC_ALPHA,
    P_SMC_G,
    P_SMC_K,
    P_SMC_LTH,
    P_SMC_LX,
    P_STH,
    P_SX,
    P_TTH,
    P_TX,
    P_UMAX,
    S_E,
    S_IS,
    S_IX1,
    S_IX3,
    S_X1,
    S_X2,
    S_X3,
    S_X4,
    Y_ST,
    Y_STH,
    Y_SX,
    Y_U,
    Y_UTH,
    Y_UX,
)

# status codes returned by the compiled code
OK = 0
NONFINITE = 1
BOUND = 2
SINGULAR = 3
STATUS_TEXT = {
    OK: "ok",
    NONFINITE: "state became non-finite",
    BOUND: "state exceeded the bound [sim] state_bound",
    SINGULAR: "control law denominator near zero (singularity)",
}


@njit
def switch(sigma, phi):
    """``sgn(sigma)`` (exact, ``phi = 0``) or the boundary-layer ``sat(sigma / phi)``."""
    if phi > 0.0:
        v = sigma / phi
        return max(-1.0, min(1.0, v))
    return 1.0 if sigma > 0 else (-1.0 if sigma < 0 else 0.0)


@njit
def pow_odd(v, s, t):
    """``v^(s/t)`` for odd ``s, t``: the real odd root, ``sign(v) |v|^(s/t)`` (NOTES.md item 3).

    Written as ``v |v|^((s - t)/t)`` (the same number) so that, inlined next to
    :func:`pow_even` of the same ``v``, the compiler evaluates one ``pow`` for both.
    """
    return v * pow_even(v, s, t)


@njit
def pow_even(v, s, t):
    """``v^(s/t - 1) = |v|^((s - t)/t)``: even numerator, never negative (NOTES.md item 3)."""
    return abs(v) ** ((s - t) / t)


@njit
def surface(pos, vel, w_hat, int_pos, ca, cb, cc, gamma, s, t):
    """DO-SMC sliding surface, eq. (5) (cart) / (21) (rotor).

    ``sigma = ca pos + cb (vel + w_hat) + cc int(pos) + (vel + w_hat)^(s/t) / gamma``
    with ``(ca, cb, cc) = (c1, c2, c3)`` or ``(c4, c5, c6)``.
    """
    xt = vel + w_hat
    return ca * pos + cb * xt + cc * int_pos + pow_odd(xt, s, t) / gamma


@njit
def surface_terms(pos, vel, w_hat, ca, cb, cc, gamma, s, t):
    """``I = ca x~ + cc pos`` and ``J = cb + eta x~^(s/t - 1)``, defined under eq. (26).

    ``x~ = vel + w_hat`` and ``eta = s / (t gamma)``; ``sigma' = ca w + I' ... `` reduces to
    ``sigma' = I + J (f + b u + w_hat')`` plus the estimation-error term.
    """
    xt = vel + w_hat
    return ca * xt + cc * pos, cb + s / (t * gamma) * pow_even(xt, s, t)


@njit
def guarded_input(num, den, den_min, u_max):
    """``u = -num / den`` with the singularity guard and the optional torque limit.

    Returns ``(u, status)``. Near a zero denominator the run stops (``SINGULAR``) unless a
    torque limit is configured, in which case the torque saturates at ``u_max``.
    """
    if abs(den) < den_min:
        if math.isinf(u_max):
            return 0.0, SINGULAR
        sgn = 1.0 if num * den < 0 else -1.0
        return sgn * u_max, OK
    u = -num / den
    return max(-u_max, min(u_max, u)), OK


@njit
def law_subsystem(f, b, I, J, xi, G, sw, den_min, u_max):
    """DO-SMC law for one subsystem, eq. (11) (cart) / (22) (rotor).

    ``u = -b^-1 (f + I / J + xi + G sgn(sigma))``; ``sw`` is ``sgn(sigma)``.
    """
    return guarded_input(f + I / J + xi + G * sw, b, den_min, u_max)


@njit
def law_single(f1, b1, f2, b2, Ix, Ith, Jx, Jth, xix, xith, reaching, den_min, u_max):
    """Single hierarchical DO-SMC law, eq. (27), and its super-twisting form, eq. (31).

    ``u = -(Jx b1 + Jth b2)^-1 [Ix + Ith + Jx f1 + Jth f2 + Jx xi_x + Jth xi_th + reaching]``
    with ``reaching = G_T sgn(sigma_T)`` for (27) and
    ``reaching = G_T1 |sigma_T|^(1/2) sgn(sigma_T) - E`` for (31).
    """
    num = Ix + Ith + Jx * f1 + Jth * f2 + Jx * xix + Jth * xith + reaching
    return guarded_input(num, Jx * b1 + Jth * b2, den_min, u_max)


@njit
def supertwist_rhs(sigma_T, G_T2, phi):
    """``E' = -G_T2 sgn(sigma_T)``, the integral state of eq. (31)."""
    return -G_T2 * switch(sigma_T, phi)


@njit
def lqr_input(X, p):
    """State feedback ``u = -K x`` of the LQR baseline, clipped at ``[sim] u_max``.

    ``K`` is :func:`tora.linear.lqr_gain`: ``ct.lqr`` on the linearisation at ``x = 0``
    with Bryson's weights of ``[baselines]``.
    """
    u = 0.0
    for i in range(4):
        u -= p[P_LQR + i] * X[i]
    return max(-p[P_UMAX], min(p[P_UMAX], u))


@njit
def smc_surfaces(X, p):
    """Linear surfaces of the conventional hierarchical SMC baseline (no disturbance estimate).

    ``s_x = lambda_x x1 + x2``, ``s_theta = lambda_theta x3 + x4``, ``S = alpha s_x + s_theta``.
    The weights are the Ackermann design of :func:`tora.linear.smc_surface_design`.
    """
    s_x = p[P_SMC_LX] * X[S_X1] + X[S_X2]
    s_th = p[P_SMC_LTH] * X[S_X3] + X[S_X4]
    return s_x, s_th, p[P_SMC_ALPHA] * s_x + s_th


@njit
def smc_nominal(X, f1, b1, f2, b2, p):
    """``S' = drift + gain u`` along the undisturbed plant (2): returns ``(drift, gain)``.

    ``drift = alpha (lambda_x x2 + f1) + lambda_theta x4 + f2``, ``gain = alpha b1 + b2``;
    ``gain`` cannot vanish while ``|alpha| < (M_x + m_e) / (m_e l)`` (about 256).
    """
    a = p[P_SMC_ALPHA]
    drift = a * (p[P_SMC_LX] * X[S_X2] + f1) + p[P_SMC_LTH] * X[S_X4] + f2
    return drift, a * b1 + b2


@njit
def ismc_surface(S, int_s, k):
    """Integral sliding variable of the ISMC baseline and its integral state's derivative.

    ``S_I = S + int_s`` with ``int_s' = k S`` and ``int_s(0) = -S(x0)``: ``int_s`` cancels
    what the nominal loop ``S' = -k S`` would do, so ``S_I = 0`` from ``t = 0`` (no reaching
    phase; Utkin and Shi, 1996). Returns ``(S_I, int_s')``.
    """
    return S + int_s, k * S


@njit
def smc_law(drift, gain, S, s_switch, k, G, phi, den_min, u_max):
    """Conventional SMC law: equivalent control, linear reaching and switching on ``s_switch``.

    ``u = -(drift + k S + G sgn(s_switch)) / gain``, which gives
    ``S' = -k S - G sgn(s_switch)`` on the undisturbed plant. ``s_switch`` is ``S`` for the
    conventional SMC and ``S_I`` of :func:`ismc_surface` for the integral SMC.
    """
    return guarded_input(drift + k * S + G * switch(s_switch, phi), gain, den_min, u_max)


@njit
def control(law, X, f1, b1, f2, b2, w_hat_x, w_hat_th, xi_x, xi_th, p, y, dX):
    """Evaluate the law ``law`` (a code of :mod:`tora.layout`) at the closed-loop state ``X``.

    Writes the law's internal state derivatives into ``dX`` and its surfaces and inputs into
    ``y``. Returns ``(u_cart, u_rotor, status)``: the torque seen by the cart and by the
    rotor equation (equal on the real plant).
    """
    phi = p[P_BL]
    u_max = p[P_UMAX]
    x1, x2, x3, x4 = X[S_X1], X[S_X2], X[S_X3], X[S_X4]
    if law == LAW_NONE:
        y[Y_U] = 0.0
        return 0.0, 0.0, OK
    if law == LAW_LQR:
        u = lqr_input(X, p)
        y[Y_U] = u
        return u, u, OK
    if law == LAW_SMC or law == LAW_ISMC:
        s_x, s_th, S = smc_surfaces(X, p)
        drift, gain = smc_nominal(X, f1, b1, f2, b2, p)
        s_switch = S
        if law == LAW_ISMC:
            s_switch, dX[S_IS] = ismc_surface(S, X[S_IS], p[P_SMC_K])
        y[Y_SX], y[Y_STH], y[Y_ST] = s_x, s_th, s_switch
        # gain = alpha b1 + b2 never vanishes for the designed alpha (smc_nominal): b1_min
        # only guards against a user-configured alpha near (M_x + m_e) / (m_e l)
        u, status = smc_law(
            drift, gain, S, s_switch, p[P_SMC_K], p[P_SMC_G], phi, p[P_B1_MIN], u_max
        )
        y[Y_U] = u
        return u, u, status

    # --- the paper's DO-SMC ---
    s_x = surface(x1, x2, w_hat_x, X[S_IX1], p[P_C1], p[P_C2], p[P_C3], p[P_GAMX], p[P_SX], p[P_TX])
    s_th = surface(
        x3, x4, w_hat_th, X[S_IX3], p[P_C4], p[P_C5], p[P_C6], p[P_GAMTH], p[P_STH], p[P_TTH]
    )
    Ix, Jx = surface_terms(x1, x2, w_hat_x, p[P_C1], p[P_C2], p[P_C3], p[P_GAMX], p[P_SX], p[P_TX])
    Ith, Jth = surface_terms(
        x3, x4, w_hat_th, p[P_C4], p[P_C5], p[P_C6], p[P_GAMTH], p[P_STH], p[P_TTH]
    )
    y[Y_SX] = s_x
    y[Y_STH] = s_th
    s_T = s_x + s_th  # eq. (24)
    y[Y_ST] = s_T
    if law == LAW_SINGLE:
        u, status = law_single(
            f1, b1, f2, b2, Ix, Ith, Jx, Jth, xi_x, xi_th,
            p[P_GT] * switch(s_T, phi), p[P_DEN_MIN], u_max,
        )  # fmt: skip
        y[Y_U] = u
        return u, u, status
    if law == LAW_SUPERTWIST:
        reaching = p[P_GT1] * math.sqrt(abs(s_T)) * switch(s_T, phi) - X[S_E]
        dX[S_E] = supertwist_rhs(s_T, p[P_GT2], phi)
        u, status = law_single(
            f1, b1, f2, b2, Ix, Ith, Jx, Jth, xi_x, xi_th, reaching, p[P_DEN_MIN], u_max
        )
        y[Y_U] = u
        return u, u, status
    u_x, st_x = law_subsystem(f1, b1, Ix, Jx, xi_x, p[P_GX], switch(s_x, phi), p[P_B1_MIN], u_max)
    u_th, st_th = law_subsystem(f2, b2, Ith, Jth, xi_th, p[P_GTH], switch(s_th, phi), 0.0, u_max)
    y[Y_UX] = u_x
    y[Y_UTH] = u_th
    if law == LAW_SEPARATE:
        return u_x, u_th, max(st_x, st_th)
    if law == LAW_UX:
        y[Y_U] = u_x
        return u_x, u_x, st_x
    # LAW_UTHETA
    y[Y_U] = u_th
    return u_th, u_th, st_th
