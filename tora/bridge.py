"""The bridge between the configuration and the compiled arrays, in both directions.

:func:`pack` turns a :class:`~tora.params.Config` into the core parameter vector
(``[plant]``, ``[model]``, disturbance, observers, differentiators, limits, noise; slots of
:data:`tora.layout.CORE_PARAMS`), :meth:`Law.vector <tora.registry.Law.vector>` gives the
law's own vector, :func:`initial_state` the closed-loop initial state, and
:func:`decode` turns the kernel's output arrays back into named signals of a
:class:`~tora.result.Result` (or the :class:`~tora.result.SimulationError` of a run that
stopped).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .kernel import BatchOutput
from .layout import (
    ALIASES,
    BOUND,
    CORE_PARAMS,
    CORE_STATES,
    N_CORE,
    N_PARAM,
    NONFINITE,
    OK,
    P_OBSTH,
    P_OBSX,
    S_DTH,
    S_DX,
    STATUS_TEXT,
)
from .observer import observers
from .params import Config
from .registry import Law
from .result import Result, SimulationError
from .structures import Structure, get_structure

__all__ = ["decode", "initial_state", "pack", "state_names"]

_SLOT = {name: i for i, name in enumerate(CORE_PARAMS)}


def pack(config: Config, structure: Structure | str = "tora") -> np.ndarray:
    """The parameter vector of ``config``: the core (:data:`tora.layout.CORE_PARAMS`), then
    the structure's block (:meth:`tora.structures.Structure.vector`).

    Parameters
    ----------
    config : Config
        The run's config (``[model]``, or ``[plant]`` when it is absent, for the model block).
    structure : Structure or str, optional
        The structure run (default ``"tora"``, which has no block).

    Returns
    -------
    ndarray
        One slot per name of :data:`tora.layout.CORE_PARAMS`, then the structure's.
    """
    block = get_structure(structure).vector(config)
    p = np.zeros(N_PARAM + block.size)
    p[N_PARAM:] = block
    for table in ("plant", "disturbance", "differentiator", "noise"):
        for key, value in getattr(config, table).to_dict().items():
            p[_SLOT[f"{table}.{key}"]] = value
    for key, value in config.controller_model.to_dict().items():
        p[_SLOT[f"model.{key}"]] = value
    p[_SLOT["sim.u_max"]] = config.sim.u_max
    p[_SLOT["sim.state_bound"]] = config.sim.state_bound
    for offset, obs in zip((P_OBSX, P_OBSTH), observers(config), strict=True):
        p[offset : offset + 4] = obs.A.ravel()
        p[offset + 4 : offset + 6] = obs.K
        p[offset + 6 : offset + 8] = obs.C
    return p


def state_names(law: Law) -> tuple[str, ...]:
    """Names of the closed-loop state of ``law``: the core, then the law's own states.

    Parameters
    ----------
    law : Law
        A registered law.

    Returns
    -------
    tuple of str
        :data:`tora.layout.CORE_STATES` then ``law.states``.
    """
    return (*CORE_STATES, *law.states)


def initial_state(
    config: Config, law: Law, p_law: np.ndarray, structure: Structure | str = "tora"
) -> np.ndarray:
    """Closed-loop initial state: plant from ``[initial]``, observer ``z(0) = 0``,
    differentiators at ``(w_hat(0), 0)`` (reading 1 of docs/readings.md), the law's states
    from its ``init`` (zeros unless it says otherwise), then the structure's
    (:meth:`tora.structures.Structure.initial_states`, at rest unless it says otherwise).

    Parameters
    ----------
    config : Config
        The run's config.
    law : Law
        The law run.
    p_law : ndarray
        The law's vector (:meth:`tora.registry.Law.vector`), for its ``init``.
    structure : Structure or str, optional
        The structure run (default ``"tora"``, which has no states of its own).

    Returns
    -------
    ndarray
        The closed-loop state at ``t = 0``.
    """
    st = get_structure(structure)
    X0 = np.zeros(N_CORE + len(law.states) + st.n_states)
    x = np.array(config.initial.as_tuple())
    X0[:4] = x
    obs_x, obs_th = observers(config)
    X0[S_DX] = obs_x.estimate(np.zeros(2), x[0])
    X0[S_DTH] = obs_th.estimate(np.zeros(2), x[2])
    X0[N_CORE : N_CORE + len(law.states)] = law.initial_states(config, p_law, X0[:N_CORE])
    X0[N_CORE + len(law.states) :] = st.initial_states(config)
    return X0


def logged_signals(law: Law, structure: Structure | str = "tora") -> tuple[str, ...]:
    """Signals a run of ``law`` records: plant state, torque, disturbance, observer and
    differentiator signals, the law's own signals and states, then the structure's own
    states and signals."""
    plant = ("x1", "x2", "x3", "x4")
    core = ("w_x", "w_theta", "w_hat_x", "w_hat_theta", "z_x1", "z_x2", "z_theta1", "z_theta2",
            "d_x0", "xi_x", "d_theta0", "xi_theta")  # fmt: skip
    u = () if law.two_inputs else ("u",)
    st = get_structure(structure)
    return (*plant, *core, *u, *law.signals, *law.states, *st.states, *st.signals)


def decode(out: BatchOutput, m: int, names: tuple[str, ...], meta: dict[str, Any]) -> Result:
    """Result of trajectory ``m`` with the signals ``names``; raises if it stopped early.

    Parameters
    ----------
    out : BatchOutput
        The batch run.
    m : int
        Index of the trajectory in the batch.
    names : tuple of str
        The signals to keep (:func:`logged_signals`).
    meta : dict
        The result's ``meta``; the status is added.

    Returns
    -------
    Result
        The complete trajectory.

    Raises
    ------
    SimulationError
        The trajectory stopped; its ``.result`` holds it up to the last good sample.
    """
    k = int(out.k_stop[m])
    status = int(out.status[m])
    # a bad state at step k was never recorded; a law that failed at step k was, with its state
    last_good = k - 1 if status in (NONFINITE, BOUND) else k
    n_valid = max(1, min(last_good // out.decim + 1, out.t.size))
    columns = {n: i for i, n in enumerate(out.state_names)}
    sig = {n: i for i, n in enumerate(out.signal_names)}
    signals = {}
    for name in names:
        col = ALIASES.get(name, name)
        if col in columns:
            signals[name] = out.X[m, :n_valid, columns[col]].copy()
        else:
            signals[name] = out.Y[m, :n_valid, sig[col]].copy()
    meta = dict(meta)
    meta["status"] = "ok" if status == OK else STATUS_TEXT[status]
    if out.n_accepted is not None:
        meta["rk45_accepted_steps"] = int(out.n_accepted[m])
    meta["states"] = [n for n in names if ALIASES.get(n, n) in columns]
    res = Result(out.t[:n_valid].copy(), signals, meta)
    if status != OK:
        t_stop = k * out.dt
        meta["stopped_at"] = t_stop
        reason = STATUS_TEXT[status]
        if meta.get("law"):
            reason = f"law {meta['law']!r}: {reason}"
        raise SimulationError(meta.get("scenario", "?"), t_stop, out.X_stop[m], reason, res)
    return res
