"""Finite-difference Jacobian strategies and their registry.

A strategy turns the current point ``x`` into a **stencil**: the batch of runs to
evaluate (base point first, then the perturbed points) and a weight matrix that
maps the residuals of those runs to the Jacobian, ``J = (W @ R).T``. The base run is
always row 0, because its residual is the iterate's residual; so one ``evaluate``
call per iteration gives both.

==============  ======================  ===============================================
name            runs (n variables)      column ``j``
==============  ======================  ===============================================
``"forward"``   ``1 + n`` (paper)       ``(r(x + h e_j) - r(x)) / h``
``"central"``   ``1 + 2n``              ``(r(x + h e_j) - r(x - h e_j)) / (2h)``
``"forward2"``  ``1 + 2n``              ``(-3 r(x) + 4 r(x + h e_j) - r(x + 2h e_j)) / (2h)``
==============  ======================  ===============================================

``h`` is :attr:`Variable.perturbation`. One-sided stencils flip the sign of ``h`` for a
variable whose positive side would leave its bounds; the central stencil falls back
to the second-order one-sided formula (same number of runs) for such a variable.

New strategies are added with :func:`register_jacobian`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "JACOBIAN_METHODS",
    "CentralDifference",
    "ForwardDifference",
    "JacobianStrategy",
    "SecondOrderForwardDifference",
    "Stencil",
    "estimate_jacobian",
    "get_jacobian_strategy",
    "register_jacobian",
]


@dataclass
class Stencil:
    """The runs of one finite-difference Jacobian and how to combine them.

    Attributes
    ----------
    X : ndarray, shape (n_runs, n_variables)
        Points to evaluate; row 0 is the base point.
    weights : ndarray, shape (n_variables, n_runs)
        ``J = (weights @ R).T`` for residuals ``R`` of shape ``(n_runs, n_residuals)``.
    steps : ndarray, shape (n_variables,)
        Signed perturbation actually used for each variable.
    """

    X: np.ndarray
    weights: np.ndarray
    steps: np.ndarray

    @property
    def n_runs(self) -> int:
        """Number of runs, base run included."""
        return self.X.shape[0]

    def jacobian(self, R: np.ndarray) -> np.ndarray:
        """Combine the residuals of the stencil's runs into the Jacobian.

        Parameters
        ----------
        R : ndarray, shape (n_runs, n_residuals)
            Residuals of the runs, in the order of :attr:`X`.

        Returns
        -------
        ndarray, shape (n_residuals, n_variables)
        """
        return (self.weights @ np.asarray(R, dtype=float)).T


class JacobianStrategy:
    """Base class of finite-difference Jacobian strategies.

    Subclasses set :attr:`name`, :attr:`runs_per_variable` and :attr:`order` and
    implement :meth:`stencil`.
    """

    #: Registry name.
    name: str = ""
    #: Perturbed runs per variable (the base run comes on top).
    runs_per_variable: int = 1
    #: Order of accuracy in the perturbation.
    order: int = 1

    def n_runs(self, n_variables: int) -> int:
        """Number of runs of one Jacobian, base run included."""
        return 1 + self.runs_per_variable * n_variables

    def stencil(self, x: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> Stencil:
        """Build the stencil about ``x``.

        Parameters
        ----------
        x : ndarray, shape (n,)
            Base point (inside the bounds).
        h : ndarray, shape (n,)
            Positive perturbation per variable.
        lower, upper : ndarray, shape (n,)
            Bounds of the variables.

        Returns
        -------
        Stencil
        """
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


def _one_sided_sign(x, h, lower, upper, reach):
    """+1 where ``x + reach*h`` stays inside the bounds, else -1 if ``x - reach*h`` does."""
    sign = np.ones_like(x)
    out = x + reach * h > upper
    back_ok = x - reach * h >= lower
    sign[out & back_ok] = -1.0
    return sign


class ForwardDifference(JacobianStrategy):
    """First-order one-sided differences: base run plus one run per variable (the paper)."""

    name = "forward"
    runs_per_variable = 1
    order = 1

    def stencil(self, x, h, lower, upper):
        n = x.size
        s = _one_sided_sign(x, h, lower, upper, 1.0) * h
        X = np.repeat(x[None, :], n + 1, axis=0)
        W = np.zeros((n, n + 1))
        for j in range(n):
            X[1 + j, j] += s[j]
            W[j, 0] = -1.0 / s[j]
            W[j, 1 + j] = 1.0 / s[j]
        return Stencil(X, W, s)


class SecondOrderForwardDifference(JacobianStrategy):
    """Second-order one-sided differences, ``(-3 f0 + 4 f1 - f2) / (2h)``: base plus two runs per variable."""

    name = "forward2"
    runs_per_variable = 2
    order = 2

    def stencil(self, x, h, lower, upper):
        n = x.size
        s = _one_sided_sign(x, h, lower, upper, 2.0) * h
        X = np.repeat(x[None, :], 2 * n + 1, axis=0)
        W = np.zeros((n, 2 * n + 1))
        for j in range(n):
            i1, i2 = 1 + 2 * j, 2 + 2 * j
            X[i1, j] += s[j]
            X[i2, j] += 2.0 * s[j]
            W[j, 0] = -3.0 / (2.0 * s[j])
            W[j, i1] = 4.0 / (2.0 * s[j])
            W[j, i2] = -1.0 / (2.0 * s[j])
        return Stencil(X, W, s)


class CentralDifference(JacobianStrategy):
    """Second-order central differences: base plus two runs per variable.

    A variable whose ``x +- h`` would leave its bounds gets the second-order one-sided
    formula instead (same runs, same order).
    """

    name = "central"
    runs_per_variable = 2
    order = 2

    def stencil(self, x, h, lower, upper):
        n = x.size
        central_ok = (x + h <= upper) & (x - h >= lower)
        one_sided = SecondOrderForwardDifference().stencil(x, h, lower, upper)
        X = np.repeat(x[None, :], 2 * n + 1, axis=0)
        W = np.zeros((n, 2 * n + 1))
        s = h.copy()
        for j in range(n):
            i1, i2 = 1 + 2 * j, 2 + 2 * j
            if central_ok[j]:
                X[i1, j] += h[j]
                X[i2, j] -= h[j]
                W[j, i1] = 1.0 / (2.0 * h[j])
                W[j, i2] = -1.0 / (2.0 * h[j])
            else:
                X[i1] = one_sided.X[i1]
                X[i2] = one_sided.X[i2]
                W[j] = one_sided.weights[j]
                s[j] = one_sided.steps[j]
        return Stencil(X, W, s)


#: Registry of Jacobian strategies by name.
JACOBIAN_METHODS: dict[str, type[JacobianStrategy]] = {}


def register_jacobian(cls: type[JacobianStrategy], name: str | None = None) -> type[JacobianStrategy]:
    """Register a Jacobian strategy class under ``name`` (default ``cls.name``).

    Parameters
    ----------
    cls : type
        Subclass of :class:`JacobianStrategy`.
    name : str, optional
        Registry name; default ``cls.name``.

    Returns
    -------
    type
        ``cls``, so the function can be used as a class decorator.
    """
    if not (isinstance(cls, type) and issubclass(cls, JacobianStrategy)):
        raise TypeError("register_jacobian expects a JacobianStrategy subclass")
    key = name or cls.name
    if not key:
        raise ValueError("a Jacobian strategy needs a name")
    JACOBIAN_METHODS[key] = cls
    return cls


for _cls in (ForwardDifference, CentralDifference, SecondOrderForwardDifference):
    register_jacobian(_cls)


def get_jacobian_strategy(method: str | JacobianStrategy | type[JacobianStrategy]) -> JacobianStrategy:
    """Return a strategy instance from a registry name, an instance or a class.

    Raises
    ------
    ValueError
        For an unknown name; the message lists the registered ones.
    """
    if isinstance(method, JacobianStrategy):
        return method
    if isinstance(method, type) and issubclass(method, JacobianStrategy):
        return method()
    if isinstance(method, str) and method in JACOBIAN_METHODS:
        return JACOBIAN_METHODS[method]()
    raise ValueError(f"unknown Jacobian method {method!r}; known: {', '.join(sorted(JACOBIAN_METHODS))}")


def estimate_jacobian(problem, x, method: str | JacobianStrategy = "forward", warm_start: Any = None):
    """Finite-difference Jacobian of a trim problem at one point, in one ``evaluate`` call.

    Useful outside the solver, e.g. to linearise about a trim point.

    Parameters
    ----------
    problem : TrimProblem
        The problem.
    x : array_like, shape (n_variables,)
        Point (moved inside the bounds if outside).
    method : str or JacobianStrategy, optional
        ``"forward"`` (default), ``"central"``, ``"forward2"`` or any registered name.
    warm_start : object, optional
        Passed on to ``problem.evaluate``.

    Returns
    -------
    jac : ndarray, shape (n_residuals, n_variables)
        The Jacobian.
    residuals : ndarray, shape (n_residuals,)
        Residuals at ``x`` (the base run).
    evaluation : Evaluation
        The whole batch, base run first.
    """
    strategy = get_jacobian_strategy(method)
    variables = problem.variables
    lower = np.array([v.lower for v in variables], dtype=float)
    upper = np.array([v.upper for v in variables], dtype=float)
    h = np.array([v.perturbation for v in variables], dtype=float)
    x = np.clip(np.asarray(x, dtype=float).reshape(len(variables)), lower, upper)
    st = strategy.stencil(x, h, lower, upper)
    ev = problem.evaluate(st.X, warm_start=warm_start, stencil=st)
    R = np.asarray(ev.residuals, dtype=float).reshape(st.n_runs, len(problem.residuals))
    return st.jacobian(R), R[0].copy(), ev
