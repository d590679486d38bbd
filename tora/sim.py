"""Compiled fixed-step batch simulator and its result object.

The closed loop (plant, observers, differentiators, surface integrals and the law's own
states) is one state vector (layout in :mod:`tora.layout`), advanced by classical RK4 at
a fixed step: sliding-mode laws switch with ``sign``, which makes adaptive solvers crawl.
A batch of trajectories (different initial states and/or parameter vectors) runs in one
call, in parallel over the trajectories.

Performance notes (measured in ``benchmarks/bench.py``, ``docs/performance.md``): numba
reference-counts every array it passes between compiled functions with an atomic
increment/decrement; in a right-hand side called 800 000 times per 20 s run those atomics
cost about a third of the run time. The hot loop therefore works on *unowned* aliases of
its arrays (:func:`_unowned`: same data, no reference count), which stay valid because
their owners are arguments of the function for its whole duration, and the right-hand
side with its law dispatcher is inlined into the loop at numba-IR level. Neither changes
the arithmetic: results are bit-for-bit those of the straightforward loop.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic

from .jit import njit, njit_cached
from .laws import BOUND, NONFINITE, OK, STATUS_TEXT, control
from .layout import (
    N_SIGNAL,
    N_STATE,
    P_BOUND,
    P_G0,
    P_G1,
    P_G2,
    P_G3,
    P_OBSTH,
    P_OBSX,
    S_DTH,
    S_DX,
    S_IX1,
    S_IX3,
    S_X1,
    S_X2,
    S_X3,
    S_X4,
    S_ZTH,
    S_ZX,
    SIGNAL_NAMES,
    STATE_NAMES,
    Y_WHTH,
    Y_WHX,
    Y_WTH,
    Y_WX,
    Y_XITH,
    Y_XIX,
)
from .observer import disturbance, exo_observer_estimate, exo_observer_rhs, levant_rhs
from .plant import eq2_terms, plant_rhs

__all__ = ["Result", "SimulationError", "closed_loop", "simulate_batch"]

# Same settings as tora.jit.njit, plus inlining into the caller at numba-IR level (the
# function stays callable from Python and keeps its ``py_func``).
_njit_inline = numba.njit(inline="always", cache=False, fastmath=False, error_model="numpy")

# The law dispatcher, inlined: the same Python function as tora.laws.control, compiled
# into closed_loop instead of being called through a function boundary.
_control = _njit_inline(control.py_func)


@intrinsic
def _unowned(typingctx, arr):
    """Alias of the array ``arr`` with no owner (NULL meminfo): numba skips its refcounting.

    The alias is valid only while the owner of ``arr`` is alive; use it only inside a
    function that receives that owner as an argument.
    """
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, sig, args):
        src = context.make_array(sig.args[0])(context, builder, value=args[0])
        out = context.make_array(sig.return_type)(context, builder)
        context.populate_array(
            out,
            data=src.data,
            shape=src.shape,
            strides=src.strides,
            itemsize=src.itemsize,
            meminfo=None,
        )
        return out._getvalue()

    return arr(arr), codegen


@_njit_inline
def closed_loop(t, X, p, law, dX, y):
    """Right-hand side of the whole closed loop; fills ``dX`` and the signals ``y``.

    Returns the law's status (``OK`` or ``SINGULAR``). Compiled into the simulator's loop;
    also callable from Python (one compiled call per evaluation).
    """
    x1, x2, x3, x4 = X[S_X1], X[S_X2], X[S_X3], X[S_X4]
    w_x, w_th = disturbance(t, p)
    w_hat_x = exo_observer_estimate(X, S_ZX, x1, p, P_OBSX)
    w_hat_th = exo_observer_estimate(X, S_ZTH, x3, p, P_OBSTH)
    xi_x = X[S_DX + 1]
    xi_th = X[S_DTH + 1]
    for i in range(dX.shape[0]):
        dX[i] = 0.0
    f1, b1, f2, b2 = eq2_terms(x1, x2, x3, x4, p)
    u_c, u_r, status = _control(law, X, f1, b1, f2, b2, w_hat_x, w_hat_th, xi_x, xi_th, p, y, dX)
    dX[S_X1], dX[S_X2], dX[S_X3], dX[S_X4] = plant_rhs(x1, x2, x3, x4, u_c, u_r, w_x, w_th, p)
    exo_observer_rhs(X, S_ZX, x1, x2, p, P_OBSX, dX)
    exo_observer_rhs(X, S_ZTH, x3, x4, p, P_OBSTH, dX)
    dX[S_DX], dX[S_DX + 1] = levant_rhs(X[S_DX], X[S_DX + 1], w_hat_x, p[P_G0], p[P_G1])
    dX[S_DTH], dX[S_DTH + 1] = levant_rhs(X[S_DTH], X[S_DTH + 1], w_hat_th, p[P_G2], p[P_G3])
    dX[S_IX1] = x1
    dX[S_IX3] = x3
    y[Y_WX], y[Y_WTH] = w_x, w_th
    y[Y_WHX], y[Y_WHTH] = w_hat_x, w_hat_th
    y[Y_XIX], y[Y_XITH] = xi_x, xi_th
    return status


@njit
def _run_one(X0, p, law, dt, n_steps, decim, out_X, out_Y, X_stop):
    """Integrate one trajectory; returns ``(status, step index where it stopped)``."""
    work = np.empty((6, X0.shape[0]))  # X, Xs, k1..k4
    ys = np.zeros((2, N_SIGNAL))  # y, y_scratch
    return _integrate(X0, p, law, dt, n_steps, decim, out_X, out_Y, X_stop, work, ys)


@njit
def _integrate(X0, p_, law, dt, n_steps, decim, out_X_, out_Y_, X_stop_, work, ys):
    """The RK4 loop of :func:`_run_one` on unowned aliases of its arguments.

    Every array here is an argument or a view of one, so the caller keeps its owner
    alive for the whole call and the aliases of :func:`_unowned` stay valid. The four
    stages share one call site of :func:`closed_loop` (inlined once: less to compile).
    """
    n = X0.shape[0]
    X = _unowned(work[0])
    Xs = _unowned(work[1])
    K = _unowned(work[2:6])  # k1..k4
    y = _unowned(ys[0])
    y_scratch = _unowned(ys[1])
    p = _unowned(p_)
    out_X = _unowned(out_X_)
    out_Y = _unowned(out_Y_)
    X_stop = _unowned(X_stop_)
    X[:] = X0
    bound = p[P_BOUND]
    for k in range(n_steps + 1):
        t = k * dt
        for i in range(N_SIGNAL):
            y[i] = 0.0
        status = OK
        for s in range(4):
            if s == 0:  # k1 at (t, X): also the recorded sample
                status = closed_loop(t, X, p, law, K[0], y)
                if k % decim == 0:
                    j = k // decim
                    out_X[j, :] = X
                    out_Y[j, :] = y
                if status != OK:
                    X_stop[:] = X
                    return status, k
                if k == n_steps:
                    return OK, n_steps
            else:  # k2, k3 at t + dt/2 from k1, k2; k4 at t + dt from k3
                c = 1.0 if s == 3 else 0.5
                for i in range(n):
                    Xs[i] = X[i] + c * dt * K[s - 1, i]
                status = max(status, closed_loop(t + c * dt, Xs, p, law, K[s], y_scratch))
        if status != OK:
            X_stop[:] = X
            return status, k
        bad = OK
        for i in range(n):
            X[i] += dt / 6.0 * (K[0, i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])
            if not math.isfinite(X[i]):
                bad = NONFINITE
            elif i < 4 and abs(X[i]) > bound and bad == OK:  # the bound is on the plant
                bad = BOUND
        if bad != OK:
            X_stop[:] = X
            return bad, k + 1
    return OK, n_steps


@njit_cached(parallel=True)
def _run_batch(X0, P, law, dt, n_steps, decim, out_X, out_Y, status, k_stop, X_stop):
    for m in numba.prange(X0.shape[0]):
        s, k = _run_one(X0[m], P[m], law, dt, n_steps, decim, out_X[m], out_Y[m], X_stop[m])
        status[m] = s
        k_stop[m] = k


@dataclass
class BatchOutput:
    """Raw arrays of a batch run: states ``X`` (N, samples, states), signals ``Y``."""

    t: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    status: np.ndarray
    k_stop: np.ndarray
    X_stop: np.ndarray
    dt: float
    decim: int


def simulate_batch(
    X0: np.ndarray,
    P: np.ndarray,
    law: int,
    dt: float,
    t_final: float,
    dt_out: float,
    threads: int | None = None,
) -> BatchOutput:
    """Integrate N closed-loop trajectories with RK4 at the fixed step ``dt``.

    Parameters
    ----------
    X0 : array (N, N_STATE)
        Initial closed-loop states.
    P : array (N, N_PARAM) or (N_PARAM,)
        Parameter vectors (one shared, or one per trajectory).
    law : int
        Law code, :data:`tora.layout.LAWS`.
    dt, t_final, dt_out : float
        Step, horizon and output interval (s); ``dt_out`` is a multiple of ``dt``.
    threads : int, optional
        numba threads for the batch (default: numba's default, all cores).
    """
    # always fresh, writable, C-contiguous copies: a read-only array (np.broadcast_to of a
    # single parameter vector is one) has another numba type, hence another compilation
    X0 = np.array(np.atleast_2d(X0), dtype=float, order="C")
    n = X0.shape[0]
    P = np.array(np.broadcast_to(np.atleast_2d(P), (n, np.shape(P)[-1])), dtype=float, order="C")
    n_steps = round(t_final / dt)
    decim = max(1, round(dt_out / dt))
    n_out = n_steps // decim + 1
    out_X = np.zeros((n, n_out, N_STATE))
    out_Y = np.zeros((n, n_out, N_SIGNAL))
    status = np.zeros(n, dtype=np.int64)
    k_stop = np.zeros(n, dtype=np.int64)
    X_stop = np.zeros((n, N_STATE))
    previous = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(threads)
    try:
        # chunks of one trajectory: a thread takes the next trajectory when it is free,
        # so early-stopping trajectories or a busy core do not leave a thread idle
        with numba.parallel_chunksize(1):
            _run_batch(
                X0,
                P,
                np.int64(law),
                float(dt),
                np.int64(n_steps),
                np.int64(decim),
                out_X,
                out_Y,
                status,
                k_stop,
                X_stop,
            )
    finally:
        numba.set_num_threads(previous)
    t = np.arange(n_out) * decim * dt
    return BatchOutput(t, out_X, out_Y, status, k_stop, X_stop, float(dt), decim)


@dataclass
class Result:
    """One simulated trajectory: the time grid and named signals.

    Signals are attributes (``res.x1``) and items (``res["sigma_T"]``). ``meta`` holds the
    scenario name, the config (as nested dict), the step and, for a run that stopped
    early, the reason and time.
    """

    t: np.ndarray
    signals: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        signals = self.__dict__.get("signals", {})
        if name in signals:
            return signals[name]
        raise AttributeError(name)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        return self.signals[name]

    def __contains__(self, name: str) -> bool:
        return name == "t" or name in self.signals

    @property
    def names(self) -> list[str]:
        return ["t", *self.signals]

    @property
    def theta(self) -> np.ndarray:
        return self.signals["x3"]

    @property
    def diverged(self) -> bool:
        return self.meta.get("status", "ok") != "ok"

    def save(self, path: str | os.PathLike) -> Path:
        """Write an ``.npz`` (signal names as keys, ``meta`` as JSON) atomically."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz")
        os.close(fd)
        try:
            np.savez_compressed(
                tmp, t=self.t, **self.signals, meta=np.array(json.dumps(self.meta, sort_keys=True))
            )
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> Result:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            signals = {k: data[k] for k in data.files if k not in ("t", "meta")}
            return cls(data["t"], signals, meta)


class SimulationError(RuntimeError):
    """A trajectory stopped: non-finite or out-of-bound state, or a singular control law.

    Attributes
    ----------
    scenario : str
    t : float
        Time (s) at which it stopped.
    state : dict
        Plant state at that time.
    reason : str
    result : Result
        The trajectory up to the last recorded sample before the stop.
    """

    def __init__(self, scenario: str, t: float, state: np.ndarray, reason: str, result: Result):
        self.scenario = scenario
        self.t = float(t)
        self.state = {n: float(v) for n, v in zip(STATE_NAMES[:4], state[:4], strict=True)}
        self.reason = reason
        self.result = result
        text = ", ".join(f"{k} = {v:.6g}" for k, v in self.state.items())
        super().__init__(
            f"scenario {scenario!r} stopped at t = {self.t:.4f} s: {reason}; state: {text}"
        )


def status_text(code: int) -> str:
    return STATUS_TEXT[int(code)]


def result_from_batch(out: BatchOutput, m: int, names: tuple[str, ...], meta: dict) -> Result:
    """Result of trajectory ``m``, with the signals ``names``; raises if it stopped early."""
    k = int(out.k_stop[m])
    # a bad state at step k was never recorded; a singular law at step k was, with its state
    last_good = k - 1 if out.status[m] in (NONFINITE, BOUND) else k
    n_valid = max(1, min(last_good // out.decim + 1, out.t.size))
    columns = {name: i for i, name in enumerate(STATE_NAMES)}
    signals = {}
    for name in names:
        if name in columns:
            signals[name] = out.X[m, :n_valid, columns[name]].copy()
        else:
            signals[name] = out.Y[m, :n_valid, SIGNAL_NAMES.index(name)].copy()
    meta = dict(meta)
    meta["status"] = status_text(out.status[m]) if out.status[m] != OK else "ok"
    res = Result(out.t[:n_valid].copy(), signals, meta)
    if out.status[m] != OK:
        t_stop = k * out.dt
        meta["stopped_at"] = t_stop
        raise SimulationError(
            meta.get("scenario", "?"), t_stop, out.X_stop[m], status_text(out.status[m]), res
        )
    return res
