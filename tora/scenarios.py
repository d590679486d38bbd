"""Named runs: each scenario is a complete description of one simulation.

A scenario fixes the law, whether the disturbance acts and any table values that define
it; everything else comes from the config (paper defaults). :func:`run_scenario` is the
Python entry point (``tora simulate NAME`` the CLI one); any registered law can be run
in place of the scenario's own (``law=``, ``law_params=``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from . import laws as _laws  # noqa: F401  (registers the built-in laws)
from .bridge import decode, initial_state, logged_signals, pack
from .kernel import simulate_batch
from .params import Config, ConfigError, Sim
from .registry import Law, get_law
from .result import Result, SimulationError

__all__ = [
    "SCENARIOS",
    "Scenario",
    "prepare",
    "register",
    "run_batch",
    "run_scenario",
    "scenario",
]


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
        Name of a registered law (:func:`tora.register_law`).
    disturbed : bool
        ``False`` zeroes both disturbance amplitudes.
    tables : dict
        Table values that define the scenario, applied over the user config.
    source : str
        Where the run comes from (figure of the paper, reading of docs/readings.md, issue).
    """

    name: str
    title: str
    law: str
    disturbed: bool = True
    tables: dict[str, dict[str, Any]] = field(default_factory=dict)
    source: str = ""

    def config(self, base: Config | None = None) -> Config:
        """The scenario's effective config on top of ``base``."""
        base = as_config(base)
        cfg = base.replace(**self.tables) if self.tables else base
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
    """The registered scenario ``name``."""
    try:
        return SCENARIOS[name]
    except (KeyError, TypeError):
        raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}") from None


def as_config(config: Config | Mapping[str, Any] | None) -> Config:
    """``None`` (the paper), a :class:`Config`, or a nested dict of tables."""
    if config is None:
        return Config()
    if isinstance(config, Config):
        return config
    if isinstance(config, Mapping):
        return Config.from_dict(dict(config))
    raise ConfigError(f"config = {config!r}: must be a tora.Config, a dict of tables or None")


_SIM_KEYS = {f.name for f in fields(Sim)}
_STATE = ("x1", "x2", "x3", "x4")


def _row(value: Any, what: str) -> tuple[float, float, float, float]:
    try:
        row = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{what} = {value!r}: must be 4 numbers (x1, x2, x3, x4)") from None
    if row.shape != (4,) or not np.all(np.isfinite(row)):
        raise ConfigError(f"{what} = {value!r}: must be 4 finite numbers (x1, x2, x3, x4)")
    return tuple(float(v) for v in row)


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
            tables["initial"] = dict(zip(_STATE, _row(value, "x0"), strict=True))
        elif isinstance(value, dict):
            tables.setdefault(key, {}).update(value)
        else:
            raise ConfigError(f"override {key}={value!r}: not a [sim] key, x0, or a table dict")
    return cfg.replace(**tables) if tables else cfg


@dataclass(frozen=True)
class Prepared:
    """A scenario resolved into everything the kernel needs, before it runs."""

    scenario: Scenario
    law: Law
    config: Config
    X0: np.ndarray
    p: np.ndarray
    p_law: np.ndarray


def _resolve(cfg: Config, law: Law, law_params: Mapping[str, float] | None):
    p_law = law.vector(cfg, law_params)
    return pack(cfg), p_law, initial_state(cfg, law, p_law)


def prepare(
    name: str,
    config: Config | Mapping[str, Any] | None = None,
    law: str | Law | None = None,
    law_params: Mapping[str, float] | None = None,
    **overrides: Any,
) -> Prepared:
    """Resolve a scenario (and optionally another law) without running it."""
    sc = scenario(name)
    lw = get_law(law if law is not None else sc.law)
    cfg = apply_overrides(sc.config(config), overrides)
    p, p_law, X0 = _resolve(cfg, lw, law_params)
    return Prepared(sc, lw, cfg, X0, p, p_law)


def _meta(sc: Scenario, law: Law, cfg: Config, law_params: Mapping | None) -> dict[str, Any]:
    return {
        "scenario": sc.name,
        "title": sc.title,
        "law": law.name,
        "law_params": dict(law_params or {}),
        "source": sc.source,
        "config": cfg.to_dict(),
        "config_hash": cfg.hash(),
        "dt": cfg.sim.dt,
        "dt_out": cfg.sim.dt_out,
        "t_final": cfg.sim.t_final,
        "x0": list(cfg.initial.as_tuple()),
    }


def run_scenario(
    name: str,
    config: Config | Mapping[str, Any] | None = None,
    law: str | Law | None = None,
    law_params: Mapping[str, float] | None = None,
    progress: bool | None = None,
    **overrides: Any,
) -> Result:
    """Run one scenario and return its :class:`~tora.result.Result`.

    Parameters
    ----------
    name : str
        A key of :data:`SCENARIOS`.
    config : Config or dict, optional
        Base configuration (default: the paper's values).
    law : str, optional
        Run this registered law instead of the scenario's own.
    law_params : dict, optional
        Values of the law's own parameters (its ``params``), by name.
    progress : bool, optional
        Progress bar (default: on a terminal, for runs longer than a few seconds).
    **overrides
        ``[sim]`` keys (``dt=5e-5``), ``x0=(...)``, or table dicts (``plant={...}``).

    Raises
    ------
    SimulationError
        The trajectory diverged, met a singular law or a non-finite torque; ``.result``
        holds it up to then.
    ConfigError
        An override breaks a rule, or the run would exceed the ``[sim]`` limits.
    """
    pr = prepare(name, config, law, law_params, **overrides)
    out = simulate_batch(pr.law, pr.X0, pr.p, pr.p_law, pr.config.sim, threads=1, progress=progress)
    meta = _meta(pr.scenario, pr.law, pr.config, law_params)
    return decode(out, 0, logged_signals(pr.law), meta)


def run_batch(
    name: str,
    x0: Sequence[Sequence[float]] | np.ndarray | None = None,
    configs: Sequence[Config] | None = None,
    config: Config | Mapping[str, Any] | None = None,
    threads: int | None = None,
    law: str | Law | None = None,
    law_params: Mapping[str, float] | None = None,
    progress: bool | None = None,
    **overrides: Any,
) -> list[Result | SimulationError]:
    """Run a scenario for many initial states and/or configs in one batch.

    Returns one entry per trajectory: its :class:`Result`, or the
    :class:`SimulationError` that stopped it (a Monte Carlo study keeps going). Every
    config must share ``[sim]`` (step, horizon, output and control intervals).
    Each entry equals :func:`run_scenario` at the same settings, bit for bit.
    """
    pr = prepare(name, config, law, law_params, **overrides)
    sc, lw = pr.scenario, pr.law
    if configs is not None:
        if isinstance(configs, Config | Mapping) or len(configs) == 0:
            raise ConfigError("configs: must be a non-empty sequence of configs")
        cfgs = [apply_overrides(sc.config(c), overrides) for c in configs]
    else:
        cfgs = [pr.config]
    if x0 is not None:
        rows = list(x0) if not isinstance(x0, np.ndarray) or x0.ndim > 1 else [x0]
        if len(rows) == 0:
            raise ConfigError("x0: must hold at least one initial state (x1, x2, x3, x4)")
        rows = [_row(r, f"x0[{i}]") for i, r in enumerate(rows)]
        if len(cfgs) == 1:
            cfgs = cfgs * len(rows)
        if len(cfgs) != len(rows):
            raise ConfigError(f"x0 has {len(rows)} rows but configs has {len(cfgs)} entries")
        cfgs = [
            c.replace(initial=dict(zip(_STATE, r, strict=True)))
            for c, r in zip(cfgs, rows, strict=True)
        ]
    sim = cfgs[0].sim
    for i, c in enumerate(cfgs):
        if c.sim != sim:
            raise ConfigError(f"configs[{i}]: [sim] differs from configs[0]; a batch shares it")
    Ps, Ls, X0s = zip(*(_resolve(c, lw, law_params) for c in cfgs), strict=True)
    if len({len(v) for v in Ls}) != 1:
        raise ConfigError(f"law {lw.name!r}: its parameter vector changes length across configs")
    out = simulate_batch(lw, np.array(X0s), np.array(Ps), np.array(Ls), sim, threads, progress)
    names = logged_signals(lw)
    results: list[Result | SimulationError] = []
    for m, c in enumerate(cfgs):
        try:
            results.append(decode(out, m, names, _meta(sc, lw, c, law_params)))
        except SimulationError as exc:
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
        "DO-SMC, separate laws (11), (22) on the idealised two-input plant (reading 4)",
        "separate",
        source="Fig. 3(a), (b), (e), (f)",
    )
)
register(
    Scenario(
        "dosmc-single",
        "DO-SMC, single hierarchical law (27) on the real plant",
        "single",
        source="Fig. 3(c), (d), (e), (f)",
    )
)
# reading 1 of docs/readings.md: the paper's differentiator gains (0.001) are far below Levant's condition.
# The variants use Levant's (1998) recommendation lambda0 = 1.5 sqrt(L), lambda1 = 1.1 L for
# |d^2 w_hat/dt^2| <= L, with L = a omega^2 = 0.5 * 2^2 = 2 (the steady harmonic estimate).
LEVANT_GAINS = {"g0": 1.5 * 2**0.5, "g1": 1.1 * 2.0, "g2": 1.5 * 2**0.5, "g3": 1.1 * 2.0}
register(
    Scenario(
        "dosmc-separate-levant",
        "DO-SMC separate laws, differentiator gains meeting Levant's condition (reading 1)",
        "separate",
        tables={"differentiator": LEVANT_GAINS},
        source="reading 1 variant",
    )
)
register(
    Scenario(
        "dosmc-single-levant",
        "DO-SMC single law (27), differentiator gains meeting Levant's condition (reading 1)",
        "single",
        tables={"differentiator": LEVANT_GAINS},
        source="reading 1 variant",
    )
)
register(
    Scenario(
        "dosmc-supertwisting",
        "DO-SMC, super-twisting law (31) on the real plant",
        "supertwisting",
        source="Sec. V, eq. (31)",
    )
)
register(
    Scenario(
        "ux-only",
        "Real one-input plant under u_x (11) alone",
        "ux",
        source="reading 4",
    )
)
register(
    Scenario(
        "utheta-only",
        "Real one-input plant under u_theta (22) alone",
        "utheta",
        source="reading 4",
    )
)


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
                source="issue 4, claim P9",
            )
        )
