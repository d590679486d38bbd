"""Named runs: each scenario is a complete description of one simulation.

A scenario fixes the law, whether the disturbance acts, which signals are logged and
any table values that define it; everything else comes from the config (paper defaults).
:func:`run_scenario` is the Python entry point; ``tora simulate NAME`` the CLI one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .layout import LAWS, N_STATE, S_DTH, S_DX, S_IS, pack
from .observer import observers
from .params import Config, ConfigError, Sim
from .sim import Result, SimulationError, result_from_batch, simulate_batch

__all__ = [
    "SCENARIOS",
    "Scenario",
    "register",
    "run_batch",
    "run_scenario",
    "scenario",
]

PLANT_SIGNALS = ("x1", "x2", "x3", "x4")
OBSERVER_SIGNALS = (
    "w_x", "w_theta", "w_hat_x", "w_hat_theta", "z_x1", "z_x2", "z_theta1", "z_theta2",
    "d_x0", "xi_x", "d_theta0", "xi_theta",
)  # fmt: skip
DOSMC_SIGNALS = ("sigma_x", "sigma_theta", "sigma_T")

# the differentiator derivative estimates are states; these names alias them
_ALIASES = {"xi_x": "d_x1", "xi_theta": "d_theta1"}


@dataclass(frozen=True)
class Scenario:
    """A named, complete run description.

    Parameters
    ----------
    name : str
        CLI name.
    title : str
        One line for listings and figure captions.
    law : str
        Key of :data:`tora.layout.LAWS`.
    disturbed : bool
        ``False`` zeroes both disturbance amplitudes.
    signals : tuple of str
        Signals besides the plant state and observer signals to log.
    tables : dict
        Table values that define the scenario, applied over the user config.
    source : str
        Where the run comes from (figure of the paper, NOTES.md item, issue).
    gain : callable, optional
        ``gain(config) -> ndarray``: a state-feedback gain computed at run time (LQR).
    """

    name: str
    title: str
    law: str
    disturbed: bool = True
    signals: tuple[str, ...] = ("u",)
    tables: dict[str, dict[str, Any]] = field(default_factory=dict)
    source: str = ""
    gain: Callable[[Config], np.ndarray] | None = None

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise ValueError(f"scenario {self.name!r}: unknown law {self.law!r}")

    @property
    def logged(self) -> tuple[str, ...]:
        return PLANT_SIGNALS + OBSERVER_SIGNALS + self.signals

    def config(self, base: Config | None = None) -> Config:
        """The scenario's effective config on top of ``base``."""
        cfg = (base or Config()).replace(**self.tables) if self.tables else (base or Config())
        if not self.disturbed:
            cfg = cfg.replace(disturbance={"amplitude_x": 0.0, "amplitude_theta": 0.0})
        return cfg


SCENARIOS: dict[str, Scenario] = {}


def register(sc: Scenario) -> Scenario:
    """Add a scenario to the registry (names are unique)."""
    if sc.name in SCENARIOS:
        raise ValueError(f"scenario {sc.name!r} already registered")
    SCENARIOS[sc.name] = sc
    return sc


def scenario(name: str) -> Scenario:
    try:
        return SCENARIOS[name]
    except KeyError:
        raise KeyError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}") from None


_SIM_KEYS = {f.name for f in fields(Sim)}


def apply_overrides(cfg: Config, overrides: dict[str, Any]) -> Config:
    """Apply ``run_scenario`` keyword overrides.

    ``dt=..., t_final=...`` (any ``[sim]`` key), ``x0=(x1, x2, x3, x4)``, or a whole
    table as a dict (``plant={"m_e": 0.1}``).
    """
    tables: dict[str, dict[str, Any]] = {}
    for key, value in overrides.items():
        if key in _SIM_KEYS:
            tables.setdefault("sim", {})[key] = value
        elif key == "x0":
            x0 = tuple(float(v) for v in value)
            if len(x0) != 4:
                raise ConfigError(f"x0 = {value!r}: must have 4 entries (x1, x2, x3, x4)")
            tables["initial"] = dict(zip(("x1", "x2", "x3", "x4"), x0, strict=True))
        elif isinstance(value, dict):
            tables.setdefault(key, {}).update(value)
        else:
            raise ConfigError(f"override {key}={value!r}: not a [sim] key, x0, or a table dict")
    return cfg.replace(**tables) if tables else cfg


def initial_state(cfg: Config, sc: Scenario, p: np.ndarray) -> np.ndarray:
    """Closed-loop initial state: plant from ``[initial]``, ``z(0) = 0``, integrals 0,
    differentiators at ``(w_hat(0), 0)`` (NOTES.md item 1), ISMC integral at ``-S(x0)``."""
    X0 = np.zeros(N_STATE)
    x = np.array(cfg.initial.as_tuple())
    X0[:4] = x
    obs_x, obs_th = observers(cfg)
    X0[S_DX] = obs_x.estimate(np.zeros(2), x[0])
    X0[S_DTH] = obs_th.estimate(np.zeros(2), x[2])
    if sc.law == "ismc":
        from .laws import smc_surfaces

        X0[S_IS] = -smc_surfaces(X0, p)[2]
    return X0


def prepare(name: str, config: Config | None = None, **overrides: Any):
    """Resolve a scenario into ``(scenario, config, X0, p)`` without running it."""
    sc = scenario(name)
    cfg = apply_overrides(sc.config(config), overrides)
    p = pack(cfg, lqr_gain=sc.gain(cfg) if sc.gain else None)
    return sc, cfg, initial_state(cfg, sc, p), p


def _meta(sc: Scenario, cfg: Config) -> dict[str, Any]:
    return {
        "scenario": sc.name,
        "title": sc.title,
        "law": sc.law,
        "source": sc.source,
        "config": cfg.to_dict(),
        "config_hash": cfg.hash(),
        "dt": cfg.sim.dt,
        "dt_out": cfg.sim.dt_out,
        "t_final": cfg.sim.t_final,
        "x0": list(cfg.initial.as_tuple()),
    }


def _names(sc: Scenario) -> tuple[str, ...]:
    return tuple(_ALIASES.get(n, n) for n in sc.logged)


def _rename(res: Result) -> Result:
    inverse = {v: k for k, v in _ALIASES.items()}
    res.signals = {inverse.get(k, k): v for k, v in res.signals.items()}
    return res


def run_scenario(name: str, config: Config | None = None, **overrides: Any) -> Result:
    """Run one scenario and return its :class:`~tora.sim.Result`.

    Parameters
    ----------
    name : str
        A key of :data:`SCENARIOS`.
    config : Config, optional
        Base configuration (default: the paper's values).
    **overrides
        ``[sim]`` keys (``dt=5e-5``), ``x0=(...)``, or table dicts (``plant={...}``).

    Raises
    ------
    SimulationError
        The trajectory diverged or met a singular law; ``.result`` holds it up to then.
    ConfigError
        An override breaks a rule.
    """
    sc, cfg, X0, p = prepare(name, config, **overrides)
    s = cfg.sim
    out = simulate_batch(X0, p, LAWS[sc.law], s.dt, s.t_final, s.dt_out, threads=1)
    try:
        return _rename(result_from_batch(out, 0, _names(sc), _meta(sc, cfg)))
    except SimulationError as exc:
        _rename(exc.result)
        raise


def run_batch(
    name: str,
    x0: Sequence[Sequence[float]] | np.ndarray | None = None,
    configs: Sequence[Config] | None = None,
    config: Config | None = None,
    threads: int | None = None,
    **overrides: Any,
) -> list[Result | SimulationError]:
    """Run a scenario for many initial states and/or configs in one compiled call.

    Returns one entry per trajectory: its :class:`Result`, or the
    :class:`SimulationError` that stopped it (a Monte Carlo study keeps going).
    Step, horizon and output interval are those of the first config.
    """
    sc, cfg, _, _ = prepare(name, config, **overrides)
    cfgs = [sc.config(c) for c in configs] if configs is not None else [cfg]
    if x0 is not None:
        x0 = np.atleast_2d(np.asarray(x0, dtype=float))
        if len(cfgs) == 1:
            cfgs = cfgs * len(x0)
        cfgs = [
            c.replace(initial=dict(zip(("x1", "x2", "x3", "x4"), map(float, row), strict=True)))
            for c, row in zip(cfgs, x0, strict=True)
        ]
    Ps, X0s = [], []
    for c in cfgs:
        p = pack(c, lqr_gain=sc.gain(c) if sc.gain else None)
        Ps.append(p)
        X0s.append(initial_state(c, sc, p))
    s = cfgs[0].sim
    out = simulate_batch(
        np.array(X0s), np.array(Ps), LAWS[sc.law], s.dt, s.t_final, s.dt_out, threads=threads
    )
    results: list[Result | SimulationError] = []
    for m, c in enumerate(cfgs):
        try:
            results.append(_rename(result_from_batch(out, m, _names(sc), _meta(sc, c))))
        except SimulationError as exc:
            _rename(exc.result)
            results.append(exc)
    return results


# --- the registry ------------------------------------------------------------------------
register(
    Scenario(
        "open-loop",
        "Open loop: u = 0, no disturbance",
        "none",
        disturbed=False,
        source="issue 2: energy-conserving free oscillation",
    )
)
register(
    Scenario(
        "open-loop-disturbed",
        "Open loop: u = 0, w = 0.5 sin(2t + 1)",
        "none",
        source="issue 2",
    )
)
register(
    Scenario(
        "dosmc-separate",
        "DO-SMC, separate laws (11), (22) on the idealised two-input plant (NOTES item 4)",
        "separate",
        signals=("u_x", "u_theta", *DOSMC_SIGNALS),
        source="Fig. 3(a), (b), (e), (f)",
    )
)
register(
    Scenario(
        "dosmc-single",
        "DO-SMC, single hierarchical law (27) on the real plant",
        "single",
        signals=("u", *DOSMC_SIGNALS),
        source="Fig. 3(c), (d), (e), (f)",
    )
)
# NOTES.md item 1: the paper's differentiator gains (0.001) are far below Levant's condition.
# The variants use Levant's (1998) recommendation lambda0 = 1.5 sqrt(L), lambda1 = 1.1 L for
# |d^2 w_hat/dt^2| <= L, with L = a omega^2 = 0.5 * 2^2 = 2 (the steady harmonic estimate).
LEVANT_GAINS = {"g0": 1.5 * 2**0.5, "g1": 1.1 * 2.0, "g2": 1.5 * 2**0.5, "g3": 1.1 * 2.0}
register(
    Scenario(
        "dosmc-separate-levant",
        "DO-SMC separate laws, differentiator gains meeting Levant's condition (NOTES item 1)",
        "separate",
        signals=("u_x", "u_theta", *DOSMC_SIGNALS),
        tables={"differentiator": LEVANT_GAINS},
        source="NOTES item 1 variant",
    )
)
register(
    Scenario(
        "dosmc-single-levant",
        "DO-SMC single law (27), differentiator gains meeting Levant's condition (NOTES item 1)",
        "single",
        signals=("u", *DOSMC_SIGNALS),
        tables={"differentiator": LEVANT_GAINS},
        source="NOTES item 1 variant",
    )
)
register(
    Scenario(
        "dosmc-supertwisting",
        "DO-SMC, super-twisting law (31) on the real plant",
        "supertwisting",
        signals=("u", *DOSMC_SIGNALS, "E"),
        source="Sec. V, eq. (31)",
    )
)
register(
    Scenario(
        "ux-only",
        "Real one-input plant under u_x (11) alone",
        "ux",
        signals=("u", *DOSMC_SIGNALS),
        source="NOTES item 4",
    )
)
register(
    Scenario(
        "utheta-only",
        "Real one-input plant under u_theta (22) alone",
        "utheta",
        signals=("u", *DOSMC_SIGNALS),
        source="NOTES item 4",
    )
)


def _lqr_gain(cfg: Config) -> np.ndarray:
    """``ct.lqr`` gain of the scenario's own config (late import: python-control is slow)."""
    from .linear import lqr_gain

    return lqr_gain(cfg)


# Baselines of claim P9 (issue 4), same initial state, disturbance and horizon as
# dosmc-single; the design rules are in the docstring of tora.params.Baselines. Each runs
# with the disturbance and without it (-nodist), with the same gains.

for _dist, _suffix, _words in ((True, "", "with w"), (False, "-nodist", "without w")):
    register(
        Scenario(
            f"lqr{_suffix}",
            f"Baseline: LQR on the linearisation (Bryson's rule), {_words}",
            "lqr",
            disturbed=_dist,
            signals=("u",),
            gain=_lqr_gain,
            source="issue 4, claim P9",
        )
    )
    for _law, _what in (
        ("smc", "conventional SMC, linear surface on the LQR poles"),
        ("ismc", "integral SMC (same surface)"),
    ):
        register(
            Scenario(
                f"{_law}{_suffix}",
                f"Baseline: {_what}, no observer, {_words}",
                _law,
                disturbed=_dist,
                signals=("u", *DOSMC_SIGNALS),
                source="issue 4, claim P9",
            )
        )
