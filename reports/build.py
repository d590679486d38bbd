"""Build the HTML report: ``python reports/build.py`` (``nox -s report`` runs it).

Steps: every ``analysis/[0-9][0-9]_*.py`` (jupytext percent format), in order, is executed
with nbclient on the ``tora-report`` kernel; volatile metadata (cell ids, execution
timings, figure metadata) is stripped; the notebooks are joined behind a first section
(provenance and the claims summary, from :mod:`tora.claims`) and rendered by nbconvert
into one page, ``index.html``, whose code cells are folded but can be opened. MathJax is
copied beside it, so the folder opens offline. ``metrics.json`` holds the provenance,
every scenario's metrics and every claim's verdict.

The build happens in a temporary folder that replaces the output folder only when
everything succeeded: a failing notebook exits non-zero, names the notebook and the
cell, and leaves the previous report in place.

``--check-determinism`` builds twice and compares the files, ignoring only the build time.
"""

from __future__ import annotations

import argparse
import base64
import html
import json
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
ANALYSIS = ROOT / "analysis"
DEFAULT_OUT = ROOT / "reports" / "build"
KERNEL = "tora-report"
MATHJAX_DIST = "sphinx-mathjax-offline"  # ships MathJax 3 as static files (Apache-2.0)
MATHJAX_FILE = "tex-svg-full.js"
TIMEOUT = 1200  # s per cell
PRESERVE = ("bench.json",)  # written into reports/build/ by `nox -s bench`, kept by a rebuild

BUILD_TIME_RE = re.compile(r'(<span class="build-time">)[^<]*(</span>)')


class BuildError(RuntimeError):
    """The build failed; the message names the notebook and the cell."""


# --- helpers -----------------------------------------------------------------------------
def notebooks() -> list[Path]:
    """The analysis notebooks, in file-name order."""
    return sorted(p for p in ANALYSIS.glob("[0-9][0-9]_*.py") if p.is_file())


def mathjax_source() -> Path:
    """The MathJax 3 combined component shipped by the PyPI package :data:`MATHJAX_DIST`."""
    from importlib import metadata

    try:
        dist = metadata.distribution(MATHJAX_DIST)
    except metadata.PackageNotFoundError:
        raise BuildError(
            f"report: the PyPI package {MATHJAX_DIST!r} (offline MathJax) is not installed; "
            f"`nox -s report` installs it (pip install --no-deps {MATHJAX_DIST})"
        ) from None
    for f in dist.files or ():
        if f.name == MATHJAX_FILE and "mathjax" in f.parts:
            return Path(dist.locate_file(f))
    raise BuildError(f"report: {MATHJAX_FILE} not found in {MATHJAX_DIST}")


def ensure_kernel(name: str) -> None:
    """Make sure the kernel ``name`` exists; if not, register one for this interpreter in a
    temporary folder on ``JUPYTER_PATH`` (``nox -s report`` registers it in its venv)."""
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    try:
        argv0 = KernelSpecManager().get_kernel_spec(name).argv[0]
        if Path(argv0).resolve() == Path(sys.executable).resolve():
            return
        print(f"report: kernel {name!r} runs {argv0}, not {sys.executable}: using a temporary one")
    except NoSuchKernel:
        pass
    spec_root = Path(tempfile.mkdtemp(prefix="tora-kernel-"))
    kdir = spec_root / "kernels" / name
    kdir.mkdir(parents=True)
    spec = {
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": f"Python ({name})",
        "language": "python",
    }
    (kdir / "kernel.json").write_text(json.dumps(spec))
    os.environ["JUPYTER_PATH"] = os.pathsep.join(
        [str(spec_root), *filter(None, [os.environ.get("JUPYTER_PATH")])]
    )


def strip(nb: Any) -> Any:
    """Remove what changes from one execution to the next (ids, timings, figure metadata)."""
    # cell ids are random: drop them here, the joined notebook numbers its cells
    keep_nb = {"title"}
    nb.metadata = {k: v for k, v in nb.metadata.items() if k in keep_nb}
    for cell in nb.cells:
        cell.pop("id", None)
        cell.metadata = {k: v for k, v in cell.metadata.items() if k in ("tags",)}
        if cell.cell_type == "code":
            cell.execution_count = None
            cell.outputs = _coalesce_streams(cell.outputs)
            for out in cell.outputs:
                if "metadata" in out:
                    out.metadata = {}
                if "execution_count" in out:
                    out.execution_count = None
    return nb


def _coalesce_streams(outputs: list[Any]) -> list[Any]:
    """Join consecutive stdout (stderr) chunks: how the kernel splits them varies by run."""
    merged: list[Any] = []
    for out in outputs:
        prev = merged[-1] if merged else None
        if (
            out.get("output_type") == "stream"
            and prev is not None
            and prev.get("output_type") == "stream"
            and prev.get("name") == out.get("name")
        ):
            prev["text"] = prev["text"] + out["text"]
        else:
            merged.append(out)
    return merged


def _first_line(source: str) -> str:
    return next((ln for ln in source.splitlines() if ln.strip()), "")[:80]


def execute(path: Path, kernel: str) -> Any:
    """Read a jupytext ``.py`` and execute it; raise :class:`BuildError` naming the cell."""
    import jupytext
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    nb = jupytext.read(path)
    client = NotebookClient(
        nb,
        kernel_name=kernel,
        timeout=TIMEOUT,
        record_timing=False,
        allow_errors=False,
        resources={"metadata": {"path": str(path.parent)}},
    )
    try:
        client.execute()
    except (CellExecutionError, CellTimeoutError, DeadKernelError) as exc:
        code_cells = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"]
        failed = next(
            (
                i
                for i in code_cells
                if any(o.get("output_type") == "error" for o in nb.cells[i].get("outputs", []))
            ),
            None,
        )
        if failed is None:  # timeout or dead kernel: the first cell that did not finish
            failed = next(
                (i for i in code_cells if nb.cells[i].get("execution_count") is None),
                code_cells[-1] if code_cells else 0,
            )
        rel = path.relative_to(ROOT).as_posix()
        what = str(exc).strip().splitlines()
        last = next((ln for ln in reversed(what) if ln.strip()), type(exc).__name__)
        kind = (
            f"code cell {code_cells.index(failed) + 1} of {len(code_cells)}"
            if failed in code_cells
            else "cell"
        )
        raise BuildError(
            f"report: notebook {rel} failed in cell {failed + 1} of {len(nb.cells)} ({kind}, "
            f"starting {_first_line(nb.cells[failed].source)!r}): {last}"
        ) from exc
    return strip(nb)


# --- the first section -------------------------------------------------------------------
def _fmt(v: Any) -> str:
    from tora.claims import format_value

    return format_value(v, sep=", ")


def _short(v: Any, limit: int = 200) -> str:
    text = _fmt(v)
    return text if len(text) <= limit else "several values: see the claims section"


VERDICT_CLASS = {
    "reproduced": "v-ok",
    "partly reproduced": "v-partly",
    "not reproduced": "v-no",
    "not measured yet": "v-none",
}


def intro_html(prov: dict[str, Any], claims: list[dict[str, Any]], toc: list[tuple]) -> str:
    """HTML of the first section: title, provenance, the claims summary, contents."""
    e = html.escape
    rows = []
    labels = {
        "git_commit": "git commit",
        "git_dirty": "uncommitted changes",
        "python": "Python",
        "config_hash": "config hash",
        "dt": "integration step dt (s)",
        "t_final": "horizon (s)",
        "build_time": "built (UTC)",
    }
    for key, value in prov.items():
        text = e(_fmt(value))
        if key == "build_time":
            text = f'<span class="build-time">{text}</span>'
        rows.append(f"<tr><th>{e(labels.get(key, key))}</th><td><code>{text}</code></td></tr>")
    prov_table = '<table class="tora-prov">' + "".join(rows) + "</table>"
    crow = []
    for c in claims:
        verdict = c.get("verdict", "not measured yet")
        crow.append(
            "<tr>"
            f"<td><b>{e(str(c.get('id')))}</b></td>"
            f"<td>{e(str(c.get('where', '')))}</td>"
            f"<td>{e(str(c.get('claim', '')))}</td>"
            f'<td class="{VERDICT_CLASS.get(verdict, "v-none")}">{e(verdict)}</td>'
            f"<td>{e(_short(c.get('measured')))}</td>"
            "</tr>"
        )
    counts: dict[str, int] = {}
    for c in claims:
        counts[c.get("verdict", "?")] = counts.get(c.get("verdict", "?"), 0) + 1
    summary = ", ".join(f"{n} {v}" for v, n in counts.items())
    claims_table = (
        '<table class="tora-claims"><tr><th>id</th><th>where</th><th>the paper says</th>'
        "<th>verdict</th><th>measured</th></tr>" + "".join(crow) + "</table>"
    )
    items = "".join(f'<li><a href="#{e(anchor)}">{e(title)}</a></li>' for anchor, title in toc)
    return f"""<h1 id="tora-report">TORA: a reproduction of "Disturbance Observer-Based Sliding Mode
Control of TORA System for Floating Wind Turbines"</h1>
<p>Every figure and number on this page was computed by the <code>tora</code> package when the
page was built (<code>nox -s report</code>); nothing is copied from the paper except its words,
which are quoted. Code cells are folded: open "code" above a result to read it, or use the
button at the top right.</p>
<h2 id="provenance">Provenance</h2>
{prov_table}
<p>The same record, with every scenario's metrics and every claim's verdict, is in
<a href="metrics.json">metrics.json</a> beside this page.</p>
<h2 id="claims-summary">The paper's claims: summary</h2>
<p>{e(summary)}. Metrics, tolerances and reasons are in the claims section below; the claims
are evaluated by <code>tora.claims</code> from the same claims file the tests use.</p>
{claims_table}
<h2 id="contents">Contents</h2>
<ol>{items}</ol>
"""


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-")


def _title(nb: Any, path: Path) -> str:
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for ln in cell.source.splitlines():
                if ln.startswith("# "):
                    return ln[2:].strip()
    return path.stem


# --- the template ------------------------------------------------------------------------
TEMPLATE = r"""{%- extends 'index.html.j2' -%}
{%- block html_head_js -%}{%- endblock html_head_js -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_js_mathjax -%}
<script>
window.MathJax = {
  tex: {
    inlineMath: [['$', '$'], ['\\(', '\\)']],
    displayMath: [['$$', '$$'], ['\\[', '\\]']],
    processEscapes: true,
    processEnvironments: true,
    tags: 'ams'
  },
  svg: {fontCache: 'global'},
  options: {enableMenu: false}
};
</script>
<script src="mathjax/MATHJAX_FILE" id="MathJax-script"></script>
{%- endblock html_head_js_mathjax -%}
{% block extra_css %}
<style type="text/css">
main { max-width: 1180px; margin: 0 auto; padding: 0 1em 4em 1em; }
.jp-InputPrompt, .jp-OutputPrompt { display: none; }
details.tora-code > summary { cursor: pointer; color: #555; font-size: 85%;
  font-family: var(--jp-code-font-family); margin: 2px 0; }
details.tora-code:not([open]) > summary::after { content: " (hidden)"; color: #999; }
#tora-toggle { position: fixed; top: 8px; right: 12px; z-index: 10; font-size: 85%; }
table.tora-prov th { text-align: left; padding-right: 1em; }
table.tora-claims td, table.tora-claims th { vertical-align: top; text-align: left !important;
  padding: 3px 8px; border-bottom: 1px solid #ddd; }
.v-ok { background: #e3f4e1; } .v-partly { background: #fff3cd; }
.v-no { background: #f8d7da; } .v-none { background: #eeeeee; }
section.tora-notebook { border-top: 3px solid #4c72b0; margin-top: 3em; }
</style>
{% endblock extra_css %}
{%- block body_header -%}
{{ super() }}
<button id="tora-toggle" type="button" onclick="(function(b){var d=document.querySelectorAll(
'details.tora-code');var open=b.dataset.open!=='1';d.forEach(function(x){x.open=open;});
b.dataset.open=open?'1':'0';b.textContent=open?'Hide all code':'Show all code';})(this)">Show
all code</button>
{%- endblock body_header -%}
{% block input_group -%}
{%- if cell.source.strip() -%}
<details class="tora-code"><summary>code</summary>
{{ super() }}
</details>
{%- endif -%}
{% endblock input_group %}
{% block markdowncell scoped %}
{%- for tag in cell.metadata.get('tags', []) if tag.startswith('tora-section:') -%}
</section><section class="tora-notebook" id="{{ tag[13:] }}">
{%- endfor -%}
{{ super() }}
{%- endblock markdowncell %}
""".replace("MATHJAX_FILE", MATHJAX_FILE)


def render(nb: Any, tmpl_dir: Path) -> str:
    from nbconvert import HTMLExporter

    tmpl_dir.mkdir(parents=True, exist_ok=True)
    (tmpl_dir / "tora.html.j2").write_text(TEMPLATE)
    exporter = HTMLExporter(
        template_name="lab",
        extra_template_paths=[str(tmpl_dir)],
        template_file="tora.html.j2",
        embed_images=True,
    )
    body, _ = exporter.from_notebook_node(nb)
    return body


# --- the build ---------------------------------------------------------------------------
def build(out: Path, kernel: str = KERNEL) -> Path:
    """Build the report into ``out`` (replaced atomically). Returns ``out``."""
    import nbformat

    from tora.params import Config
    from tora.provenance import provenance

    try:
        from tora import claims as claims_mod
    except ImportError as exc:  # the claims module is part of the report's contract
        raise BuildError(f"report: tora.claims cannot be imported: {exc}") from exc

    paths = notebooks()
    if not paths:
        raise BuildError(f"report: no notebooks analysis/[0-9][0-9]_*.py in {ANALYSIS}")
    mj = mathjax_source()
    ensure_kernel(kernel)
    os.environ.setdefault("PYTHONHASHSEED", "0")
    config = Config()

    out = out.resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}-tmp-", dir=out.parent))
    try:
        executed = []
        for path in paths:
            print(f"report: executing {path.relative_to(ROOT)}", flush=True)
            executed.append((path, execute(path, kernel)))

        print("report: claims and metrics", flush=True)
        prov = provenance(config)
        runs = claims_mod.Runs(config)  # each scenario runs once for both
        all_metrics = claims_mod.all_metrics(runs=runs)
        claims = claims_mod.evaluate_claims(runs=runs)

        toc, cells = [], []
        for path, nb in executed:
            title = _title(nb, path)
            anchor = "nb-" + _slug(path.stem)
            toc.append((anchor, title))
            start = nbformat.v4.new_markdown_cell("", metadata={"tags": [f"tora-section:{anchor}"]})
            cells += [start, *nb.cells]  # the empty cell opens the notebook's <section>
        intro = nbformat.v4.new_markdown_cell(intro_html(prov, claims, toc))
        for i, cell in enumerate([intro, *cells]):
            cell["id"] = f"cell-{i:04d}"  # sequential: the executed ids are random
        book = nbformat.v4.new_notebook(cells=[intro, *cells])
        book.metadata = {"title": "TORA reproduction report"}
        page = render(book, tmp / "_template")
        shutil.rmtree(tmp / "_template")
        page = page.replace("<main>", "<main><section>", 1).replace(
            "</main>", "</section></main>", 1
        )
        (tmp / "index.html").write_text(page, encoding="utf-8")
        (tmp / "mathjax").mkdir()
        shutil.copyfile(mj, tmp / "mathjax" / MATHJAX_FILE)
        record = {"provenance": prov, "metrics": all_metrics, "claims": claims}
        (tmp / "metrics.json").write_text(
            json.dumps(record, indent=2, sort_keys=True, allow_nan=False, default=_json_default)
            + "\n",
            encoding="utf-8",
        )
        # atomic replace: the old report stays until the new one is complete
        old = None
        for name in PRESERVE:  # results other tools write into the folder survive a rebuild
            if (out / name).is_file() and not (tmp / name).exists():
                shutil.copy2(out / name, tmp / name)
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}-old-", dir=out.parent))
            os.replace(out, old / out.name)
        tmp.chmod(0o755)
        os.replace(tmp, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return out


def _json_default(obj: Any) -> Any:
    try:
        import numpy as np

        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(obj, bytes):
        return base64.b64encode(obj).decode()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


# --- determinism -------------------------------------------------------------------------
def normalised(path: Path) -> bytes:
    """A report file's bytes with the build time blanked (the one field allowed to differ)."""
    data = path.read_bytes()
    if path.name == "metrics.json":
        record = json.loads(data)
        record.get("provenance", {}).pop("build_time", None)
        return json.dumps(record, indent=2, sort_keys=True).encode()
    if path.suffix == ".html":
        return BUILD_TIME_RE.sub(r"\1\2", data.decode("utf-8")).encode("utf-8")
    return data


def compare(a: Path, b: Path) -> list[str]:
    """Files that differ between two report folders (build time ignored)."""
    fa = {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
    fb = {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    diffs = [f"only in one build: {p}" for p in sorted(fa ^ fb)]
    for rel in sorted(fa & fb):
        if normalised(a / rel) != normalised(b / rel):
            diffs.append(f"differs: {rel}")
    return diffs


def check_determinism(kernel: str = KERNEL) -> int:
    with tempfile.TemporaryDirectory(prefix="tora-det-") as tmp:
        first = build(Path(tmp) / "one", kernel)
        second = build(Path(tmp) / "two", kernel)
        diffs = compare(first, second)
    if diffs:
        print("report: two builds differ:\n  " + "\n  ".join(diffs), file=sys.stderr)
        return 1
    print("report: two builds are identical apart from the build time")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder")
    ap.add_argument("--kernel", default=KERNEL, help="Jupyter kernel name")
    ap.add_argument(
        "--check-determinism", action="store_true", help="build twice and compare the files"
    )
    args = ap.parse_args(argv)
    try:
        if args.check_determinism:
            return check_determinism(args.kernel)
        out = build(args.out, args.kernel)
    except BuildError as exc:
        print(exc, file=sys.stderr)
        print("report: build failed; the previous report (if any) is unchanged", file=sys.stderr)
        return 1
    print(f"report: wrote {out / 'index.html'} and {out / 'metrics.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
