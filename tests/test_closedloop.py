"""The closed loop as a python-control system (issue 9, section 4).

``tora.closed_loop_nlsys`` wraps the simulator's compiled right-hand side; integrated by
``ct.input_output_response`` (scipy's adaptive solvers) it must reproduce
``tora.run_scenario`` (fixed-step RK4, dt = 1e-4 s) within the error of either solver.
Each comparison also runs the simulator at dt/2: the step-halving difference estimates
RK4's own error at dt and sets the tolerance.
"""

import math
import time

import control as ct
import numpy as np
import pytest

import tora
from tora import linear
from tora.closedloop import output_names
from tora.kernel import kernel
from tora.layout import ALIASES, CORE_STATES
from tora.plant import nlsys

PLANT = ["x1", "x2", "x3", "x4"]
SOLVER = {"solve_ivp_method": "LSODA", "solve_ivp_kwargs": {"rtol": 1e-9, "atol": 1e-12}}


def _response(name, t_final, fine_input=False, **kw):
    """python-control's closed loop and the simulator's runs at dt and dt/2."""
    res = tora.run_scenario(name, t_final=t_final, **kw)
    half = tora.run_scenario(name, t_final=t_final, dt=res.meta["dt"] / 2, **kw)
    sys = tora.closed_loop_nlsys(name, **kw)
    X0 = tora.initial_state(name, **kw)
    # inputs on the simulator's step (python-control interpolates them linearly), outputs
    # on the simulator's output grid
    T = np.linspace(0.0, t_final, round(t_final / res.meta["dt"]) + 1) if fine_input else res.t
    started = time.perf_counter()
    resp = ct.input_output_response(
        sys, T, tora.disturbance_input(name, T, **kw), X0, t_eval=res.t, **SOLVER
    )
    took = time.perf_counter() - started
    assert resp.success, resp.message
    return sys, resp, res, half, took


def _errors(resp, res, half, names):
    err = {n: float(np.max(np.abs(resp.outputs[n] - res[n]))) for n in names}
    rk4 = {n: float(np.max(np.abs(half[n] - res[n]))) for n in names}
    return err, rk4


def test_lqr_nodist_reproduces_the_simulator():
    sys, resp, res, half, took = _response("lqr-nodist", 5.0)
    assert took < 20.0
    names = list(sys.output_labels)
    assert names == [*PLANT, "u", "w_hat_x", "w_hat_theta"]
    np.testing.assert_array_equal(resp.time, res.t)
    err, rk4 = _errors(resp, res, half, names)
    # the loop is smooth: RK4's error at dt = 1e-4 is ~ (|p| dt)^4 with |p| <= 27 /s, i.e.
    # ~1e-12 (measured by step halving), so the difference is the adaptive solver's
    # (rtol = 1e-9 of states up to ~24 rad/s: measured ~5e-8 in x4)
    assert max(rk4.values()) < 1e-10
    for n in names:
        assert err[n] < 1e-6, (n, err[n])
    assert np.ptp(res.x4) > 10.0 and np.ptp(res.x1) > 0.1  # a real transient is compared


def test_boundary_layer_dosmc_reproduces_the_simulator():
    kw = {"boundary_layer": 0.05}
    sys, resp, res, half, took = _response("dosmc-single", 2.0, fine_input=True, **kw)
    assert took < 20.0
    names = list(sys.output_labels)
    assert names == [*PLANT, "u", "w_hat_x", "w_hat_theta", "sigma_x", "sigma_theta", "sigma_T"]
    err, rk4 = _errors(resp, res, half, names)
    # The law is continuous (sat(sigma/phi)) but not smooth: the surface terms hold
    # |x2 + w_hat_x|^(2/109) (reading 3), not Lipschitz where the argument crosses zero,
    # so RK4 is only about first order there and its error at dt = 1e-4 is ~1e-6 of the
    # signals (step halving: ~7e-5 rad/s in x4, range 29 rad/s). python-control's
    # adaptive solution is checked against that estimate, not against RK4's nominal dt^4.
    assert rk4["x1"] < 1e-8 and rk4["x4"] < 2e-4  # the simulator itself is accurate
    for n in names:
        assert err[n] <= 2.0 * rk4[n] + 1e-8, (n, err[n], rk4[n])
    # the true disturbance really acts, and the observer really estimates it
    assert np.max(np.abs(res.w_x)) > 0.4
    assert np.max(np.abs(resp.outputs["w_hat_x"])) > 0.1


def test_names_and_initial_state():
    sys = tora.closed_loop_nlsys("dosmc-single", boundary_layer=0.05)
    k = kernel("single")
    assert sys.name == "dosmc-single"
    assert list(sys.state_labels) == list(k.state_names)
    assert list(sys.state_labels[:4]) == PLANT
    assert list(sys.state_labels) == [*CORE_STATES, "int_x1", "int_x3"]
    assert list(sys.input_labels) == ["w_x", "w_theta"]
    assert list(sys.output_labels) == list(output_names(k.law))
    res = tora.run_scenario("dosmc-single", t_final=0.01, boundary_layer=0.05)
    X0 = tora.initial_state("dosmc-single", boundary_layer=0.05)
    assert X0.shape == (sys.nstates,)
    inv = {v: n for n, v in ALIASES.items()}  # the Result calls d_x1 "xi_x"
    first = np.array([res[inv.get(n, n)][0] for n in sys.state_labels])
    np.testing.assert_array_equal(X0, first)
    np.testing.assert_array_equal(res.to_timeresponse().states[:, 0], X0)
    # the outputs at t = 0 are the simulator's first recorded signals
    y0 = sys.output(0.0, X0, tora.disturbance_input("dosmc-single", [0.0])[:, 0])
    for n, v in zip(sys.output_labels, y0, strict=True):
        assert v == pytest.approx(res[n][0], rel=1e-14, abs=1e-14), n


def test_two_input_law_has_no_u_output():
    sys = tora.closed_loop_nlsys("dosmc-separate")
    assert "u" not in sys.output_labels
    assert list(sys.output_labels[-2:]) == ["u_x", "u_theta"]
    assert "u" not in tora.run_scenario("dosmc-separate", t_final=0.01)


def test_disturbance_input_is_the_simulators():
    res = tora.run_scenario("dosmc-single", t_final=1.0)
    w = tora.disturbance_input("dosmc-single", res.t)
    assert w.shape == (2, res.t.size)
    np.testing.assert_allclose(w, [res.w_x, res.w_theta], rtol=0, atol=1e-15)
    assert not np.any(tora.disturbance_input("lqr-nodist", res.t))
    w2 = tora.disturbance_input("dosmc-single", [0.0], disturbance={"amplitude_x": 2.0})
    assert w2[0, 0] == pytest.approx(2.0 * math.sin(1.0))


def test_singular_law_raises_simulation_error_naming_the_time():
    # at x3 = pi/2 the cart law (11) divides by b1 = 0
    kw = {"x0": (0.1, 0.0, math.pi / 2, 0.0)}
    sys = tora.closed_loop_nlsys("ux-only", **kw)
    X0 = tora.initial_state("ux-only", **kw)
    with pytest.raises(tora.SimulationError, match=r"t = 0\.7000 s.*singular") as info:
        sys.dynamics(0.7, X0, [0.0, 0.0])
    assert info.value.t == 0.7 and info.value.state["x3"] == pytest.approx(math.pi / 2)
    with pytest.raises(tora.SimulationError, match="singular"):
        ct.input_output_response(sys, np.linspace(0.0, 0.1, 11), 0.0, X0)
    bad = tora.initial_state("lqr-nodist")
    bad[5] = math.nan
    with pytest.raises(tora.SimulationError, match="non-finite"):
        tora.closed_loop_nlsys("lqr-nodist").output(0.0, bad, [0.0, 0.0])


def test_sampled_control_and_noise_are_refused_or_flagged():
    with pytest.raises(tora.ConfigError, match="control_period"):
        tora.closed_loop_nlsys("lqr-nodist", control_period=1e-3)
    with pytest.warns(UserWarning, match="noise"):
        tora.closed_loop_nlsys("lqr-nodist", noise={"std_x1": 1e-4})


def test_result_to_timeresponse_has_named_signals():
    res = tora.run_scenario("dosmc-single", t_final=0.5)
    resp = res.to_timeresponse()
    sys = tora.closed_loop_nlsys("dosmc-single")
    n = res.t.size
    assert list(resp.output_labels) == list(sys.output_labels)  # same labels, same order
    assert list(resp.state_labels) == list(sys.state_labels)
    assert list(resp.input_labels) == ["w_x", "w_theta"]
    assert resp.outputs.shape == (len(sys.output_labels), n)
    assert resp.states.shape == (sys.nstates, n) and resp.inputs.shape == (2, n)
    np.testing.assert_array_equal(resp.time, res.t)
    np.testing.assert_array_equal(resp.outputs["u"], res.u)
    np.testing.assert_array_equal(resp.outputs["sigma_T"], res.sigma_T)
    np.testing.assert_array_equal(resp.states["d_x1"], res.xi_x)
    np.testing.assert_array_equal(resp.inputs["w_theta"], res.w_theta)
    assert resp.outputs[["x1", "x3"]].shape == (2, n)
    assert resp.sysname == "dosmc-single"


def test_timeresponse_to_pandas():
    pd = pytest.importorskip("pandas")
    res = tora.run_scenario("lqr-nodist", t_final=0.1)
    df = res.to_timeresponse().to_pandas()
    assert isinstance(df, pd.DataFrame)
    np.testing.assert_array_equal(df["u"], res.u)
    np.testing.assert_array_equal(df["w_x"], res.w_x)


def test_linearize_keeps_signal_names(paper):
    lin = linear.linearize(paper)
    assert list(lin.input_labels) == ["u", "w_x", "w_theta"]
    assert list(lin.state_labels) == PLANT and list(lin.output_labels) == PLANT
    torque = lin[:, "u"]
    assert list(torque.input_labels) == ["u"] and list(torque.output_labels) == PLANT
    _, B_u = linear.torque_channel(lin)
    np.testing.assert_array_equal(np.asarray(torque.B), B_u)
    np.testing.assert_array_equal(np.asarray(lin["x3", "w_theta"].D), [[0.0]])


def _frequency(pl):
    """Linear cart frequency sqrt(k_x (m_e l^2 + I) / D0), rad/s, computed here by hand."""
    j = pl["m_e"] * pl["l"] ** 2 + pl["I"]
    d0 = (pl["M_x"] + pl["m_e"]) * j - (pl["m_e"] * pl["l"]) ** 2
    return math.sqrt(pl["k_x"] * j / d0)


def _measured_frequency(t, x):
    """Angular frequency from the zero crossings of ``x`` (linear interpolation)."""
    i = np.nonzero(np.signbit(x[:-1]) != np.signbit(x[1:]))[0]
    tz = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return math.pi / np.mean(np.diff(tz))


def test_nlsys_params_override_the_plant(paper):
    sys = nlsys(paper)
    defaults = paper.plant.to_dict()
    assert sys.params == defaults
    stiff = {**defaults, "k_x": 1000.0}
    w_default, w_stiff = _frequency(defaults), _frequency(stiff)
    assert w_default == pytest.approx(11.54, abs=0.01) and w_stiff > 2 * w_default
    T = np.linspace(0.0, 1.5, 15001)
    X0 = [1e-3, 0.0, 0.0, 0.0]  # small: the nonlinear terms shift the frequency by ~1e-5
    kw = {"solve_ivp_kwargs": {"rtol": 1e-10, "atol": 1e-13}}
    resp = ct.input_output_response(sys, T, 0.0, X0, params={"k_x": 1000.0}, **kw)
    assert _measured_frequency(T, resp.outputs[0]) == pytest.approx(w_stiff, rel=1e-3)
    # the override is for that call only
    again = ct.input_output_response(sys, T, 0.0, X0, **kw)
    assert _measured_frequency(T, again.outputs[0]) == pytest.approx(w_default, rel=1e-3)
    # and ct.linearize sees it too
    lin = ct.linearize(sys, np.zeros(4), np.zeros(3), params={"k_x": 1000.0})
    assert np.max(np.abs(np.linalg.eigvals(lin.A))) == pytest.approx(w_stiff, rel=1e-6)
