"""Tests against independent oracles: expected values derived here, never tora's output.

1. The host model: Lagrange's equations derived by sympy from the kinematics of the bodies.
2. JONSWAP: DNV-RP-C205 sec. 3.5.5 written out in angular frequency, converted to Hz.
3. Damage-equivalent loads: fatpack's rainflow count.
4. tora's Dormand-Prince 5(4): scipy's ``solve_ivp(method="RK45")`` on the same loop.
5. The counter-based noise: statistical tests of independence and normality.

Tolerances are justified where they are set; nothing that went through BLAS/LAPACK is
compared bit for bit.
"""

from __future__ import annotations

import math

import fatpack
import numpy as np
import pytest
import sympy as sp
from scipy import integrate, stats

import tora
from tora import fatigue, waves
from tora.host import energy, nlsys
from tora.params import Config, Host, Plant

# --------------------------------------------------------------------------- 1. host model


def _lagrange(lock_rotor: bool):
    """Accelerations of the host model from T, V and D by Lagrange's equations (sympy).

    Bodies: the nacelle ``M_h`` at ``X``; the cart ``M_x`` at ``X + x``; the proof mass
    ``m_e`` at ``(X + x + l sin(th), l cos(th))`` in the horizontal plane of the TORA
    (Bupp et al.'s TORA moves horizontally, and tora/host.py's docstring has no gravity
    term: ``V`` holds only the springs); the rotor's own inertia ``I`` about its axis.
    Returns a function ``(q, qd, u, F, params) -> accelerations``, and the energy
    ``T + V`` as a function ``(q, qd, params)``.
    """
    t = sp.Symbol("t")
    M_h, K_h, c_h, M_x, m_e, k, c_x, inertia, l = sp.symbols(
        "M_h K_h c_h M_x m_e k c_x I l", positive=True
    )
    u, F = sp.symbols("u F")
    X = sp.Function("X")(t)
    x = sp.Function("x")(t)
    th = sp.Integer(0) if lock_rotor else sp.Function("theta")(t)
    q = [X, x] if lock_rotor else [X, x, th]
    # positions of the bodies, differentiated for their velocities
    cart = X + x
    proof = sp.Matrix([X + x + l * sp.sin(th), l * sp.cos(th)])
    v_proof = proof.diff(t)
    T = (
        sp.Rational(1, 2) * M_h * X.diff(t) ** 2
        + sp.Rational(1, 2) * M_x * cart.diff(t) ** 2
        + sp.Rational(1, 2) * m_e * (v_proof.T * v_proof)[0, 0]
        + sp.Rational(1, 2) * inertia * sp.diff(th, t) ** 2
    )
    V = sp.Rational(1, 2) * K_h * X**2 + sp.Rational(1, 2) * k * x**2
    D = sp.Rational(1, 2) * c_h * X.diff(t) ** 2 + sp.Rational(1, 2) * c_x * x.diff(t) ** 2
    Q = [F, 0] if lock_rotor else [F, 0, u]
    L = T - V
    eqs = [
        sp.diff(L.diff(qi.diff(t)), t) - L.diff(qi) + D.diff(qi.diff(t)) - Qi
        for qi, Qi in zip(q, Q, strict=True)
    ]
    # plain symbols for the coordinates, their rates and accelerations
    n = len(q)
    qs = sp.symbols(f"q0:{n}")
    vs = sp.symbols(f"v0:{n}")
    acc = sp.symbols(f"a0:{n}")
    subs = {}
    for qi, v, a in zip(q, vs, acc, strict=True):
        subs[qi.diff(t, 2)] = a
        subs[qi.diff(t)] = v
    eqs = [e.subs(subs) for e in eqs]
    energy_expr = (T + V).subs(subs)
    back = dict(zip(q, qs, strict=True))
    eqs = [e.subs(back) for e in eqs]
    energy_expr = energy_expr.subs(back)
    sol = sp.solve(eqs, acc, dict=True)
    assert len(sol) == 1
    accel = [sol[0][a] for a in acc]
    params = (M_h, K_h, c_h, M_x, m_e, k, c_x, inertia, l)
    f_acc = sp.lambdify((qs, vs, u, F, params), accel, modules="math")
    f_energy = sp.lambdify((qs, vs, params), energy_expr, modules="math")
    return f_acc, f_energy


@pytest.fixture(scope="module")
def lagrange_free():
    return _lagrange(lock_rotor=False)


@pytest.fixture(scope="module")
def lagrange_locked():
    return _lagrange(lock_rotor=True)


_HOST_ODD = Config(
    plant=Plant(m_e=0.2, M_x=2.1, k_x=240.0, I=0.0004, l=0.08),
    host=Host(M_h=7.5, K_h=1200.0, zeta_h=0.04, c_x=0.9, k_tmd=150.0),
)
_HOST_CONFIGS = {"default": Config(), "non-default": _HOST_ODD}


def _physical(config: Config) -> tuple[float, ...]:
    """The parameters of the derivation, from the config's tables (not tora's vector).

    ``c_h = 2 zeta_h sqrt(K_h M_h)`` is the definition of a damping ratio; the cart's
    spring is ``[host] k_tmd`` when set, else ``[plant] k_x`` (tora/params.py, Host).
    """
    h, pl = config.host, config.plant
    c_h = 2.0 * h.zeta_h * math.sqrt(h.K_h * h.M_h)
    k = h.k_tmd if h.k_tmd > 0 else pl.k_x
    return (h.M_h, h.K_h, c_h, pl.M_x, pl.m_e, k, h.c_x, pl.I, pl.l)


# Relative 1e-10, no absolute floor: both sides evaluate the same rational function of the
# state in double precision, in different orders of operations, with no BLAS; the
# mass matrix's determinant m j - c^2 (7.7e-4 kg^2 m^2 at the paper's plant, m j = 8.1e-4)
# cancels little. Measured: at most 2e-14 over 200 random points, so 1e-10 has a margin
# of ~5000 while any wrong term (a coefficient, a sign, a missing coupling) is O(1).
RTOL_HOST = 1e-10


@pytest.mark.parametrize("which", list(_HOST_CONFIGS))
def test_host_equations_match_lagrange(which, lagrange_free):
    """Oracle: sympy's Lagrange equations of the bodies' kinematics (T, V, Rayleigh D)."""
    config = _HOST_CONFIGS[which]
    f_acc, f_energy = lagrange_free
    params = _physical(config)
    sys = nlsys(config)
    assert list(sys.state_labels) == ["x1", "x2", "x3", "x4", "X", "X_dot"]
    assert list(sys.input_labels) == ["u", "F"]
    rng = np.random.default_rng(20240613)
    for _ in range(20):
        x1, x2 = rng.uniform(-0.2, 0.2), rng.uniform(-2.0, 2.0)
        x3, x4 = rng.uniform(-np.pi, np.pi), rng.uniform(-30.0, 30.0)
        X, V = rng.uniform(-0.05, 0.05), rng.uniform(-0.5, 0.5)
        u, F = rng.uniform(-0.5, 0.5), rng.uniform(-50.0, 50.0)
        state = np.array([x1, x2, x3, x4, X, V])
        ddX, ddx, ddth = f_acc((X, x1, x3), (V, x2, x4), u, F, params)
        expected = np.array([x2, ddx, x4, ddth, V, ddX])
        got = np.asarray(sys.updfcn(0.0, state, np.array([u, F]), {}), dtype=float)
        np.testing.assert_allclose(got, expected, rtol=RTOL_HOST, atol=0.0)
        # the energy of the docstring, against the bodies' T + V
        e_expected = f_energy((X, x1, x3), (V, x2, x4), params)
        assert energy(state, config) == pytest.approx(e_expected, rel=RTOL_HOST)


@pytest.mark.parametrize("which", list(_HOST_CONFIGS))
def test_host_equations_rotor_locked_match_lagrange(which, lagrange_locked):
    """Oracle: sympy's Lagrange equations with the rotor fixed at theta = 0 (passive TMD)."""
    config = _HOST_CONFIGS[which]
    f_acc, _ = lagrange_locked
    params = _physical(config)
    sys = nlsys(config, lock_rotor=True)
    assert list(sys.state_labels) == ["x1", "x2", "X", "X_dot"]
    rng = np.random.default_rng(77)
    for _ in range(20):
        x1, x2 = rng.uniform(-0.2, 0.2), rng.uniform(-2.0, 2.0)
        X, V = rng.uniform(-0.05, 0.05), rng.uniform(-0.5, 0.5)
        u, F = rng.uniform(-0.5, 0.5), rng.uniform(-50.0, 50.0)
        ddX, ddx = f_acc((X, x1), (V, x2), u, F, params)
        expected = np.array([x2, ddx, V, ddX])
        got = np.asarray(
            sys.updfcn(0.0, np.array([x1, x2, X, V]), np.array([u, F]), {}), dtype=float
        )
        # the locked rotor takes no torque: u must not enter
        np.testing.assert_allclose(got, expected, rtol=RTOL_HOST, atol=0.0)


# --------------------------------------------------------------------------- 2. JONSWAP

SIGMA_A_DNV, SIGMA_B_DNV = 0.07, 0.09  # DNV-RP-C205 3.5.5.1: omega <= omega_p, > omega_p


def _dnv_jonswap_omega(omega, Hs, Tp, gamma, sigma_a=SIGMA_A_DNV, sigma_b=SIGMA_B_DNV):
    """DNV-RP-C205 (2010) eqs. 3.5.5.1-3.5.5.3, in angular frequency (m^2 s/rad):

    S_PM(w) = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (w/wp)^-4),
    S_J(w)  = A_gamma S_PM(w) gamma^exp(-0.5 ((w - wp) / (sigma wp))^2),
    A_gamma = 1 - 0.287 ln(gamma),  wp = 2 pi / Tp.
    """
    omega = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / Tp
    s_pm = 5.0 / 16.0 * Hs**2 * wp**4 * omega**-5 * np.exp(-1.25 * (omega / wp) ** -4)
    sigma = np.where(omega <= wp, sigma_a, sigma_b)
    peak = gamma ** np.exp(-0.5 * ((omega - wp) / (sigma * wp)) ** 2)
    return (1.0 - 0.287 * np.log(gamma)) * s_pm * peak


def _dnv_jonswap_hz(f, Hs, Tp, gamma, **kw):
    """The same density per Hz: S(f) = S_J(2 pi f) d omega / d f = 2 pi S_J(2 pi f)."""
    return 2.0 * np.pi * _dnv_jonswap_omega(2.0 * np.pi * np.asarray(f, dtype=float), Hs, Tp,
                                            gamma, **kw)  # fmt: skip


def _m0(spectrum, fp):
    """Zeroth moment by adaptive quadrature, split at the peak (where sigma changes)."""
    low = integrate.quad(spectrum, 0.0, fp, epsabs=0.0, epsrel=1e-12, limit=200)[0]
    high = integrate.quad(spectrum, fp, np.inf, epsabs=0.0, epsrel=1e-12, limit=200)[0]
    return low + high


X_OFF_PEAK = np.array([0.8, 0.95, 1.05, 1.3, 2.0])  # f / fp
GAMMAS = (1.0, 2.0, 3.3, 5.0)
HS, TP = 2.5, 9.0  # m, s (any sea state: the checks are relative)

# The shape S(f)/S(fp) of both sides is the same closed form evaluated in a different
# order (omega against f/fp): ~10 roundings of 1e-16, plus exp() of arguments up to ~30
# (the x = 2 tail at gamma = 5 has gamma^r with r ~ e^-62): 1e-12 relative is ample.
# The test is sensitive: with sigma_a and sigma_b swapped, the peak factor gamma^(r - 1) of
# S(0.95 fp)/S(fp) at gamma = 3.3 changes from 3.3^(0.7748 - 1) = 0.7643 to
# 3.3^(0.8570 - 1) = 0.8430 (+10.3 %), that of S(1.05 fp)/S(fp) from 0.8430 to 0.7643
# (-9.3 %), the PM factor being unchanged; at gamma = 2 by +5.9 % / -5.5 %.
# (At gamma = 1 the sigma has no effect: the PM spectrum.)
RTOL_SHAPE = 1e-12


@pytest.mark.parametrize("gamma", GAMMAS)
def test_jonswap_shape_matches_dnv(gamma):
    """Oracle: DNV-RP-C205 3.5.5 in omega (sigma_a = 0.07 below the peak, sigma_b = 0.09
    above), converted to Hz; compared as the shape S(f)/S(fp), which tora's exact
    renormalisation of m0 leaves unchanged."""
    fp = 1.0 / TP
    f = X_OFF_PEAK * fp
    ours = waves.jonswap(f, HS, TP, gamma) / waves.jonswap(fp, HS, TP, gamma)
    dnv = _dnv_jonswap_hz(f, HS, TP, gamma) / _dnv_jonswap_hz(fp, HS, TP, gamma)
    np.testing.assert_allclose(ours, dnv, rtol=RTOL_SHAPE, atol=0.0)
    if gamma > 1.0:  # the oracle distinguishes the two widths at the points tested
        swapped = _dnv_jonswap_hz(f, HS, TP, gamma, sigma_a=SIGMA_B_DNV, sigma_b=SIGMA_A_DNV)
        swapped = swapped / _dnv_jonswap_hz(fp, HS, TP, gamma)
        near = np.isin(X_OFF_PEAK, (0.95, 1.05))
        assert np.all(np.abs(swapped[near] / dnv[near] - 1.0) > 0.05)


@pytest.mark.parametrize("gamma", GAMMAS)
def test_jonswap_density_matches_dnv_normalised_by_m0(gamma):
    """Oracle: DNV's S(f) divided by its own numerically integrated m0, times Hs^2/16;
    and tora's spectrum integrates to Hs^2/16 (H_m0 = 4 sqrt(m0))."""
    fp = 1.0 / TP
    f = X_OFF_PEAK * fp

    def dnv(ff):
        return float(_dnv_jonswap_hz(ff, HS, TP, gamma))

    def ours(ff):
        return float(waves.jonswap(ff, HS, TP, gamma))

    m0_dnv = _m0(dnv, fp)
    expected = _dnv_jonswap_hz(f, HS, TP, gamma) * (HS**2 / 16.0) / m0_dnv
    # two quadratures at epsrel 1e-12 (tora's C(gamma), and m0_dnv here): 1e-9 is ~1000x
    # their requested accuracy and far below what A_gamma alone leaves (0.2 % at gamma 2
    # and 3.3), so it tells an exact renormalisation from DNV's approximate one
    np.testing.assert_allclose(waves.jonswap(f, HS, TP, gamma), expected, rtol=1e-9, atol=0.0)
    assert _m0(ours, fp) == pytest.approx(HS**2 / 16.0, rel=1e-9)
    # DNV calls A_gamma approximate: it alone leaves m0 within a few % of Hs^2/16 (tora's
    # docstring: up to ~2 % for 1 <= gamma <= 7)
    assert m0_dnv == pytest.approx(HS**2 / 16.0, rel=0.03)
    if gamma == 1.0:  # Pierson-Moskowitz: m0 = Hs^2/16 in closed form (u = 5/4 (fp/f)^4)
        np.testing.assert_allclose(
            waves.jonswap(f, HS, TP, 1.0), _dnv_jonswap_hz(f, HS, TP, 1.0), rtol=1e-12
        )


# --------------------------------------------------------------------------- 3. DEL


def _seeded_load(n: int = 4000, levels: int = 2**20) -> np.ndarray:
    """Filtered noise plus a sine, rounded to whole numbers 0..levels.

    Whole numbers make fatpack's classification of the load into ``k = levels`` classes
    lossless (its class centres are then the integers themselves, the class boundaries the
    half-integers), so both counts see the same series; tora does not quantise.
    """
    rng = np.random.default_rng(31415)
    t = np.arange(n) * 0.05
    noise = rng.standard_normal(n)
    filtered = np.convolve(noise, np.ones(8) / 8.0, mode="same")
    raw = filtered + 0.6 * np.sin(2 * np.pi * 0.13 * t) + 0.05 * t / t[-1]
    raw = (raw - raw.min()) / (raw.max() - raw.min())
    return np.round(raw * levels)


def _fatpack_astm(load: np.ndarray, levels: int) -> tuple[np.ndarray, np.ndarray]:
    """Ranges and counts by fatpack, the residue as ASTM E1049 half cycles.

    fatpack's ``find_rainflow_ranges`` closes the residue by repeating it (the residue
    concatenated with itself, counted again as full cycles, for a repeated record).
    ASTM E1049-85 5.4.4 instead counts what is left as half cycles, each range between
    successive residue points once at 0.5; so: fatpack's reversals and its four-point
    first pass for the full cycles, and the residue's successive ranges at 0.5.
    """
    reversals, _ = fatpack.find_reversals(load, k=levels)
    cycles, residue = fatpack.find_rainflow_cycles(reversals)
    full = np.abs(cycles[:, 1] - cycles[:, 0])
    half = np.abs(np.diff(residue))
    ranges = np.concatenate((full, half))
    counts = np.concatenate((np.ones(full.size), np.full(half.size, 0.5)))
    return ranges, counts


@pytest.mark.parametrize("m", [3.0, 4.0, 5.0, 10.0])
def test_del_matches_fatpack(m):
    """Oracle: fatpack's rainflow count (residue as ASTM half cycles) and Miner's rule,
    DEL = (sum n_i S_i^m / N_eq)^(1/m) with N_eq = f_eq T, f_eq = 1 Hz."""
    levels = 2**20
    load = _seeded_load(levels=levels)
    t = np.arange(load.size) * 0.05
    ranges, counts = _fatpack_astm(load, levels)
    n_eq = t[-1] - t[0]
    expected = (np.sum(counts * ranges**m) / n_eq) ** (1.0 / m)
    got = fatigue.del_from_series(load, m=m, t=t)
    # same cycles on both sides (checked below); the ranges differ only by fatpack's
    # class centres Y0 + dY/2 + (i - 1) dY, integers to ~1e-16 relative, and the sums are
    # taken in another order: ~1e-15 relative, so 1e-9 leaves six orders of margin
    assert got == pytest.approx(expected, rel=1e-9)
    # and the counts themselves: the same multiset of full cycles and of half cycles
    r_tora, n_tora = fatigue.rainflow_cycles(load)
    for weight in (1.0, 0.5):
        np.testing.assert_allclose(
            np.sort(r_tora[n_tora == weight]),
            np.sort(ranges[counts == weight]),
            rtol=1e-12,
            atol=0.0,
        )
    # fatpack's own default (residue closed by repetition) counts differently: the half
    # cycles become full cycles of the repeated residue, which is why it is not the oracle
    closed = fatpack.find_rainflow_ranges(load, k=levels)
    assert closed.size != ranges.size or not np.allclose(np.sort(closed), np.sort(ranges))


# --------------------------------------------------------------------------- 4. RK45

RK45_TOL = {"rtol": 1e-8, "atol": 1e-10}
RK45_T_FINAL = 5.0


@pytest.mark.parametrize("name", ["lqr-nodist", "lqr"])
def test_rk45_matches_scipy(name):
    """Oracle: scipy's ``solve_ivp(method="RK45")`` (Dormand-Prince 5(4) with its own step
    control and dense output) on the closed loop's python-control right-hand side, with the
    scenario's disturbance as the input, from the same initial state at the same
    tolerances; and DOP853 at rtol 1e-13 as the exact solution."""
    res = tora.run_scenario(
        name, method="rk45", t_final=RK45_T_FINAL, dt_out=1e-2, progress=False, **RK45_TOL
    )
    sys = tora.closed_loop_nlsys(name)
    x0 = tora.initial_state(name)
    states = list(sys.state_labels)
    # the input w = a sin(omega t + phase) of [disturbance] (tora/params.py), written here
    # (tora.disturbance_input costs ~1 ms a call) and checked against it on the grid
    d = res.meta["config"]["disturbance"]

    def w(t):
        phase = d["frequency"] * t
        return np.array(
            [
                d["amplitude_x"] * np.sin(phase + d["phase_x"]),
                d["amplitude_theta"] * np.sin(phase + d["phase_theta"]),
            ]
        )

    np.testing.assert_allclose(w(res.t), tora.disturbance_input(name, res.t), rtol=1e-13,
                               atol=1e-15)  # fmt: skip

    def rhs(t, x):
        return sys.updfcn(t, x, w(t), {})

    sol = integrate.solve_ivp(
        rhs, (0.0, RK45_T_FINAL), x0, method="RK45", dense_output=True, **RK45_TOL
    )
    exact = integrate.solve_ivp(
        rhs, (0.0, RK45_T_FINAL), x0, method="DOP853", t_eval=res.t, rtol=1e-13, atol=1e-15
    )
    assert sol.success and exact.success
    logged = [i for i, s in enumerate(states) if s in res]
    assert [states[i] for i in logged[:4]] == ["x1", "x2", "x3", "x4"]
    ours = np.column_stack([res[states[i]] for i in logged])
    ref = sol.sol(res.t)[logged].T
    true = exact.y[logged].T
    # The error of an adaptive solver is controlled per step (rtol |x| + atol, the same RMS
    # norm in both), not globally: over 5 s each solver's global error, measured against
    # DOP853, reaches ~9 tolerances in these loops (tora 8.9 and 9.2, scipy 4.5 and 8.0),
    # and the two step sequences differ (tora starts at [sim] dt and grows by <= 5x, scipy
    # from its own estimate by <= 10x, capped after a rejection), so the two errors do
    # not cancel: the difference reached 14 tolerances (lqr). Per state the scale is
    # rtol max_t |x| + atol, as a pointwise rtol |x(t)| is meaningless where a state crosses
    # zero; bound: 10 tolerances on each solver's own error, so 20 on their difference.
    scale = RK45_TOL["rtol"] * np.max(np.abs(true), axis=0) + RK45_TOL["atol"]
    err_tora = np.max(np.abs(ours - true) / scale)
    err_scipy = np.max(np.abs(ref - true) / scale)
    diff = np.max(np.abs(ours - ref) / scale)
    assert err_scipy <= 10.0  # the oracle itself meets the bound
    assert err_tora <= 10.0, (
        f"tora's global error {err_tora:.3g} tolerances (scipy {err_scipy:.3g})"
    )
    assert diff <= 20.0, f"max |tora - scipy| = {diff:.3g} tolerances"

    # the number of accepted steps: with t_eval=None sol.t holds every accepted step
    if "rk45_accepted_steps" not in res.meta:
        pytest.skip("run_scenario does not report meta['rk45_accepted_steps'] yet")
    n_scipy = len(sol.t) - 1
    n_tora = res.meta["rk45_accepted_steps"]
    # both controllers aim at err = 1 with the same safety factor 0.9 and exponent -1/5;
    # the first steps and the growth limits differ (measured 718 and 714 for lqr): 20 %
    assert n_tora == pytest.approx(n_scipy, rel=0.2)


# --------------------------------------------------------------------------- 5. noise

N_NOISE = 200_000


@pytest.fixture(scope="module")
def noise_draws():
    """gaussian(seed, k, c) for k < N_NOISE, c = 0..3, by a compiled loop, per seed."""
    from numba import njit

    from tora.noise import gaussian

    @njit(cache=False)
    def draw(seed, n):
        out = np.empty((4, n))
        for c in range(4):
            for k in range(n):
                out[c, k] = gaussian(seed, k, c)
        return out

    return {seed: draw(seed, N_NOISE) for seed in (0, 1, 7, 123456789)}


def test_noise_is_standard_normal_and_independent(noise_draws):
    """Oracle: the statistics of i.i.d. N(0, 1) samples. For n samples the mean has
    standard error 1/sqrt(n), the variance sqrt(2/n), a correlation coefficient (between
    channels, or lag 1) 1/sqrt(n); each is checked at 5 standard errors (a false alarm
    ~6e-7 per check), and the KS test against N(0, 1) at p > 1e-4."""
    n = N_NOISE
    se = 1.0 / math.sqrt(n)
    for seed, z in noise_draws.items():
        for c in range(4):
            zc = z[c]
            assert abs(zc.mean()) < 5 * se, (seed, c)
            assert abs(zc.var() - 1.0) < 5 * math.sqrt(2.0 / n), (seed, c)
            lag1 = np.corrcoef(zc[:-1], zc[1:])[0, 1]
            assert abs(lag1) < 5 * se, (seed, c, lag1)
            assert stats.kstest(zc, "norm").pvalue > 1e-4, (seed, c)
        r = np.corrcoef(z)
        off = r[~np.eye(4, dtype=bool)]
        assert np.all(np.abs(off) < 5 * se), (seed, r)


def test_noise_seeds_are_independent(noise_draws):
    """Oracle: two independent N(0, 1) sequences have correlation ~ N(0, 1/n) per channel;
    also two seeds' draws never coincide."""
    n = N_NOISE
    seeds = sorted(noise_draws)
    for i, a in enumerate(seeds):
        for b in seeds[i + 1 :]:
            for c in range(4):
                r = np.corrcoef(noise_draws[a][c], noise_draws[b][c])[0, 1]
                assert abs(r) < 5 / math.sqrt(n), (a, b, c, r)
            # and across channels (seed a's channel 0 against seed b's channel 1, ...)
            r = np.corrcoef(noise_draws[a][0], noise_draws[b][1])[0, 1]
            assert abs(r) < 5 / math.sqrt(n), (a, b, r)
            assert not np.any(noise_draws[a] == noise_draws[b])
