"""Provenance of a result: which code, which libraries, which parameters, which step."""

from __future__ import annotations

import datetime as dt
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from .params import Config

__all__ = ["PACKAGES", "provenance"]

#: Libraries whose versions are recorded.
PACKAGES = ("numpy", "scipy", "control", "matplotlib", "numba")

_ROOT = Path(__file__).resolve().parent.parent


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", *args], cwd=_ROOT, capture_output=True, text=True, check=True, timeout=30
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def provenance(config: Config | None = None) -> dict[str, Any]:
    """Everything needed to say where a set of results comes from.

    Parameters
    ----------
    config : Config, optional
        The base configuration of the runs (default: the paper's values).

    Returns
    -------
    dict
        ``git_commit`` (``None`` outside a git checkout), ``git_dirty`` (tracked files
        modified; ``None`` outside git), ``python``, one key per :data:`PACKAGES` entry plus
        ``tora``, ``config_hash``, ``dt`` and ``t_final`` (s), and ``build_time`` (UTC, ISO
        8601; ``SOURCE_DATE_EPOCH`` when set, for reproducible builds).
    """
    cfg = config or Config()
    commit = _git("rev-parse", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no") if commit else None
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    now = (
        dt.datetime.fromtimestamp(int(epoch), dt.UTC)
        if epoch
        else dt.datetime.now(dt.UTC).replace(microsecond=0)
    )
    out: dict[str, Any] = {
        "git_commit": commit,
        "git_dirty": None if status is None else bool(status),
        "python": platform.python_version(),
    }
    for name in PACKAGES:
        out[name] = _version(name)
    out["tora"] = _version("tora")
    out["config_hash"] = cfg.hash()
    out["dt"] = cfg.sim.dt
    out["t_final"] = cfg.sim.t_final
    out["build_time"] = now.isoformat().replace("+00:00", "Z")
    return out
