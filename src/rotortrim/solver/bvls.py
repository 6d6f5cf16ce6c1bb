"""Bounded-variable least squares, the same arithmetic as ``scipy.optimize.lsq_linear(method="bvls")``.

``minimize ||A x - b||`` subject to ``lb <= x <= ub`` by the active-set method of Stark & Parker
(Computational Statistics 10, 1995). This is a line-for-line port of SciPy's implementation
(``scipy/optimize/_lsq/bvls.py`` and the ``bvls`` path of ``lsq_linear``, BSD-3-Clause, Copyright (c)
2001-2002 Enthought, Inc. and 2003-2024 SciPy Developers), so that the solver's ``"box"`` limiter gives
bit-for-bit the results it gave through SciPy while the solver no longer imports ``scipy.optimize``
(a quarter of a second of every ``rotortrim`` process). tests/test_trim_solver.py checks the equality.
"""

from __future__ import annotations

import numpy as np
from numpy.linalg import lstsq

__all__ = ["bvls"]


def _kkt_optimality(g: np.ndarray, on_bound: np.ndarray) -> float:
    """Largest violation of the KKT conditions (gradient ``g`` of the cost, ``on_bound`` -1/0/+1)."""
    g_kkt = g * on_bound
    free_set = on_bound == 0
    g_kkt[free_set] = np.abs(g[free_set])
    return float(np.max(g_kkt))


def bvls(A: np.ndarray, b: np.ndarray, lb: np.ndarray, ub: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """The ``x`` minimising ``||A x - b||`` with ``lb <= x <= ub`` (as ``lsq_linear(A, b, (lb, ub),
    method="bvls", tol=tol).x``).

    Parameters
    ----------
    A : ndarray, shape (m, n)
        The matrix (any consistent units).
    b : ndarray, shape (m,)
        The right-hand side (units of ``A x``).
    lb, ub : ndarray, shape (n,)
        Bounds of ``x`` (units of ``x``), ``lb < ub``.
    tol : float, optional
        Tolerance on the KKT optimality and the relative cost change (dimensionless). Default 1e-10.

    Returns
    -------
    ndarray, shape (n,)
        The bounded least-squares solution.
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    b = np.atleast_1d(np.asarray(b, dtype=float))
    lb = np.asarray(lb, dtype=float)
    ub = np.asarray(ub, dtype=float)
    m, n = A.shape
    x_lsq = lstsq(A, b, rcond=-1)[0]
    if np.all((x_lsq >= lb) & (x_lsq <= ub)):
        return x_lsq

    x = x_lsq.copy()
    on_bound = np.zeros(n)
    mask = x <= lb
    x[mask] = lb[mask]
    on_bound[mask] = -1
    mask = x >= ub
    x[mask] = ub[mask]
    on_bound[mask] = 1
    free_set = on_bound == 0
    active_set = ~free_set
    (free_set,) = np.nonzero(free_set)
    r = A.dot(x) - b
    cost = 0.5 * np.dot(r, r)
    g = A.T.dot(r)
    iteration = 0
    # initialisation: least squares on the free variables until it is feasible
    while free_set.size > 0:
        iteration += 1
        A_free = A[:, free_set]
        b_free = b - A.dot(x * active_set)
        z = lstsq(A_free, b_free, rcond=None)[0]
        lbv = z < lb[free_set]
        ubv = z > ub[free_set]
        v = lbv | ubv
        if np.any(lbv):
            ind = free_set[lbv]
            x[ind] = lb[ind]
            active_set[ind] = True
            on_bound[ind] = -1
        if np.any(ubv):
            ind = free_set[ubv]
            x[ind] = ub[ind]
            active_set[ind] = True
            on_bound[ind] = 1
        ind = free_set[~v]
        x[ind] = z[~v]
        r = A.dot(x) - b
        cost = 0.5 * np.dot(r, r)
        g = A.T.dot(r)
        if np.any(v):
            free_set = free_set[~v]
        else:
            break

    max_iter = n + iteration
    done = False
    optimality = _kkt_optimality(g, on_bound)
    for _ in range(iteration, max_iter):  # loop A
        if optimality < tol:
            done = True
        if done:
            break
        move_to_free = np.argmax(g * on_bound)
        on_bound[move_to_free] = 0
        while True:  # loop B
            free_set = on_bound == 0
            active_set = ~free_set
            (free_set,) = np.nonzero(free_set)
            x_free = x[free_set]
            lb_free = lb[free_set]
            ub_free = ub[free_set]
            A_free = A[:, free_set]
            b_free = b - A.dot(x * active_set)
            z = lstsq(A_free, b_free, rcond=None)[0]
            (lbv,) = np.nonzero(z < lb_free)
            (ubv,) = np.nonzero(z > ub_free)
            v = np.hstack((lbv, ubv))
            if v.size > 0:
                alphas = np.hstack((lb_free[lbv] - x_free[lbv], ub_free[ubv] - x_free[ubv])) / (z[v] - x_free[v])
                i = np.argmin(alphas)
                i_free = v[i]
                alpha = alphas[i]
                x_free *= 1 - alpha
                x_free += alpha * z
                x[free_set] = x_free
                on_bound[free_set[i_free]] = -1 if i < lbv.size else 1
            else:
                x[free_set] = z
                break
        r = A.dot(x) - b
        cost_new = 0.5 * np.dot(r, r)
        if cost - cost_new < tol * cost:
            done = True
        cost = cost_new
        g = A.T.dot(r)
        optimality = _kkt_optimality(g, on_bound)
    return x
