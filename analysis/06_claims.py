# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The paper's claims and the provenance
#
# Each claim P1-P9 of `docs/readings.md` in measurable form: the paper's words, the metric,
# the measured value, the verdict and its reason. Everything below is read from
# `tora/claims.toml` and computed by `tora.claims.evaluate_claims`, the same code the tests
# assert on; nothing is typed here.

# %%
import html

from IPython.display import HTML, Markdown, display

import tora
from tora.claims import evaluate_claims, format_value
from tora.provenance import provenance

cfg = tora.Config()
claims = evaluate_claims(cfg)


fmt = format_value


COLOURS = {
    "reproduced": "#e3f4e1",
    "partly reproduced": "#fff3cd",
    "not reproduced": "#f8d7da",
    "not measured yet": "#eeeeee",
}


def esc(value):
    return html.escape(str(value))


def measured_html(value):
    """The measured value; a claim measured in parts lists each part with its verdict."""
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        items = "".join(
            f"<li><b>{esc(v.get('claim', ''))}</b> {esc(v.get('text', ''))}: "
            f'<span style="background:{COLOURS.get(v.get("verdict"), "#fff")}">'
            f"{esc(v.get('verdict', ''))}</span>. {esc(v.get('metric', ''))}. "
            f"Measured: {esc(fmt(v.get('measured')))}. {esc(v.get('reason', ''))}</li>"
            for v in value
        )
        return f"<ul>{items}</ul>"
    return esc(fmt(value))


head = ("claim", "the paper's words", "our metric", "measured", "verdict", "reason")
rows = []
for c in claims:
    metric = (
        f"{esc(c['metric'])}; comparison {esc(c['comparison'])}"
        f"{'' if c['paper_value'] is None else ', paper value ' + esc(fmt(c['paper_value']))}; "
        f"tolerance {esc(fmt(c['tolerance']))} ({esc(c['tolerance_reason'])}); "
        f"scenarios: {esc(', '.join(c['scenarios']))}"
    )
    cells = (
        f"<b>{esc(c['id'])}</b><br>{esc(c['where'])}<br><small>{esc(c['source'])}</small>",
        f"&ldquo;{esc(c.get('paper_words') or c['claim'])}&rdquo;",
        metric,
        measured_html(c["measured"]),
        f'<span style="background:{COLOURS.get(c["verdict"], "#fff")}">{esc(c["verdict"])}</span>',
        esc(c["reason"]),
    )
    rows.append(
        "<tr>"
        + "".join(f'<td style="vertical-align:top;text-align:left">{x}</td>' for x in cells)
        + "</tr>"
    )
display(
    HTML(
        '<table class="tora-claims" style="table-layout:fixed;width:100%">'
        + "".join(f'<col style="width:{w}%">' for w in (8, 17, 20, 28, 9, 18))
        + "<tr>"
        + "".join(f'<th style="text-align:left">{h}</th>' for h in head)
        + "</tr>"
        + "".join(rows)
        + "</table>"
    )
)

# %%
counts = {}
for c in claims:
    counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
display(Markdown("Verdicts: " + ", ".join(f"**{n}** {v}" for v, n in counts.items()) + "."))

# %% [markdown]
# ## Provenance
#
# The code, libraries, configuration and step these results come from (also in
# `metrics.json`, with every scenario's metrics and every claim's verdict).

# %%
prov = provenance(cfg)
prov.pop("build_time")  # the page's build time is in the first section
display(
    Markdown(
        "| item | value |\n|---|---|\n" + "\n".join(f"| {k} | `{v}` |" for k, v in prov.items())
    )
)
