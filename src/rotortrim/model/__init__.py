"""Compiled model kernels. They are decorated with :func:`rotortrim._jit.njit`, so importing this package
imports no numba: numba is loaded, and its cache pointed at the folder keyed by the kernel sources
(:mod:`rotortrim._numba_cache`), when a kernel is first needed."""
