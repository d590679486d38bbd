"""Compiled fixed-step batch simulator and its result object.

The closed loop (plant, observers, differentiators, surface integrals and the law's own
states) is one state vector (layout in :mod:`tora.layout`), advanced by classical RK4 at
a fixed step: sliding-mode laws switch with ``sign``, which makes adaptive solvers crawl.
A batch of trajectories (different initial states and/or parameter vectors) runs in one
call, in parallel over the trajectories.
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


@njit
def closed_loop(t, X, p, law, dX, y):
    """Right-hand side of the whole closed loop; fills ``dX`` and the signals ``y``.

    Returns the law's status (``OK`` or ``SINGULAR``).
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
    u_c, u_r, status = control(law, X, f1, b1, f2, b2, w_hat_x, w_hat_th, xi_x, xi_th, p, y, dX)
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
    n = X0.shape[0]
    X = X0.copy()
    Xs = np.empty(n)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    y = np.zeros(N_SIGNAL)
    y_scratch = np.zeros(N_SIGNAL)
    bound = p[P_BOUND]
    for k in range(n_steps + 1):
        t = k * dt
        for i in range(N_SIGNAL):
            y[i] = 0.0
        status = closed_loop(t, X, p, law, k1, y)
        if k % decim == 0:
            j = k // decim
            out_X[j, :] = X
            out_Y[j, :] = y
        if status != OK:
            X_stop[:] = X
            return status, k
        if k == n_steps:
            break
        for i in range(n):
            Xs[i] = X[i] + 0.5 * dt * k1[i]
        s2 = closed_loop(t + 0.5 * dt, Xs, p, law, k2, y_scratch)
        for i in range(n):
            Xs[i] = X[i] + 0.5 * dt * k2[i]
        s3 = closed_loop(t + 0.5 * dt, Xs, p, law, k3, y_scratch)
        for i in range(n):
            Xs[i] = X[i] + dt * k3[i]
        s4 = closed_loop(t + dt, Xs, p, law, k4, y_scratch)
        if s2 != OK or s3 != OK or s4 != OK:
            X_stop[:] = X
            return max(s2, max(s3, s4)), k
        bad = OK
        for i in range(n):
            X[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if not math.isfinite(X[i]):
                bad = NONFINITE
            elif abs(X[i]) > bound and bad == OK:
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
    X0 = np.ascontiguousarray(np.atleast_2d(X0), dtype=float)
    n = X0.shape[0]
    P = np.ascontiguousarray(np.broadcast_to(np.atleast_2d(P), (n, np.shape(P)[-1])), dtype=float)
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
