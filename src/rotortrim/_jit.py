"""numba for rotortrim's kernels, and the threads they run on.

``import numba`` costs about 0.3 s of CPU and loading the first cached kernel another 0.3 s. A process that
runs only the kernels compiled ahead of time (a single trim from the command line, :mod:`rotortrim.sim.aot`)
needs neither, so numba is imported only where a kernel is defined. The rules:

1. Importing this module imports no numba: every layer may use it (:func:`set_threads`, :func:`threads`,
   :func:`loaded`).
2. :func:`load` imports numba, points its on-disk cache at the folder keyed by the kernel sources
   (:func:`rotortrim._numba_cache.configure`; numba reads its cache folder when a cached function is
   decorated, so this comes first) and applies the thread count :func:`set_threads` asked for. Idempotent
   and thread-safe; returns the numba module.
3. Every kernel (``model/``'s and ``sim/kernels.py``'s) is decorated with :func:`njit` of this module, which
   is ``load().njit(**options)``: numba's own decorator, so each kernel is numba's dispatcher from the moment
   its module is imported and kernels call kernels as numba's own do. ``prange`` is ``numba.prange``,
   imported from numba. Nothing stands in for a kernel and no module rewrites another module's names.
4. Importing a kernel module therefore imports numba. Python code reaches the kernels through the entry
   points of :mod:`rotortrim.sim.entries`, which import a kernel module only when they run numba's kernel
   (not when the extension compiled ahead of time serves the call), and the constants and Python
   functions other layers read live in modules without kernels (``model/layout.py``,
   ``rotortrim/atmosphere.py``, ``model/momentum.py``, ``model/pack.py``, ``sim/methods.py``).

This module imports only :mod:`rotortrim._numba_cache` (when it loads numba).
"""

from __future__ import annotations

import os
import threading
from typing import Any

__all__ = ["njit", "load", "loaded", "set_threads", "threads"]

_lock = threading.Lock()
_numba: Any = None  # the numba module once loaded
_threads_wanted: int | None = None  # set_threads() before numba is loaded


def load() -> Any:
    """Import numba with its cache in the kernel-keyed folder and the threads asked for (rule 2); returns
    the numba module."""
    global _numba
    if _numba is not None:
        return _numba
    with _lock:
        if _numba is not None:
            return _numba
        from rotortrim import _numba_cache

        _numba_cache.configure()  # before any cached dispatcher is made
        import numba

        if _threads_wanted is not None:
            numba.set_num_threads(min(_threads_wanted, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]  # numba sets its config names at run time
        _numba = numba
        return numba


def njit(**options: Any) -> Any:
    """numba's ``njit(**options)`` after :func:`load` (rule 3): ``@njit(cache=True, error_model="numpy")``
    makes numba's dispatcher, its cache in the kernel-keyed folder."""
    return load().njit(**options)


def loaded() -> bool:
    """Whether numba has been loaded for the kernels (:func:`load` has run: a kernel module was imported)."""
    return _numba is not None


def set_threads(n: int) -> None:
    """Run parallel kernels on ``n`` threads (at most numba's ``NUMBA_NUM_THREADS``): at once if numba is
    loaded, else when it is (so that a process whose kernels never need numba does not load it for this)."""
    global _threads_wanted
    _threads_wanted = max(1, int(n))
    if _numba is not None:
        _numba.set_num_threads(min(_threads_wanted, _numba.config.NUMBA_NUM_THREADS))


def threads() -> int:
    """The threads a parallel kernel of this process runs on (numba's count once loaded; before, the count
    :func:`set_threads` asked for, else ``NUMBA_NUM_THREADS`` or the CPUs this process may use)."""
    if _numba is not None:
        return int(_numba.get_num_threads())
    if _threads_wanted is not None:
        return _threads_wanted
    env = os.environ.get("NUMBA_NUM_THREADS", "").strip()
    if env.isdigit() and int(env) > 0:
        return int(env)
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1
