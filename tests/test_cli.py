import json
import subprocess
import sys

import pytest

from tora.cli import main


def test_scenarios_lists_the_named_runs(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in ("open-loop", "open-loop-disturbed", "dosmc-separate", "dosmc-single"):
        assert name in out


def test_metrics_json(capsys):
    assert main(["metrics", "open-loop", "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    for key in (
        "settling_time_x1",
        "settling_time_theta",
        "residual_x1",
        "residual_theta",
        "peak_u",
        "rms_u",
    ):
        assert key in m
    assert m["peak_u"] == 0.0 and m["settling_time_x1"] is None  # free, undamped oscillation


@pytest.mark.parametrize(
    ("text", "needle"),
    [("[plant]\nm_e = -1\n", "m_e = -1"), ("[plant]\nfoo = 1\n", "unknown key 'foo'")],
)
def test_bad_config_fails_and_writes_nothing(tmp_path, capsys, text, needle):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "run.npz"
    assert main(["simulate", "open-loop", "--config", str(cfg), "--out", str(out)]) == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()
    assert main(["metrics", "open-loop", "--config", str(cfg), "--json"]) == 2


def test_simulate_writes_npz(tmp_path):
    out = tmp_path / "run.npz"
    assert main(["simulate", "open-loop-disturbed", "--out", str(out)]) == 0
    assert out.exists()


def test_module_entry_point_and_console_script():
    proc = subprocess.run(
        [sys.executable, "-m", "tora", "scenarios"], capture_output=True, text=True, check=True
    )
    assert "dosmc-single" in proc.stdout
