"""Smoke tests of the mutation-testing machinery (``benchmarks/mutants.py``); the mutant
runs themselves are ``nox -s mutants``."""

import importlib.util
import sys
from pathlib import Path

import pytest

_ROOT = Path(__file__).resolve().parents[1]
_PATH = _ROOT / "benchmarks" / "mutants.py"


def _mutants():
    name = "tora_mutants"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, _PATH)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return sys.modules[name]


@pytest.mark.parametrize("name", list(_mutants().MUTANTS))
def test_every_snippet_occurs_once_in_the_current_tree(name):
    mm = _mutants()
    file, snippet, replacement, description = mm.MUTANTS[name]
    text = mm.check_snippet(_ROOT, mm.MUTANTS[name])  # raises unless exactly once
    assert text.count(snippet) == 1 and snippet != replacement and description
    assert file.startswith("tora/")


def test_the_set_covers_every_module_with_equations():
    files = {m[0] for m in _mutants().MUTANTS.values()}
    assert files == {"tora/plant.py", "tora/observer.py", "tora/laws.py", "tora/metrics.py"}
    assert len(_mutants().MUTANTS) >= 30


def _fake_tree(root: Path) -> Path:
    (root / "tora" / "__pycache__").mkdir(parents=True)
    (root / "tora" / "__init__.py").write_text("def f():\n    return 1 + 1\n")
    (root / "tora" / "__pycache__" / "junk.pyc").write_bytes(b"\0")
    (root / "tests").mkdir()
    (root / "tests" / "test_f.py").write_text(
        "import tora\n\n\ndef test_f():\n    assert tora.f() == 2\n"
    )
    (root / "pyproject.toml").write_text("[tool.pytest.ini_options]\naddopts = ['-ra']\n")
    (root / "README.md").write_text("fake\n")
    (root / "docs").mkdir()
    (root / "docs" / "x.md").write_text("doc\n")
    (root / "other.txt").write_text("not copied\n")
    return root


def test_copy_and_apply_touch_only_the_copy(tmp_path):
    mm = _mutants()
    src = _fake_tree(tmp_path / "src")
    dst = mm.copy_tree(src, tmp_path / "dst")
    assert sorted(p.relative_to(dst).as_posix() for p in dst.rglob("*") if p.is_file()) == [
        "README.md", "docs/x.md", "pyproject.toml", "tests/test_f.py", "tora/__init__.py",
    ]  # fmt: skip
    mm.apply_mutant(dst, ("tora/__init__.py", "1 + 1", "1 - 1", "plus to minus"))
    assert "1 - 1" in (dst / "tora" / "__init__.py").read_text()
    assert "1 + 1" in (src / "tora" / "__init__.py").read_text()
    with pytest.raises(mm.MutantError, match="occurs 0 times"):
        mm.apply_mutant(dst, ("tora/__init__.py", "1 + 1", "2", "gone"))
    (dst / "tora" / "__init__.py").write_text("a = 1\nb = 1\n")
    with pytest.raises(mm.MutantError, match="occurs 2 times"):
        mm.apply_mutant(dst, ("tora/__init__.py", "= 1", "= 2", "twice"))
    with pytest.raises(mm.MutantError, match="working tree"):
        mm.apply_mutant(_ROOT, next(iter(mm.MUTANTS.values())))


def test_a_mutant_is_killed_on_the_copys_own_package(tmp_path):
    """End to end on a fake tree whose package is also called ``tora``: the editable
    install of the real one must not be imported."""
    mm = _mutants()
    src = _fake_tree(tmp_path / "src")
    files = ("tests/test_f.py", "tests/test_missing.py")
    kill = ("tora/__init__.py", "1 + 1", "1 - 1", "plus to minus")
    killed = mm.run_mutant("m", kill, src, tmp_path / "a", tmp_path / "cache", files, 60)
    assert (killed.status, killed.by) == ("killed", "tests/test_f.py::test_f"), killed.log
    keep = ("tora/__init__.py", "1 + 1", "2 * 1", "same value")
    survived = mm.run_mutant("m", keep, src, tmp_path / "b", tmp_path / "cache", files, 60)
    assert survived.status == "survived" and not survived.killed, survived.log
    base = mm.run_mutant(None, None, src, tmp_path / "c", tmp_path / "cache", files, 60)
    assert base.status == "survived", base.log
    assert "1 + 1" in (src / "tora" / "__init__.py").read_text()


def test_outcomes():
    mm = _mutants()
    out = "F\n=== short test summary info ===\nFAILED tests/test_a.py::test_b[x-1] - Assert\n"
    assert mm.first_failure(out) == "tests/test_a.py::test_b[x-1]"
    assert mm.classify("m", 1, out, 1.0).status == "killed"
    assert mm.classify("m", None, "", 1.0).status == "timeout"
    assert mm.classify("m", None, "", 1.0).killed
    assert mm.classify("m", -11, "", 1.0).status == "crashed"
    assert mm.classify("m", 0, "", 1.0).status == "survived"
    assert mm.classify("m", 5, "", 1.0).status == "error"
    assert mm.classify("m", 99, "", 1.0).status == "error"


def test_list_and_unknown_names(capsys):
    mm = _mutants()
    assert mm.main(["--list", "--only", "b1-sign"]) == 0
    assert "b1-sign" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        mm.main(["--only", "no-such-mutant"])
