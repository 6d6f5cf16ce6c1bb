"""Finite-difference Jacobian strategies, Jacobian updates between them, and their registries.

All quantities are in the trim problem's own units: variables in the units of their
:class:`~rotortrim.solver.problem.Variable`, residuals in those of their
:class:`~rotortrim.solver.problem.Residual`, Jacobians in residual units per variable unit.

Finite-difference strategies (:data:`JACOBIAN_METHODS`)
-------------------------------------------------------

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

Jacobian updates (:data:`JACOBIAN_UPDATES`)
-------------------------------------------

What the solver does with the Jacobian between finite-difference ones, a
:class:`JacobianUpdate` subclass chosen by ``solve(jacobian_update=...)``:

=============  ======================================================================
``"none"``     a finite-difference Jacobian at every iterate (the paper)
``"reuse"``    keep the Jacobian while the norm falls fast enough and it is young
``"broyden"``  the same, with a good-Broyden rank-one update after each step
=============  ======================================================================

New updates are added with :func:`register_jacobian_update`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from typing import Protocol

    class _Registered(Protocol):
        """A registered strategy class: it names itself."""

        name: str

__all__ = [
    "JACOBIAN_METHODS",
    "JACOBIAN_UPDATES",
    "BroydenUpdate",
    "CentralDifference",
    "ForwardDifference",
    "JacobianStrategy",
    "JacobianUpdate",
    "NoUpdate",
    "ReuseUpdate",
    "SecondOrderForwardDifference",
    "Stencil",
    "estimate_jacobian",
    "get_jacobian_strategy",
    "register_jacobian",
    "register_jacobian_update",
]


@dataclass
class Stencil:
    """The runs of one finite-difference Jacobian and how to combine them.

    Values are in the problem's own units (variables, residuals, residual units per
    variable unit).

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
            Residual units per variable unit.
        """
        return (self.weights @ np.asarray(R, dtype=float)).T


class JacobianStrategy:
    """Base class of finite-difference Jacobian strategies.

    Subclasses set :attr:`name`, :attr:`runs_per_variable` and :attr:`order` and
    implement :meth:`stencil` (all values in the problem's own units). The base run
    must be row 0 of the stencil, and every run must stay inside the bounds.
    """

    #: Registry name.
    name: str = ""
    #: Perturbed runs per variable (the base run comes on top).
    runs_per_variable: int = 1
    #: Order of accuracy in the perturbation.
    order: int = 1

    def n_runs(self, n_variables: int) -> int:
        """Number of runs of one Jacobian of ``n_variables`` variables, base run included."""
        return 1 + self.runs_per_variable * n_variables

    def stencil(self, x: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> Stencil:
        """Build the stencil about ``x``.

        Parameters
        ----------
        x : ndarray, shape (n,)
            Base point (inside the bounds), in the variables' units.
        h : ndarray, shape (n,)
            Positive perturbation per variable (:attr:`Variable.perturbation`, same units).
        lower, upper : ndarray, shape (n,)
            Bounds of the variables (same units).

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

    Parameters
    ----------
    method : str, JacobianStrategy or JacobianStrategy subclass
        A name in :data:`JACOBIAN_METHODS`, or the strategy itself (unitless choice).

    Raises
    ------
    TypeError
        For anything but a string, a strategy or a strategy class.
    ValueError
        For an unknown name; the message lists the registered ones.
    """
    if isinstance(method, JacobianStrategy):
        return method
    if isinstance(method, type) and issubclass(method, JacobianStrategy):
        return method()
    if not isinstance(method, str):
        raise TypeError(
            f"jacobian must be a registered name ({', '.join(sorted(JACOBIAN_METHODS))}), a JacobianStrategy "
            f"or a JacobianStrategy subclass; got {method!r} ({type(method).__name__})"
        )
    if method in JACOBIAN_METHODS:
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
        Point, in the variables' units (moved inside the bounds if outside).
    method : str or JacobianStrategy, optional
        ``"forward"`` (default), ``"central"``, ``"forward2"`` or any registered name.
    warm_start : object, optional
        Passed on to ``problem.evaluate``.

    Returns
    -------
    jac : ndarray, shape (n_residuals, n_variables)
        The Jacobian, in residual units per variable unit.
    residuals : ndarray, shape (n_residuals,)
        Residuals at ``x`` (the base run), in the residuals' units.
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


# --------------------------------------------------------------------------- Jacobian updates


class JacobianUpdate:
    """Base class of what the solver does with the Jacobian between finite-difference ones.

    The solver holds one Jacobian (residual units per variable unit) and its *age*: the
    number of steps since it was differenced (0 for a fresh one). A subclass decides when
    the next iterate is evaluated together with its finite-difference stencil, and how an
    old Jacobian is carried to the next iterate otherwise. The subclass contract:

    1. Set :attr:`name` (the registry name) and :attr:`source` (the label of carried
       Jacobians in :attr:`TrimIteration.jacobian_source`, e.g. ``"reused"``).
    2. ``__init__`` takes the solver's options as keyword arguments (those of
       ``TrimResult.options``: ``max_jacobian_age``, ``refresh_ratio``, ``epsilon``, ...)
       and ignores the ones it does not use (``**options``). One instance serves one solve.
    3. :meth:`difference_next` says whether the next iterate is evaluated with its stencil in
       the same batch, which gives it a fresh Jacobian. It is asked before every step except
       the last one allowed (which never needs a Jacobian).
    4. :meth:`update` carries the Jacobian used for a step to the iterate the step reached
       when that iterate came without a fresh one; returning ``None`` discards it, and the
       next step then differences a fresh Jacobian in a batch of its own (``n`` runs, or
       ``n + 1`` with warm starts). It must not modify ``J`` in place.
    5. :meth:`keep` is asked after every carried (not discarded) Jacobian: ``False`` discards
       it too. The carried Jacobian's age is one more than the old one's.
    6. :meth:`retry` says whether a step that failed from a Jacobian of a given age is
       retried from a fresh Jacobian at the same iterate. A step fails when the linear model
       promises no decrease, when it no longer moves ``x``, or when it increases the
       residual norm. The default retries any old (age > 0) Jacobian; a fresh one is never
       retried (the failure is then reported, or handed to the globalization).
    7. :meth:`observe` is told the outcome of every accepted step: the age of the Jacobian that
       made it and the norms before and after (the default ignores it).
    8. Strategies know nothing about the model: only arrays in the problem's own units.
    """

    #: Registry name.
    name: str = ""
    #: :attr:`TrimIteration.jacobian_source` of a carried Jacobian.
    source: str = "reused"

    def __init__(self, **options: Any):
        pass

    def difference_next(self, age: int) -> bool:
        """Whether the next iterate is evaluated with its finite-difference stencil.

        Parameters
        ----------
        age : int
            Age the carried Jacobian would have at the next iterate (steps, >= 1).

        Returns
        -------
        bool
            Default True: a fresh Jacobian at every iterate (the paper).
        """
        return True

    def update(self, J: np.ndarray, dx: np.ndarray, dr: np.ndarray, x_scale: np.ndarray) -> np.ndarray | None:
        """Carry the Jacobian over a step.

        Parameters
        ----------
        J : ndarray, shape (m, n)
            Jacobian used for the step (residual units per variable unit). Do not modify.
        dx : ndarray, shape (n,)
            The step taken, in the variables' units.
        dr : ndarray, shape (m,)
            The change of the residuals over the step, in the residuals' units.
        x_scale : ndarray, shape (n,)
            Typical variable magnitudes (:attr:`Variable.scale`, variables' units).

        Returns
        -------
        ndarray, shape (m, n), or None
            The Jacobian for the new iterate; ``None`` (the default) to discard it.
        """
        return None

    def keep(self, norm_old: float, norm_new: float) -> bool:
        """Whether a carried Jacobian is kept, from the residual norms before and after the step.

        Parameters
        ----------
        norm_old, norm_new : float
            The solver's convergence norm at the iterates before and after the step (in the residuals'
            units, or scaled with ``norm="scaled"``).

        Returns
        -------
        bool
            Default True.
        """
        return True

    def retry(self, age: int) -> bool:
        """Whether a failed step from a Jacobian of this ``age`` (steps) is retried with a fresh one.

        Default: ``age > 0``.
        """
        return age > 0

    def observe(self, age: int, norm_old: float, norm_new: float) -> None:
        """Be told of an accepted step. Default: nothing.

        Parameters
        ----------
        age : int
            Age of the Jacobian that made the step (steps; 0 for a fresh one).
        norm_old, norm_new : float
            The solver's convergence norm before and after the step (in the residuals' units, or scaled
            with ``norm="scaled"``; ``nan`` if not finite).
        """

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class NoUpdate(JacobianUpdate):
    """``"none"``: a finite-difference Jacobian at every iterate, in the iterate's own batch (the paper)."""

    name = "none"


class ReuseUpdate(JacobianUpdate):
    """``"reuse"``: keep the Jacobian while it works.

    The Jacobian is kept while each step reduces the norm at least by the factor
    ``refresh_ratio`` (new norm <= ``refresh_ratio`` times the old) and is differenced anew
    with the iterate at which it would reach the age ``max_jacobian_age`` (steps). Once a step
    from a *fresh* Jacobian has not reduced the norm, the iteration is where a carried Jacobian
    cannot be trusted (strongly nonlinear, or residuals that depend on the runs' history): from
    then on every iterate is differenced with its stencil, the paper's procedure.

    Parameters
    ----------
    max_jacobian_age : int, optional
        Steps a Jacobian may serve before the next iterate is differenced with its stencil.
        Default 5.
    refresh_ratio : float, optional
        Largest ratio new norm / old norm (dimensionless) that keeps the Jacobian. Default 0.5.
    **options
        The solver's other options, ignored.
    """

    name = "reuse"
    source = "reused"

    def __init__(self, *, max_jacobian_age: int = 5, refresh_ratio: float = 0.5, **options: Any):
        self.max_jacobian_age = max_jacobian_age
        self.refresh_ratio = refresh_ratio
        #: whether a fresh Jacobian's step failed: every iterate differenced from then on
        self.every_iteration = False

    def difference_next(self, age: int) -> bool:
        return self.every_iteration or age >= self.max_jacobian_age

    def observe(self, age: int, norm_old: float, norm_new: float) -> None:
        """Switch to a Jacobian differenced at every iterate after a step from a fresh one that did not reduce
        the norm.

        Parameters
        ----------
        age : int
            Age of the Jacobian that made the step (steps; 0 for a fresh one).
        norm_old, norm_new : float
            The solver's convergence norm before and after the step (in the residuals' units, or scaled
            with ``norm="scaled"``; ``nan`` if not finite).
        """
        if age == 0 and not norm_new < norm_old:
            self.every_iteration = True

    def update(self, J, dx, dr, x_scale):
        return J

    def keep(self, norm_old: float, norm_new: float) -> bool:
        """Whether the step reduced the norm enough: ``norm_new <= refresh_ratio * norm_old`` (both in the
        solver's convergence norm, in the residuals' units)."""
        return not norm_new > self.refresh_ratio * norm_old

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(max_jacobian_age={self.max_jacobian_age!r}, "
            f"refresh_ratio={self.refresh_ratio!r})"
        )


class BroydenUpdate(ReuseUpdate):
    """``"broyden"``: as ``"reuse"``, with a good-Broyden rank-one update after each step.

    In scaled variables ``z = x / x_scale``: ``J += (dr - J dx) (dx / x_scale**2)^T / |dz|^2``,
    so that the updated Jacobian reproduces the last step exactly (``J dx = dr``) and changes
    least in the scaled norm. A zero step leaves the Jacobian as it is. ``dx`` and ``x_scale``
    are in the variables' units, ``dr`` in the residuals' units, ``J`` in residual units per
    variable unit.

    Parameters
    ----------
    max_jacobian_age, refresh_ratio, **options
        As :class:`ReuseUpdate` (``refresh_ratio`` dimensionless).
    """


    name = "broyden"
    source = "broyden"

    def update(self, J, dx, dr, x_scale):
        dz2 = float(np.sum((dx / x_scale) ** 2))
        if dz2 > 0:
            return J + np.outer(dr - J @ dx, dx / x_scale**2) / dz2
        return J


#: Registry of Jacobian updates by name (``solve(jacobian_update=...)``); iterating gives the names.
JACOBIAN_UPDATES: dict[str, type[JacobianUpdate]] = {}


def register_jacobian_update(cls: type[JacobianUpdate], name: str | None = None) -> type[JacobianUpdate]:
    """Register a Jacobian update class under ``name`` (default ``cls.name``).

    Parameters
    ----------
    cls : type
        Subclass of :class:`JacobianUpdate` (see its contract).
    name : str, optional
        Registry name; default ``cls.name``. An existing name is replaced.

    Returns
    -------
    type
        ``cls``, so the function can be used as a class decorator.
    """
    return _register(JACOBIAN_UPDATES, JacobianUpdate, "register_jacobian_update", cls, name)


def _register(registry: dict, base: type[_Registered], what: str, cls: Any, name: str | None) -> Any:
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise TypeError(f"{what} expects a {base.__name__} subclass, got {cls!r}")
    key = cls.name if name is None else name
    if not isinstance(key, str) or not key:
        raise ValueError(f"{what}: the name must be a non-empty string, got {key!r}")
    registry[key] = cls
    return cls


for _upd in (NoUpdate, ReuseUpdate, BroydenUpdate):
    register_jacobian_update(_upd)
