"""Mutation testing of the model equations (issue 12): ``nox -s mutants``.

Each mutant is one edit, a sign or a coefficient, in one surface, law, observer,
differentiator, plant term or metric. For each mutant the script copies the repository
(``tora/``, ``tests/``, ``pyproject.toml``, ``README.md``, ``docs/``) into a temporary
folder, applies the edit to the copy (``/work/main`` itself is never written) and runs the
fast tests of the equations on the copy's own package, stopping at the first failure. A
mutant is *killed* when that run fails; a mutant the tests pass with has *survived*, which
means no test depends on that sign or coefficient. The script prints a table, the score
``killed/total`` and exits non-zero if any mutant survived.

A mutant is ``(file, snippet, replacement, description)`` under a name (:data:`MUTANTS`);
the snippet must occur exactly once in its file, so a refactor that moves or rewrites it
is reported (status ``invalid``, exit code 2) rather than silently skipped.

Outcomes
--------
``killed``
    pytest failed; the table names the first failing test (or collection error).
``timeout``
    the run did not finish within ``--timeout`` seconds (default: three times the
    unmutated run's time, at least 600 s: a surviving mutant runs every test, like the
    baseline, and two workers share the cores). Counted as killed (the mutation
    testing convention: a mutant that makes the suite hang is detected), but listed
    separately in the summary, since a hang can also be a slow machine.
``crashed``
    the interpreter died on a signal (e.g. a segfault in compiled code): killed.
``survived``
    pytest passed.
``error`` / ``invalid``
    the machinery failed (the copy's package could not be imported from the copy, pytest
    found no tests, ...) or the snippet is not unique: neither killed nor survived; exit
    code 2.

The tree is copied once at the start (a snapshot: edits made to the working tree during the
run do not reach it); the baseline and every mutant are copies of that snapshot. Before
the mutants, the unmutated copy is run once (skip with ``--no-baseline``): if the
tests fail without a mutation, every mutant would look killed, so the script stops.

Isolation: the tests run with ``cwd`` and ``PYTHONPATH`` set to the copy, with
setuptools' editable finder (an editable install of the working tree may be in the venv)
removed from ``sys.meta_path``, and the child checks that ``tora`` resolves inside the
copy before running pytest. The compiled-kernel cache (``TORA_CACHE_DIR``) is one folder
shared by all runs: its entries are keyed by a hash of the compiled modules' sources, so
each mutant of a compiled module compiles its own kernels, and mutants of
``tora/metrics.py`` (not compiled) reuse the baseline's.

Usage::

    python benchmarks/mutants.py              # all mutants, 2 workers
    python benchmarks/mutants.py --list       # the mutants and whether their snippet is valid
    python benchmarks/mutants.py --only b1-sign levant-sqrt --jobs 1
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# what the copy holds; a missing entry is skipped
COPY_ITEMS = ("tora", "tests", "pyproject.toml", "README.md", "docs")
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc", ".pytest_cache")

# the fast tests of the equations, in this order (a missing file is skipped)
TEST_FILES = (
    "tests/test_plant.py",
    "tests/test_observer.py",
    "tests/test_laws.py",
    "tests/test_equations.py",
    "tests/test_metrics.py",
    "tests/test_registry.py",
    "tests/test_sampling.py",
    "tests/test_model.py",
    "tests/test_linear.py",
    "tests/test_baselines.py",
    "tests/test_claims.py",
)
PYTEST_ARGS = ("-x", "-q", "-p", "no:cacheprovider", "-m", "not slow")
TIMEOUT = 600.0  # s per mutant, at least; the default is 3 x the baseline's time
BASE_TIMEOUT = 3600.0

# fmt: off
# name: (file, snippet (exactly once in the file), replacement, description)
MUTANTS: dict[str, tuple[str, str, str, str]] = {
    # --- plant, eq. (2): f1, b1, f2, b2 -------------------------------------------------
    "f1-spring-sign": (
        "tora/plant.py", "f1 = j * (mel * sn * x4 * x4 - kx * x1) / den",
        "f1 = j * (mel * sn * x4 * x4 + kx * x1) / den", "f1: spring force -k_x x1 -> +k_x x1"),
    "f1-centrifugal-factor": (
        "tora/plant.py", "f1 = j * (mel * sn * x4 * x4",
        "f1 = j * (2.0 * mel * sn * x4 * x4", "f1: centrifugal term m_e l sin x3 x4^2 doubled"),
    "b1-sign": (
        "tora/plant.py", "b1 = -mel * c / den", "b1 = mel * c / den",
        "b1: -m_e l cos x3 / den -> +"),
    "f2-sign": (
        "tora/plant.py", "f2 = mel * c * (kx * x1", "f2 = -mel * c * (kx * x1",
        "f2: sign of m_e l cos x3 (k_x x1 - ...)"),
    "b2-factor": (
        "tora/plant.py", "b2 = (mx + me) / den", "b2 = mx / den",
        "b2: (M_x + m_e) / den -> M_x / den"),
    "den-coupling-sign": (
        "tora/plant.py", "den = (mx + me) * j - (mel * c) ** 2",
        "den = (mx + me) * j + (mel * c) ** 2", "den: (M+m) J - (m l cos)^2 -> + (m l cos)^2"),
    # --- plant, eqs. (3)/(4): the disturbance and input channels ------------------------
    "rhs-wx-sign": (
        "tora/plant.py", "return x2 + w_x, f1", "return x2 - w_x, f1",
        "plant_rhs: x1' = x2 + w_x -> x2 - w_x"),
    "rhs-wtheta-sign": (
        "tora/plant.py", "x4 + w_theta, f2 + b2 * u_rotor", "x4 - w_theta, f2 + b2 * u_rotor",
        "plant_rhs: x3' = x4 + w_theta -> x4 - w_theta"),
    "rhs-urotor-channel": (
        "tora/plant.py", "f2 + b2 * u_rotor", "f2 + b2 * u_cart",
        "plant_rhs: the rotor equation driven by u_cart (two-input plant)"),
    # --- plant, eq. (1): mass matrix and energy ------------------------------------------
    "mass-offdiag-sign": (
        "tora/plant.py", "[mel * math.cos(x3), plant.m_e * plant.l**2 + plant.I]",
        "[-mel * math.cos(x3), plant.m_e * plant.l**2 + plant.I]",
        "mass_matrix: sign of the lower coupling entry m_e l cos x3"),
    "energy-cross-factor": (
        "tora/plant.py", "+ 2 * mel * np.cos(x3) * x2 * x4", "+ mel * np.cos(x3) * x2 * x4",
        "energy: kinetic cross term 2 m_e l cos x3 x2 x4 halved"),
    # --- observer (29)/(30) ---------------------------------------------------------------
    "est-K-sign": (
        "tora/observer.py", "return p[o + 6] * (X[s] + p[o + 4] * y)",
        "return p[o + 6] * (X[s] - p[o + 4] * y)", "exo_observer_estimate: xi0 = z1 - k y"),
    "est-C2-coefficient": (
        "tora/observer.py", "+ p[o + 7] * (X[s + 1] + p[o + 5] * y)",
        "+ p[o + 6] * (X[s + 1] + p[o + 5] * y)", "exo_observer_estimate: C2 = 0 read as C1 = 1"),
    "obs-xi0-K-sign": (
        "tora/observer.py", "xi0 = X[s] + p[o + 4] * y", "xi0 = X[s] - p[o + 4] * y",
        "exo_observer_rhs: xi_hat0 = z1 - k y"),
    "obs-A-sign": (
        "tora/observer.py", "dX[s + 1] = p[o + 2] * xi0", "dX[s + 1] = -p[o + 2] * xi0",
        "exo_observer_rhs: A21 = -omega -> +omega"),
    "obs-injection-sign": (
        "tora/observer.py", "dX[s] = p[o] * xi0 + p[o + 1] * xi1 - p[o + 4] * (w_hat + v)",
        "dX[s] = p[o] * xi0 + p[o + 1] * xi1 + p[o + 4] * (w_hat + v)",
        "exo_observer_rhs: z1' = ... - K1 (w_hat + v) -> + K1 (...)"),
    "obs-velocity-sign": (
        "tora/observer.py", "- p[o + 5] * (w_hat + v)", "- p[o + 5] * (w_hat - v)",
        "exo_observer_rhs: z2' nominal velocity v -> -v"),
    # --- Levant's differentiator (10)/(23) -----------------------------------------------
    "levant-g0-sign": (
        "tora/observer.py", "return -g0 * math.sqrt", "return g0 * math.sqrt",
        "levant_rhs: root gain -g0 -> +g0"),
    "levant-g1-sign": (
        "tora/observer.py", "+ d1, -g1 * sg", "+ d1, g1 * sg", "levant_rhs: sign gain -g1 -> +g1"),
    "levant-sqrt": (
        "tora/observer.py", "math.sqrt(abs(e)) * sg", "abs(e) * sg",
        "levant_rhs: |e|^(1/2) -> |e| (linear correction)"),
    # --- surfaces (5)/(21) and I, J under (26) --------------------------------------------
    "surface-ca": (
        "tora/laws.py", "return ca * pos + cb * xt", "return 2.0 * ca * pos + cb * xt",
        "surface: c1/c4 doubled"),
    "surface-cb-sign": (
        "tora/laws.py", "ca * pos + cb * xt + cc * int_pos", "ca * pos - cb * xt + cc * int_pos",
        "surface: +c2/c5 (vel + w_hat) -> -"),
    "surface-cc-sign": (
        "tora/laws.py", "cc * int_pos", "-cc * int_pos", "surface: +c3/c6 int(pos) -> -"),
    "surface-power-sign": (
        "tora/laws.py", "+ pow_odd(xt, s, t) / gamma", "- pow_odd(xt, s, t) / gamma",
        "surface: + x~^(s/t) / gamma -> -"),
    "surface-gamma": (
        "tora/laws.py", "pow_odd(xt, s, t) / gamma", "pow_odd(xt, s, t) / (2.0 * gamma)",
        "surface: gamma doubled"),
    "terms-I-sign": (
        "tora/laws.py", "return ca * xt + cc * pos", "return ca * xt - cc * pos",
        "surface_terms: I = ca x~ + cc pos -> ca x~ - cc pos"),
    "terms-J-sign": (
        "tora/laws.py", "cb + s / (t * gamma)", "cb - s / (t * gamma)",
        "surface_terms: J = cb + eta x~^(s/t-1) -> cb - eta ..."),
    # --- the input guard and the laws (11)/(22), (27), (31) -------------------------------
    "guard-sign": (
        "tora/laws.py", "\n    u = -num / den", "\n    u = num / den", "guarded_input: u = -num/den -> +"),
    "guard-clip": (
        "tora/laws.py", "return max(-u_max, min(u_max, u)), OK",
        "return max(-2.0 * u_max, min(2.0 * u_max, u)), OK",
        "guarded_input: torque limit doubled"),
    "subsystem-G-sign": (
        "tora/laws.py", "+ xi + G * sw, b", "+ xi - G * sw, b",
        "law_subsystem: + G sgn(sigma) -> -"),
    "subsystem-xi-sign": (
        "tora/laws.py", "guarded_input(f + I / J + xi", "guarded_input(f + I / J - xi",
        "law_subsystem: + xi (derivative estimate) -> -"),
    "single-Ith-sign": (
        "tora/laws.py", "num = Ix + Ith", "num = Ix - Ith", "law_single: numerator + Ith -> -"),
    "single-f2-sign": (
        "tora/laws.py", "+ Jx * f1 + Jth * f2", "+ Jx * f1 - Jth * f2",
        "law_single: numerator + Jth f2 -> -"),
    "single-xi-sign": (
        "tora/laws.py", "+ Jx * xix + Jth * xith", "- Jx * xix + Jth * xith",
        "law_single: numerator + Jx xi_x -> -"),
    "single-reaching-sign": (
        "tora/laws.py", "+ Jth * xith + reaching", "+ Jth * xith - reaching",
        "law_single: numerator + reaching -> -"),
    "single-den-sign": (
        "tora/laws.py", "Jx * b1 + Jth * b2", "Jx * b1 - Jth * b2",
        "law_single: denominator Jx b1 + Jth b2 -> Jx b1 - Jth b2"),
    "st-GT1-sign": (
        "tora/laws.py", "reaching = p[D_GT1] * math.sqrt", "reaching = -p[D_GT1] * math.sqrt",
        "supertwisting: + G_T1 |s|^(1/2) sgn -> -"),
    "st-sqrt": (
        "tora/laws.py", "math.sqrt(abs(s_T))", "abs(s_T)",
        "supertwisting: |sigma_T|^(1/2) -> |sigma_T|"),
    "st-GT2-sign": (
        "tora/laws.py", "return -G_T2 * switch", "return G_T2 * switch",
        "supertwist_rhs: E' = -G_T2 sgn -> +G_T2 sgn"),
    # --- baselines ---------------------------------------------------------------------------
    "lqr-sign": (
        "tora/laws.py", "u -= p[L_K + i] * y[C_X1 + i]", "u += p[L_K + i] * y[C_X1 + i]",
        "lqr_input: u = -K x -> +K x"),
    "smc-sx-sign": (
        "tora/laws.py", "s_x = p[M_LX] * y[C_X1] + y[C_X2]", "s_x = p[M_LX] * y[C_X1] - y[C_X2]",
        "smc_surfaces: s_x = lambda_x x1 + x2 -> - x2"),
    "smc-drift-f1-sign": (
        "tora/laws.py", "drift = a * (p[M_LX] * y[C_X2] + f1)",
        "drift = a * (p[M_LX] * y[C_X2] - f1)", "smc_nominal: drift alpha (... + f1) -> - f1"),
    "ismc-k-sign": (
        "tora/laws.py", "return S + int_s, k * S", "return S + int_s, -k * S",
        "ismc_surface: int_s' = k S -> -k S"),
    "smc-G-sign": (
        "tora/laws.py", "+ k * S + G * switch(s_switch, phi)", "+ k * S - G * switch(s_switch, phi)",
        "smc_law: + G sgn(s) -> -"),
    # --- metrics -----------------------------------------------------------------------------
    "settling-band": (
        "tora/metrics.py", "band = frac * s[0] if band", "band = 2.5 * frac * s[0] if band",
        "settling_time: 2 % band -> 5 %"),
    "residual-window": (
        "tora/metrics.py", "t >= t[-1] - window - 1e-12", "t >= t[-1] - 0.5 * window - 1e-12",
        "residual: window halved"),
    "chattering-abs": (
        "tora/metrics.py", "np.sum(np.abs(np.diff(ss)))", "np.abs(np.sum(np.diff(ss)))",
        "chattering: total variation -> |net change|"),
    "rms-sqrt": (
        "tora/metrics.py", "np.sqrt(np.mean(np.square(s)))", "np.mean(np.square(s))",
        "rms: root of the mean square dropped"),
}
# fmt: on


class MutantError(Exception):
    """A mutant's snippet does not occur exactly once in its file."""


@dataclass
class Outcome:
    name: str
    status: str  # killed, timeout, crashed, survived, error, invalid
    by: str  # the first failing test, or a note
    seconds: float
    log: str = ""

    @property
    def killed(self) -> bool:
        return self.status in ("killed", "timeout", "crashed")


# --- the machinery ---------------------------------------------------------------------------
def copy_tree(src: Path, dst: Path, items=COPY_ITEMS) -> Path:
    """Copy ``items`` of the repository ``src`` into ``dst`` (created), without caches."""
    dst.mkdir(parents=True, exist_ok=True)
    for item in items:
        path = src / item
        if path.is_dir():
            shutil.copytree(path, dst / item, ignore=IGNORE)
        elif path.is_file():
            shutil.copy2(path, dst / item)
    return dst


def check_snippet(root: Path, mutant: tuple[str, str, str, str]) -> str:
    """The text of the mutant's file under ``root``; raises :class:`MutantError` unless the
    snippet occurs exactly once and differs from its replacement."""
    file, snippet, replacement, _ = mutant
    path = root / file
    if not path.is_file():
        raise MutantError(f"{file}: no such file")
    if snippet == replacement:
        raise MutantError(f"{file}: the replacement is the snippet")
    text = path.read_text()
    n = text.count(snippet)
    if n != 1:
        raise MutantError(f"{file}: snippet {snippet!r} occurs {n} times (must be once)")
    return text


def apply_mutant(root: Path, mutant: tuple[str, str, str, str]) -> None:
    """Apply the mutant's edit to the tree ``root`` (a copy: never the working tree)."""
    if root.resolve() == ROOT:
        raise MutantError("refusing to mutate the working tree itself")
    text = check_snippet(root, mutant)
    (root / mutant[0]).write_text(text.replace(mutant[1], mutant[2], 1))


def test_files(root: Path, files=TEST_FILES) -> list[str]:
    """The test files of :data:`TEST_FILES` that exist under ``root``."""
    return [f for f in files if (root / f).is_file()]


_FAILED = re.compile(r"^(?:FAILED|ERROR) (\S+)", re.MULTILINE)


def first_failure(output: str) -> str:
    """The first failing test id in pytest's ``-ra`` summary (``FAILED``/``ERROR`` lines)."""
    m = _FAILED.search(output)
    if m:
        return m.group(1)
    if "error" in output.lower() and "collect" in output.lower():
        return "(collection error)"
    return "(no test id in the output)"


def _child_code(copy: Path, args: list[str]) -> str:
    """``python -c`` program: drop the editable finder, check ``tora`` is the copy's, pytest."""
    return "\n".join(
        [
            "import importlib.util, sys",
            "sys.meta_path = [f for f in sys.meta_path",
            "                 if 'editable' not in getattr(f, '__module__', '') + repr(f)]",
            "spec = importlib.util.find_spec('tora')",
            f"root = {str(copy)!r}",
            "if spec is None or not str(spec.origin).startswith(root + '/'):",
            "    print('mutants: tora is not imported from the copy:', spec and spec.origin)",
            "    sys.exit(99)",
            "import pytest",
            f"sys.exit(pytest.main({args!r}))",
        ]
    )


_NOT_THE_COPY = 99


def run_tests(copy: Path, cache: Path, files: list[str], timeout: float) -> tuple[int | None, str]:
    """Run pytest on ``files`` of the tree ``copy`` with its own package.

    Returns ``(returncode, output)``; ``returncode`` is ``None`` on a timeout.
    """
    env = dict(os.environ, PYTHONPATH=str(copy), TORA_CACHE_DIR=str(cache))
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env.pop("NUMBA_CACHE_DIR", None)
    args = [*PYTEST_ARGS, *files]
    proc = subprocess.Popen(
        [sys.executable, "-c", _child_code(copy, args)], cwd=copy, env=env,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
    )  # fmt: skip
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the child's own session: only what it started
        out, _ = proc.communicate()
        return None, out


def classify(name: str, rc: int | None, output: str, seconds: float) -> Outcome:
    """The outcome of a run from pytest's return code and output."""
    if rc is None:
        return Outcome(name, "timeout", "(no result in time)", seconds, output)
    if rc == 0:
        return Outcome(name, "survived", "-", seconds, output)
    if rc < 0:
        return Outcome(name, "crashed", f"(signal {-rc})", seconds, output)
    if rc == _NOT_THE_COPY:
        return Outcome(name, "error", "tora not imported from the copy", seconds, output)
    if rc in (1, 2):  # tests failed / interrupted (a collection error is 2)
        return Outcome(name, "killed", first_failure(output), seconds, output)
    return Outcome(name, "error", f"pytest exit code {rc}", seconds, output)


def run_mutant(
    name: str | None,
    mutant: tuple[str, str, str, str] | None,
    source: Path,
    work: Path,
    cache: Path,
    files=TEST_FILES,
    timeout: float = TIMEOUT,
) -> Outcome:
    """Copy ``source`` into ``work``, apply ``mutant`` (``None``: the baseline), run the tests."""
    label = name or "(baseline)"
    t0 = time.perf_counter()
    copy = copy_tree(source, work)
    try:
        if mutant is not None:
            apply_mutant(copy, mutant)
    except MutantError as exc:
        return Outcome(label, "invalid", str(exc), 0.0)
    present = test_files(copy, files)
    if not present:
        return Outcome(label, "error", "no test file found", 0.0)
    rc, out = run_tests(copy, cache, present, timeout)
    outcome = classify(label, rc, out, time.perf_counter() - t0)
    shutil.rmtree(copy, ignore_errors=True)
    return outcome


# --- the command line ----------------------------------------------------------------------
def _table(outcomes: list[Outcome]) -> str:
    rows = [("mutant", "description", "result", "by", "time")]
    for o in outcomes:
        desc = MUTANTS[o.name][3] if o.name in MUTANTS else ""
        rows.append((o.name, desc, o.status, o.by, f"{o.seconds:.0f} s"))
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _list(names: list[str]) -> int:
    bad = 0
    for name in names:
        file, _, _, desc = MUTANTS[name]
        try:
            check_snippet(ROOT, MUTANTS[name])
            state = "ok"
        except MutantError as exc:
            state, bad = f"INVALID: {exc}", bad + 1
        print(f"{name:24} {file:18} {desc}  [{state}]")
    print(f"{len(names)} mutants, {bad} invalid; tests: {' '.join(test_files(ROOT))}")
    return 2 if bad else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutants")
    ap.add_argument("--jobs", type=int, default=2, help="parallel workers (default 2)")
    ap.add_argument(
        "--timeout", type=float, default=None,
        help=f"seconds per mutant (default: 3 x the baseline's time, at least {TIMEOUT:.0f})",
    )  # fmt: skip
    ap.add_argument("--no-baseline", action="store_true", help="skip the unmutated run")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = ap.parse_args(argv)

    names = list(MUTANTS)
    if args.only:
        unknown = [n for n in args.only if n not in MUTANTS]
        if unknown:
            ap.error(f"unknown mutant(s): {', '.join(unknown)} (see --list)")
        names = list(dict.fromkeys(args.only))
    if args.list:
        return _list(names)

    tmp = Path(tempfile.mkdtemp(prefix="tora-mutants-"))
    cache = tmp / "cache"
    t_start = time.perf_counter()
    # one snapshot of the tree: the baseline and every mutant start from the same sources,
    # even if the working tree is edited during the run
    source = copy_tree(ROOT, tmp / "source")
    timeout = args.timeout or TIMEOUT
    print(f"mutants: {len(names)}, jobs {args.jobs}, in {tmp}")
    print(f"tests: {' '.join(test_files(source))}", flush=True)
    try:
        if not args.no_baseline:
            base = run_mutant(
                None, None, source, tmp / "baseline", cache, timeout=args.timeout or BASE_TIMEOUT
            )
            print(f"baseline: {base.status} ({base.seconds:.0f} s)", flush=True)
            if base.status != "survived":  # the unmutated tree must pass
                print(base.log[-4000:])
                print("mutants: the unmutated copy does not pass its tests; stopping")
                return 2
            timeout = args.timeout or max(TIMEOUT, 3.0 * base.seconds)
        print(f"timeout per mutant: {timeout:.0f} s", flush=True)
        lock = threading.Lock()
        done = []

        def work(name: str) -> Outcome:
            o = run_mutant(name, MUTANTS[name], source, tmp / name, cache, timeout=timeout)
            with lock:
                done.append(o)
                print(f"[{len(done)}/{len(names)}] {name}: {o.status} {o.by} ({o.seconds:.0f} s)",
                      flush=True)  # fmt: skip
            return o

        with ThreadPoolExecutor(max(1, args.jobs)) as pool:
            outcomes = list(pool.map(work, names))
    finally:
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)

    print()
    print(_table(outcomes))
    killed = [o for o in outcomes if o.killed]
    survived = [o for o in outcomes if o.status == "survived"]
    broken = [o for o in outcomes if o.status in ("error", "invalid")]
    hung = [o for o in outcomes if o.status == "timeout"]
    print()
    print(f"score: {len(killed)}/{len(outcomes)} killed"
          f" ({len(hung)} by timeout), {len(survived)} survived, {len(broken)} errors;"
          f" {time.perf_counter() - t_start:.0f} s")  # fmt: skip
    for o in hung:
        print(f"timeout (counted as killed): {o.name}")
    for o in survived:
        print(f"SURVIVED: {o.name}: {MUTANTS[o.name][3]}")
    for o in broken:
        print(f"ERROR: {o.name}: {o.by}\n{o.log[-2000:]}")
    if broken:
        return 2
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
