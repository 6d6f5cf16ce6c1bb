"""Compiled model kernels (numba). Importing this package first points numba's cache at the folder keyed
by the kernel sources (:mod:`rotortrim._numba_cache`)."""

from rotortrim import _numba_cache

_numba_cache.configure()
