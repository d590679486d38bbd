"""The package's structure: no import cycles, numba's configuration left alone, lazy
submodules, and one slot per name in the compiled arrays."""

import ast
import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import tora

SRC = Path(tora.__file__).parent


def _imports(path: Path) -> set[str]:
    """tora modules imported anywhere in a module, top level or inside functions."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                out.add(node.module.split(".")[0])
            else:  # from . import x
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("tora."):
            out.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            out.update(a.name.split(".")[1] for a in node.names if a.name.startswith("tora."))
    return out


def test_no_import_cycles_late_imports_included():
    modules = {p.stem for p in SRC.glob("*.py") if p.stem not in ("__init__", "__main__")}
    graph = {m: _imports(SRC / f"{m}.py") & modules for m in modules}
    graph["cli"].discard("__version__")
    state: dict[str, int] = {}

    def visit(m, path):
        state[m] = 1
        for n in sorted(graph[m]):
            assert state.get(n) != 1, f"import cycle: {' -> '.join([*path, m, n])}"
            if n not in state:
                visit(n, [*path, m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


def test_importing_tora_leaves_numba_configuration_alone():
    code = (
        "import numba, json\n"
        "keys = [k for k in dir(numba.config) if k.isupper()]\n"
        "before = {k: repr(getattr(numba.config, k)) for k in keys}\n"
        "threads = numba.get_num_threads()\n"
        "import tora\n"
        "tora.run_scenario('open-loop', t_final=0.01)\n"
        "after = {k: repr(getattr(numba.config, k)) for k in keys}\n"
        "print(json.dumps([k for k in keys if before[k] != after[k]]), threads == "
        "numba.get_num_threads())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[] True", out.stdout + out.stderr


def test_every_submodule_is_reachable_after_import_tora():
    names = {m.name for m in pkgutil.iter_modules(tora.__path__)} - {"__main__"}
    assert names <= set(tora._SUBMODULES) | {"cli"}, names - set(tora._SUBMODULES)
    code = "import tora; print(tora.metrics.rms, tora.linear.linearize)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and "function" in out.stdout, out.stderr


def test_slots_are_derived_from_names():
    from tora import layout

    for names in (layout.CORE_STATES, layout.CORE_SIGNALS, layout.CORE_PARAMS,
                  layout.CONTROLLER_INPUTS, layout.STATUSES):  # fmt: skip
        assert len(set(names)) == len(names)
    assert layout.CORE_STATES[layout.S_ZTH] == "z_theta1"
    assert layout.CORE_PARAMS[layout.P_MODEL] == "model.m_e"
    assert layout.CONTROLLER_INPUTS[: layout.N_LAW_INPUT] == layout.LAW_INPUTS
    assert layout.LAW_INPUTS == (
        "x1", "x2", "x3", "x4", "w_hat_x", "w_hat_theta", "dw_hat_x", "dw_hat_theta",
    )  # fmt: skip
    importlib.reload(layout)  # the import-time checks pass
