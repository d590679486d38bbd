"""The repository stands alone: no reference to folders outside it, and every reference to
the project's readings of the paper (docs/readings.md) resolves to an anchor there."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
READINGS = ROOT / "docs" / "readings.md"

# Built by concatenation so that this file does not match itself.
FORBIDDEN = ("../" + "shared", "shared" + "/paper", "N" + "OTES.md", "N" + "OTES item")

ANCHOR_RE = re.compile(r"""<a\s+id=["']([^"']+)["']""")
LINK_RE = re.compile(r"docs/readings\.md#([A-Za-z0-9_-]+)")
LOCAL_LINK_RE = re.compile(r"\]\(#([A-Za-z0-9_-]+)\)")
# "reading 4 of docs/readings.md", "readings 7, 8 of docs/readings.md", also when a comment
# wraps the line ("reading 4 of\n# `docs/readings.md`")
READING_REF_RE = re.compile(
    r"\breadings?\s+(\d+(?:\s*(?:,|and|-)\s*\d+)*)\s+of\s+(?:(?:#|//)\s*)?`?docs/readings\.md",
    re.IGNORECASE,
)


def _files() -> list[Path]:
    """Tracked files plus new, not ignored ones (a file about to be committed counts too)."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout.decode()
    return [ROOT / p for p in sorted(set(out.split("\0"))) if p and (ROOT / p).is_file()]


def _text(path: Path) -> str:
    return path.read_bytes().decode("utf-8", errors="replace")


def _anchors() -> set[str]:
    return set(ANCHOR_RE.findall(READINGS.read_text(encoding="utf-8")))


def _numbers(group: str) -> list[int]:
    nums = [int(n) for n in re.findall(r"\d+", group)]
    if "-" in group and len(nums) == 2:  # a range "1-9"
        return list(range(nums[0], nums[1] + 1))
    return nums


def test_no_reference_outside_the_repository():
    hits = []
    for path in _files():
        for n, line in enumerate(_text(path).splitlines(), 1):
            hits += [f"{path.relative_to(ROOT)}:{n}: {s!r}" for s in FORBIDDEN if s in line]
    assert not hits, "references to files outside the repository:\n" + "\n".join(hits)


def test_readings_file_has_its_anchors():
    anchors = _anchors()
    expected = {"contents", "figures", "claims", "readings"}
    expected |= {f"claim-p{i}" for i in range(1, 10)}
    expected |= {f"reading-{i}" for i in range(1, 10)}
    assert not expected - anchors, f"missing anchors: {sorted(expected - anchors)}"


def test_reading_anchors_match_their_numbered_headings():
    """``<a id="reading-N">`` stands right before the heading ``### N. ...``."""
    text = READINGS.read_text(encoding="utf-8")
    pairs = re.findall(r'<a id="reading-(\d+)"></a>\s*\n###\s+(\d+)\.', text)
    n_anchors = len(re.findall(r'id="reading-\d+"', text))
    assert len(pairs) == n_anchors, "every reading anchor must precede its '### N.' heading"
    assert all(a == h for a, h in pairs), f"anchor and heading numbers differ: {pairs}"
    numbers = [int(a) for a, _ in pairs]
    assert numbers == list(range(1, len(numbers) + 1)), f"readings not numbered 1..N: {numbers}"


def test_every_link_to_the_readings_resolves():
    anchors = _anchors()
    bad = []
    for path in _files():
        text = _text(path)
        refs = LINK_RE.findall(text)
        if path == READINGS:
            refs += LOCAL_LINK_RE.findall(text)
        bad += [f"{path.relative_to(ROOT)}: #{a}" for a in refs if a not in anchors]
    assert not bad, "links to missing anchors of docs/readings.md:\n" + "\n".join(bad)


def test_every_numbered_reading_reference_resolves():
    anchors = _anchors()
    seen, bad = 0, []
    for path in _files():
        for m in READING_REF_RE.finditer(_text(path)):
            for n in _numbers(m.group(1)):
                seen += 1
                if f"reading-{n}" not in anchors:
                    bad.append(f"{path.relative_to(ROOT)}: reading {n}")
    assert seen, "no 'reading N of docs/readings.md' reference found: is the pattern stale?"
    missing = "\n".join(bad)
    assert not bad, f"references to readings that docs/readings.md does not have:\n{missing}"
