import math

import numpy as np
import pytest

import tora
from tora.laws import pow_even, pow_odd, surface, switch


def test_odd_root_powers():
    assert pow_odd(-2.0, 111, 109) == pytest.approx(-(2.0 ** (111 / 109)))
    assert pow_odd(0.0, 111, 109) == 0.0
    assert pow_even(-0.5, 111, 109) == pytest.approx(0.5 ** (2 / 109))
    assert pow_even(-0.5, 111, 109) > 0


def test_switch_exact_and_boundary_layer():
    assert (switch(0.3, 0.0), switch(-1e-12, 0.0), switch(0.0, 0.0)) == (1.0, -1.0, 0.0)
    assert switch(0.05, 0.1) == pytest.approx(0.5) and switch(-3.0, 0.1) == -1.0


def test_initial_surface_values_match_eq_5_and_21(paper):
    res = tora.run_scenario("dosmc-single", t_final=0.01)
    s = paper.smc
    w_hat_x0 = paper.observer.k1 * 0.1  # z(0) = 0: w_hat = k1 x1
    w_hat_th0 = paper.observer.k3 * math.pi / 12
    sx = s.c1 * 0.1 + s.c2 * w_hat_x0 + w_hat_x0 ** (111 / 109) / s.gamma_x
    sth = s.c4 * math.pi / 12 + s.c5 * w_hat_th0 + w_hat_th0 ** (111 / 109) / s.gamma_theta
    assert res.sigma_x[0] == pytest.approx(sx) and res.sigma_theta[0] == pytest.approx(sth)
    assert res.sigma_T[0] == pytest.approx(sx + sth)
    assert surface(0.1, 0.0, w_hat_x0, 0.0, 40, 40, 40, 1, 111, 109) == pytest.approx(sx)


def test_singular_law_stops_with_a_clear_message():
    with pytest.raises(tora.SimulationError, match="singularity") as info:
        tora.run_scenario("dosmc-separate", x0=(0.1, 0, math.pi / 2, 0), t_final=1.0)
    assert info.value.t == 0.0 and info.value.state["x3"] == pytest.approx(math.pi / 2)


def test_torque_limit_saturates_instead():
    res = tora.run_scenario("dosmc-single", t_final=2.0, u_max=0.05)
    assert np.max(np.abs(res.u)) <= 0.05 + 1e-15
    assert np.max(np.abs(res.u)) == pytest.approx(0.05)  # it does bind


def test_ux_only_diverges_as_a_result():
    with pytest.raises(tora.SimulationError) as info:
        tora.run_scenario("ux-only")
    assert 0 < info.value.t < 1.0


def test_supertwisting_is_continuous_where_sign_law_chatters():
    from tora.metrics import chattering

    st = tora.run_scenario("dosmc-supertwisting", t_final=5.0)
    sg = tora.run_scenario("dosmc-single", t_final=5.0)
    assert chattering(st.t, st.u, start=2.0) < 0.1 * chattering(sg.t, sg.u, start=2.0)


def test_split_laws_clip_their_own_torques():
    """(11) and (22) each saturate at u_max (guarded_input), not only the applied torque."""
    res = tora.run_scenario("dosmc-separate", t_final=1.0, u_max=0.05)
    for name in ("u_x", "u_theta"):
        assert np.max(np.abs(res[name])) <= 0.05 + 1e-15
        assert np.max(np.abs(res[name])) == pytest.approx(0.05)  # it binds
