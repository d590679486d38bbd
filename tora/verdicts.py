"""The verdict words of the claims, the one rule that combines checks into a verdict, and
the claims file (``claims.toml``) they are read from."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

__all__ = ["CLAIMS_FILE", "NOT", "PARTLY", "REPRODUCED", "VERDICTS", "load_claims", "verdict_of"]

CLAIMS_FILE = Path(__file__).with_name("claims.toml")
REPRODUCED = "reproduced"
PARTLY = "partly reproduced"
NOT = "not reproduced"
VERDICTS = (REPRODUCED, PARTLY, NOT)


def verdict_of(n_ok: int, n: int) -> str:
    """All ``n`` checks hold: reproduced; some: partly reproduced; none: not reproduced."""
    if n <= 0:
        raise ValueError("a verdict needs at least one check")
    return REPRODUCED if n_ok == n else (PARTLY if n_ok > 0 else NOT)


def load_claims(path: Path = CLAIMS_FILE) -> tuple[list[dict[str, Any]], dict[str, dict]]:
    """The claims (in file order) and the metric tolerances of ``claims.toml``."""
    data = tomllib.loads(Path(path).read_text())
    claims = data["claim"]
    for c in claims:
        if c["expected"] not in VERDICTS:
            raise ValueError(f"claims.toml {c['id']}: expected {c['expected']!r} not in {VERDICTS}")
    return claims, data["tolerances"]
