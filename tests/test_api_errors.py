"""Probes of the Python API with careless input: each ends in a ConfigError that says what
is wrong, or is accepted (issue 11, item 7)."""

import json
import zipfile

import numpy as np
import pytest

import tora
from tora.result import ResultFileError


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"x0": []}, "at least one initial state"),
        ({"x0": [[0.1, 0, 0.2, 0], [0.1, 0]]}, r"x0\[1\].*4 finite numbers"),
        ({"x0": [[0.1, 0, 0.2]]}, r"x0\[0\].*4 finite numbers"),
        ({"x0": [["a", 0, 0, 0]]}, r"x0\[0\].*4 numbers"),
        ({"x0": [[0.1, 0, np.nan, 0]]}, "finite"),
        ({"configs": []}, "non-empty sequence"),
        ({"configs": tora.Config()}, "non-empty sequence"),
        (
            {"configs": [tora.Config()] * 2, "x0": [[0.1, 0, 0.2, 0]] * 3},
            "3 rows but configs has 2",
        ),
        ({"configs": [tora.Config(), tora.Config().replace(sim={"dt": 5e-5})]}, r"\[sim\] differs"),
    ],
)
def test_run_batch_probes(kwargs, needle):
    with pytest.raises(tora.ConfigError, match=needle):
        tora.run_batch("open-loop", t_final=0.01, **kwargs)


@pytest.mark.parametrize("value", [np.int64(1), np.float32(0.5), np.float64(0.25), 1, 0.5])
def test_numpy_scalars_are_numbers(value):
    cfg = tora.Config().replace(initial={"x1": value})
    assert cfg.initial.x1 == float(value) and isinstance(cfg.initial.x1, float)


@pytest.mark.parametrize("value", [True, np.bool_(True), "0.1", None, [0.1]])
def test_non_numbers_are_refused(value):
    with pytest.raises(tora.ConfigError, match=r"\[initial\] x1 = .*must be a number"):
        tora.Config().replace(initial={"x1": value})


def test_config_may_be_a_dict():
    res = tora.run_scenario("open-loop", {"initial": {"x1": 0.05}}, t_final=0.01)
    assert res.x1[0] == 0.05
    with pytest.raises(tora.ConfigError, match="unknown table"):
        tora.run_scenario("open-loop", {"plnt": {}}, t_final=0.01)
    with pytest.raises(tora.ConfigError, match=r"must be a tora\.Config"):
        tora.run_scenario("open-loop", "plant.m_e=1", t_final=0.01)


def test_final_time_is_never_silently_truncated():
    with pytest.raises(tora.ConfigError, match=r"t_final = 1.0005: must be a whole multiple"):
        tora.run_scenario("open-loop", t_final=1.0005)
    res = tora.run_scenario("open-loop", t_final=1.001)
    assert res.t[-1] == pytest.approx(1.001) and res.meta["t_final"] == 1.001


def test_x0_override_probes():
    with pytest.raises(tora.ConfigError, match="x0 = "):
        tora.run_scenario("open-loop", x0=(0.1, 0.0))
    res = tora.run_scenario("open-loop", x0=np.array([0.05, 0, 0.1, 0]), t_final=0.01)
    assert res.x3[0] == 0.1


@pytest.fixture
def saved(tmp_path):
    path = tmp_path / "run.npz"
    tora.run_scenario("open-loop", t_final=0.05).save(path)
    return path


def test_result_round_trip(saved):
    back = tora.Result.load(saved)
    assert back.t.size == 51 and back.meta["scenario"] == "open-loop"


def test_result_load_truncated(saved):
    data = saved.read_bytes()
    saved.write_bytes(data[: len(data) // 2])
    with pytest.raises(ResultFileError, match="not a readable tora result"):
        tora.Result.load(saved)


def test_result_load_garbage_missing_directory(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x00\x01garbage")
    with pytest.raises(ResultFileError, match="not a readable"):
        tora.Result.load(junk)
    with pytest.raises(ResultFileError, match="file not found"):
        tora.Result.load(tmp_path / "missing.npz")
    with pytest.raises(ResultFileError, match="directory"):
        tora.Result.load(tmp_path)


def test_result_load_mismatched_lengths_and_bad_meta(tmp_path):
    path = tmp_path / "bad.npz"
    np.savez(path, t=np.arange(5.0), x1=np.arange(4.0), meta=np.array(json.dumps({})))
    with pytest.raises(ResultFileError, match=r"signal 'x1' has shape \(4,\), 't' has \(5,\)"):
        tora.Result.load(path)
    np.savez(path, t=np.arange(5.0), meta=np.array("not json"))
    with pytest.raises(ResultFileError, match="JSONDecodeError"):
        tora.Result.load(path)
    np.savez(path, x1=np.arange(5.0))
    with pytest.raises(ResultFileError, match="no 't' array"):
        tora.Result.load(path)
    with zipfile.ZipFile(tmp_path / "z.npz", "w") as z:
        z.writestr("t.npy", b"not an npy")
    with pytest.raises(ResultFileError):
        tora.Result.load(tmp_path / "z.npz")


def test_unknown_scenario_is_a_config_error():
    with pytest.raises(tora.ConfigError, match="unknown scenario 'nope'"):
        tora.run_scenario("nope")
