"""The trim problem protocol: named variables, named residuals, batch evaluation.

A trim problem is the only thing the solver sees of a model. It declares

* its **variables** (:class:`Variable`): the quantities the solver adjusts, each with a
  unit, a typical magnitude used to scale the Newton system, a finite-difference
  perturbation, a limiter value and bounds;
* its **residuals** (:class:`Residual`): the quantities driven to zero (for a hold-mode
  rotorcraft trim, the six body accelerations averaged over whole rotor revolutions);
* an :meth:`TrimProblem.evaluate` method that runs a **batch** of variable vectors, one
  row per run, and returns an :class:`Evaluation`. The solver puts the base point and
  all of its perturbations into one call, so a model may run them in parallel.

Nothing here knows what the model is. A built-in rotorcraft model, a user's Python
model or an external simulator all plug in by subclassing :class:`TrimProblem`;
:class:`FunctionProblem` wraps a plain function ``f(x) -> r``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Evaluation", "FunctionProblem", "Residual", "TrimProblem", "Variable"]


@dataclass(frozen=True)
class Variable:
    """One trim variable (an unknown the solver adjusts).

    Parameters
    ----------
    name : str
        Unique name, e.g. ``"collective"``.
    unit : str, optional
        Unit of the variable's values, e.g. ``"rad"``. Informative only.
    scale : float, optional
        Typical magnitude (same unit). Columns of the Jacobian are multiplied by it
        before the Newton system is solved, so that variables in different units
        weigh alike. Default 1.
    perturbation : float, optional
        Finite-difference step (same unit, > 0). The sign is flipped where a
        positive step would leave the bounds. Default 1e-3.
    max_step : float, optional
        Limiter: the largest change of this variable in one iteration (same unit,
        > 0). The paper uses about 5 deg for angles. Default ``inf`` (no limit).
    lower, upper : float, optional
        Bounds; iterates and perturbed runs stay inside ``[lower, upper]``.
    display_unit : str, optional
        The unit the variable's values are shown in where the solver writes them in words (a failure's
        diagnosis), e.g. ``"deg"`` for a variable in rad. Default None: ``unit``.
    display_factor : float, optional
        The shown value over the value (finite, > 0; 180/pi from rad to deg). Default 1.
    """

    name: str
    unit: str = ""
    scale: float = 1.0
    perturbation: float = 1e-3
    max_step: float = math.inf
    lower: float = -math.inf
    upper: float = math.inf
    display_unit: str | None = None
    display_factor: float = 1.0

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Variable name must be a non-empty string, got {self.name!r}")
        if not (math.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"Variable {self.name!r}: scale must be finite and > 0, got {self.scale!r}")
        if not (math.isfinite(self.perturbation) and self.perturbation > 0):
            raise ValueError(
                f"Variable {self.name!r}: perturbation must be finite and > 0, got {self.perturbation!r}"
            )
        if not (self.max_step > 0) or math.isnan(self.max_step):
            raise ValueError(
                f"Variable {self.name!r}: max_step must be > 0 (inf for none), got {self.max_step!r}"
            )
        if math.isnan(self.lower) or math.isnan(self.upper) or self.lower > self.upper:
            raise ValueError(
                f"Variable {self.name!r}: bounds must satisfy lower <= upper, got [{self.lower!r}, {self.upper!r}]"
            )
        if not (math.isfinite(self.display_factor) and self.display_factor > 0):
            raise ValueError(
                f"Variable {self.name!r}: display_factor must be finite and > 0, got {self.display_factor!r}"
            )

    @property
    def shown_unit(self) -> str:
        """The unit its values are shown in: ``display_unit``, else ``unit``."""
        return self.unit if self.display_unit is None else self.display_unit


@dataclass(frozen=True)
class Residual:
    """One trim residual (a quantity the solver drives to zero).

    Parameters
    ----------
    name : str
        Unique name, e.g. ``"udot"``.
    unit : str, optional
        Unit, e.g. ``"m/s^2"``. Informative only.
    scale : float, optional
        Typical magnitude (same unit, > 0). Rows of the Jacobian and the residual
        are divided by it before the Newton system is solved; it enters the
        convergence test only with ``solve(..., norm="scaled")``. Default 1.
    """

    name: str
    unit: str = ""
    scale: float = 1.0

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Residual name must be a non-empty string, got {self.name!r}")
        if not (math.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"Residual {self.name!r}: scale must be finite and > 0, got {self.scale!r}")


@dataclass
class Evaluation:
    """What a problem returns for one batch of runs.

    Parameters
    ----------
    residuals : ndarray, shape (n_runs, n_residuals)
        Residuals of each run, in the units of the problem's :class:`Residual` s.
        Non-finite values are allowed; the solver reports them (``reason="nan"``).
    states : list, optional
        Opaque settled model state per run (length ``n_runs``). The solver never looks
        inside; it hands ``states[0]`` of the base run back to later ``evaluate`` calls
        as ``warm_start`` (with ``solve(..., warm_start=True)``) and returns the final
        one as ``TrimResult.state``.
    outputs : list of dict, optional
        Derived outputs per run (floats or arrays), e.g. rotor thrust or power.
    rhs_evaluations : int, optional
        Total right-hand-side evaluations spent by this batch (all runs).
    simulations : int, optional
        Number of simulations run; ``None`` (default) means ``n_runs``.
    revolutions : int, optional
        Main-rotor revolutions simulated by this batch (all runs together); 0 (default): not counted.
    """

    residuals: np.ndarray
    states: list | None = None
    outputs: list[dict] | None = None
    rhs_evaluations: int = 0
    simulations: int | None = None
    revolutions: int = 0


class TrimProblem(ABC):
    """Base class of trim problems: what a model must provide for :func:`rotortrim.solver.solve`.

    A subclass follows these rules (the solver relies on nothing else):

    1. It sets :attr:`variables` (a tuple of :class:`Variable`) and :attr:`residuals` (a tuple of
       :class:`Residual`), as class attributes or in ``__init__``. Their order is the column order of
       ``X`` and of ``Evaluation.residuals``; names are unique, and each carries its unit.
    2. It implements :meth:`evaluate`, which runs a **batch**: ``X`` has shape ``(n_runs, n_variables)``,
       one independent run per row, in the variables' units. The rows must not influence one another
       (a model may run them in parallel, in any order).
    3. When the batch is a finite-difference stencil, the solver passes it as ``stencil`` (a
       :class:`~rotortrim.solver.jacobian.Stencil`): then ``X`` is ``stencil.X``, row 0 is the base point
       (the iterate) and the other rows are its perturbations (``stencil.steps[j]`` is the signed step of
       variable ``j``; ``stencil.weights`` says how the rows combine). Otherwise (``stencil=None``) the rows are trial points with no structure: a single
       iterate, a backtracking trial, or the perturbed runs of a stencil whose base is already known. A
       problem must not guess the layout from the shape of ``X``.
    4. ``warm_start`` is ``None`` (every run starts from the model's own initial state) or one object
       the problem itself returned in ``Evaluation.states`` (the base run's settled state of an earlier
       call); every run of the batch may start from it.
    5. It returns an :class:`Evaluation` (or a bare residual array): residuals of shape
       ``(n_runs, n_residuals)``, non-finite values allowed (the solver reports them); optionally one
       settled state and one output dict per run, and cost counters.
    6. Errors in its input it reports by raising ``ValueError``/``TypeError``; any other exception raised
       by :meth:`evaluate` ends the solve with status ``error`` and the best iterate.
    7. :meth:`initial_guess` may be overridden; the default is zeros moved inside the bounds.

    Attributes
    ----------
    variables : tuple of Variable
        The trim variables, in the column order of ``X``.
    residuals : tuple of Residual
        The residuals, in the column order of ``Evaluation.residuals``.
    """

    variables: tuple[Variable, ...] = ()
    residuals: tuple[Residual, ...] = ()

    @abstractmethod
    def evaluate(self, X: np.ndarray, warm_start: Any = None, stencil: Any = None) -> Evaluation:
        """Run a batch of variable vectors (rules 2-6 of the class docstring).

        Parameters
        ----------
        X : ndarray, shape (n_runs, n_variables)
            One row per run, in the variables' units.
        warm_start : object, optional
            ``None`` or one opaque state taken from an earlier ``Evaluation.states`` row; every run of
            this batch may start from it.
        stencil : Stencil, optional
            The finite-difference stencil when ``X`` is ``stencil.X`` (base point in row 0), else ``None``.

        Returns
        -------
        Evaluation
            Residuals of every run (shape ``(n_runs, n_residuals)``, in the residuals' units) and,
            optionally, settled states, outputs and cost counters. A bare array is accepted as
            ``Evaluation(residuals=array)``.
        """

    def initial_guess(self) -> np.ndarray:
        """Return the default starting point: zeros, moved inside the bounds.

        Returns
        -------
        ndarray, shape (n_variables,)
            In the variables' units.
        """
        lower = np.array([v.lower for v in self.variables], dtype=float)
        upper = np.array([v.upper for v in self.variables], dtype=float)
        return np.clip(np.zeros(len(self.variables)), lower, upper)


def _as_variable(v: Variable | str) -> Variable:
    if isinstance(v, Variable):
        return v
    if isinstance(v, str):
        return Variable(v)
    raise TypeError(f"expected a Variable or a name, got {type(v).__name__}")


def _as_residual(r: Residual | str) -> Residual:
    if isinstance(r, Residual):
        return r
    if isinstance(r, str):
        return Residual(r)
    raise TypeError(f"expected a Residual or a name, got {type(r).__name__}")


@dataclass
class FunctionProblem(TrimProblem):
    """A trim problem made from a plain function of the variables.

    Parameters
    ----------
    fun : callable
        ``fun(x) -> r`` with ``x`` of shape ``(n_variables,)`` and ``r`` of shape
        ``(n_residuals,)``; with ``vectorized=True``, ``fun(X) -> R`` on a whole batch
        ``X`` of shape ``(n_runs, n_variables)``.
    variables : sequence of Variable or str
        The variables (a name gives a :class:`Variable` with default settings).
    residuals : sequence of Residual or str, optional
        The residuals; default as many as there are variables, named ``r0``, ``r1``, ...
    vectorized : bool, optional
        Whether ``fun`` takes a whole batch. Default False.
    x0 : array_like, optional
        Value returned by :meth:`initial_guess`, in the variables' units; default zeros (inside the
        bounds).
    """

    fun: Callable[[np.ndarray], Any]
    # the constructor takes names too; __post_init__ stores the tuples of Variable and Residual the base declares
    variables: Sequence[Variable | str] = ()  # type: ignore[assignment]
    residuals: Sequence[Residual | str] | None = None  # type: ignore[assignment]
    vectorized: bool = False
    x0: Sequence[float] | np.ndarray | None = None
    _x0: np.ndarray | None = field(init=False, repr=False, default=None)

    def __post_init__(self):
        self.variables = tuple(_as_variable(v) for v in self.variables)
        if self.residuals is None:
            self.residuals = tuple(Residual(f"r{i}") for i in range(len(self.variables)))
        else:
            self.residuals = tuple(_as_residual(r) for r in self.residuals)
        if self.x0 is not None:
            self._x0 = np.asarray(self.x0, dtype=float).reshape(len(self.variables))

    def evaluate(self, X: np.ndarray, warm_start: Any = None, stencil: Any = None) -> Evaluation:
        """Evaluate ``fun`` on every row of ``X`` (in the variables' units; residuals in the residuals'
        units); see :meth:`TrimProblem.evaluate`."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        assert self.residuals is not None  # __post_init__ made it a tuple
        if self.vectorized:
            R = np.asarray(self.fun(X), dtype=float).reshape(X.shape[0], len(self.residuals))
        else:
            R = np.array([np.asarray(self.fun(x), dtype=float).reshape(len(self.residuals)) for x in X])
        return Evaluation(residuals=R, simulations=X.shape[0])

    def initial_guess(self) -> np.ndarray:
        """Return ``x0`` if given (a copy), else zeros moved inside the bounds; in the variables' units."""

        if self._x0 is not None:
            return self._x0.copy()
        return super().initial_guess()
