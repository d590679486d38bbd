"""Smoke tests of the benchmark helpers (``benchmarks/bench.py``); the suite itself is
``nox -s bench``."""

import importlib.util
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

from tora import sim

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench.py"


def _bench():
    name = "tora_bench"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, _PATH)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return sys.modules[name]


def _called(fn, seen):
    """Functions and numba dispatchers reachable from ``fn`` through its global names."""
    if fn in seen:
        return
    seen.add(fn)
    if isinstance(fn, CPUDispatcher):
        return
    for name in fn.__code__.co_names:
        value = fn.__globals__.get(name)
        if isinstance(value, CPUDispatcher | types.FunctionType):
            _called(value, seen)


def test_pure_python_twin_compiles_nothing():
    seen = set()
    _called(_bench().pure_python(sim.closed_loop), seen)
    assert len(seen) > 5  # closed_loop, the law dispatcher, plant, observer, ...
    assert not [f for f in seen if isinstance(f, CPUDispatcher)]


def test_pure_python_rk4_matches_compiled_simulator():
    bench = _bench()
    X0, p = bench.setup()
    t_final, dt = 0.01, 1e-4
    t, X = bench.rk4_python(bench.pure_python(sim.closed_loop), X0, p, bench.LAW, dt, t_final, dt)
    out = sim.simulate_batch(X0, p, bench.LAW, dt, t_final, dt, threads=1)
    assert out.status[0] == 0
    np.testing.assert_array_equal(t, out.t)
    assert np.max(np.abs(X - out.X[0])) <= 1e-12


def test_errors_on_reference_grid():
    bench = _bench()
    X0, p = bench.setup()
    ref = sim.simulate_batch(X0, p, bench.LAW, 1e-4, 0.01, 1e-3, threads=1)
    X = ref.X[0, ::2].copy()
    X[1, 0] += 2e-3
    X[2, 2] -= 3e-3
    assert bench.errors(ref.t[::2], X, ref) == pytest.approx((2e-3, 3e-3), rel=1e-9)


def test_table_is_markdown():
    text = _bench().table(["a", "bb"], [[1, "x"], ["long", 2.5]])
    lines = text.splitlines()
    assert lines[0] == "| a    | bb  |"
    assert set(lines[1]) <= {"|", "-"}
    assert len({len(line) for line in lines}) == 1
