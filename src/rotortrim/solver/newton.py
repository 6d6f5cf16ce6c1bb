"""Limited Newton trim solver (Friedman & Rand, AIAA 2008-6361, section III).

Each iteration follows the paper's procedure, one call per stage in the solver's
loop:

1. **evaluate** the base point together with its finite-difference perturbations, in
   one batch (the stencil of a :class:`~rotortrim.solver.jacobian.JacobianStrategy`);
2. **Jacobian** from that batch (or carried over or refreshed, see below);
3. **Newton step**: solve ``J dx = -r`` in scaled form by SVD (:func:`newton_step`);
4. **limit** each variable's change (the paper's limiter, about 5 deg), then the bounds;
5. **globalise**: evaluate the new point and decide how much of the step to take;
6. **accept** the new iterate and carry the Jacobian to it;
7. **test convergence**: stop when the Euclidean norm of the residuals is below
   ``epsilon`` (the paper's ``sqrt(u'^2 + v'^2 + w'^2 + p'^2 + q'^2 + r'^2) < eps``), and
   otherwise say why (:class:`~rotortrim.solver.result.TrimStatus`), returning the best
   iterate.

The step logic is a set of registered strategies, in the style of
``scipy.integrate.solve_ivp``'s methods; each registry is a dict from name to strategy
(iterating over it gives the names, so it serves as ``choices`` of a command line):

=========================  =====================================  ==================================
registry                   strategy                               register a new one with
=========================  =====================================  ==================================
:data:`LIMITERS`           a function (see :func:`limit_step`)    :func:`register_limiter`
:data:`GLOBALIZATIONS`     a :class:`Globalization` subclass      :func:`register_globalization`
:data:`JACOBIAN_UPDATES`   a :class:`JacobianUpdate` subclass     :func:`register_jacobian_update`
``JACOBIAN_METHODS``       a :class:`JacobianStrategy` subclass   :func:`register_jacobian`
=========================  =====================================  ==================================

Each base class (and :func:`register_limiter`) states its contract as numbered rules.

Built in beyond the paper (all off by default): the ``"uniform"`` and ``"box"``
limiters, Jacobian reuse or Broyden updates between finite-difference Jacobians, warm
starts of the model from the previous base run's settled state, backtracking on the
step length, and a convergence probe that saves the last iteration's perturbed runs.

The solver is generic: it sees only the :class:`~rotortrim.solver.problem.TrimProblem`
protocol, and every value is in the problem's own units (variables in those of their
:class:`~rotortrim.solver.problem.Variable`, residuals in those of their
:class:`~rotortrim.solver.problem.Residual`).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import time
import weakref
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .bvls import bvls
from .diagnosis import Diagnosis, diagnose, settling
from .jacobian import (
    JACOBIAN_UPDATES,
    JacobianStrategy,
    JacobianUpdate,
    _register,
    get_jacobian_strategy,
    register_jacobian_update,
)
from .problem import Evaluation, TrimProblem
from .result import TrimIteration, TrimResult, TrimStatus

__all__ = [
    "GLOBALIZATIONS",
    "JACOBIAN_UPDATES",
    "LIMITERS",
    "NORMS",
    "Backtracking",
    "Globalization",
    "NewtonStep",
    "NoGlobalization",
    "Point",
    "TrimStop",
    "limit_step",
    "newton_step",
    "register_globalization",
    "register_jacobian_update",
    "register_limiter",
    "solve",
]

#: Accepted values of ``solve(norm=...)``.
NORMS = ("raw", "scaled")

#: A rank-deficient step must promise at least this relative decrease of the
#: (scaled) residual norm, otherwise the solver stops with ``singular_jacobian``.
_SINGULAR_PROGRESS = 1e-3
#: Statuses of a failed trim that :func:`~rotortrim.solver.diagnosis.diagnose` explains.
_DIAGNOSED = frozenset({TrimStatus.MAX_ITERATIONS, TrimStatus.LIMITER_ACTIVE, TrimStatus.SINGULAR_JACOBIAN,
                        TrimStatus.BOUNDS, TrimStatus.STALLED, TrimStatus.NAN, TrimStatus.NOT_SETTLING})
#: ``settle_window``: the norm has stalled when its best has not fallen below this fraction of its best
#: ``settle_window`` iterations earlier (a Newton iteration on settled runs halves it in far fewer).
STALL_RATIO = 0.5
#: Diagnoses that add nothing to a non-finite step's own message.
_NAN_SAYS_WHY = frozenset({"still_converging", "stagnated"})
#: Weight above which a residual or variable is named in a singular-Jacobian message.
_NULL_WEIGHT = 0.3


class NewtonStep(NamedTuple):
    """Solution of the scaled Newton system (see :func:`newton_step`).

    ``dx`` is in the variables' units and ``predicted_norm`` is the norm of the residuals
    divided by their scales (dimensionless); ``condition`` and ``singular_values`` belong to
    the scaled (dimensionless) Jacobian.
    """

    dx: np.ndarray
    condition: float
    rank: int
    singular_values: np.ndarray
    predicted_norm: float
    singular: bool
    null_residuals: tuple[int, ...]
    null_variables: tuple[int, ...]


def newton_step(
    J: np.ndarray,
    r: np.ndarray,
    x_scale: np.ndarray | None = None,
    r_scale: np.ndarray | None = None,
    rcond: float = 1e-10,
) -> NewtonStep:
    """Solve ``J dx = -r`` in scaled form by truncated SVD.

    The system is scaled as ``(J * x_scale / r_scale[:, None]) dz = -r / r_scale`` with
    ``dx = x_scale * dz``; singular values below ``rcond`` times the largest are
    dropped, giving the minimum-norm least-squares step when the Jacobian is
    rank-deficient (and the least-squares step for more residuals than variables).

    Parameters
    ----------
    J : ndarray, shape (m, n)
        Jacobian (residual units per variable unit).
    r : ndarray, shape (m,)
        Residuals, in their own units.
    x_scale : ndarray, shape (n,), optional
        Typical variable magnitudes (variables' units); default ones.
    r_scale : ndarray, shape (m,), optional
        Typical residual magnitudes (residuals' units); default ones.
    rcond : float, optional
        Relative singular-value cutoff (dimensionless). Default 1e-10.

    Returns
    -------
    NewtonStep
        ``dx`` (variables' units); ``condition`` (largest over smallest singular value of the scaled
        Jacobian, ``inf`` if one is zero); ``rank``; ``singular_values``;
        ``predicted_norm`` (scaled norm of ``r + J dx``); ``singular``
        (``rank < min(m, n)``); and the indices of residuals and variables that carry
        weight in the left and right null spaces (residuals the variables cannot
        change; variables without effect or acting alike).
    """
    J = np.asarray(J, dtype=float)
    r = np.asarray(r, dtype=float)
    m, n = J.shape
    xs = np.ones(n) if x_scale is None else np.asarray(x_scale, dtype=float)
    rs = np.ones(m) if r_scale is None else np.asarray(r_scale, dtype=float)
    Js = J * xs[None, :] / rs[:, None]
    b = -r / rs
    U, s, Vt = np.linalg.svd(Js, full_matrices=True)
    smax = s[0] if s.size else 0.0
    keep = s > rcond * smax if smax > 0 else np.zeros_like(s, dtype=bool)
    rank = int(keep.sum())
    k = min(m, n)
    if k == 0:
        condition = math.nan
    else:
        condition = float(s[0] / s[k - 1]) if s[k - 1] > 0 else math.inf
    if rank:
        dz = Vt[:rank].T @ ((U[:, :rank].T @ b) / s[:rank])
    else:
        dz = np.zeros(n)
    dx = dz * xs
    predicted = float(np.linalg.norm((r + J @ dx) / rs))
    singular = rank < k
    null_res: tuple[int, ...] = ()
    null_var: tuple[int, ...] = ()
    if rank < m:
        w = np.abs(U[:, rank:]).max(axis=1)
        null_res = tuple(int(i) for i in np.flatnonzero(w > _NULL_WEIGHT))
    if rank < n:
        w = np.abs(Vt[rank:, :]).max(axis=0)
        null_var = tuple(int(i) for i in np.flatnonzero(w > _NULL_WEIGHT))
    return NewtonStep(dx, condition, rank, s, predicted, singular, null_res, null_var)


# --------------------------------------------------------------------------- limiters

#: A step limiter: ``limiter(dx, max_step, J, r, x_scale, r_scale) -> (dx_limited, limited)``.
Limiter = Callable[..., tuple[np.ndarray, np.ndarray]]

#: Registry of step limiters by name (``solve(limiter=...)``); iterating gives the names.
LIMITERS: dict[str, Limiter] = {}


def register_limiter(name: str, func: Limiter | None = None):
    """Register a step limiter under ``name``; usable as a decorator, ``@register_limiter("mine")``.

    The limiter contract:

    1. It is called as ``func(dx, max_step, J, r, x_scale, r_scale)``, all in the problem's
       own units: ``dx`` (shape ``(n,)``, variables' units) the Newton step (re-solved for the
       free variables when bounds hold some); ``max_step`` (shape ``(n,)``, same units, > 0,
       ``inf`` for no limit); ``J`` (shape ``(m, n)``, residual units per variable unit) and
       ``r`` (shape ``(m,)``, residuals' units) the Jacobian and residuals of the iterate;
       ``x_scale`` and ``r_scale`` (shapes ``(n,)``, ``(m,)``) the typical magnitudes of the
       variables and residuals. The solver passes all six as float arrays; through
       :func:`limit_step` a user may leave ``J``, ``r`` and the scales ``None``.
    2. It returns ``(dx_limited, limited)``: the step to take (a new float array of shape
       ``(n,)``) and a bool array of shape ``(n,)`` telling which variables it reduced
       (reported in :attr:`TrimIteration.limited`, and as ``limiter_active`` when the
       iteration limit is reached with any set).
    3. It must not modify its arguments in place.
    4. The solver applies the variables' bounds after the limiter, and stops with
       ``stalled`` (or retries from a fresh Jacobian) if the limited step does not move ``x``.

    Parameters
    ----------
    name : str
        Registry name; an existing name is replaced.
    func : callable, optional
        The limiter. Without it, a decorator is returned.

    Returns
    -------
    callable
        ``func``, or the decorator.
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"register_limiter: the name must be a non-empty string, got {name!r}")

    def add(f: Limiter) -> Limiter:
        if not callable(f):
            raise TypeError(f"register_limiter expects a callable limiter, got {f!r}")
        LIMITERS[name] = f
        return f

    return add if func is None else add(func)


@register_limiter("componentwise")
def _limit_componentwise(dx, max_step, J=None, r=None, x_scale=None, r_scale=None):
    """The paper's limiter: clip each change independently to ``+-max_step``."""
    return np.clip(dx, -max_step, max_step), np.abs(dx) > max_step


@register_limiter("uniform")
def _limit_uniform(dx, max_step, J=None, r=None, x_scale=None, r_scale=None):
    """Scale the whole step so that the largest ``|dx_j| / max_step_j`` is 1 (keeps the direction)."""
    ratio = float(np.max(np.abs(dx) / max_step)) if dx.size else 0.0
    if ratio > 1.0:
        return dx / ratio, dx != 0.0
    return dx.copy(), np.zeros(dx.shape, dtype=bool)


@register_limiter("box")
def _limit_box(dx, max_step, J=None, r=None, x_scale=None, r_scale=None):
    """Best step inside the box ``|dx_j| <= max_step_j`` for the linearised residual (bounded least squares)."""
    over = np.abs(dx) > max_step
    if not np.any(over):
        return dx.copy(), over
    if J is None or r is None:
        raise ValueError("limiter 'box' needs the Jacobian J and the residuals r")
    n = dx.size
    xs = np.ones(n) if x_scale is None else np.asarray(x_scale, dtype=float)
    rs = np.ones(len(r)) if r_scale is None else np.asarray(r_scale, dtype=float)
    Js = np.asarray(J, dtype=float) * xs[None, :] / rs[:, None]
    b = -np.asarray(r, dtype=float) / rs
    lim = max_step / xs
    # bounded least squares (scipy's lsq_linear "bvls" arithmetic, without importing scipy.optimize)
    dz = np.clip(bvls(Js, b, -lim, lim, tol=1e-12), -lim, lim)
    out = dz * xs
    return out, np.abs(out) >= max_step * (1.0 - 1e-9)


@register_limiter("none")
def _limit_none(dx, max_step, J=None, r=None, x_scale=None, r_scale=None):
    """No limit."""
    return dx.copy(), np.zeros(dx.shape, dtype=bool)


def limit_step(
    dx: np.ndarray,
    max_step: np.ndarray,
    mode: str = "componentwise",
    J: np.ndarray | None = None,
    r: np.ndarray | None = None,
    x_scale: np.ndarray | None = None,
    r_scale: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply a registered step limiter (see :func:`register_limiter` for the contract).

    All values are in the problem's own units.

    Parameters
    ----------
    dx : ndarray, shape (n,)
        Newton step, in the variables' units.
    max_step : ndarray, shape (n,)
        Largest allowed change per variable (same units; ``inf`` for none).
    mode : str, optional
        A name in :data:`LIMITERS`; built in:

        ``"componentwise"`` (default, the paper): clip each change independently.
        ``"uniform"``: scale the whole step so that the largest ``|dx_j| / max_step_j``
        is 1 (keeps the direction). ``"box"``: when the Newton step leaves the box
        ``|dx_j| <= max_step_j``, take the step inside the box that minimises the
        linearised residual ``||(r + J dx) / r_scale||`` (bounded linear least squares;
        needs ``J`` and ``r``). Every change is limited as with clipping, but the variables
        that are not limited re-balance the ones that are, instead of keeping the values
        the unlimited step gave them. ``"none"``: no limit.
    J : ndarray, shape (m, n), optional
        Jacobian, residual units per variable unit (``"box"`` needs it).
    r : ndarray, shape (m,), optional
        Residuals, in their own units (``"box"`` needs them).
    x_scale, r_scale : ndarray, optional
        Typical variable and residual magnitudes (same units); default ones.

    Returns
    -------
    dx : ndarray
        Limited step (variables' units).
    limited : ndarray of bool
        Per variable: whether the limiter reduced its change.

    Raises
    ------
    ValueError
        For an unknown ``mode``, or ``"box"`` without ``J`` and ``r`` when it has to limit.
    """
    limiter = _lookup("limiter", mode, LIMITERS)
    return limiter(np.asarray(dx, dtype=float), np.asarray(max_step, dtype=float), J, r, x_scale, r_scale)


# --------------------------------------------------------------------------- points, stops


class Point(NamedTuple):
    """An evaluated point (the base run of a batch), in the problem's own units."""

    #: Variables, shape ``(n,)``, in the variables' units.
    x: np.ndarray
    #: Residuals, shape ``(m,)``, in the residuals' units.
    r: np.ndarray
    #: Convergence norm of ``r`` (residual units, or scaled with ``norm="scaled"``); ``nan`` if not finite.
    norm: float
    #: Settled model state of the run (``Evaluation.states[0]``) or None.
    state: Any
    #: Derived outputs of the run (``Evaluation.outputs[0]``) or None.
    outputs: dict | None


class TrimStop(Exception):
    """Raised (by the solver or a strategy) to end the solve with ``status`` and ``message``.

    The solve returns a :class:`TrimResult` with that status, the message, and the best iterate.
    """

    def __init__(self, status: TrimStatus, message: str, exception: BaseException | None = None):
        super().__init__(message)
        self.status = status
        self.message = message
        self.exception = exception


class _Retry(Exception):
    """Internal: the step from an old Jacobian failed; retry it from a fresh one."""


# --------------------------------------------------------------------------- globalizations


class Globalization:
    """Base class of step-length control: how much of the limited step the solver takes.

    The subclass contract:

    1. Set :attr:`name`, the registry name.
    2. ``__init__`` takes the solver's options as keyword arguments (those of
       ``TrimResult.options``: ``max_backtracks``, ``epsilon``, ...) and ignores the ones it
       does not use (``**options``). One instance serves one solve.
    3. :meth:`globalize` receives the current iterate, the step (limited, inside the bounds)
       and the trial point ``current.x + dx`` already evaluated, and returns
       ``(alpha, point)``: the accepted point at ``current.x + alpha * dx`` and ``alpha``.
    4. It evaluates further points only through ``evaluate(x)`` (one ``evaluate`` call of the
       base run alone, counted by the solver), and never outside the bounds (``alpha`` in
       ``[0, 1]`` keeps a point inside).
    5. It appends a dict ``{"alpha": float, "norm": float, "rejected": str}`` to
       ``record.trials`` for every trial it rejects (``norm`` as :attr:`Point.norm`).
    6. Returning ``trial`` itself keeps the finite-difference Jacobian evaluated in its batch;
       any other point gets its Jacobian from the Jacobian update (:class:`JacobianUpdate`).
    7. A returned point with non-finite residuals stops the solve with status ``nan``; raise
       :class:`TrimStop` to stop with another status.
    8. It must not modify its arguments (apart from ``record.trials``), and it knows nothing
       about the model: values are in the problem's own units.
    """

    #: Registry name.
    name: str = ""

    def __init__(self, **options: Any):
        pass

    def globalize(
        self,
        current: Point,
        dx: np.ndarray,
        trial: Point,
        evaluate: Callable[[np.ndarray], Point],
        record: TrimIteration,
    ) -> tuple[float, Point]:
        """Choose the next iterate along ``dx``.

        Parameters
        ----------
        current : Point
            The current iterate (finite residuals).
        dx : ndarray, shape (n,)
            The limited step inside the bounds, in the variables' units.
        trial : Point
            ``current.x + dx``, evaluated (its norm may be ``nan``).
        evaluate : callable
            ``evaluate(x) -> Point`` runs ``x`` (variables' units) alone.
        record : TrimIteration
            The record of the current iterate (append rejected trials to ``record.trials``).

        Returns
        -------
        alpha : float
            Fraction of ``dx`` taken.
        point : Point
            The accepted point.
        """
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


#: Registry of globalizations by name (``solve(globalization=...)``); iterating gives the names.
GLOBALIZATIONS: dict[str, type[Globalization]] = {}


def register_globalization(cls: type[Globalization], name: str | None = None) -> type[Globalization]:
    """Register a globalization class under ``name`` (default ``cls.name``).

    Parameters
    ----------
    cls : type
        Subclass of :class:`Globalization` (see its contract).
    name : str, optional
        Registry name; default ``cls.name``. An existing name is replaced.

    Returns
    -------
    type
        ``cls``, so the function can be used as a class decorator.
    """
    return _register(GLOBALIZATIONS, Globalization, "register_globalization", cls, name)


@register_globalization
class NoGlobalization(Globalization):
    """``"none"`` (the paper): always take the whole limited step."""

    name = "none"

    def globalize(self, current, dx, trial, evaluate, record):
        return 1.0, trial


@register_globalization
class Backtracking(Globalization):
    """``"backtracking"``: halve a step that does not reduce the residual norm.

    If the trial's norm is larger than the current one (or not finite), the step is halved
    up to ``max_backtracks`` times (one extra run each) until the norm does not increase; if
    no trial qualifies, the one with the smallest finite norm is taken (all non-finite: stop
    with ``nan``).
    """

    name = "backtracking"

    def __init__(self, *, max_backtracks: int = 4, **options: Any):
        self.max_backtracks = max_backtracks

    def globalize(self, current, dx, trial, evaluate, record):
        if np.isfinite(trial.norm) and not trial.norm > current.norm:
            return 1.0, trial
        trials = [(1.0, trial)]
        record.trials.append({"alpha": 1.0, "norm": trial.norm, "rejected": "backtracking"})
        a = 1.0
        for _ in range(self.max_backtracks):
            a *= 0.5
            pb = evaluate(current.x + a * dx)
            trials.append((a, pb))
            if np.isfinite(pb.norm) and pb.norm <= current.norm:
                return a, pb
            record.trials.append({"alpha": a, "norm": pb.norm, "rejected": "backtracking"})
        finite = [t for t in trials if np.isfinite(t[1].norm)]
        if not finite:
            raise TrimStop(
                TrimStatus.NAN,
                f"non-finite residuals at every backtracking trial from iterate {record.iteration}",
            )
        return min(finite, key=lambda t: t[1].norm)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(max_backtracks={self.max_backtracks!r})"


# --------------------------------------------------------------------------- the solver


def _lookup(what: str, value: Any, registry: dict) -> Any:
    if not isinstance(value, str):
        raise TypeError(
            f"{what} must be a name, one of {', '.join(registry)}; got {value!r} ({type(value).__name__})"
        )
    if value not in registry:
        raise ValueError(f"unknown {what} {value!r}; known: {', '.join(registry)}")
    return registry[value]


def _names(idx, names) -> str:
    return ", ".join(repr(names[i]) for i in idx)


class _Jacobian:
    """The solver's current Jacobian and its provenance."""

    __slots__ = ("J", "age", "nan", "source")

    def __init__(self):
        self.J: np.ndarray | None = None
        self.age = 0
        self.source: str | None = None
        self.nan: str | None = None  # why the last stencil gave no Jacobian

    def fresh(self, J: np.ndarray | None, nan: str | None = None):
        self.J, self.age, self.source, self.nan = J, 0, "finite_difference", nan

    def discard(self):
        self.J = None


class _Solver:
    """One solve: holds the problem, options, strategies, counters and the iteration state."""

    def __init__(self, problem: TrimProblem, x0, opts: dict, strategy: JacobianStrategy, initial_state: Any):
        self.problem = problem
        self.o = opts
        variables = tuple(problem.variables)
        residuals = tuple(problem.residuals)
        if not variables:
            raise ValueError("the trim problem declares no variables")
        if not residuals:
            raise ValueError("the trim problem declares no residuals")
        for kind, items in (("variable", variables), ("residual", residuals)):
            names = [it.name for it in items]
            dup = sorted({nm for nm in names if names.count(nm) > 1})
            if dup:
                raise ValueError(f"duplicate {kind} names: {', '.join(dup)}")
        self.variables, self.residuals = variables, residuals
        self.n, self.m = len(variables), len(residuals)
        self.vnames = tuple(v.name for v in variables)
        self.rnames = tuple(r.name for r in residuals)
        self.lower = np.array([v.lower for v in variables], dtype=float)
        self.upper = np.array([v.upper for v in variables], dtype=float)
        self.h = np.array([v.perturbation for v in variables], dtype=float)
        self.xs = np.array([v.scale for v in variables], dtype=float)
        self.rs = np.array([r.scale for r in residuals], dtype=float)
        ms = opts["max_step"]
        if ms is None:
            self.max_step = np.array([v.max_step for v in variables], dtype=float)
        else:
            self.max_step = _check_max_step(ms, self.n)
        if x0 is None:
            x0 = problem.initial_guess()
        x0 = np.asarray(x0, dtype=float).reshape(-1)
        if x0.size != self.n:
            raise ValueError(f"x0 has {x0.size} values, the problem has {self.n} variables")
        if not np.all(np.isfinite(x0)):
            raise ValueError("x0 must be finite")
        outside = np.flatnonzero((x0 < self.lower) | (x0 > self.upper))
        if outside.size:  # an error, never a silent clip: the user asked for a point that is not allowed
            j = int(outside[0])
            v = variables[j]
            unit = f" {v.unit}" if v.unit else ""
            raise ValueError(f"x0[{v.name}] = {x0[j]:g}{unit}: outside the bounds {v.lower:g}..{v.upper:g}{unit} "
                             f"of {v.name}")
        self.x0 = x0.copy()
        # the strategies of this solve
        self.strategy = strategy
        self.initial_state = initial_state
        self.limiter: Limiter = LIMITERS[opts["limiter"]]
        self.globalization: Globalization = GLOBALIZATIONS[opts["globalization"]](**opts)
        self.update: JacobianUpdate = JACOBIAN_UPDATES[opts["jacobian_update"]](**opts)
        # counters and state
        self.nsim = self.nrhs = self.nrev = self.ncalls = 0
        self.t0 = time.perf_counter()
        self.history: list[TrimIteration] = []
        self.last_jac: np.ndarray | None = None
        self.jac = _Jacobian()
        self.cur: Point | None = None
        self.best: tuple[int, Point] | None = None
        self.initial_jacobian: np.ndarray | None = None
        self.probe: tuple[int, np.ndarray] | None = None  # (iterate, residuals) of its run continued, once run
        self.settle_checked = 0  # the iteration of the last settling check

    def set_initial_jacobian(self, J: Any) -> None:
        """Start from the Jacobian ``J`` (shape (m, n), finite; see ``solve(initial_jacobian=...)``)."""
        try:
            arr = np.array(J, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"initial_jacobian must be an array of numbers; got {_type_name(J)}") from None
        if arr.shape != (self.m, self.n):
            raise ValueError(
                f"initial_jacobian must have shape ({self.m}, {self.n}) (residuals, variables); got {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise ValueError("initial_jacobian must be finite")
        self.initial_jacobian = arr

    # ------------------------------------------------------------------ the procedure
    def run(self, callback) -> TrimResult:
        """Iterate until a stop; the paper's procedure, one call per stage."""
        k = 0
        try:
            if self.initial_jacobian is not None:
                # a given Jacobian: the starting point alone, the Jacobian carried (age 1)
                self.cur, _, _ = self.evaluate(self.x0, stencil=False)
                self.jac.J, self.jac.age, self.jac.source = self.initial_jacobian, 1, "initial"
                self.last_jac = self.initial_jacobian.copy()
            else:
                # evaluate the starting point with its stencil: the first Jacobian comes in the same batch
                self.cur, J, nan_msg = self.evaluate(self.x0, stencil=self.o["max_iterations"] > 0)
                if J is not None or nan_msg is not None:
                    self.jac.fresh(J, nan_msg)
            while True:
                rec = self.record(k, self.cur)
                self.test_convergence(k, rec, callback)
                self.cur = self.step(k, rec)
                k += 1
        except TrimStop as stop:
            return self.result(stop.status, stop.message, stop.exception, k)

    def step(self, k: int, rec: TrimIteration) -> Point:
        """From the current iterate to the next; raises TrimStop when no step is possible."""
        cur = self.cur
        assert cur is not None  # run() evaluated the starting point first
        while True:
            try:
                J = self.jacobian()
                dx, held = self.newton(k, cur, J, rec)
                x_new, dx = self.limit(k, cur, dx, held, J, rec)
                trial = self.evaluate_step(k, cur, x_new, dx, J)
                new, J_new, nan_new = self.globalize(k, cur, dx, trial, rec)
            except _Retry:  # the step from an old Jacobian failed: the same step from a fresh one
                self.jac.discard()
                continue
            self.accept(cur, new, J_new, nan_new, rec)
            return new

    # ------------------------------------------------------------------ the stages
    def jacobian(self) -> np.ndarray:
        """The Jacobian at the current iterate: the one in hand, or a fresh one differenced now."""
        if self.jac.J is None:
            if self.jac.nan is not None:
                raise TrimStop(TrimStatus.NAN, self.jac.nan)
            self.fresh_jacobian_at_current()
        assert self.jac.J is not None  # fresh_jacobian_at_current() gives one or raises TrimStop
        return self.jac.J

    def newton(self, k: int, cur: Point, J: np.ndarray, rec: TrimIteration):
        """Scaled SVD Newton step; variables on a bound that it pushes outward are held there."""
        ns = newton_step(J, cur.r, self.xs, self.rs, self.o["rcond"])
        self._describe_jacobian(rec, ns)
        rec.newton_step = ns.dx.copy()
        scaled_now = float(np.linalg.norm(cur.r / self.rs))
        if ns.predicted_norm > (1.0 - _SINGULAR_PROGRESS) * scaled_now:
            # the linear model promises no decrease: rank-deficient (or least-squares
            # minimum of an overdetermined problem) with the rest already solved
            self._retry_or_stop(TrimStatus.SINGULAR_JACOBIAN, self._singular_message, ns)
        if not np.all(np.isfinite(ns.dx)):
            raise TrimStop(TrimStatus.SINGULAR_JACOBIAN, f"non-finite Newton step from iterate {k}")
        dx = ns.dx
        # active set: a variable sitting on a bound that the step pushes outward is held
        # there, and the step is re-solved for the others (least squares)
        held = ((cur.x >= self.upper) & (dx > 0)) | ((cur.x <= self.lower) & (dx < 0))
        if np.any(held):
            dx = np.zeros(self.n)
            if not np.all(held):
                free = ~held
                dx[free] = newton_step(J[:, free], cur.r, self.xs[free], self.rs, self.o["rcond"]).dx
            rec.newton_step = dx.copy()
        return dx, held

    def limit(self, k: int, cur: Point, dx: np.ndarray, held: np.ndarray, J: np.ndarray, rec: TrimIteration):
        """The limiter, then the bounds. Returns the new point and the step to it."""
        dx, limited = self.limiter(dx, self.max_step, J, cur.r, self.xs, self.rs)
        dx = np.asarray(dx, dtype=float)
        limited = np.asarray(limited, dtype=bool)
        if dx.shape != (self.n,) or limited.shape != (self.n,):
            raise ValueError(
                f"limiter {self.o['limiter']!r} returned shapes {dx.shape} and {limited.shape}, expected ({self.n},)"
            )
        target = cur.x + dx
        x_new = np.clip(target, self.lower, self.upper)
        at_bound = held | (target != x_new)
        dx = x_new - cur.x
        rec.limited, rec.at_bound = limited, at_bound
        # blocked: bounds hold some variables and the move left is at round-off level
        tiny = bool(np.all(np.abs(dx) <= 1e-12 * np.maximum(np.abs(cur.x), self.xs)))
        blocked = tiny and bool(np.any(at_bound))
        if blocked:
            self._retry_or_stop(
                TrimStatus.BOUNDS,
                lambda: (
                    f"the Newton step is blocked by the bounds of {_names(np.flatnonzero(at_bound), self.vnames)}"
                ),
            )
        elif not np.any(x_new != cur.x):
            self._retry_or_stop(
                TrimStatus.STALLED,
                lambda: (
                    f"the Newton step from iterate {k} no longer changes x (round-off); "
                    f"epsilon={self.o['epsilon']:g} is below what this problem can reach"
                ),
            )
        return x_new, dx

    def evaluate_step(self, k: int, cur: Point, x_new: np.ndarray, dx: np.ndarray, J: np.ndarray):
        """Evaluate the new point, with its stencil when the Jacobian update asks for a fresh Jacobian there."""
        last = k + 1 >= self.o["max_iterations"]
        stencil = not last and self.update.difference_next(self.jac.age + 1)
        if stencil and self.o["probe_convergence"]:
            # when the linear model says the step lands inside epsilon, run the base point alone
            # first: if it has converged, the perturbation runs of this iterate are not needed
            predicted = self.norm(cur.r + J @ dx)
            if np.isfinite(predicted) and predicted < self.o["epsilon"]:
                probe, _, _ = self.evaluate(x_new, stencil=False)
                if np.isfinite(probe.norm) and probe.norm < self.o["epsilon"]:
                    return probe, None, None
        return self.evaluate(x_new, stencil=stencil)

    def globalize(self, k: int, cur: Point, dx: np.ndarray, trial, rec: TrimIteration):
        """Take the whole step or part of it (:class:`Globalization`); returns (point, J, nan message)."""
        pt, J_t, nan_t = trial
        if (not np.isfinite(pt.norm) or pt.norm > cur.norm) and self.update.retry(self.jac.age):
            # a step from an old Jacobian made things worse: refresh at the current point, retry
            rec.trials.append({"alpha": 1.0, "norm": pt.norm, "rejected": "stale_jacobian"})
            raise _Retry
        alpha, new = self.globalization.globalize(cur, dx, pt, self._evaluate_alone, rec)
        if not np.isfinite(new.norm):
            bad = np.flatnonzero(~np.isfinite(new.r))
            rec.trials.append({"alpha": alpha, "norm": new.norm, "rejected": "nan"})
            raise TrimStop(
                TrimStatus.NAN,
                f"non-finite residuals ({_names(bad, self.rnames)}) at the step from iterate {k}",
            )
        rec.alpha = alpha
        if new is pt:
            return new, J_t, nan_t
        return new, None, None

    def accept(self, cur: Point, new: Point, J_new, nan_new, rec: TrimIteration):
        """Move to ``new`` and carry the Jacobian to it (:class:`JacobianUpdate`)."""
        rec.step = new.x - cur.x
        jac = self.jac
        self.update.observe(jac.age, cur.norm, new.norm)
        if J_new is not None or nan_new is not None:  # differenced in the new point's batch
            jac.fresh(J_new, nan_new)
            return
        if jac.J is None:
            return
        J = self.update.update(jac.J, new.x - cur.x, new.r - cur.r, self.xs)
        if J is None:
            jac.discard()
            return
        if J is not jac.J:
            self.last_jac = J
        jac.J, jac.source = J, self.update.source
        jac.age += 1
        if not self.update.keep(cur.norm, new.norm):
            jac.discard()

    def test_convergence(self, k: int, rec: TrimIteration, callback):
        """Stop when converged, asked to by the callback, or at the iteration limit."""
        stop_cb = False
        if callback is not None:
            try:
                stop_cb = bool(callback(rec))
            except StopIteration:
                stop_cb = True
        cur = self.cur
        assert cur is not None  # run() evaluated the starting point first
        if not np.isfinite(cur.norm):
            bad = np.flatnonzero(~np.isfinite(cur.r))
            raise TrimStop(
                TrimStatus.NAN, f"non-finite residuals ({_names(bad, self.rnames)}) at iterate {k}"
            )
        if cur.norm < self.o["epsilon"]:
            raise TrimStop(
                TrimStatus.CONVERGED,
                f"converged in {k} iterations: norm {cur.norm:.3e} < {self.o['epsilon']:g}",
            )
        if stop_cb:
            raise TrimStop(TrimStatus.CALLBACK, f"stopped by the callback at iterate {k}")
        if k >= self.o["max_iterations"]:
            raise TrimStop(*self._limit_reason(k))
        self.check_settling(k)

    def check_settling(self, k: int):
        """With ``settle_window`` w > 0: once the best norm has not fallen below :data:`STALL_RATIO` of the best
        w iterations earlier (and w iterations after the last check), run the best iterate once more from its own
        end state; if its residuals change as :func:`~rotortrim.solver.diagnosis.settling` defines, the runs do not
        settle and more iterations on them cannot converge: stop with ``not_settling``."""
        w = self.o["settle_window"]
        if w <= 0 or k < w or k < self.settle_checked + w or self.best is None:
            return
        norms = [h.norm for h in self.history]
        if not np.all(np.isfinite(norms)) or min(norms) < STALL_RATIO * min(norms[: k + 1 - w]):
            return
        self.settle_checked = k
        best_k, pt = self.best
        if pt.state is None or not np.all(np.isfinite(pt.r)):
            return
        R, _, _ = self.run_batch(pt.x[None, :], pt.state)
        self.probe = (best_k, R[0].copy())
        found = settling(pt.r, R[0], self.rs, self.o["epsilon"], self.rnames)
        if found is not None:
            raise TrimStop(TrimStatus.NOT_SETTLING, f"the norm stalled for {w} iterations (best {pt.norm:.3e} at "
                                                    f"iterate {best_k}) and {found.text}")

    # ------------------------------------------------------------------ evaluation
    def norm(self, r: np.ndarray) -> float:
        if not np.all(np.isfinite(r)):
            return math.nan
        if self.o["norm"] == "scaled":
            return float(np.linalg.norm(r / self.rs))
        return float(np.linalg.norm(r))

    def warm(self) -> Any:
        if self.o["warm_start"] and self.cur is not None and self.cur.state is not None:
            return self.cur.state
        return self.initial_state

    def run_batch(self, X: np.ndarray, warm: Any, stencil: Any = None):
        """Call the problem on a batch (``stencil``: the finite-difference stencil whose ``X`` this is, rule 3
        of :class:`TrimProblem`); validate; count. Returns (R, states, outputs)."""
        n_runs = X.shape[0]
        self.ncalls += 1
        try:
            ev = self.problem.evaluate(X.copy(), warm_start=warm, stencil=stencil)
        except Exception as exc:  # the problem's own failure becomes a status
            raise TrimStop(
                TrimStatus.ERROR, f"problem.evaluate raised {type(exc).__name__}: {exc}", exc
            ) from exc
        if not isinstance(ev, Evaluation):
            ev = Evaluation(residuals=ev)
        try:
            R = np.asarray(ev.residuals, dtype=float)
            if R.size != n_runs * self.m or (R.ndim == 2 and R.shape != (n_runs, self.m)):
                raise ValueError(f"expected residuals of shape ({n_runs}, {self.m}), got {R.shape}")
            R = R.reshape(n_runs, self.m)
        except (TypeError, ValueError) as exc:
            raise TrimStop(TrimStatus.ERROR, f"problem.evaluate returned bad residuals: {exc}", exc) from exc
        for what, seq in (("states", ev.states), ("outputs", ev.outputs)):
            if seq is not None and len(seq) != n_runs:
                raise TrimStop(
                    TrimStatus.ERROR,
                    f"problem.evaluate returned {len(seq)} {what} for {n_runs} runs",
                )
        self.nsim += int(n_runs if ev.simulations is None else ev.simulations)
        self.nrhs += int(ev.rhs_evaluations or 0)
        self.nrev += int(ev.revolutions or 0)
        return R, ev.states, ev.outputs

    def evaluate(self, x: np.ndarray, stencil: bool):
        """Evaluate ``x`` alone, or with its stencil. Returns (Point, J or None, nan message or None)."""
        warm = self.warm()
        if stencil:
            st = self.strategy.stencil(x, self.h, self.lower, self.upper)
            R, states, outputs = self.run_batch(st.X, warm, st)
        else:
            st = None
            R, states, outputs = self.run_batch(x[None, :], warm)
        r = R[0].copy()
        pt = Point(
            x.copy(),
            r,
            self.norm(r),
            None if states is None else states[0],
            None if outputs is None else outputs[0],
        )
        J, nan_msg = None, None
        if st is not None:
            J, nan_msg = self._jac_from(st, R)
        return pt, J, nan_msg

    def _evaluate_alone(self, x: np.ndarray) -> Point:
        """``evaluate(x)`` as handed to a globalization: the base run alone, inside the bounds."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n,) or np.any(x < self.lower) or np.any(x > self.upper):
            raise ValueError(
                f"globalization {self.o['globalization']!r} evaluated a point outside the bounds: {x}"
            )
        return self.evaluate(x, stencil=False)[0]

    def _jac_from(self, st, R):
        bad_rows = ~np.all(np.isfinite(R[1:]), axis=1)
        if np.any(bad_rows):
            bad_vars = sorted(
                {int(j) for j in np.flatnonzero(np.abs(st.weights[:, 1:][:, bad_rows]).sum(axis=1))}
            )
            return None, ("non-finite residuals in the perturbed runs of " + _names(bad_vars, self.vnames))
        J = st.jacobian(R)
        self.last_jac = J
        return J, None

    def fresh_jacobian_at_current(self):
        """Finite-difference Jacobian about the current point (its base run is known)."""
        cur = self.cur
        assert cur is not None  # run() evaluated the starting point first
        st = self.strategy.stencil(cur.x, self.h, self.lower, self.upper)
        warm = self.warm()
        if self.o["warm_start"] and cur.state is not None:
            # The perturbed runs start from the base run's *settled* state, not from the
            # state the base run itself started from; differencing them against that
            # base residual would mix in whatever transient it had left. Re-run the base
            # in the same batch so that every run of the difference starts alike.
            R, _, _ = self.run_batch(st.X, warm, st)
        else:
            Rp, _, _ = self.run_batch(st.X[1:], warm)
            R = np.vstack([cur.r[None, :], Rp])
        J, nan_msg = self._jac_from(st, R)
        if J is None:
            raise TrimStop(TrimStatus.NAN, nan_msg)
        self.jac.fresh(J)

    # ------------------------------------------------------------------ records, messages
    def record(self, k: int, pt: Point) -> TrimIteration:
        rec = TrimIteration(
            iteration=k,
            x=pt.x.copy(),
            residuals=pt.r.copy(),
            norm=pt.norm,
            nsim=self.nsim,
            nrhs=self.nrhs,
            elapsed_s=time.perf_counter() - self.t0,
            nrev=self.nrev,
        )
        if self.jac.J is not None:
            self._describe_jacobian(rec, newton_step(self.jac.J, pt.r, self.xs, self.rs, self.o["rcond"]))
        self.history.append(rec)
        if self.best is None or (np.isfinite(pt.norm) and not pt.norm >= self.best[1].norm):
            self.best = (k, pt)
        return rec

    def _describe_jacobian(self, rec: TrimIteration, ns: NewtonStep):
        assert self.jac.J is not None  # called only with a Jacobian in hand
        rec.jacobian = self.jac.J.copy()
        rec.jacobian_source = self.jac.source
        rec.condition = ns.condition
        rec.rank = ns.rank

    def _retry_or_stop(self, status: TrimStatus, message: Callable[..., str], *args):
        """A failed step: retry from a fresh Jacobian if the update says so, else stop."""
        if self.update.retry(self.jac.age):
            raise _Retry
        raise TrimStop(status, message(*args))

    def _singular_message(self, ns: NewtonStep) -> str:
        if ns.singular:
            head = f"the Jacobian is singular (rank {ns.rank} of {min(self.m, self.n)}, condition {ns.condition:.3g})"
        else:
            head = f"least-squares minimum reached ({self.m} residuals, rank {ns.rank})"
        parts = [head]
        if ns.null_residuals:
            parts.append(
                f"residual(s) {_names(ns.null_residuals, self.rnames)} cannot be changed by the variables"
            )
        if ns.null_variables:
            parts.append(f"variable(s) {_names(ns.null_variables, self.vnames)} have no effect or act alike")
        parts.append("no further progress is possible")
        return "; ".join(parts)

    def _limit_reason(self, k: int) -> tuple[TrimStatus, str]:
        prev = self.history[-2] if len(self.history) >= 2 else None
        assert self.cur is not None  # asked at the iteration limit, after the starting point
        msg = f"not converged in {k} iterations (norm {self.cur.norm:.3e} >= {self.o['epsilon']:g})"
        if prev is not None and prev.rank is not None and prev.rank < min(self.m, self.n):
            msg += "; the Jacobian was rank-deficient"
        if prev is not None and prev.at_bound is not None and np.any(prev.at_bound):
            names = _names(np.flatnonzero(prev.at_bound), self.vnames)
            return TrimStatus.BOUNDS, msg + f"; the step was still held by the bounds of {names}"
        if prev is not None and prev.limited is not None and np.any(prev.limited):
            names = _names(np.flatnonzero(prev.limited), self.vnames)
            return TrimStatus.LIMITER_ACTIVE, msg + f"; the limiter was still active on {names}"
        return TrimStatus.MAX_ITERATIONS, msg

    def result(self, status, message, exception, k) -> TrimResult:
        if status is None:  # pragma: no cover - defensive
            status, message = TrimStatus.ERROR, "internal error: no status"
        if self.best is None:
            # failed before the first iterate was recorded (the problem raised at x0)
            pt = Point(self.x0.copy(), np.full(self.m, np.nan), math.nan, None, None)
            best_k = 0
        elif status == TrimStatus.CONVERGED:
            assert self.cur is not None  # converged at the current iterate
            pt, best_k = self.cur, k
        else:
            best_k, pt = self.best
            message += f"; returning the best iterate ({best_k}, norm {pt.norm:.3e})"
        if status == TrimStatus.CONVERGED:
            sing = [h.iteration for h in self.history if h.rank is not None and h.rank < min(self.m, self.n)]
            if sing:
                message += "; note: the Jacobian was rank-deficient"
        diagnosis = self._diagnose(pt, best_k) if status in _DIAGNOSED and self.best is not None else None
        if status == TrimStatus.NAN and diagnosis is not None and diagnosis.kind in _NAN_SAYS_WHY:
            diagnosis = None  # a step that went non-finite says more than "still converging" or "wanders"
        opts = dict(self.o)
        opts["jacobian"] = self.strategy.name or type(self.strategy).__name__
        if opts["max_step"] is not None:
            opts["max_step"] = np.broadcast_to(np.asarray(opts["max_step"], float), (self.n,)).tolist()
        return TrimResult(
            success=status == TrimStatus.CONVERGED,
            status=status,
            message=message,
            x=pt.x.copy(),
            residuals=pt.r.copy(),
            residual_norm=pt.norm,
            nit=k,
            nsim=self.nsim,
            nrhs=self.nrhs,
            nrev=self.nrev,
            ncalls=self.ncalls,
            elapsed_s=time.perf_counter() - self.t0,
            history=self.history,
            jac=None if self.last_jac is None else self.last_jac.copy(),
            state=pt.state,
            outputs=pt.outputs,
            variable_names=self.vnames,
            variable_units=tuple(v.unit for v in self.variables),
            residual_names=self.rnames,
            residual_units=tuple(r.unit for r in self.residuals),
            best_iteration=best_k,
            options=opts,
            exception=exception,
            diagnosis=diagnosis,
        )

    def _diagnose(self, pt: Point, best_k: int) -> Diagnosis:
        """Why the trim failed (:func:`rotortrim.solver.diagnosis.diagnose`), from the Jacobian at the best
        iterate (else the last one) and, with ``probe_failure``, one more run of it from its own end state."""
        rec = self.history[best_k] if best_k < len(self.history) else None
        J = rec.jacobian if rec is not None and rec.jacobian is not None else self.last_jac
        probe = None
        if self.probe is not None and self.probe[0] == best_k:  # the settling check ran it already
            probe = self.probe[1]
        elif self.o["probe_failure"] and pt.state is not None and np.all(np.isfinite(pt.r)):
            try:
                R, _, _ = self.run_batch(pt.x[None, :], pt.state)
                probe = R[0]
            except TrimStop:
                probe = None
        return diagnose(self.history, pt.x, pt.r, J, x_scale=self.xs, r_scale=self.rs, lower=self.lower,
                        upper=self.upper, variable_names=self.vnames,
                        variable_units=tuple(v.shown_unit for v in self.variables),
                        variable_factors=tuple(v.display_factor for v in self.variables), residual_names=self.rnames,
                        epsilon=self.o["epsilon"], probe=probe)


# --------------------------------------------------------------------------- argument checks

_REAL = (int, float, np.integer, np.floating)
_INTEGER = (int, np.integer)


def _type_name(value: Any) -> str:
    return type(value).__name__


def _check_real(name: str, value: Any, allowed: str, ok: Callable[[float], bool]) -> float:
    """A real number (Python or numpy scalar, not bool) with ``ok(value)``; ``allowed`` says what is allowed."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, _REAL):
        raise TypeError(f"{name} must be {allowed}; got {value!r} ({_type_name(value)})")
    v = float(value)
    if not (math.isfinite(v) and ok(v)):
        raise ValueError(f"{name} must be {allowed}; got {value!r}")
    return v


def _check_int(name: str, value: Any, minimum: int) -> int:
    """An integer (Python or numpy, not bool) >= ``minimum``."""
    allowed = f"an integer >= {minimum}"
    if isinstance(value, bool | np.bool_) or not isinstance(value, _INTEGER):
        raise TypeError(f"{name} must be {allowed}; got {value!r} ({_type_name(value)})")
    if value < minimum:
        raise ValueError(f"{name} must be {allowed}; got {value!r}")
    return int(value)


def _check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be True or False; got {value!r} ({_type_name(value)})")
    return bool(value)


def _check_max_step(value: Any, n: int | None = None) -> np.ndarray:
    """``max_step``: a number, or one per variable (``n`` of them), each > 0 (``inf`` for no limit)."""
    allowed = "a number or one number per variable, each > 0 (inf for no limit)"
    arr = None
    if not isinstance(value, str | bytes | bool | np.bool_):
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):  # pragma: no cover - ragged input
            arr = None
    if arr is None or arr.dtype.kind not in "iuf":
        raise TypeError(f"max_step must be {allowed}; got {value!r} ({_type_name(value)})")
    arr = arr.astype(float)
    if arr.ndim > 1 or (n is not None and arr.ndim == 1 and arr.size not in (1, n)):
        raise ValueError(f"max_step must be {allowed} ({n} variables here); got shape {arr.shape}")
    if np.any(~(arr > 0)):
        raise ValueError(f"max_step must be > 0 (inf for no limit); got {value!r}")
    return arr if n is None else np.broadcast_to(arr, (n,)).copy()


# --------------------------------------------------------------------------- solve


#: the keywords of the contract each ``evaluate`` method lacks (:func:`_check_problem`), by its function
_MISSING_KEYWORDS: weakref.WeakKeyDictionary[Any, tuple[str, ...]] = weakref.WeakKeyDictionary()


def _check_problem(problem) -> None:
    """A :class:`TrimProblem` whose ``evaluate`` takes the batch the contract describes (rules 1-3)."""
    if not isinstance(problem, TrimProblem):
        raise TypeError(f"problem must be a TrimProblem (rotortrim.solver.TrimProblem); got {_type_name(problem)}")
    function = getattr(problem.evaluate, "__func__", None)  # a method: its signature is its class's, checked once
    missing = _MISSING_KEYWORDS.get(function) if function is not None else None
    if missing is None:
        try:
            params = inspect.signature(problem.evaluate).parameters
        except (TypeError, ValueError):
            return
        takes_kwargs = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
        missing = tuple(k for k in ("warm_start", "stencil") if k not in params and not takes_kwargs)
        if function is not None:
            _MISSING_KEYWORDS[function] = missing
    if missing:
        raise TypeError(
            f"{type(problem).__name__}.evaluate must accept the keyword arguments warm_start and stencil "
            f"(TrimProblem rules 3 and 4); it lacks {', '.join(missing)}: define "
            "evaluate(self, X, warm_start=None, stencil=None)"
        )


def solve(
    problem: TrimProblem,
    x0=None,
    *,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
    jacobian: str | JacobianStrategy = "forward",
    jacobian_update: str = "none",
    warm_start: bool = False,
    globalization: str = "none",
    callback: Callable[[TrimIteration], Any] | None = None,
    limiter: str = "componentwise",
    max_step=None,
    norm: str = "raw",
    rcond: float = 1e-10,
    max_jacobian_age: int = 5,
    refresh_ratio: float = 0.5,
    max_backtracks: int = 4,
    initial_state: Any = None,
    probe_convergence: bool = False,
    initial_jacobian=None,
    probe_failure: bool = False,
    fallback_update: str | None = None,
    settle_window: int = 0,
) -> TrimResult:
    """Trim a problem with the limited Newton method of Friedman & Rand.

    All values are in the problem's own units: variables in those of their
    :class:`Variable`, residuals in those of their :class:`Residual`. Numbers may be
    Python or numpy scalars (not bools); integers must be integers.

    Parameters
    ----------
    problem : TrimProblem
        The problem (variables, residuals, batch ``evaluate``).
    x0 : array_like, shape (n_variables,), optional
        Starting point (variables' units); default ``problem.initial_guess()``. It must lie
        inside the bounds (``ValueError`` naming the variable otherwise, never a silent clip). Bounds (:attr:`Variable.lower`, :attr:`Variable.upper`) clip
        every step; a variable on a bound that the step pushes outward is held there and
        the step is re-solved for the others (``reason="bounds"`` once nothing can move).
    epsilon : float, optional
        Convergence threshold on the residual norm (strict ``<``; residual units, or
        scaled with ``norm="scaled"``), finite and >= 0. Default 1e-3, as in the paper.
    max_iterations : int, optional
        Most Newton steps, >= 0. Default 20 (the paper needs at most about 10).
    jacobian : str, JacobianStrategy or JacobianStrategy subclass, optional
        Finite-difference Jacobian: ``"forward"`` (default, the paper: base + n runs),
        ``"central"`` or ``"forward2"`` (base + 2n runs each), or any name in
        ``JACOBIAN_METHODS`` (:func:`register_jacobian`).
    jacobian_update : str, optional
        A name in :data:`JACOBIAN_UPDATES` (:func:`register_jacobian_update`).
        ``"none"`` (default, the paper): a finite-difference Jacobian every iteration,
        evaluated in the same batch as the iterate. ``"reuse"``: keep the Jacobian
        while the norm falls by at least ``refresh_ratio`` per step and its age is
        below ``max_jacobian_age``. ``"broyden"``: the same, with a good-Broyden
        rank-one update (in scaled variables) after each step. In both, a step from an
        old Jacobian that increases the norm is rejected and retried with a fresh one.
    warm_start : bool, optional
        Pass the settled state of the current iterate's base run
        (``Evaluation.states[0]``) as ``warm_start`` to later ``evaluate`` calls (the
        next iterate and its perturbed runs, backtracking trials, Jacobian refreshes).
        A Jacobian computed in a batch of its own then re-runs the base point in that
        batch, so that all differenced runs start from the same state. Default False.
    globalization : str, optional
        A name in :data:`GLOBALIZATIONS` (:func:`register_globalization`).
        ``"backtracking"``: if the new norm is larger than the current one (or not
        finite), halve the step up to ``max_backtracks`` times (one extra run each);
        if none is better, take the best trial. Default ``"none"`` (the paper).
    callback : callable, optional
        ``callback(record)`` with a :class:`TrimIteration` for each iterate; return
        True (or raise ``StopIteration``) to stop (``reason="callback"``).
    limiter : str, optional
        How ``max_step`` limits a step: a name in :data:`LIMITERS`
        (:func:`register_limiter`); built in ``"componentwise"`` (default, the paper),
        ``"uniform"``, ``"box"`` and ``"none"``, see :func:`limit_step`.
    max_step : float or array_like, optional
        Override of every variable's :attr:`Variable.max_step` (variables' units, > 0,
        ``inf`` for no limit): one number for all, or one per variable.
    norm : {"raw", "scaled"}, optional
        Convergence norm: Euclidean norm of the raw residuals (default, the paper) or
        of the residuals divided by :attr:`Residual.scale`.
    rcond : float, optional
        Relative singular-value cutoff of the scaled Newton system (dimensionless,
        finite, >= 0). Default 1e-10.
    max_jacobian_age : int, optional
        With reuse/broyden: iterations after which the Jacobian is recomputed
        regardless (>= 1). Default 5.
    refresh_ratio : float, optional
        With reuse/broyden: recompute the Jacobian after a step that reduced the norm by
        less than this factor (dimensionless, in (0, 1]). Default 0.5.
    max_backtracks : int, optional
        Most step halvings with ``globalization="backtracking"`` (>= 0). Default 4.
    initial_state : object, optional
        State passed as ``warm_start`` to the first ``evaluate`` call (and to all calls
        when ``warm_start`` is False).
    probe_convergence : bool, optional
        When the linearised model predicts that a step lands inside ``epsilon``, evaluate the
        new base point alone first and skip its perturbation runs if it has converged (saves
        the last iteration's n perturbed runs). Default False (the paper's procedure).
    initial_jacobian : array_like, shape (n_residuals, n_variables), optional
        A Jacobian to start from (residual units per variable unit), e.g. that of a neighbouring
        solution in a continuation: the starting point is then evaluated alone (no stencil) and the
        first step taken with this Jacobian, which counts as carried (age 1): a step from it that fails
        is retried from a fresh finite-difference Jacobian (:meth:`JacobianUpdate.retry`), and the
        Jacobian update decides as usual whether the next iterate is differenced. Default None: the
        first Jacobian is differenced with the starting point.
    probe_failure : bool, optional
        When the trim fails (``max_iterations``, ``limiter_active``, ``singular_jacobian``, ``bounds``,
        ``stalled``, ``nan`` after a finite iterate), run the best iterate once more, continued from its own end state, so that its
        :attr:`TrimResult.diagnosis` can tell a model that does not settle from the other causes (one more
        simulation, counted). Default False: the diagnosis from what the iteration saw.
    fallback_update : str, optional
        A name in :data:`JACOBIAN_UPDATES`: when the trim fails (the statuses ``probe_failure`` names) with
        ``jacobian_update``, it is solved once more from ``x0`` with this update instead (e.g. ``"none"``, the
        paper's Jacobian at every iterate, after a failed Broyden iteration); the counters add up, the message
        says so, and the second solve's result is returned. Default None: no second solve.
    settle_window : int, optional
        When > 0 (iterations): once the norm's best has not fallen below :data:`STALL_RATIO` (half) of its best
        ``settle_window`` iterations earlier, run the best iterate once more, continued from its own end state (one
        simulation, counted; at most once per window); if its residuals change by more than
        :data:`~rotortrim.solver.diagnosis.SETTLE_FRACTION` of their norm (and more than ``epsilon``), the model
        has not settled within its runs and further iterations on them cannot converge: the trim stops with
        ``not_settling`` (diagnosed, with that probe), and no ``fallback_update`` solve follows (another Jacobian
        update does not make the runs settle). Default 0: no check (the paper's procedure).

    Returns
    -------
    TrimResult
        ``success``, ``status``/``reason``, ``message``, ``x`` (the solution or the best
        iterate), counters, history, last Jacobian, settled state and outputs.

    Raises
    ------
    TypeError
        For an option of the wrong type (e.g. ``max_iterations=2.5``, ``epsilon="1e-3"``,
        ``warm_start=1``); the message names the option, the value and what is allowed.
    ValueError
        For an option out of range (``epsilon=nan``, ``max_iterations=-1``), an unknown
        strategy name, an invalid problem definition or a bad ``x0``. Failures of the
        problem itself (exceptions, bad data, non-finite residuals) are reported in the
        result instead.
    """
    _check_problem(problem)
    epsilon = _check_real("epsilon", epsilon, "a finite number >= 0", lambda v: v >= 0)
    max_iterations = _check_int("max_iterations", max_iterations, 0)
    max_jacobian_age = _check_int("max_jacobian_age", max_jacobian_age, 1)
    refresh_ratio = _check_real("refresh_ratio", refresh_ratio, "a number in (0, 1]", lambda v: 0 < v <= 1)
    max_backtracks = _check_int("max_backtracks", max_backtracks, 0)
    settle_window = _check_int("settle_window", settle_window, 0)
    rcond = _check_real("rcond", rcond, "a finite number >= 0", lambda v: v >= 0)
    if callback is not None and not callable(callback):
        raise TypeError(f"callback must be callable or None; got {callback!r} ({_type_name(callback)})")
    strategy = get_jacobian_strategy(jacobian)
    _lookup("jacobian_update", jacobian_update, JACOBIAN_UPDATES)
    _lookup("globalization", globalization, GLOBALIZATIONS)
    _lookup("limiter", limiter, LIMITERS)
    _lookup("norm", norm, dict.fromkeys(NORMS))
    if max_step is not None:
        _check_max_step(max_step)  # type and sign here, the length against the problem's variables
    if fallback_update is not None:
        _lookup("fallback_update", fallback_update, JACOBIAN_UPDATES)
    # the options as recorded in TrimResult.options (and handed to the strategies)
    opts = {
        "epsilon": epsilon,
        "max_iterations": max_iterations,
        "jacobian_update": jacobian_update,
        "warm_start": _check_bool("warm_start", warm_start),
        "globalization": globalization,
        "limiter": limiter,
        "max_step": max_step,
        "norm": norm,
        "rcond": rcond,
        "max_jacobian_age": max_jacobian_age,
        "refresh_ratio": refresh_ratio,
        "max_backtracks": max_backtracks,
        "probe_convergence": _check_bool("probe_convergence", probe_convergence),
        "probe_failure": _check_bool("probe_failure", probe_failure),
        "fallback_update": fallback_update,
        "settle_window": settle_window,
        "jacobian": strategy.name or type(strategy).__name__,
    }
    solver = _Solver(problem, x0, opts, strategy, initial_state)
    if initial_jacobian is not None:
        solver.set_initial_jacobian(initial_jacobian)
    res = solver.run(callback)
    if (fallback_update is None or fallback_update == jacobian_update or res.status not in _DIAGNOSED
            or res.status == TrimStatus.NOT_SETTLING):
        return res
    return _fall_back(res, problem, x0, {**opts, "jacobian_update": fallback_update}, strategy, initial_state,
                      initial_jacobian, callback)


def _fall_back(first: TrimResult, problem, x0, opts: dict, strategy, initial_state, initial_jacobian,
               callback) -> TrimResult:
    """The solve once more from ``x0`` with the fallback Jacobian update (``solve(fallback_update=...)``): its
    result, with both solves' counters and the first one's failure in the message."""
    solver = _Solver(problem, x0, opts, strategy, initial_state)
    if initial_jacobian is not None:
        solver.set_initial_jacobian(initial_jacobian)
    res = solver.run(callback)
    return dataclasses.replace(
        res, nsim=first.nsim + res.nsim, nrhs=first.nrhs + res.nrhs, nrev=first.nrev + res.nrev,
        ncalls=first.ncalls + res.ncalls, elapsed_s=first.elapsed_s + res.elapsed_s,
        message=f"{res.message} (jacobian_update {opts['jacobian_update']!r} after {first.options['jacobian_update']!r} "
                f"ended {first.reason} in {first.nit} iterations)",
    )
