"""Result objects of the trim solver: status codes, per-iteration records, the result.

:class:`TrimResult` follows scipy's ``OptimizeResult``: attribute access, item access
(``res["x"]``), ``success``, ``status``, ``message``, ``x``, ``nit``. On top of that it
carries the reason code, names and units, the cost counters, the full history, the
last Jacobian and the settled model state and outputs of the returned point.
:meth:`TrimResult.to_dict` gives plain JSON-serialisable data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from enum import IntEnum
from typing import Any

import numpy as np

__all__ = ["TrimIteration", "TrimResult", "TrimStatus", "to_jsonable"]


class TrimStatus(IntEnum):
    """Integer status of a trim; ``reason`` is the lower-case name.

    ========================  ===================================================
    ``CONVERGED`` (0)         residual norm below ``epsilon``
    ``MAX_ITERATIONS`` (1)    iteration limit reached
    ``LIMITER_ACTIVE`` (2)    iteration limit reached with the limiter still clipping
    ``SINGULAR_JACOBIAN`` (3) Jacobian rank-deficient and no further progress possible
    ``NAN`` (4)               a run returned non-finite residuals
    ``ERROR`` (5)             the problem raised an exception or returned bad data
    ``CALLBACK`` (6)          the callback asked to stop
    ``BOUNDS`` (7)            the step is blocked (or, at the limit, still held) by bounds
    ``STALLED`` (8)           the step no longer changes ``x`` (round-off floor)
    ``NOT_SETTLING`` (10)     the norm stopped falling and the best iterate's run,
                              continued, changed its residuals: the runs are too
                              short for the model to settle (``settle_window``)
    ========================  ===================================================

    (9 is a rotorcraft trim's ``beyond_limits``, :data:`rotortrim.solver.verdict.STATUS_BEYOND_LIMITS`.)
    """

    CONVERGED = 0
    MAX_ITERATIONS = 1
    LIMITER_ACTIVE = 2
    SINGULAR_JACOBIAN = 3
    NAN = 4
    ERROR = 5
    CALLBACK = 6
    BOUNDS = 7
    STALLED = 8
    NOT_SETTLING = 10

    @property
    def reason(self) -> str:
        """Lower-case reason code, e.g. ``"converged"``."""
        return self.name.lower()


def to_jsonable(value: Any) -> Any:
    """Convert arrays, numpy scalars, tuples and dicts to plain JSON data.

    Non-finite floats become ``None`` so that ``json.dumps(..., allow_nan=False)``
    works. Objects with a ``to_dict`` method are converted through it; other
    unknown objects become their ``repr``.

    Parameters
    ----------
    value : object
        Anything; numbers keep their values (and so their units), dict keys become ``str``.

    Returns
    -------
    object
        ``None``, bool, int, float, str, list or dict, recursively.
    """

    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if hasattr(value, "to_dict"):
        return to_jsonable(value.to_dict())
    return repr(value)


@dataclass
class TrimIteration:
    """Record of one iterate of the trim (iteration 0 is the starting point).

    Attributes
    ----------
    iteration : int
        Iterate number ``k``.
    x : ndarray
        Variables of the iterate.
    residuals : ndarray
        Residuals of the iterate (its base run).
    norm : float
        Convergence norm of ``residuals``.
    jacobian : ndarray or None
        Jacobian used for the step from this iterate (``None`` if no step was taken).
    jacobian_source : str or None
        ``"finite_difference"`` (computed at this iterate), ``"reused"`` or ``"broyden"``.
    condition : float
        Condition number of the scaled Jacobian (``nan`` if no step was taken).
    rank : int or None
        Numerical rank of the scaled Jacobian.
    newton_step : ndarray or None
        Unlimited Newton step.
    step : ndarray or None
        Step actually taken (after limiter, bounds and backtracking).
    alpha : float
        Fraction of the limited step that was taken (below 1 after backtracking).
    limited : ndarray of bool or None
        Per variable: the limiter reduced its change.
    at_bound : ndarray of bool or None
        Per variable: a bound clipped its change.
    trials : list of dict
        Rejected or backtracking trial points of this step: ``{"alpha", "norm"}``.
    nsim, nrhs, nrev : int
        Cumulative simulations, right-hand-side evaluations and main-rotor revolutions simulated when
        this iterate was recorded.
    elapsed_s : float
        Wall time since the start of the solve.
    """

    iteration: int
    x: np.ndarray
    residuals: np.ndarray
    norm: float
    jacobian: np.ndarray | None = None
    jacobian_source: str | None = None
    condition: float = math.nan
    rank: int | None = None
    newton_step: np.ndarray | None = None
    step: np.ndarray | None = None
    alpha: float = 1.0
    limited: np.ndarray | None = None
    at_bound: np.ndarray | None = None
    trials: list[dict] = field(default_factory=list)
    nsim: int = 0
    nrhs: int = 0
    elapsed_s: float = 0.0
    nrev: int = 0

    def to_dict(self) -> dict:
        """JSON-serialisable dict of the record."""
        return {f.name: to_jsonable(getattr(self, f.name)) for f in fields(self)}


@dataclass
class TrimResult:
    """Outcome of :func:`rotortrim.solver.solve`.

    Attributes
    ----------
    success : bool
        Whether the residual norm fell below ``epsilon``.
    status : TrimStatus
        Integer status (an ``IntEnum``).
    reason : str
        Reason code: ``"converged"``, ``"max_iterations"``, ``"limiter_active"``,
        ``"singular_jacobian"``, ``"nan"``, ``"error"``, ``"callback"``, ``"bounds"`` or
        ``"stalled"``.
    message : str
        Human-readable explanation.
    x : ndarray
        Solution, or the best iterate (lowest norm) if not converged.
    residuals : ndarray
        Residuals at ``x``.
    residual_norm : float
        Convergence norm at ``x``.
    nit : int
        Newton steps taken.
    nsim : int
        Simulations run (all evaluate calls together).
    nrhs : int
        Right-hand-side evaluations reported by the problem.
    nrev : int
        Main-rotor revolutions simulated, all runs together, as reported by the problem
        (:attr:`Evaluation.revolutions`; 0 where the problem does not count them).
    ncalls : int
        Calls of ``problem.evaluate``.
    elapsed_s : float
        Wall time of the solve.
    history : list of TrimIteration
        One record per iterate, starting point first.
    jac : ndarray or None
        Last Jacobian computed or updated.
    state : object
        Settled model state of the base run at ``x`` (``Evaluation.states[0]``).
    outputs : dict or None
        Derived outputs of the base run at ``x``.
    variable_names, variable_units, residual_names, residual_units : tuple of str
        Names and units, in the order of ``x`` and ``residuals``.
    best_iteration : int
        Index in ``history`` of the returned ``x``.
    options : dict
        Solver options used.
    exception : BaseException or None
        The exception raised by the problem (``reason="error"``); not in :meth:`to_dict`.
    diagnosis : Diagnosis or None
        Why a failed trim failed (:mod:`rotortrim.solver.diagnosis`: no equilibrium nearby, a fold, a
        limiter cycle, a model that does not settle ...); None for a converged trim and for failures
        that say why themselves (``nan``, ``error``, ``callback``).
    """

    success: bool
    status: TrimStatus
    message: str
    x: np.ndarray
    residuals: np.ndarray
    residual_norm: float
    nit: int
    nsim: int
    nrhs: int
    ncalls: int
    elapsed_s: float
    history: list[TrimIteration]
    jac: np.ndarray | None
    state: Any
    outputs: dict | None
    variable_names: tuple[str, ...]
    variable_units: tuple[str, ...]
    residual_names: tuple[str, ...]
    residual_units: tuple[str, ...]
    best_iteration: int = 0
    options: dict = field(default_factory=dict)
    exception: BaseException | None = None
    diagnosis: Any = None
    nrev: int = 0

    @property
    def reason(self) -> str:
        """Reason code (lower-case name of :attr:`status`)."""
        return TrimStatus(self.status).reason

    @property
    def explained_message(self) -> str:
        """:attr:`message`, and for a failed trim its :attr:`diagnosis` (``"...; diagnosis (KIND): TEXT"``)."""
        d = self.diagnosis
        return self.message if d is None else f"{self.message}; diagnosis ({d.kind}): {d.text}"

    @property
    def x_named(self) -> dict[str, float]:
        """``{variable name: value}`` of :attr:`x`."""
        return {n: float(v) for n, v in zip(self.variable_names, self.x, strict=True)}

    @property
    def residuals_named(self) -> dict[str, float]:
        """``{residual name: value}`` of :attr:`residuals`."""
        return {n: float(v) for n, v in zip(self.residual_names, self.residuals, strict=True)}

    def __getitem__(self, key: str) -> Any:
        try:
            return getattr(self, key)
        except AttributeError:
            raise KeyError(key) from None

    def keys(self) -> list[str]:
        """Field names, as for a scipy ``OptimizeResult``."""
        return [f.name for f in fields(self)] + ["reason", "x_named"]

    def to_dict(self, include_history: bool = True) -> dict:
        """JSON-serialisable dict (lists, not arrays; non-finite floats as ``None``).

        Parameters
        ----------
        include_history : bool, optional
            Include the per-iteration records. Default True.

        Returns
        -------
        dict
            All fields except ``exception``; ``status`` as int plus ``reason``;
            ``state`` only if it has a ``to_dict`` method.
        """
        out: dict[str, Any] = {}
        for f in fields(self):
            name = f.name
            if name in ("exception", "history", "state"):
                continue
            value = getattr(self, name)
            out[name] = int(value) if name == "status" else to_jsonable(value)
        out["reason"] = self.reason
        out["x_named"] = to_jsonable(self.x_named)
        if hasattr(self.state, "to_dict"):
            out["state"] = to_jsonable(self.state.to_dict())
        if include_history:
            out["history"] = [h.to_dict() for h in self.history]
        return out

    def __repr__(self) -> str:
        lines = [
            f"TrimResult(success={self.success}, reason={self.reason!r}, nit={self.nit}, "
            f"residual_norm={self.residual_norm:.3e}, nsim={self.nsim})",
            f"  message: {self.message}",
        ]
        for n, u, v in zip(self.variable_names, self.variable_units, self.x, strict=True):
            lines.append(f"  {n} = {v:.9g} {u}".rstrip())
        return "\n".join(lines)
