"""The claims file and the verdicts the project reports; the dt/2 step-size check."""

import pytest

import tora
from tora.claims import Runs, evaluate_claims, load_claims, tolerance_class, within
from tora.metrics import metrics
from tora.verdicts import VERDICTS


@pytest.fixture(scope="module")
def verdicts():
    return {c["id"]: c for c in evaluate_claims(runs=Runs())}


def test_claims_file_covers_p1_to_p9():
    claims, tolerances = load_claims()
    assert [c["id"] for c in claims] == [f"P{i}" for i in range(1, 10)]
    for c in claims:
        for key in (
            "where",
            "claim",
            "scenarios",
            "metric",
            "comparison",
            "tolerance",
            "tolerance_reason",
            "source",
            "expected",
        ):
            assert key in c, (c["id"], key)
        for name in c["scenarios"]:
            assert name in tora.SCENARIOS
    assert next(c for c in claims if c["id"] == "P1")["paper_value"] == 9.0
    assert all("reason" in t for t in tolerances.values())


@pytest.mark.parametrize("cid", [f"P{i}" for i in range(1, 10)])
def test_measured_verdict_is_the_reported_one(verdicts, cid):
    c = verdicts[cid]
    assert c["verdict"] in VERDICTS
    assert c["verdict"] == c["expected"], f"{cid}: measured {c['verdict']!r}: {c['reason']}"


def test_p1_to_p6_are_measured(verdicts):
    for cid in ("P1", "P2", "P3", "P4", "P5", "P6"):
        assert verdicts[cid]["verdict"] != "not measured yet"
        assert verdicts[cid]["measured"] is not None


@pytest.mark.parametrize("name", ["dosmc-single", "dosmc-separate"])
def test_halving_the_step_changes_no_reported_metric(name):
    _, tolerances = load_claims()
    coarse = metrics(tora.run_scenario(name))
    fine = metrics(tora.run_scenario(name, dt=coarse_dt_half()))
    checked = 0
    for key, value in coarse.items():
        cls = tolerance_class(key)
        if cls is None or not (value is None or isinstance(value, float)):
            continue
        tol = tolerances[cls]
        assert within(value, fine[key], tol), (key, value, fine[key], tol)
        checked += 1
    assert checked >= 10


def coarse_dt_half():
    return tora.Config().sim.dt / 2
