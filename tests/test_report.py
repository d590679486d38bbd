"""The built report (``nox -s report``) opened in headless Chromium, with the network off.

Skipped when no report has been built or Chromium is missing, except in CI (``CI=true``),
where ``.ci/run`` installs Chromium and builds the report first, so a missing one fails.
The determinism check (two builds, identical files) is ``nox -s report_determinism``;
:func:`test_compare_ignores_only_the_build_time` tests its comparison here.
"""

from __future__ import annotations

import base64
import importlib.util
import itertools
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BUILD = Path(os.environ.get("TORA_REPORT_DIR", ROOT / "reports" / "build"))  # folder to check
INDEX = BUILD / "index.html"
SCREENSHOT = BUILD / "screenshot.png"
IN_CI = os.environ.get("CI", "").lower() == "true"
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--hide-scrollbars",
)


def _need(ok: bool, why: str) -> None:
    if not ok:
        if IN_CI:
            pytest.fail(f"{why} (CI builds the report and installs Chromium: .ci/run)")
        pytest.skip(why)


def _build_module():
    spec = importlib.util.spec_from_file_location("tora_report_build", ROOT / "reports/build.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class Chromium:
    """A headless Chromium driven over the DevTools protocol (one page target)."""

    def __init__(self, exe: str):
        import websocket

        self.profile = tempfile.mkdtemp(prefix="tora-chromium-")
        self.proc = subprocess.Popen(
            [exe, *CHROMIUM_FLAGS, f"--user-data-dir={self.profile}",
             "--remote-debugging-port=0", "--window-size=1280,900", "about:blank"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )  # fmt: skip
        port_file = Path(self.profile) / "DevToolsActivePort"
        deadline = time.monotonic() + 60
        while not (port_file.exists() and port_file.read_text().count("\n") >= 1):
            if time.monotonic() > deadline or self.proc.poll() is not None:
                self.close()
                raise RuntimeError("Chromium did not start its DevTools endpoint")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        targets = self._json(f"http://127.0.0.1:{port}/json/list")
        page = next(t for t in targets if t["type"] == "page")
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=120)
        self.ids = itertools.count(1)
        self.events: list[dict] = []

    @staticmethod
    def _json(url: str):
        from urllib.request import urlopen

        deadline = time.monotonic() + 30
        while True:
            try:
                with urlopen(url, timeout=5) as r:
                    return json.loads(r.read())
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)

    def send(self, method: str, **params):
        """Send a command and return its result; events that arrive meanwhile are kept."""
        msg_id = next(self.ids)
        self.ws.send(json.dumps({"id": msg_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == msg_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def evaluate(self, expression: str):
        res = self.send(
            "Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True
        )
        if "exceptionDetails" in res:
            raise RuntimeError(f"page script failed: {res['exceptionDetails']}")
        return res["result"].get("value")

    def wait_event(self, method: str, timeout: float = 120):
        deadline = time.monotonic() + timeout
        while not any(e.get("method") == method for e in self.events):
            if time.monotonic() > deadline:
                raise TimeoutError(method)
            self.events.append(json.loads(self.ws.recv()))

    def close(self) -> None:
        if getattr(self, "ws", None) is not None:
            self.ws.close()
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def page():
    """The report's index page loaded offline; yields ``(browser, checks)``."""
    _need(INDEX.exists(), f"no report at {INDEX}: build it with `nox -s report`")
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    _need(exe is not None, "Chromium not installed (apt-get install chromium)")
    pytest.importorskip("websocket", reason="websocket-client is in the [report] extra")
    browser = Chromium(exe)
    try:
        for domain in ("Page", "Runtime", "Log", "Network"):
            browser.send(f"{domain}.enable")
        browser.send(
            "Network.emulateNetworkConditions",
            offline=True,
            latency=0,
            downloadThroughput=0,
            uploadThroughput=0,
        )
        browser.send("Page.navigate", url=INDEX.as_uri())
        browser.wait_event("Page.loadEventFired")
        checks = browser.evaluate(
            """(async () => {
              await MathJax.startup.promise;
              const imgs = Array.from(document.images);
              const decoded = await Promise.all(imgs.map(i => i.decode().then(
                () => ({ok: i.naturalWidth > 0 && i.naturalHeight > 0, src: i.src.slice(0, 30)}),
                e => ({ok: false, src: i.src.slice(0, 30), error: String(e)}))));
              return {
                images: decoded,
                math: document.querySelectorAll('mjx-container').length,
                math_svg: document.querySelectorAll('mjx-container svg').length,
                math_errors: document.querySelectorAll('mjx-merror, [data-mjx-error]').length,
                text: document.body.innerText,
                details: document.querySelectorAll('details.tora-code').length,
                open_details: document.querySelectorAll('details.tora-code[open]').length,
                gifs: imgs.filter(i => i.src.startsWith('data:image/gif')).length,
                broken_links: Array.from(document.querySelectorAll('a[href^="#"]'))
                  .map(a => a.getAttribute('href').slice(1))
                  .filter(id => id && !document.getElementById(id) &&
                                !document.getElementById(decodeURIComponent(id))),
              };
            })()"""
        )
        shot = browser.send("Page.captureScreenshot", format="png")
        SCREENSHOT.write_bytes(base64.b64decode(shot["data"]))
        yield browser, checks
    finally:
        browser.close()


@pytest.mark.browser
def test_every_image_decodes(page):
    _, checks = page
    assert checks["images"], "no images on the page"
    bad = [i for i in checks["images"] if not i["ok"]]
    assert not bad, f"images that do not decode: {bad}"


@pytest.mark.browser
def test_equations_render(page):
    _, checks = page
    assert checks["math"] > 0, "MathJax rendered no equation"
    assert checks["math_svg"] == checks["math"]
    assert checks["math_errors"] == 0


@pytest.mark.browser
def test_no_console_errors_and_no_network(page):
    browser, _ = page
    errors = []
    requests = []
    for e in browser.events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.exceptionThrown":
            errors.append(p["exceptionDetails"].get("text"))
        elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            errors.append(str(p.get("args")))
        elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
            errors.append(p["entry"].get("text"))
        elif m == "Network.requestWillBeSent":
            requests.append(p["request"]["url"])
    assert not errors, f"console errors: {errors}"
    remote = [u for u in requests if not u.startswith(("file:", "data:"))]
    assert not remote, f"network fetches at view time: {remote}"


@pytest.mark.browser
def test_page_shows_everything(page):
    _, checks = page
    text = checks["text"]
    for needle in (
        "Provenance",
        "git commit",
        "config hash",
        "Fig. 1.",
        "Fig. 2.",
        "Fig. 3. A stable TORA system",
        *(f"({k}) " for k in "abcdef"),
        "Animation",
        *(f"P{i}" for i in range(1, 10)),
        "Separate laws (reading 4)",
        "Differentiator (reading 1)",
        "Powers (reading 3)",
        "Reading 6",
        "Reading 7",
    ):
        assert needle in text, f"{needle!r} not on the page"
    assert checks["gifs"] >= 1, "the animation is missing"
    assert not checks["broken_links"], f"links to missing anchors: {checks['broken_links']}"
    assert checks["details"] > 0 and checks["open_details"] == 0, "code must be folded"
    assert SCREENSHOT.stat().st_size > 10_000


@pytest.mark.browser
def test_code_is_hidden_but_can_be_revealed(page):
    browser, checks = page
    assert checks["details"] > 0
    hidden = browser.evaluate(
        "document.querySelector('details.tora-code .jp-InputArea').checkVisibility() ? 1 : 0"
    )
    assert hidden == 0, "code is visible before it is asked for"
    shown = browser.evaluate(
        """(() => { document.getElementById('tora-toggle').click();
          const d = Array.from(document.querySelectorAll('details.tora-code'));
          const ok = d.every(x => x.open) &&
            d[0].querySelector('.jp-InputArea').checkVisibility();
          document.getElementById('tora-toggle').click();
          return ok && d.every(x => !x.open); })()"""
    )
    assert shown, "the 'Show all code' button does not open and close the code cells"


@pytest.mark.browser
def test_metrics_json_is_complete():
    _need(INDEX.exists(), f"no report at {INDEX}: build it with `nox -s report`")
    record = json.loads((BUILD / "metrics.json").read_text())
    prov = record["provenance"]
    for key in ("git_commit", "git_dirty", "python", "numpy", "scipy", "control",
                "matplotlib", "numba", "config_hash", "dt", "build_time"):  # fmt: skip
        assert key in prov
    import tora

    assert set(record["metrics"]) == set(tora.SCENARIOS)
    assert [c["id"] for c in record["claims"]] == [f"P{i}" for i in range(1, 10)]
    assert all(c["verdict"] for c in record["claims"])


def test_compare_ignores_only_the_build_time(tmp_path):
    """The determinism check's comparison: build time ignored, any other change reported."""
    build = _build_module()
    a, b = tmp_path / "a", tmp_path / "b"
    for d, when in ((a, "2020-01-01T00:00:00Z"), (b, "2030-06-01T12:00:00Z")):
        d.mkdir()
        (d / "index.html").write_text(f'<p>x <span class="build-time">{when}</span></p>')
        (d / "metrics.json").write_text(json.dumps({"provenance": {"build_time": when, "a": 1}}))
    assert build.compare(a, b) == []
    (b / "metrics.json").write_text(json.dumps({"provenance": {"build_time": "z", "a": 2}}))
    (b / "extra.png").write_bytes(b"\x89PNG")
    assert build.compare(a, b) == ["only in one build: extra.png", "differs: metrics.json"]


def test_failing_notebook_fails_the_build_and_keeps_the_report(tmp_path, monkeypatch):
    """A failing cell: non-zero exit, a message naming notebook and cell, old report kept."""
    pytest.importorskip("nbclient")
    build = _build_module()
    nbdir = tmp_path / "analysis"
    nbdir.mkdir()
    (nbdir / "01_ok.py").write_text("# %% [markdown]\n# # ok\n\n# %%\nx = 1\n")
    (nbdir / "02_bad.py").write_text("# %%\ny = 2\n\n# %%\nraise ValueError('boom')\n")
    out = tmp_path / "build"
    out.mkdir()
    (out / "index.html").write_text("previous")
    monkeypatch.delenv("JUPYTER_PATH", raising=False)  # restored after: ensure_kernel sets it
    monkeypatch.setattr(build, "ANALYSIS", nbdir)
    monkeypatch.setattr(build, "ROOT", tmp_path)
    monkeypatch.setattr(build, "mathjax_source", lambda: tmp_path / "none.js")
    with pytest.raises(build.BuildError) as err:
        build.build(out)
    msg = str(err.value)
    assert "analysis/02_bad.py" in msg and "cell 2" in msg and "boom" in msg
    assert (out / "index.html").read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".build")] == []


def test_main_exit_status(tmp_path, monkeypatch):
    build = _build_module()

    def fail(out, kernel):
        raise build.BuildError("report: notebook analysis/x.py failed in cell 3")

    monkeypatch.setattr(build, "build", fail)
    assert build.main(["--out", str(tmp_path)]) == 1


# --- the drawings (tora.figures), without a browser ------------------------------------------
@pytest.fixture()
def mpl():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


def test_draw_tora_puts_the_proof_mass_at_l_from_the_axis(mpl, paper):
    import math

    from tora import figures

    _fig, ax = mpl.subplots()
    x1, theta = 0.03, 0.7
    figures.draw_tora(ax, x1, theta, paper.plant)
    arm = next(ln for ln in ax.lines if ln.get_linewidth() == 2)
    (xa, xb), (ya, yb) = arm.get_xdata(), arm.get_ydata()
    assert (xa, ya) == (x1, 0.0)
    assert math.hypot(xb - xa, yb - ya) == pytest.approx(paper.plant.l)
    assert xb == pytest.approx(x1 + paper.plant.l * math.sin(theta))


def test_fig3_has_the_papers_six_panels(mpl):
    import tora
    from tora import figures

    sep = tora.run_scenario("dosmc-separate", t_final=1.0)
    single = tora.run_scenario("dosmc-single", t_final=1.0)
    fig = figures.fig3(sep, single)
    titles = [ax.get_title() for ax in fig.axes]
    assert [t[:3] for t in titles] == [f"({k})" for k in "abcdef"]
    assert all(figures.FIG3_PANELS[t[1]] in t for t in titles)


def test_animation_bytes_are_deterministic(mpl):
    import tora
    from tora import figures

    res = tora.run_scenario("dosmc-single", t_final=0.5)
    a = figures.animation_gif(res, n_frames=4, dpi=30)
    b = figures.animation_gif(res, n_frames=4, dpi=30)
    assert a == b and a[:6] in (b"GIF87a", b"GIF89a")
    assert figures.animation_html(a).startswith('<img src="data:image/gif;base64,')


def test_provenance_names_code_libraries_config_and_step(paper):
    from tora.provenance import PACKAGES, provenance

    prov = provenance(paper)
    assert prov["config_hash"] == paper.hash() and prov["dt"] == paper.sim.dt
    assert all(prov[name] for name in (*PACKAGES, "python"))
    assert prov["git_commit"] is None or len(prov["git_commit"]) == 40
    assert prov["build_time"].endswith("Z")
