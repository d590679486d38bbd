"""Smoke tests of the benchmark helpers (``benchmarks/bench.py``); the suite itself is
``nox -s bench``."""

import importlib.util
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

from tora import kernel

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
    """Functions and numba dispatchers reachable from ``fn`` through its globals and closure."""
    if fn in seen:
        return
    seen.add(fn)
    if isinstance(fn, CPUDispatcher):
        return
    refs = [fn.__globals__.get(name) for name in fn.__code__.co_names]
    refs += [c.cell_contents for c in fn.__closure__ or ()]
    for value in refs:
        if isinstance(value, CPUDispatcher | types.FunctionType):
            _called(value, seen)


def test_pure_python_twin_compiles_nothing():
    seen = set()
    law = _bench().setup().law
    _called(_bench().pure_python(kernel._build(law)[1]), seen)
    assert len(seen) > 5  # the right-hand side, the law, plant, observer, ...
    assert not [f for f in seen if isinstance(f, CPUDispatcher)]


def test_pure_python_rk4_matches_compiled_simulator():
    bench = _bench()
    pr = bench.setup()
    t_final, dt = 0.01, 1e-4
    t, X = bench.rk4_python(bench.closed_loop(pr, compiled=False), pr.X0, dt, t_final, dt)
    out = bench.run_tora(pr, dt=dt, t_final=t_final, dt_out=dt)
    assert out.status[0] == 0
    np.testing.assert_array_equal(t, out.t)
    assert np.max(np.abs(X - out.X[0])) <= 1e-12


def test_errors_on_reference_grid():
    bench = _bench()
    ref = bench.run_tora(bench.setup(), dt=1e-4, t_final=0.01, dt_out=1e-3)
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
