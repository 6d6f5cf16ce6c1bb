"""numba's ``njit`` and ``prange``, with numba imported only when a kernel is first needed.

``import numba`` costs about 0.3 s of CPU and loading the first cached kernel another 0.3 s (numba loads
its typing and lowering registries then). A process that runs only the kernels compiled ahead of time
(:mod:`rotortrim.sim.aot`: a single trim from the command line) needs neither, so every kernel of
``model/`` and ``sim/`` is decorated with :func:`njit` from this module instead of numba's:

1. ``njit(**options)`` (numba's options, passed on unchanged) records the Python function and returns a
   :class:`Kernel` that stands for it; nothing of numba is imported.
2. The first use of any kernel that needs numba (a call from Python, or a public attribute of numba's
   dispatcher other than ``py_func``, ``signatures`` for one) calls :func:`load`: it imports numba, points numba's cache at the folder keyed
   by the kernel sources (:func:`rotortrim._numba_cache.configure`, which must run before any cached
   dispatcher is made), makes every recorded function a numba dispatcher, in the order they were
   decorated, and puts each dispatcher, and ``numba.prange`` for :data:`prange`, in place of its stand-in
   in every ``rotortrim`` module loaded. Kernels that call kernels therefore compile against numba's
   dispatchers, exactly as if numba's own ``njit`` had decorated them.
3. A kernel decorated after :func:`load` is numba's dispatcher at once.
4. A stand-in that survives elsewhere (a name imported into a module outside the package) forwards calls to
   its dispatcher and types as it in other numba code (``_numba_type_``).

This module imports only :mod:`rotortrim._numba_cache` (when it loads numba): every layer may use it.
"""

from __future__ import annotations

import os
import sys
import threading
from typing import Any

__all__ = ["Kernel", "njit", "prange", "load", "loaded", "set_threads", "threads"]

_lock = threading.RLock()
_kernels: list[Kernel] = []
_numba: Any = None  # the numba module once loaded
_threads_wanted: int | None = None  # set_threads() before numba is loaded


class _PRange:
    """Stand-in for ``numba.prange`` until :func:`load`: ``range`` when a kernel's Python source runs."""

    def __call__(self, *args):
        return range(*args)

    def __repr__(self) -> str:
        return "rotortrim._jit.prange"


#: ``numba.prange`` once numba is loaded; ``range`` in pure Python before.
prange = _PRANGE = _PRange()


class Kernel:
    """A compiled kernel before numba is loaded: the Python function, numba's options, and (after
    :func:`load`) numba's dispatcher, to which it forwards calls and attributes."""

    def __init__(self, py_func, options: dict):
        self.py_func = py_func
        self.options = options
        self._dispatcher = None
        self.__name__ = py_func.__name__
        self.__qualname__ = py_func.__qualname__
        self.__module__ = py_func.__module__
        self.__doc__ = py_func.__doc__
        self.__wrapped__ = py_func

    @property
    def dispatcher(self):
        """numba's dispatcher of this kernel (loads numba on first use)."""
        if self._dispatcher is None:
            load()
        return self._dispatcher

    def __call__(self, *args, **kwargs):
        return self.dispatcher(*args, **kwargs)

    def __getattr__(self, name: str):
        # only numba's public dispatcher attributes (signatures, overloads, inspect_types ...): a probe for a
        # private or special name (pytest's, pickle's, copy's) must not load numba
        if name.startswith("_"):
            raise AttributeError(f"{self!r} has no attribute {name!r}")
        return getattr(self.dispatcher, name)

    @property
    def _numba_type_(self):  # numba's typeof of a dispatcher
        return self.dispatcher._numba_type_

    def __reduce__(self):  # pickled by reference, as numba pickles its dispatchers' functions
        return (_by_name, (self.__module__, self.__qualname__))

    def __repr__(self) -> str:
        state = "loaded" if self._dispatcher is not None else "numba not loaded"
        return f"<rotortrim kernel {self.__module__}.{self.__qualname__} ({state})>"


def _by_name(module: str, qualname: str):
    __import__(module)
    obj = sys.modules[module]
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


def njit(*args, **options):
    """``numba.njit`` without importing numba until a kernel is needed (see the module's rules).

    Use as numba's: ``@njit`` or ``@njit(cache=True, ...)``."""
    if args and callable(args[0]) and len(args) == 1 and not options:
        return njit()(args[0])
    if args:
        raise TypeError("rotortrim._jit.njit takes keyword options only (numba's explicit signatures are "
                        "not used by rotortrim's kernels)")

    def decorate(func):
        with _lock:
            if _numba is not None:
                return _numba.njit(**options)(func)
            k = Kernel(func, dict(options))
            _kernels.append(k)
            return k

    return decorate


def loaded() -> bool:
    """Whether numba has been loaded for the kernels (:func:`load` has run)."""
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


def load():
    """Import numba and make every kernel numba's dispatcher (rule 2); returns the numba module. Idempotent
    and thread-safe."""
    global _numba
    if _numba is not None:
        return _numba
    with _lock:
        if _numba is not None:
            return _numba
        from rotortrim import _numba_cache

        _numba_cache.configure()  # before any cached dispatcher is made
        import numba

        for k in _kernels:
            k._dispatcher = numba.njit(**k.options)(k.py_func)
        replace = {id(k): k._dispatcher for k in _kernels}
        stand_in = _PRANGE  # this module's own `prange` is replaced too, during the loop
        for name, module in list(sys.modules.items()):
            if not (name == "rotortrim" or name.startswith("rotortrim.")) or module is None:
                continue
            namespace = vars(module)
            for key, value in list(namespace.items()):
                if isinstance(value, Kernel):
                    namespace[key] = replace[id(value)]
                elif value is stand_in:
                    namespace[key] = numba.prange
        _numba = numba
        if _threads_wanted is not None:
            numba.set_num_threads(min(_threads_wanted, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]  # numba sets its config names at run time
        return numba
