"""The compiled cache heals itself, runs stop on Ctrl-C (the CLI also while importing), long
runs show progress."""

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

import tora

ROOT = Path(tora.__file__).resolve().parents[1]
RUN = (
    "import sys, tora; r = tora.run_scenario('open-loop', t_final=0.05); "
    "sys.stdout.write(repr(float(r.x1[-1])))"
)


def _python(code, cache, pythonpath=None, **kw):
    env = dict(os.environ, TORA_CACHE_DIR=str(cache))
    env.pop("NUMBA_CACHE_DIR", None)
    if pythonpath:  # this copy of tora, not the (editable) install
        env["PYTHONPATH"] = str(pythonpath)
        code = (
            "import sys; sys.meta_path = [f for f in sys.meta_path "
            "if 'editable' not in getattr(f, '__module__', '') + repr(f)]\n"
            + code
            + "\nassert tora.__file__.startswith("
            + repr(str(pythonpath))
            + "), tora.__file__"
        )
    return subprocess.run(  # from another folder: "" on sys.path must not find ./tora
        [sys.executable, "-c", code], capture_output=True, text=True, env=env,
        cwd=tempfile.gettempdir(), **kw,
    )  # fmt: skip


def test_unwritable_cache_folder_falls_back_to_a_private_one(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    out = _python(RUN, blocker / "cache")  # a folder under a file cannot be made, even by root
    assert out.returncode == 0, out.stderr
    warnings = [line for line in out.stderr.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "cannot be written" in warnings[0], out.stderr
    assert not list(ROOT.glob("tora/__pycache__/*.nbi"))  # nothing beside the sources


def test_corrupt_cache_file_is_discarded_and_recompiled(tmp_path):
    first = _python(RUN, tmp_path)
    assert first.returncode == 0, first.stderr
    files = list(tmp_path.rglob("*.nbc"))
    assert files
    for f in files:
        with open(f, "r+b") as fh:
            fh.truncate(100)
    second = _python(RUN, tmp_path)
    assert second.returncode == 0, second.stderr
    assert second.stdout == first.stdout
    assert "discarded a corrupt compiled cache" in second.stderr
    assert len(second.stderr.strip().splitlines()) == 1
    third = _python(RUN, tmp_path)
    assert third.returncode == 0 and third.stderr == "" and third.stdout == first.stdout


def test_edited_source_is_never_served_from_a_stale_binary(tmp_path):
    """The bug of issue 11: an edit to plant.py missed because the cache was keyed by sim.py."""
    pkg = tmp_path / "src"
    shutil.copytree(ROOT / "tora", pkg / "tora", ignore=shutil.ignore_patterns("__pycache__"))
    cache = tmp_path / "cache"
    before = _python(RUN, cache, pythonpath=pkg)
    assert before.returncode == 0, before.stderr
    plant = pkg / "tora" / "plant.py"
    text = plant.read_text()
    assert "return x2 + w_x, f1 + b1 * u_cart" in text
    edited = "return x2 + w_x + 1.0, f1 + b1 * u_cart"  # x1' = x2 + w_x + 1
    plant.write_text(text.replace("return x2 + w_x, f1 + b1 * u_cart", edited))
    after = _python(RUN, cache, pythonpath=pkg)
    assert after.returncode == 0, after.stderr
    # the extra unit velocity moves the cart by up to 1 m/s x 0.05 s, less the spring's pull
    assert 0.04 < float(after.stdout) - float(before.stdout) <= 0.05


def test_ctrl_c_stops_a_long_run_within_a_second(tmp_path):
    out = tmp_path / "run.npz"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tora", "simulate", "dosmc-single", "--set", "sim.t_final=2000",
         "--set", "sim.dt_out=0.1", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    time.sleep(6.0)  # past the imports, into the compiled loop
    assert proc.poll() is None
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    took = time.perf_counter() - t0
    assert proc.returncode == 130, err
    assert took < 1.0, took
    assert err.strip().splitlines()[-1] == "tora: interrupted"
    assert not out.exists() and not list(tmp_path.iterdir())


def test_progress_bar_when_asked(capsys):
    tora.run_scenario("open-loop", t_final=0.5, progress=True)
    err = capsys.readouterr().err
    assert "step" in err and "5.00k" in err


def test_no_progress_bar_off_a_terminal(capsys):
    res = tora.run_scenario("open-loop", t_final=0.5)
    assert capsys.readouterr().err == "" and np.all(np.isfinite(res.x1))


def test_laws_compiled_in_one_process_keep_their_own_kernels(tmp_path):
    """Several laws compiled one after the other in a fresh process (empty cache) each get
    their own kernel: numba's IR inlining once served the first law's closure to the next."""
    code = (
        "import json, numpy as np, tora\n"
        "out = {}\n"
        "for name in ('dosmc-separate', 'dosmc-supertwisting', 'lqr-nodist', 'ux-only'):\n"
        "    try:\n"
        "        r = tora.run_scenario(name, t_final=1.0)\n"
        "    except tora.SimulationError as e:\n"
        "        r = e.result\n"
        "    out[name] = [float(np.sum(r.x1)), int(r.x1.size)]\n"
        "print(json.dumps(out))\n"
    )
    together = _python(code, tmp_path / "cache")
    assert together.returncode == 0, together.stderr
    got = json.loads(together.stdout)
    for name, value in got.items():
        try:
            res = tora.run_scenario(name, t_final=1.0)
        except tora.SimulationError as exc:
            res = exc.result
        assert value == [float(np.sum(res.x1)), int(res.x1.size)], name


def test_kernels_cached_by_different_processes_load_side_by_side(tmp_path):
    """Two kernels compiled by two processes, then both loaded from the cache into a third:
    their closures' symbols once collided and the second law ran the first one's code."""
    cache = tmp_path / "cache"
    for name in ("dosmc-separate", "dosmc-supertwisting"):
        out = _python(f"import tora; tora.run_scenario({name!r}, t_final=0.01)", cache)
        assert out.returncode == 0, out.stderr
    code = (
        "import tora\n"
        "tora.run_scenario('dosmc-supertwisting', t_final=0.01)\n"
        "print(repr(float(tora.run_scenario('dosmc-separate', t_final=0.01, dt_out=1e-4).u_x[1])))"
    )
    both = _python(code, cache)
    assert both.returncode == 0, both.stderr
    ref = tora.run_scenario("dosmc-separate", t_final=0.01, dt_out=1e-4).u_x[1]
    assert float(both.stdout) == ref and ref > 1.0


def _interrupting_numpy(tmp_path: Path) -> dict[str, str]:
    """An environment whose first ``import numpy`` sends the process SIGINT: a real Ctrl-C
    in the middle of ``import tora`` (numpy is among its first heavy imports), at a known
    point instead of after a guessed delay."""
    shadow = tmp_path / "shadow"
    shadow.mkdir()
    (shadow / "numpy.py").write_text(
        "import os, signal, time\nos.kill(os.getpid(), signal.SIGINT)\ntime.sleep(30)\n"
    )
    env = dict(os.environ, PYTHONPATH=str(shadow))
    env.pop("NUMBA_CACHE_DIR", None)
    return env


def _launch(argv, env, cwd):
    return subprocess.run(argv, capture_output=True, text=True, env=env, cwd=cwd, timeout=120)


def test_ctrl_c_while_the_console_script_imports_tora_is_one_line_and_exit_130(tmp_path):
    script = Path(sys.executable).with_name("tora")
    if not script.is_file():
        pytest.skip(f"no console script {script} (pip install -e . installs it)")
    env = _interrupting_numpy(tmp_path)
    # the launcher imports nothing heavy: the whole import of tora happens inside its handler
    light = _launch(
        [sys.executable, "-c", "import sys, _tora_launch; "
         "print(sorted(m for m in sys.modules if m.split('.')[0] in ('tora', 'numpy')))"],
        dict(os.environ), tmp_path,
    )  # fmt: skip
    assert light.returncode == 0 and light.stdout == "[]\n", light.stdout + light.stderr
    proc = _launch([str(script), "scenarios"], env, tmp_path)
    assert (proc.returncode, proc.stderr, proc.stdout) == (130, "tora: interrupted\n", "")
    # a library import in the same environment is interrupted as always: KeyboardInterrupt
    lib = _launch([sys.executable, "-c", "import tora"], env, tmp_path)
    assert lib.returncode == -signal.SIGINT, lib.stderr
    assert lib.stderr.rstrip().endswith("KeyboardInterrupt") and "numpy.py" in lib.stderr


def test_ctrl_c_while_python_m_tora_imports_tora_is_one_line_and_exit_130(tmp_path):
    proc = _launch([sys.executable, "-m", "tora", "scenarios"], _interrupting_numpy(tmp_path),
                   tmp_path)  # fmt: skip
    assert (proc.returncode, proc.stderr, proc.stdout) == (130, "tora: interrupted\n", "")
