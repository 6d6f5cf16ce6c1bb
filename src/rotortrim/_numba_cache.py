"""Point numba's on-disk cache at a folder keyed by the hash of every compiled source file.

numba checks only the timestamp of the file that defines a cached function, not of the functions it calls
in other modules, so an edit to ``model/rotor.py`` would leave a stale ``aircraft_rhs`` in the cache.
Keying the cache folder by the content of all kernel sources makes every edit start a fresh cache.
Runs when rotortrim is imported, before any kernel is defined (numba reads the folder when a cached function
is decorated, so this works even when numba itself was imported first). A user's own ``NUMBA_CACHE_DIR`` is
respected.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

_KERNEL_DIRS = ("model", "sim")  # every compiled kernel and the packed-array layout they read


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    files = [p for d in _KERNEL_DIRS for p in sorted((root / d).glob("*.py"))]
    for p in files:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "rotortrim" / "numba"
    target = base / h.hexdigest()[:16]
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return  # read-only home: numba falls back to its own default
    os.environ["NUMBA_CACHE_DIR"] = str(target)
    if "numba" in sys.modules:  # numba read the environment at its own import: tell its config directly
        from numba.core import config

        config.CACHE_DIR = str(target)
