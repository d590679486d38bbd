"""Baselines of claim P9 (issue 4): LQR, conventional SMC, integral SMC, and their table."""

import json

import numpy as np
import pytest

import tora
from tora import linear
from tora.cli import main
from tora.compare import comparison_table, p9_verdicts


def test_smc_defaults_are_the_stated_design(paper):
    """The [baselines] SMC defaults are what the stated design rule gives (no hand tuning)."""
    d = linear.smc_surface_design(paper)
    b = paper.baselines
    for key in ("alpha", "lambda_x", "lambda_theta", "k", "G"):
        assert getattr(b, f"smc_{key}") == pytest.approx(d[key], rel=1e-5), key


def test_smc_nominal_loop_is_the_lqr_loop(paper):
    smc = linear.smc_closed_loop(paper)
    lqr = linear.lqr_design(paper)
    np.testing.assert_allclose(
        np.sort_complex(smc["nominal_poles"]), np.sort_complex(lqr["poles"]), rtol=1e-4
    )
    assert np.all(np.real(smc["sliding_poles"]) < 0)
    assert len(smc["sliding_poles"]) == 3


@pytest.mark.parametrize("name", ["lqr-nodist", "smc-nodist", "ismc-nodist"])
def test_baselines_stabilise_the_nominal_plant(paper, name):
    m = tora.metrics.metrics(tora.run_scenario(name, paper))
    assert m["settling_time_x1"] is not None and m["settling_time_theta"] is not None
    assert m["residual_x1"] < 0.02 * paper.initial.x1


def test_ismc_has_no_reaching_phase(paper):
    ismc = tora.run_scenario("ismc-nodist", paper, t_final=1.0)
    smc = tora.run_scenario("smc-nodist", paper, t_final=1.0)
    s0 = abs(smc.sigma_T[0])
    assert s0 > 1.0
    assert np.max(np.abs(ismc.sigma_T)) < 0.01 * s0


def test_comparison_table_reports_a_diverged_run(paper):
    cfg = paper.replace(sim={"state_bound": 0.5, "t_final": 3.0})  # theta exceeds 0.5 rad
    rows = comparison_table(["smc", "lqr-nodist"], cfg)
    assert rows[0]["diverged"] and "bound" in rows[0]["reason"] and rows[0]["peak_u"] is None
    assert rows[1]["scenario"] == "lqr-nodist"


def test_cli_compare_json(capsys):
    assert main(["compare", "lqr-nodist", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["scenario"] == "lqr-nodist" and rows[0]["settling_time_x1"] is not None
    assert main(["compare", "lqr-nodist"]) == 0
    assert "lqr-nodist" in capsys.readouterr().out


def test_cli_compare_unknown_name(capsys):
    assert main(["compare", "no-such-run"]) == 2


def test_cli_analyze_json(capsys):
    assert main(["analyze", "--json"]) == 0
    a = json.loads(capsys.readouterr().out)
    assert a["plant"]["ctrb"]["rank"] == 4 and len(a["observers"]) == 2


def test_p9_verdicts_are_measured(paper):
    verdicts = p9_verdicts(paper)
    assert [v["claim"] for v in verdicts] == ["P9.1", "P9.2", "P9.3"]
    for v in verdicts:
        assert v["reason"] and v["measured"]
    # the measured verdicts, pinned (claims.toml pins them too, with their values)
    assert [v["verdict"] for v in verdicts] == [
        "reproduced", "reproduced", "partly reproduced",
    ]  # fmt: skip
    json.dumps(verdicts, allow_nan=False)
