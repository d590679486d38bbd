"""Every check of tora.claims and tora.compare.p9_verdicts on synthetic data, one test per
verdict branch; check_pins, the claims file's pins and ``tora claims`` on fake results.

Nothing here runs a simulation: trajectories are built by hand as :class:`Result` objects
served by a fake Runs, and ``run_batch``, ``p9_verdicts`` and ``comparison_table`` are
stubbed where a check calls them.
"""

import ast
import json
import math
from pathlib import Path

import numpy as np
import pytest

import tora.claims as claims_mod
import tora.compare as compare_mod
from tora import cli
from tora.claims import (
    baselines,
    chattering_reduced,
    check_pins,
    flat_measured,
    format_checks,
    initial_conditions,
    moved,
    pin_tolerance,
    same_convergence,
    settles_within,
    small_residual,
    to_zero,
)
from tora.compare import p9_verdicts
from tora.result import Result, SimulationError
from tora.verdicts import NOT, PARTLY, REPRODUCED, credit, load_claims, verdict_of

T = np.linspace(0.0, 20.0, 2001)  # 10 ms grid, the metrics' 20 s horizon


def res(**signals) -> Result:
    """A fake run: ``theta`` is stored as ``x3``, as the simulator does."""
    if "theta" in signals:
        signals["x3"] = signals.pop("theta")
    x0 = [float(signals.get("x1", [0.1])[0]), 0.0, float(signals.get("x3", [0.2])[0]), 0.0]
    return Result(T, {k: np.asarray(v, float) for k, v in signals.items()}, {"x0": x0})


def stopped(name: str = "fake") -> SimulationError:
    return SimulationError(
        name, 3.0, np.zeros(4), "x1 out of bounds", res(x1=0.1 * np.ones_like(T))
    )


class FakeRuns:
    """The interface of :class:`tora.runs.Runs` (get, result, metrics, config) on given data."""

    def __init__(self, results=None, metrics=None, config=None):
        self.results, self._metrics, self.config = results or {}, metrics or {}, config

    def get(self, name):
        return self.results[name]

    def result(self, name):
        r = self.results[name]
        if isinstance(r, SimulationError):
            raise r
        return r

    def metrics(self, name):
        return self._metrics[name]


def decay(x0: float, settle: float) -> np.ndarray:
    """``x0 exp(-t/tau)`` that enters the 2 % band at ``settle`` seconds."""
    return x0 * np.exp(-T * math.log(50.0) / settle)


FAST, LATE, NEVER = decay(0.1, 4.0), decay(0.1, 12.0), 0.1 * np.cos(T)
GROW = 0.1 * np.exp(0.1 * T)


# --- the one verdict rule ------------------------------------------------------------------
def test_verdict_of_and_credit():
    assert verdict_of(2, 2) == REPRODUCED
    assert verdict_of(1, 2) == verdict_of(0.5, 2) == PARTLY
    assert verdict_of(0, 2) == NOT
    with pytest.raises(ValueError):
        verdict_of(0, 0)
    assert [credit(v) for v in (REPRODUCED, PARTLY, NOT)] == [1.0, 0.5, 0.0]


def test_no_check_reimplements_the_verdict_rule():
    """claims.py and compare.py combine checks only through verdict_of/credit: they never name
    REPRODUCED or PARTLY (NOT only for a run that stopped, which is reported, not judged)."""
    for module in (claims_mod, compare_mod):
        tree = ast.parse(Path(module.__file__).read_text())
        names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
        assert not names & {"REPRODUCED", "PARTLY"}, module.__name__


# --- P1: settles_within --------------------------------------------------------------------
P1 = {"scenarios": ["sep"], "signals": ["x1", "theta"], "paper_value": 9.0, "tolerance": 0.5}


@pytest.mark.parametrize(
    ("x1", "theta", "verdict"),
    [(FAST, FAST, REPRODUCED), (FAST, LATE, PARTLY), (NEVER, LATE, NOT)],
)
def test_settles_within(x1, theta, verdict):
    measured, v, reason = settles_within(P1, FakeRuns({"sep": res(x1=x1, theta=theta)}))
    assert v == verdict
    assert measured["x1"] == (None if x1 is NEVER else pytest.approx(4.0, abs=0.02))
    assert "limit 9.0 s + 0.5 s" in reason


# --- P2, P3, P6: to_zero -------------------------------------------------------------------
P2 = {"scenarios": ["a", "b"], "signals": ["sigma_x"], "band": 0.02, "tolerance": 0.0}


@pytest.mark.parametrize(
    ("a", "b", "verdict"),
    [(FAST, FAST, REPRODUCED), (FAST, np.ones_like(T), PARTLY), (NEVER, GROW, NOT)],
)
def test_to_zero(a, b, verdict):
    runs = FakeRuns({"a": res(sigma_x=a), "b": res(sigma_x=b)})
    measured, v, _ = to_zero(P2, runs)
    assert v == verdict
    assert set(measured) == {"a:sigma_x", "b:sigma_x"}


def test_to_zero_of_a_signal_that_starts_at_zero_is_not_measurable():
    z = np.zeros_like(T)
    measured, v, _ = to_zero(P2, FakeRuns({"a": res(sigma_x=z), "b": res(sigma_x=z)}))
    assert v == NOT and measured["a:sigma_x"] == math.inf


def test_to_zero_of_the_estimation_error():
    """``ew_x`` is w_x - w_hat_x, built from the logged signals."""
    runs = FakeRuns({"a": res(w_x=np.ones_like(T), w_hat_x=1.0 - FAST / 0.1)})
    claim = {**P2, "scenarios": ["a"], "signals": ["ew_x"]}
    measured, v, _ = to_zero(claim, runs)
    assert v == REPRODUCED and measured["a:ew_x"] < 1e-6


# --- P4: small_residual --------------------------------------------------------------------
P4 = {"scenarios": ["single"], "signals": ["x1", "theta"], "band": 0.02, "tolerance": 0.0}
WOBBLE = 0.1 * (0.9 * np.exp(-T) + 0.1 * np.cos(5 * T))  # stable, 10 % residual


@pytest.mark.parametrize(
    ("x1", "theta", "verdict", "words"),
    [
        (FAST, FAST, REPRODUCED, "stable;"),
        (FAST, WOBBLE, PARTLY, "larger than the 2 % band"),
        (FAST, GROW, NOT, "residual"),
    ],
)
def test_small_residual(x1, theta, verdict, words):
    measured, v, reason = small_residual(P4, FakeRuns({"single": res(x1=x1, theta=theta)}))
    assert v == verdict and words in reason
    assert set(measured) == {"x1", "theta"}


def test_small_residual_of_a_run_that_stopped():
    measured, v, reason = small_residual(P4, FakeRuns({"single": stopped("single")}))
    assert (measured, v) == (None, NOT) and "stopped" in reason


# --- P5: same_convergence ------------------------------------------------------------------
P5 = {"scenarios": ["a", "b"], "signals": ["ew_x"], "tolerance": 0.05}


def ew(err: np.ndarray) -> Result:
    return res(w_x=np.ones_like(T), w_hat_x=1.0 - err)


@pytest.mark.parametrize(
    ("a", "b", "verdict"),
    [
        (FAST, FAST, REPRODUCED),
        (FAST, LATE, PARTLY),  # both converge, 8 s apart
        (FAST, NEVER, NOT),
    ],
)
def test_same_convergence(a, b, verdict):
    measured, v, _ = same_convergence(P5, FakeRuns({"a": ew(a), "b": ew(b)}))
    assert v == verdict
    assert measured["a:ew_x"] == pytest.approx(4.0, abs=0.02)


# --- P7: initial_conditions ----------------------------------------------------------------
P7 = {
    "signals": ["x1", "theta"],
    "n_runs": 2,
    "seed": 1,
    "x1_range": [-0.1, 0.1],
    "theta_range": [-0.5, 0.5],
    "tolerance": 0.1,
}
NOMINAL = res(x1=WOBBLE, theta=WOBBLE)


def batch(monkeypatch, separate, single):
    def fake_run_batch(name, x0, config):
        assert len(x0) == P7["n_runs"]
        return {"dosmc-separate": separate, "dosmc-single": single}[name]

    monkeypatch.setattr(claims_mod, "run_batch", fake_run_batch)


def test_initial_conditions_reproduced(monkeypatch):
    batch(monkeypatch, [res(x1=FAST, theta=FAST)] * 2, [NOMINAL] * 2)
    measured, v, _ = initial_conditions(P7, FakeRuns({"dosmc-single": NOMINAL}))
    assert v == REPRODUCED
    assert measured == {
        "separate_meets_P1": 1.0,
        "single_forgets_x0": 1.0,
        "single_worst_spread": 0.0,
    }


def test_initial_conditions_partly(monkeypatch):
    other = res(x1=2 * WOBBLE, theta=WOBBLE)  # its tail is twice the nominal one
    batch(monkeypatch, [res(x1=FAST, theta=FAST), res(x1=LATE, theta=FAST)], [NOMINAL, other])
    measured, v, reason = initial_conditions(P7, FakeRuns({"dosmc-single": NOMINAL}))
    assert v == PARTLY
    assert measured["separate_meets_P1"] == 0.5 and measured["single_forgets_x0"] == 0.5
    assert measured["single_worst_spread"] == pytest.approx(1.0)
    assert "1/2 runs of the separate laws" in reason


def test_initial_conditions_not(monkeypatch):
    batch(monkeypatch, [stopped(), res(x1=NEVER, theta=FAST)], [stopped(), stopped()])
    measured, v, _ = initial_conditions(P7, FakeRuns({"dosmc-single": NOMINAL}))
    assert v == NOT
    assert measured["separate_meets_P1"] == measured["single_forgets_x0"] == 0.0
    assert measured["single_worst_spread"] == math.inf


# --- P8: chattering_reduced ----------------------------------------------------------------
P8 = {"scenarios": ["ref", "st"], "band": 0.5, "tolerance": 0.1}
REF = {"chattering_u": 10.0, "residual_x1": 0.01, "residual_theta": 0.02}


@pytest.mark.parametrize(
    ("st", "verdict"),
    [
        ({"chattering_u": 1.0, "residual_x1": 0.01, "residual_theta": 0.021}, REPRODUCED),
        ({"chattering_u": 1.0, "residual_x1": 0.02, "residual_theta": 0.02}, PARTLY),
        ({"chattering_u": 8.0, "residual_x1": 0.01, "residual_theta": 0.02}, NOT),
    ],
)
def test_chattering_reduced(st, verdict):
    measured, v, reason = chattering_reduced(P8, FakeRuns(metrics={"ref": REF, "st": st}))
    assert v == verdict
    assert measured["chattering_ratio"] == pytest.approx(st["chattering_u"] / 10.0)
    assert ("worse: residual_x1" in reason) == (verdict == PARTLY)


def test_chattering_reduced_of_a_run_that_stopped():
    st = {"diverged": True, "diverged_at": 2.5}
    measured, v, _ = chattering_reduced(P8, FakeRuns(metrics={"ref": REF, "st": st}))
    assert (measured, v) == (None, NOT)


# --- P9: baselines and p9_verdicts ---------------------------------------------------------
@pytest.mark.parametrize(
    ("subs", "verdict"),
    [
        ((REPRODUCED,) * 3, REPRODUCED),
        ((REPRODUCED, REPRODUCED, PARTLY), PARTLY),
        ((PARTLY, NOT, NOT), PARTLY),
        ((NOT,) * 3, NOT),
    ],
)
def test_baselines(monkeypatch, subs, verdict):
    parts = [
        {"claim": f"P9.{i}", "verdict": s, "reason": "r", "measured": {}}
        for i, s in enumerate(subs, 1)
    ]
    monkeypatch.setattr(claims_mod, "p9_verdicts", lambda runs: parts)
    measured, v, reason = baselines({}, FakeRuns())
    assert v == verdict and measured is parts and reason.startswith("P9.1: ")


def row(name, rx1, rth, tx1=None, tth=None, ex1=0.0, eth=0.0):
    return {
        "scenario": name,
        "diverged": False,
        "residual_x1": rx1,
        "residual_theta": rth,
        "settling_time_x1": tx1,
        "settling_time_theta": tth,
        "excursion_x1": ex1,
        "excursion_theta": eth,
    }


# bands (paper config): x1 0.002 m, theta 0.00524 rad; this is what the project measures
ROWS = {
    "smc": row("smc", 0.0099, 0.67),
    "smc-nodist": row("smc-nodist", 0.0011, 0.0125, 15.6, 19.9),
    "ismc": row("ismc", 0.012, 0.70, ex1=0.064, eth=5.6),
    "dosmc-single": row("dosmc-single", 0.0087, 0.022, ex1=0.065, eth=4.45),
}
GOOD = row("dosmc-single", 0.001, 0.003, 5.0, 4.0)  # inside the bands, fast, no overshoot


def p9(monkeypatch, **changes):
    rows = {**ROWS, **changes}
    monkeypatch.setattr(
        compare_mod, "comparison_table", lambda names, runs=None: [rows[n] for n in names]
    )
    return {p["claim"]: p for p in p9_verdicts(runs=FakeRuns())}


def test_p9_as_measured(monkeypatch):
    out = p9(monkeypatch)
    assert [out[k]["verdict"] for k in ("P9.1", "P9.2", "P9.3")] == [REPRODUCED, REPRODUCED, PARTLY]
    assert out["P9.1"]["measured"]["band_x1"] == pytest.approx(0.002)
    assert out["P9.3"]["measured"]["residual_improvement_theta"] == pytest.approx(0.67 / 0.022)


@pytest.mark.parametrize(
    ("smc", "verdict"),
    [
        (row("smc", 0.0099, 0.67), REPRODUCED),
        (row("smc", 0.0099, 0.02), PARTLY),  # theta only x1.6 its no-w residual
        (row("smc", 0.0015, 0.004), NOT),  # both inside the bands
    ],
)
def test_p9_1(monkeypatch, smc, verdict):
    assert p9(monkeypatch, smc=smc)["P9.1"]["verdict"] == verdict


@pytest.mark.parametrize(
    ("ismc", "verdict"),
    [
        (row("ismc", 0.012, 0.7, ex1=0.064, eth=5.6), REPRODUCED),
        (row("ismc", 0.012, 0.7, tx1=12.0, tth=3.0), PARTLY),  # slow, no overshoot
        (row("ismc", 0.001, 0.003, tx1=5.0, tth=3.0, ex1=0.01), NOT),
    ],
)
def test_p9_2(monkeypatch, ismc, verdict):
    assert p9(monkeypatch, ismc=ismc)["P9.2"]["verdict"] == verdict


@pytest.mark.parametrize(
    ("do", "verdict"),
    [
        (GOOD, REPRODUCED),
        (row("dosmc-single", 0.001, 0.003, ex1=0.5), PARTLY),  # (i) only
        (row("dosmc-single", 0.005, 0.4, 5.0, 4.0), PARTLY),  # (ii) only
        (ROWS["dosmc-single"], PARTLY),  # neither, but theta x30 smaller than the baselines'
        (row("dosmc-single", 0.0099, 0.6, ex1=0.5), NOT),  # neither, and no better
    ],
)
def test_p9_3(monkeypatch, do, verdict):
    assert p9(monkeypatch, **{"dosmc-single": do})["P9.3"]["verdict"] == verdict


def test_p9_of_a_run_that_stopped(monkeypatch):
    dead = {**ROWS["ismc"], "diverged": True, "diverged_at": 1.5, "reason": "x1 out of bounds"}
    out = p9(monkeypatch, ismc=dead)
    assert all(p["verdict"] == NOT and "ismc diverged" in p["reason"] for p in out.values())


# --- check_pins ----------------------------------------------------------------------------
def fake_claim(**over):
    c = {
        "id": "PX",
        "check": "settles_within",
        "verdict": REPRODUCED,
        "expected": REPRODUCED,
        "reason": "why",
        "measured": {"x1": 7.16, "theta": 1.365},
        "pinned": {"x1": 7.16, "theta": 1.4},
        "pinned_tol": {"atol": 0.1, "reason": "r"},
    }
    return {**c, **over}


def test_check_pins_all_within():
    (c,) = check_pins([fake_claim()])
    assert c["ok"] and c["verdict_ok"] and c["moved"] == []
    assert [p["ok"] for p in c["pins"]] == [True, True]
    assert c["pins"][1]["bound"] == pytest.approx(0.1) and c["pins"][1]["unit"] == "s"


def test_check_pins_a_verdict_that_moved():
    (c,) = check_pins([fake_claim(verdict=PARTLY)])
    assert not c["ok"] and not c["verdict_ok"]
    assert c["moved"] == ["PX verdict 'partly reproduced' (expected 'reproduced')"]


@pytest.mark.parametrize(
    ("value", "ok"),
    [(1.4, True), (1.49, True), (1.51, False), (1.29, False), (math.nan, False), (math.inf, False),
     (None, False)],
)  # fmt: skip
def test_check_pins_a_value_against_its_tolerance(value, ok):
    (c,) = check_pins([fake_claim(measured={"x1": 7.16, "theta": value})])
    assert c["pins"][1]["ok"] is ok and c["ok"] is ok
    if not ok:
        assert (
            c["moved"][0].startswith("PX theta = ") and "(pinned 1.4 s +- 0.1 s)" in c["moved"][0]
        )


def test_check_pins_rtol_and_per_key_tolerance():
    c = fake_claim(
        measured={"x1": 7.16 * 1.04, "theta": 1.365},
        pinned={"x1": 7.16, "theta": 1.365},
        pinned_tol={"rtol": 0.05, "reason": "r"},
        pinned_tol_by_key={"theta": {"atol": 1e-9, "reason": "exact"}},
    )
    assert pin_tolerance(c, "theta")["atol"] == 1e-9 and pin_tolerance(c, "x1")["rtol"] == 0.05
    (out,) = check_pins([c])
    assert out["ok"]
    (out,) = check_pins([{**c, "measured": {"x1": 7.16, "theta": 1.365 + 1e-6}}])
    assert [p["ok"] for p in out["pins"]] == [True, False]


def test_check_pins_none_and_missing():
    c = fake_claim(measured={"x1": None, "theta": 3.0}, pinned={"x1": "none", "theta": "none"})
    (out,) = check_pins([c])
    assert [p["ok"] for p in out["pins"]] == [True, False]
    assert out["pins"][0]["pinned"] is None and out["pins"][0]["bound"] is None
    (out,) = check_pins([fake_claim(measured=None)])  # a run that stopped: nothing measured
    assert not out["ok"] and all("not measured" in m for m in out["moved"])


def test_check_pins_of_p9_sub_claims():
    parts = [
        {"claim": "P9.1", "verdict": REPRODUCED, "measured": {"ratio": 8.8, "ts": None}},
        {"claim": "P9.2", "verdict": PARTLY, "measured": {"rows": {"nested": 1}}},
    ]
    flat = flat_measured(parts)
    assert flat == {"P9.1.verdict": REPRODUCED, "P9.1.ratio": 8.8, "P9.1.ts": None,
                    "P9.2.verdict": PARTLY}  # fmt: skip
    c = fake_claim(
        id="P9",
        check="baselines",
        measured=parts,
        pinned={"P9.1.verdict": REPRODUCED, "P9.1.ratio": 8.8, "P9.1.ts": "none",
                "P9.2.verdict": REPRODUCED},
        pinned_tol={"rtol": 1e-3, "reason": "r"},
    )  # fmt: skip
    (out,) = check_pins([c])
    assert [p["ok"] for p in out["pins"]] == [True, True, True, False]
    assert out["moved"] == ["P9.2.verdict = partly reproduced (pinned reproduced)"]


def test_format_checks_flags_what_moved():
    checks = check_pins([fake_claim(), fake_claim(id="PY", measured={"x1": 9.0, "theta": 1.4})])
    text = format_checks(checks, claims=[])
    assert "PX  ok     reproduced (expected reproduced)" in text
    assert "    MOVED  x1 = 9 s (pinned 7.16 +- 0.1)" in text
    assert text.splitlines()[-1] == (
        "2 claims: 2 verdicts as expected, 3 of 4 pinned values within tolerance"
    )
    assert moved(checks) == ["PY x1 = 9 s (pinned 7.16 s +- 0.1 s)"]


# --- the claims file -----------------------------------------------------------------------
def test_every_claim_pins_its_verdict_and_values():
    claims, _ = load_claims()
    for c in claims:
        assert c["pinned"] and c["pinned_tol"]["reason"], c["id"]
        for key in c.get("pinned_tol_by_key", {}):
            assert key in c["pinned"]
    p9 = next(c for c in claims if c["id"] == "P9")["pinned"]
    assert [p9[f"P9.{i}.verdict"] for i in (1, 2, 3)] == [REPRODUCED, REPRODUCED, PARTLY]


GOOD_CLAIM = """
[tolerances]
[[claim]]
id = "P1"
expected = "reproduced"
pinned.x1 = 7.16
pinned_tol = { atol = 0.1, reason = "dt/2" }
"""


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("pinned.x1 = 7.16\n", "", "no pinned values"),
        (', reason = "dt/2"', "", "with a reason"),
        ("atol = 0.1", "atol = -0.1", "must be a number >= 0"),
        ("atol = 0.1, ", "", "needs atol and/or rtol"),
        ("pinned.x1 = 7.16", 'pinned.x1 = "fast"', "is not a value"),
        ("pinned.x1 = 7.16", 'pinned."P9.1.verdict" = "done"', "is not a value"),
        ("pinned_tol =", 'pinned_tol_by_key.y = { atol = 1, reason = "r" }\npinned_tol =',
         "is not pinned"),
    ],
)  # fmt: skip
def test_load_claims_refuses_bad_pins(tmp_path, old, new, match):
    path = tmp_path / "claims.toml"
    path.write_text(GOOD_CLAIM)
    assert load_claims(path)[0][0]["pinned"] == {"x1": 7.16}
    path.write_text(GOOD_CLAIM.replace(old, new))
    with pytest.raises(ValueError, match=match):
        load_claims(path)


# --- tora claims on fake results -----------------------------------------------------------
def fake_cli(monkeypatch, results):
    monkeypatch.setattr(claims_mod, "evaluate_claims", lambda runs: results)
    monkeypatch.setattr(cli, "_prepare", lambda name, cfg: None)


def test_cli_claims_exit_codes(monkeypatch, capsys):
    fake_cli(monkeypatch, [fake_claim()])
    assert cli.main(["claims"]) == 0
    out, err = capsys.readouterr()
    assert "PX  ok" in out and err == ""
    fake_cli(monkeypatch, [fake_claim(measured={"x1": 9.0, "theta": 1.4})])
    assert cli.main(["claims"]) == 1
    out, err = capsys.readouterr()
    assert (
        "MOVED" in out and err.strip() == "tora: claims moved: PX x1 = 9 s (pinned 7.16 s +- 0.1 s)"
    )


def test_cli_claims_json_is_strict(monkeypatch, capsys):
    fake_cli(monkeypatch, [fake_claim(measured={"x1": math.nan, "theta": 1.4})])
    assert cli.main(["claims", "--json", "--set", "sim.t_final=15"]) == 1
    out, _ = capsys.readouterr()
    assert "NaN" not in out and "Infinity" not in out
    d = json.loads(out)
    assert d["ok"] is False and d["moved"][0].startswith("PX x1 = nan")
    pin = d["claims"][0]["pins"][0]
    assert pin["measured"] is None and pin["measured_note"] == "not finite: nan"
    assert d["paper_config"] is False and "paper_config_note" in d
