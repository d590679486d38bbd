import numpy as np
import pytest

import tora
from tora.kernel import simulate_batch
from tora.result import Result, SimulationError
from tora.scenarios import prepare, run_batch


def test_result_names_and_npz_round_trip(tmp_path):
    res = tora.run_scenario("dosmc-single", t_final=0.5)
    for name in (
        "t",
        "x1",
        "x2",
        "x3",
        "x4",
        "u",
        "w_x",
        "w_theta",
        "w_hat_x",
        "w_hat_theta",
        "sigma_x",
        "sigma_theta",
        "sigma_T",
        "xi_x",
        "xi_theta",
    ):
        assert name in res.names
    assert res.t.size == 501 and res.t[1] == pytest.approx(1e-3)
    back = Result.load(res.save(tmp_path / "r.npz"))
    assert back.names == res.names and back.meta == res.meta
    np.testing.assert_array_equal(back.sigma_T, res.sigma_T)
    assert back.meta["scenario"] == "dosmc-single" and back.meta["dt"] == 1e-4


def test_decimation_samples_the_same_trajectory():
    fine = tora.run_scenario("dosmc-single", t_final=0.2, dt_out=1e-4)
    coarse = tora.run_scenario("dosmc-single", t_final=0.2, dt_out=1e-2)
    np.testing.assert_array_equal(coarse.x1, fine.x1[::100])
    np.testing.assert_array_equal(coarse.u, fine.u[::100])


def test_batch_equals_single_runs():
    x0 = [[0.1, 0, np.pi / 12, 0], [0.05, 0.1, -0.2, 0], [-0.1, 0, 0.3, 1.0]]
    batch = run_batch("dosmc-single", x0=x0, t_final=1.0, threads=2)
    for row, res in zip(x0, batch, strict=True):
        single = tora.run_scenario("dosmc-single", x0=row, t_final=1.0)
        np.testing.assert_array_equal(res.x1, single.x1)
        np.testing.assert_array_equal(res.u, single.u)


def test_bound_stops_with_time_state_and_scenario():
    with pytest.raises(SimulationError) as info:
        tora.run_scenario("open-loop", state_bound=0.5)
    exc = info.value
    msg = str(exc)
    assert "'open-loop'" in msg and "t = " in msg and "x3 = " in msg and "bound" in msg
    assert 0 < exc.t < 20 and max(abs(v) for v in exc.state.values()) > 0.5
    assert np.all(np.isfinite(exc.result.x3)) and exc.result.t[-1] <= exc.t


def test_nonfinite_state_is_caught():
    pr = prepare("open-loop", state_bound=1e300)  # the bound check alone cannot stop it
    X0 = pr.X0.copy()
    X0[3] = 1e200  # rotor rate: x4^2 overflows in f1
    sim = pr.config.sim.__class__(**{**pr.config.sim.to_dict(), "t_final": 0.01})
    out = simulate_batch(pr.law, X0, pr.p, pr.p_law, sim)
    from tora.layout import NONFINITE

    assert out.status[0] == NONFINITE and out.k_stop[0] == 1


def test_compiled_cache_is_on_disk():
    """A kernel this test compiles (a law of its own) is written to the cache folder."""
    import numba

    from tora.jit import CACHE_DIR
    from tora.kernel import kernel

    @numba.njit
    def cache_probe(t, y, p):
        return 0.0

    tora.register_law("test-cache-probe", cache_probe, replace=True)
    try:
        before = set(CACHE_DIR.rglob("*.nbi"))
        k = kernel("test-cache-probe")
        tora.run_scenario("open-loop", law="test-cache-probe", t_final=0.01)
        after = set(CACHE_DIR.rglob("*.nbi"))
        assert sum(k.batch.stats.cache_misses.values()) + sum(k.batch.stats.cache_hits.values())
        assert after - before or any(k.batch.stats.cache_hits.values()), CACHE_DIR
    finally:
        tora.unregister_law("test-cache-probe")


def test_cache_key_covers_every_module_with_compiled_code():
    """A compiled function in a module outside the cache key would go stale on edit."""
    import importlib
    import pkgutil

    import numba

    import tora
    from tora.jit import COMPILED_MODULES

    for info in pkgutil.iter_modules(tora.__path__):
        if info.name == "__main__":  # runs the CLI on import
            continue
        mod = importlib.import_module(f"tora.{info.name}")
        compiled = [
            name
            for name, obj in vars(mod).items()
            if isinstance(obj, numba.core.registry.CPUDispatcher) and obj.__module__ == mod.__name__
        ]
        if compiled:
            assert info.name in COMPILED_MODULES, (info.name, compiled)


@pytest.mark.parametrize("period", [0.0, 3e-3])
def test_chunking_does_not_change_the_trajectory(monkeypatch, period):
    """Tiny chunks (Ctrl-C granularity) give bit-for-bit the run of large ones."""
    from tora import kernel

    ref = tora.run_scenario("dosmc-supertwisting", t_final=1.0, control_period=period)
    monkeypatch.setattr(kernel, "_CHUNK_SECONDS", 1e-7)  # chunks of one output sample
    small = tora.run_scenario("dosmc-supertwisting", t_final=1.0, control_period=period)
    for name in ref.names:
        np.testing.assert_array_equal(small[name], ref[name], err_msg=name)


def test_run_is_refused_before_allocating_beyond_the_limits():
    with pytest.raises(
        tora.ConfigError,
        match=r"t_final = 100000 s, dt = 0.0001 s, dt_out = 0.001 s would record 17.6 GB",
    ):
        tora.run_scenario("dosmc-single", t_final=1e5)
    with pytest.raises(
        tora.ConfigError, match=r"needs 2e\+09 integration steps, over max_steps = 1e\+09"
    ):
        tora.run_scenario("dosmc-single", t_final=2e6, dt_out=1e3, dt=1e-3)
    with pytest.raises(tora.ConfigError, match="max_steps"):
        tora.run_scenario("dosmc-single", dt=1e-12, dt_out=1e-3, t_final=1.0)


def test_rk45_matches_rk4_at_a_fine_step():
    """Dormand-Prince with error control against the fixed-step RK4 at dt/2 (smooth laws)."""
    for name, kw, tol in (
        ("lqr-nodist", {}, 1e-8),
        ("dosmc-single", {"boundary_layer": 0.05}, 2e-6),
    ):
        ref = tora.run_scenario(name, dt=5e-5, t_final=5.0, **kw)
        res = tora.run_scenario(name, method="rk45", rtol=1e-9, atol=1e-12, t_final=5.0, **kw)
        np.testing.assert_array_equal(res.t, ref.t)  # dense output on the dt_out grid
        for sig in ("x1", "x3"):
            assert np.max(np.abs(res[sig] - ref[sig])) < tol, (name, sig)
        assert res.u[-1] == pytest.approx(ref.u[-1], abs=10 * tol)


def test_rk45_does_not_depend_on_the_chunks(monkeypatch):
    from tora import kernel

    ref = tora.run_scenario("lqr-nodist", method="rk45", t_final=2.0)
    monkeypatch.setattr(kernel, "_CHUNK_SECONDS", 1e-7)
    small = tora.run_scenario("lqr-nodist", method="rk45", t_final=2.0)
    np.testing.assert_array_equal(small.x3, ref.x3)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({}, "exact sign"),
        ({"boundary_layer": 0.05, "control_period": 1e-3}, "sampled control"),
        ({"boundary_layer": 0.05, "noise": {"std_x1": 1e-4}}, "noise"),
    ],
)
def test_rk45_refuses_what_it_cannot_integrate(kwargs, needle):
    with pytest.raises(tora.ConfigError, match=needle):
        tora.run_scenario("dosmc-single", method="rk45", t_final=0.1, **kwargs)
    with pytest.raises(tora.ConfigError, match="must be one of 'rk4', 'rk45'"):
        tora.run_scenario("lqr", method="euler")
