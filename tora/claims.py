"""The paper's claims P1-P9 measured: reads ``claims.toml``, runs the scenarios, gives verdicts.

The data file holds what each claim says, how it is measured, its threshold and tolerance
(fixed before measuring); the functions here turn simulated trajectories into a measured
value and a verdict. The tests and the report both read from here.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Callable
from typing import Any

import numpy as np

from .compare import p9_verdicts
from .metrics import residual, settling_time
from .params import Config
from .result import Result, SimulationError
from .runs import Runs
from .scenarios import SCENARIOS, run_batch
from .verdicts import CLAIMS_FILE, NONE_PIN, NOT, credit, load_claims, verdict_of

__all__ = [
    "CLAIMS_FILE",
    "Runs",
    "all_metrics",
    "check_pins",
    "evaluate_claims",
    "flat_measured",
    "format_checks",
    "format_value",
    "load_claims",
    "moved",
    "pin_tolerance",
    "tolerance_class",
    "within",
]

# Metric key prefix -> entry of [tolerances]; the first matching prefix wins.
_TOLERANCE_OF = (
    ("settling_time", "settling_time"),
    ("residual_ew", "residual_ew"),
    ("residual_sigma", "residual_sigma"),
    ("residual_x1", "residual_state"),
    ("residual_theta", "residual_state"),
    ("peak", "peak"),
    ("rms", "rms"),
    ("chattering", "chattering"),
)


def tolerance_class(key: str) -> str | None:
    """The ``[tolerances]`` entry of ``claims.toml`` that applies to a metric key, if any."""
    return next((name for prefix, name in _TOLERANCE_OF if key.startswith(prefix)), None)


def within(a: float | None, b: float | None, tol: dict[str, float]) -> bool:
    """``|a - b| <= atol + rtol |b|`` (both ``None``: equal; one ``None``: not)."""
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tol.get("atol", 0.0) + tol.get("rtol", 0.0) * abs(b)


def signal(res: Result, name: str) -> np.ndarray:
    """A logged signal, or ``theta`` (= x3), or ``ew_x``/``ew_theta`` (= w - w_hat)."""
    if name == "theta":
        return res.x3
    if name.startswith("ew_"):
        axis = name[3:]
        return res[f"w_{axis}"] - res[f"w_hat_{axis}"]
    return res[name]


def format_value(value: Any, sep: str = "; ") -> str:
    """A measured or paper value as short text (report tables): 4 significant digits."""
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict):
        return sep.join(f"{k} = {format_value(v, sep)}" for k, v in value.items())
    if isinstance(value, list | tuple):
        return sep.join(format_value(v, sep) for v in value)
    return str(value)


def _fmt(v: float | None, unit: str = "") -> str:
    return "never" if v is None else f"{v:.3g}{unit}"


def settles_within(claim: dict, runs: Runs):
    """P1: every signal's 2 % settling time <= paper value + tolerance."""
    res = runs.result(claim["scenarios"][0])
    limit = claim["paper_value"] + claim["tolerance"]
    times = {s: settling_time(res.t, signal(res, s)) for s in claim["signals"]}
    ok = [t is not None and t <= limit for t in times.values()]
    text = ", ".join(f"{s} settles at {_fmt(t, ' s')}" for s, t in times.items())
    verdict = verdict_of(sum(ok), len(ok))
    return times, verdict, f"{text} (limit {claim['paper_value']} s + {claim['tolerance']} s)"


def to_zero(claim: dict, runs: Runs):
    """P2, P3, P6: residual over the last 2 s <= band x |s(0)| for every signal and scenario."""
    measured, ok, parts = {}, [], []
    for name in claim["scenarios"]:
        res = runs.result(name)
        for s in claim["signals"]:
            x = signal(res, s)
            rel = residual(res.t, x) / abs(x[0]) if x[0] != 0 else math.inf
            measured[f"{name}:{s}"] = rel
            ok.append(rel <= claim["band"] + claim["tolerance"])
            parts.append(f"{s} ({name}) residual {rel:.2e} x |s(0)|")
    verdict = verdict_of(sum(ok), len(ok))
    return measured, verdict, "; ".join(parts) + f" (band {claim['band']})"


def small_residual(claim: dict, runs: Runs):
    """P4: stable (finite, residual < |s(0)|) and residual within the 2 % band."""
    name = claim["scenarios"][0]
    res = runs.get(name)
    if isinstance(res, SimulationError):
        return None, NOT, f"{name} stopped: {res}"
    measured = {}
    for s in claim["signals"]:
        x = signal(res, s)
        measured[s] = residual(res.t, x) / abs(x[0])
    stable = all(v < 1 for v in measured.values())
    small = all(v <= claim["band"] + claim["tolerance"] for v in measured.values())
    text = ", ".join(f"{s} residual {100 * v:.1f} % of |{s}(0)|" for s, v in measured.items())
    small = small and stable
    if small:
        text = f"stable; {text}"
    elif stable:
        text = (
            f"stable and bounded, but {text}: a residual oscillation larger than the "
            f"{100 * claim['band']:.0f} % band at the end of the horizon"
        )
    # stable and small; stable only; neither
    return measured, verdict_of(int(stable) + int(small), 2), text


def same_convergence(claim: dict, runs: Runs):
    """P5: the estimate converges (2 % settling exists) and at the same time in all scenarios."""
    measured = {}
    for name in claim["scenarios"]:
        res = runs.result(name)
        for s in claim["signals"]:
            measured[f"{name}:{s}"] = settling_time(res.t, signal(res, s))
    converged = all(v is not None for v in measured.values())
    same = converged and all(
        max(measured[f"{n}:{s}"] for n in claim["scenarios"])
        - min(measured[f"{n}:{s}"] for n in claim["scenarios"])
        <= claim["tolerance"]
        for s in claim["signals"]
    )
    text = ", ".join(f"{k} settles at {_fmt(v, ' s')}" for k, v in measured.items())
    # "same" implies "converged": both, converged only, or neither
    return measured, verdict_of(int(converged) + int(same), 2), text


def _random_initial_states(claim: dict) -> np.ndarray:
    rng = np.random.default_rng(claim["seed"])
    n = claim["n_runs"]
    x0 = np.zeros((n, 4))
    x0[:, 0] = rng.uniform(*claim["x1_range"], n)
    x0[:, 2] = rng.uniform(*claim["theta_range"], n)
    return x0


def initial_conditions(claim: dict, runs: Runs):
    """P7: seeded random initial states; separate laws meet P1, the single law forgets x(0)."""
    x0 = _random_initial_states(claim)
    p1 = next(c for c in load_claims()[0] if c["id"] == "P1")
    limit = p1["paper_value"] + p1["tolerance"]
    sep = run_batch("dosmc-separate", x0=x0, config=runs.config)
    sep_ok = 0
    for r in sep:
        if isinstance(r, Result):
            ts = [settling_time(r.t, signal(r, s)) for s in claim["signals"]]
            sep_ok += all(t is not None and t <= limit for t in ts)
    nominal = runs.result("dosmc-single")
    single = run_batch("dosmc-single", x0=x0, config=runs.config)
    tail = nominal.t >= nominal.t[-1] - 2.0
    single_ok, worst = 0, 0.0
    for r in single:
        if not isinstance(r, Result):
            worst = math.inf
            continue
        spreads = []
        for s in claim["signals"]:
            ref = signal(nominal, s)[tail]
            spreads.append(np.max(np.abs(signal(r, s)[tail] - ref)) / np.max(np.abs(ref)))
        worst = max(worst, max(spreads))
        single_ok += max(spreads) <= claim["tolerance"]
    n = len(x0)
    measured = {
        "separate_meets_P1": sep_ok / n,
        "single_forgets_x0": single_ok / n,
        "single_worst_spread": worst,
    }
    text = (
        f"{sep_ok}/{n} runs of the separate laws settle within {limit} s; {single_ok}/{n} runs "
        f"of the single law end within {100 * claim['tolerance']:.0f} % of the nominal residual "
        f"(worst spread {worst:.2g} x nominal residual)"
    )
    return measured, verdict_of(sep_ok + single_ok, 2 * n), text


def chattering_reduced(claim: dict, runs: Runs):
    """P8: chattering of (31) < band x chattering of (27), residuals no worse by > tolerance."""
    ref_name, st_name = claim["scenarios"]
    ref, st = runs.metrics(ref_name), runs.metrics(st_name)
    if st.get("diverged"):
        return None, NOT, f"{st_name} stopped at t = {st['diverged_at']} s"
    ratio = st["chattering_u"] / ref["chattering_u"]
    worse = [
        k for k in ("residual_x1", "residual_theta")
        if st[k] > (1 + claim["tolerance"]) * ref[k]
    ]  # fmt: skip
    measured = {
        "chattering_ratio": ratio,
        "chattering_u": st["chattering_u"],
        "chattering_u_ref": ref["chattering_u"],
    }
    text = (
        f"chattering {st['chattering_u']:.3g} vs {ref['chattering_u']:.3g} per s "
        f"(ratio {ratio:.3g}); residual x1 {st['residual_x1']:.3g} vs {ref['residual_x1']:.3g} m, "
        f"theta {st['residual_theta']:.3g} vs {ref['residual_theta']:.3g} rad"
    )
    reduced = ratio < claim["band"]
    if reduced and worse:
        text += f"; worse: {', '.join(worse)}"
    # reduced and no worse residual; reduced only; not reduced
    return measured, verdict_of(int(reduced) + int(reduced and not worse), 2), text


def baselines(claim: dict, runs: Runs):
    """P9: delegated to :func:`tora.compare.p9_verdicts` (the baselines of issue 4)."""
    parts = p9_verdicts(runs=runs)
    # a sub-claim partly reproduced counts as half: all reproduced, none reproduced, or partly
    verdict = verdict_of(sum(credit(p["verdict"]) for p in parts), len(parts))
    text = "; ".join(f"{p['claim']}: {p['verdict']} ({p['reason']})" for p in parts)
    return parts, verdict, text


CHECKS: dict[str, Callable] = {
    f.__name__: f
    for f in (settles_within, to_zero, small_residual, same_convergence, initial_conditions,
              chattering_reduced, baselines)
}  # fmt: skip


def evaluate_claims(config: Config | None = None, runs: Runs | None = None) -> list[dict]:
    """Measure every claim; one dict per claim with the file's fields plus
    ``measured``, ``verdict`` and ``reason``."""
    runs = runs or Runs(config)
    claims, _ = load_claims()
    out = []
    for c in claims:
        try:
            measured, verdict, reason = CHECKS[c["check"]](c, runs)
        except SimulationError as exc:  # a run that stopped is reported, not judged
            measured, verdict, reason = None, NOT, f"stopped: {exc}"
        out.append(
            {
                **c,
                "paper_value": c.get("paper_value"),
                "measured": measured,
                "verdict": verdict,
                "reason": reason,
            }
        )
    return out


def all_metrics(config: Config | None = None, runs: Runs | None = None) -> dict[str, dict]:
    """Metrics of every registered scenario (diverged runs say so)."""
    runs = runs or Runs(config)
    return {name: runs.metrics(name) for name in SCENARIOS}
