"""numba settings shared by every compiled function.

numba's on-disk cache is keyed by the file of the *entry* function only, so an edit to
a helper it inlines (a control law, the plant) would leave a stale binary in the cache.
We therefore point numba at a cache folder named after a hash of the sources the
compiled code is made of (:data:`COMPILED_MODULES`): any edit to them gives a fresh
folder, and an unchanged install reuses its binaries across processes.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_SRC = Path(__file__).resolve().parent


# Modules whose code is compiled into the simulator, or fixes its index layout (params:
# the order of its fields is the parameter vector's). Add a module here when it gains
# compiled code.
COMPILED_MODULES = ("jit", "layout", "params", "plant", "observer", "laws", "sim")


def _source_hash() -> str:
    h = hashlib.sha256(numba.__version__.encode())
    for name in COMPILED_MODULES:
        path = _SRC / f"{name}.py"
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _cache_root() -> Path:
    base = os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("XDG_CACHE_HOME")
    root = Path(base) if base else Path.home() / ".cache"
    return root / "tora-numba" / _source_hash()


CACHE_DIR = _cache_root()
numba.config.CACHE_DIR = str(CACHE_DIR)

# Inlined helpers: compiled into their callers, never cached on their own.
njit = numba.njit(cache=False, fastmath=False, error_model="numpy")


def njit_cached(**kwargs):
    """Decorator for entry points, cached on disk under :data:`CACHE_DIR`."""
    return numba.njit(cache=True, error_model="numpy", **kwargs)
