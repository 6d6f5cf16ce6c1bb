"""Limited Newton trim solver (Friedman & Rand, AIAA 2008-6361, section III).

Each iteration runs the base point and its finite-difference perturbations in one
batch, builds the Jacobian, solves ``J dx = -r`` in scaled form by SVD, limits each
variable's change (the paper's limiter, about 5 deg) and moves. It stops when the
Euclidean norm of the residuals is below ``epsilon`` (the paper's
``sqrt(u'^2 + v'^2 + w'^2 + p'^2 + q'^2 + r'^2) < eps``) and otherwise says why
(:class:`~rotortrim.solver.result.TrimStatus`), returning the best iterate.

Options beyond the paper (all off by default): Jacobian reuse or Broyden updates
between finite-difference Jacobians, warm starts of the model from the previous
base run's settled state, and backtracking on the step length.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import lsq_linear

from .jacobian import JacobianStrategy, get_jacobian_strategy
from .problem import Evaluation, TrimProblem
from .result import TrimIteration, TrimResult, TrimStatus

__all__ = [
    "GLOBALIZATIONS",
    "JACOBIAN_UPDATES",
    "LIMITERS",
    "NORMS",
    "NewtonStep",
    "limit_step",
    "newton_step",
    "solve",
]

#: Accepted values of ``solve(jacobian_update=...)``.
JACOBIAN_UPDATES = ("none", "reuse", "broyden")
#: Accepted values of ``solve(limiter=...)``.
LIMITERS = ("componentwise", "uniform", "box", "none")
#: Accepted values of ``solve(globalization=...)``.
GLOBALIZATIONS = ("none", "backtracking")
#: Accepted values of ``solve(norm=...)``.
NORMS = ("raw", "scaled")

#: A rank-deficient step must promise at least this relative decrease of the
#: (scaled) residual norm, otherwise the solver stops with ``singular_jacobian``.
_SINGULAR_PROGRESS = 1e-3
#: Weight above which a residual or variable is named in a singular-Jacobian message.
_NULL_WEIGHT = 0.3


class NewtonStep(NamedTuple):
    """Solution of the scaled Newton system (see :func:`newton_step`)."""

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
        Residuals.
    x_scale : ndarray, shape (n,), optional
        Typical variable magnitudes; default ones.
    r_scale : ndarray, shape (m,), optional
        Typical residual magnitudes; default ones.
    rcond : float, optional
        Relative singular-value cutoff. Default 1e-10.

    Returns
    -------
    NewtonStep
        ``dx``; ``condition`` (largest over smallest singular value of the scaled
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


def limit_step(
    dx: np.ndarray,
    max_step: np.ndarray,
    mode: str = "componentwise",
    J: np.ndarray | None = None,
    r: np.ndarray | None = None,
    x_scale: np.ndarray | None = None,
    r_scale: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply the step limiter.

    Parameters
    ----------
    dx : ndarray, shape (n,)
        Newton step.
    max_step : ndarray, shape (n,)
        Largest allowed change per variable (``inf`` for none).
    mode : {"componentwise", "uniform", "box", "none"}, optional
        ``"componentwise"`` (default, the paper): clip each change independently.
        ``"uniform"``: scale the whole step so that the largest ``|dx_j| / max_step_j``
        is 1 (keeps the direction). ``"box"``: when the Newton step leaves the box
        ``|dx_j| <= max_step_j``, take the step inside the box that minimises the
        linearised residual ``||(r + J dx) / r_scale||`` (bounded linear least squares;
        needs ``J`` and ``r``). Every change is limited as with clipping, but the variables
        that are not limited re-balance the ones that are, instead of keeping the values
        the unlimited step gave them. ``"none"``: no limit.
    J, r, x_scale, r_scale : ndarray, optional
        Jacobian, residuals and scales (``"box"`` only).

    Returns
    -------
    dx : ndarray
        Limited step.
    limited : ndarray of bool
        Per variable: whether the limiter reduced its change.
    """
    dx = np.asarray(dx, dtype=float)
    max_step = np.asarray(max_step, dtype=float)
    if mode == "none":
        return dx.copy(), np.zeros(dx.shape, dtype=bool)
    over = np.abs(dx) > max_step
    if mode == "componentwise":
        return np.clip(dx, -max_step, max_step), over
    if mode == "uniform":
        ratio = float(np.max(np.abs(dx) / max_step)) if dx.size else 0.0
        if ratio > 1.0:
            return dx / ratio, dx != 0.0
        return dx.copy(), np.zeros(dx.shape, dtype=bool)
    if mode == "box":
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
        res = lsq_linear(Js, b, bounds=(-lim, lim), method="bvls", tol=1e-12)
        dz = np.clip(res.x, -lim, lim)
        out = dz * xs
        return out, np.abs(out) >= max_step * (1.0 - 1e-9)
    raise ValueError(f"unknown limiter {mode!r}; known: {', '.join(LIMITERS)}")


class _Stop(Exception):
    """Internal: unwinds the iteration with a status."""

    def __init__(self, status: TrimStatus, message: str, exception: BaseException | None = None):
        super().__init__(message)
        self.status = status
        self.message = message
        self.exception = exception


class _Point(NamedTuple):
    x: np.ndarray
    r: np.ndarray
    norm: float
    state: Any
    outputs: dict | None


def _choose(name: str, value: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"unknown {name} {value!r}; known: {', '.join(allowed)}")
    return value


def _names(idx, names) -> str:
    return ", ".join(repr(names[i]) for i in idx)


class _Solver:
    """One solve: holds the problem, options, counters and the iteration state."""

    def __init__(self, problem: TrimProblem, x0, opts: dict):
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
            self.max_step = np.broadcast_to(np.asarray(ms, dtype=float), (self.n,)).copy()
            if np.any(~(self.max_step > 0)):
                raise ValueError("max_step must be > 0 (inf for no limit)")
        if x0 is None:
            x0 = problem.initial_guess()
        x0 = np.asarray(x0, dtype=float).reshape(-1)
        if x0.size != self.n:
            raise ValueError(f"x0 has {x0.size} values, the problem has {self.n} variables")
        if not np.all(np.isfinite(x0)):
            raise ValueError("x0 must be finite")
        self.x0 = np.clip(x0, self.lower, self.upper)
        self.strategy: JacobianStrategy = opts["strategy"]
        self.nsim = self.nrhs = self.ncalls = 0
        self.t0 = time.perf_counter()
        self.history: list[TrimIteration] = []
        self.last_jac: np.ndarray | None = None
        # current Jacobian and its provenance
        self.J: np.ndarray | None = None
        self.J_age = 0
        self.J_source: str | None = None
        self.jac_nan: str | None = None
        self.cur: _Point | None = None
        self.best: tuple[int, _Point] | None = None

    # ------------------------------------------------------------------ helpers
    def norm(self, r: np.ndarray) -> float:
        if not np.all(np.isfinite(r)):
            return math.nan
        if self.o["norm"] == "scaled":
            return float(np.linalg.norm(r / self.rs))
        return float(np.linalg.norm(r))

    def warm(self) -> Any:
        if self.o["warm_start"] and self.cur is not None and self.cur.state is not None:
            return self.cur.state
        return self.o["initial_state"]

    def evaluate(self, X: np.ndarray, warm: Any, stencil: Any = None):
        """Call the problem on a batch (``stencil``: the finite-difference stencil whose ``X`` this is);
        validate; count. Returns (R, states, outputs)."""
        n_runs = X.shape[0]
        self.ncalls += 1
        try:
            ev = self.problem.evaluate(X.copy(), warm_start=warm, stencil=stencil)
        except Exception as exc:  # the problem's own failure becomes a status
            raise _Stop(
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
            raise _Stop(TrimStatus.ERROR, f"problem.evaluate returned bad residuals: {exc}", exc) from exc
        for what, seq in (("states", ev.states), ("outputs", ev.outputs)):
            if seq is not None and len(seq) != n_runs:
                raise _Stop(
                    TrimStatus.ERROR,
                    f"problem.evaluate returned {len(seq)} {what} for {n_runs} runs",
                )
        self.nsim += int(n_runs if ev.simulations is None else ev.simulations)
        self.nrhs += int(ev.rhs_evaluations or 0)
        return R, ev.states, ev.outputs

    def eval_point(self, x: np.ndarray, with_jacobian: bool):
        """Evaluate ``x`` alone, or with its stencil. Returns (_Point, J or None, nan message)."""
        warm = self.warm()
        if with_jacobian:
            st = self.strategy.stencil(x, self.h, self.lower, self.upper)
            R, states, outputs = self.evaluate(st.X, warm, st)
        else:
            st = None
            R, states, outputs = self.evaluate(x[None, :], warm)
        r = R[0].copy()
        pt = _Point(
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
        st = self.strategy.stencil(cur.x, self.h, self.lower, self.upper)
        warm = self.warm()
        if self.o["warm_start"] and cur.state is not None:
            # The perturbed runs start from the base run's *settled* state, not from the
            # state the base run itself started from; differencing them against that
            # base residual would mix in whatever transient it had left. Re-run the base
            # in the same batch so that every run of the difference starts alike.
            R, _, _ = self.evaluate(st.X, warm, st)
        else:
            Rp, _, _ = self.evaluate(st.X[1:], warm)
            R = np.vstack([cur.r[None, :], Rp])
        J, nan_msg = self._jac_from(st, R)
        if J is None:
            raise _Stop(TrimStatus.NAN, nan_msg)
        self.J, self.J_age, self.J_source = J, 0, "finite_difference"

    def record(self, k: int, pt: _Point) -> TrimIteration:
        rec = TrimIteration(
            iteration=k,
            x=pt.x.copy(),
            residuals=pt.r.copy(),
            norm=pt.norm,
            nsim=self.nsim,
            nrhs=self.nrhs,
            elapsed_s=time.perf_counter() - self.t0,
        )
        if self.J is not None:
            self._describe_jacobian(rec, newton_step(self.J, pt.r, self.xs, self.rs, self.o["rcond"]))
        self.history.append(rec)
        if self.best is None or (np.isfinite(pt.norm) and not pt.norm >= self.best[1].norm):
            self.best = (k, pt)
        return rec

    def _describe_jacobian(self, rec: TrimIteration, ns: NewtonStep):
        rec.jacobian = self.J.copy()
        rec.jacobian_source = self.J_source
        rec.condition = ns.condition
        rec.rank = ns.rank

    # ------------------------------------------------------------------ the step
    def take_step(self, k: int, rec: TrimIteration) -> _Point:
        """From the current iterate to the next; raises _Stop when no step is possible."""
        o = self.o
        cur = self.cur
        last = k + 1 >= o["max_iterations"]
        while True:
            if self.J is None:
                if self.jac_nan is not None:
                    raise _Stop(TrimStatus.NAN, self.jac_nan)
                self.fresh_jacobian_at_current()
            stale = self.J_age > 0
            ns = newton_step(self.J, cur.r, self.xs, self.rs, o["rcond"])
            self._describe_jacobian(rec, ns)
            rec.newton_step = ns.dx.copy()
            scaled_now = float(np.linalg.norm(cur.r / self.rs))
            if ns.predicted_norm > (1.0 - _SINGULAR_PROGRESS) * scaled_now:
                # the linear model promises no decrease: rank-deficient (or least-squares
                # minimum of an overdetermined problem) with the rest already solved
                if stale:
                    self.J = None
                    continue
                raise _Stop(TrimStatus.SINGULAR_JACOBIAN, self._singular_message(ns))
            if not np.all(np.isfinite(ns.dx)):
                raise _Stop(TrimStatus.SINGULAR_JACOBIAN, f"non-finite Newton step from iterate {k}")
            dx0 = ns.dx
            # active set: a variable sitting on a bound that the step pushes outward is held
            # there, and the step is re-solved for the others (least squares)
            held = ((cur.x >= self.upper) & (dx0 > 0)) | ((cur.x <= self.lower) & (dx0 < 0))
            if np.any(held):
                dx0 = np.zeros(self.n)
                if not np.all(held):
                    free = ~held
                    dx0[free] = newton_step(self.J[:, free], cur.r, self.xs[free], self.rs, o["rcond"]).dx
                rec.newton_step = dx0.copy()
            dx, limited = limit_step(dx0, self.max_step, o["limiter"], self.J, cur.r, self.xs, self.rs)
            target = cur.x + dx
            x_new = np.clip(target, self.lower, self.upper)
            at_bound = held | (target != x_new)
            dx = x_new - cur.x
            rec.limited, rec.at_bound = limited, at_bound
            # blocked: bounds hold some variables and the move left is at round-off level
            tiny = bool(np.all(np.abs(dx) <= 1e-12 * np.maximum(np.abs(cur.x), self.xs)))
            blocked = tiny and bool(np.any(at_bound))
            stalled = not blocked and not np.any(x_new != cur.x)
            if blocked or stalled:
                if stale:
                    self.J = None
                    continue
                if blocked:
                    raise _Stop(
                        TrimStatus.BOUNDS,
                        f"the Newton step is blocked by the bounds of {_names(np.flatnonzero(at_bound), self.vnames)}",
                    )
                raise _Stop(
                    TrimStatus.STALLED,
                    f"the Newton step from iterate {k} no longer changes x (round-off); "
                    f"epsilon={o['epsilon']:g} is below what this problem can reach",
                )
            want_jac = not last and (
                o["jacobian_update"] == "none" or self.J_age + 1 >= o["max_jacobian_age"]
            )
            pt = None
            if want_jac and o["probe_convergence"]:
                # when the linear model says the step lands inside epsilon, run the base point alone
                # first: if it has converged, the perturbation runs of this iterate are not needed
                predicted = self.norm(cur.r + self.J @ dx)
                if np.isfinite(predicted) and predicted < o["epsilon"]:
                    probe, _, _ = self.eval_point(x_new, False)
                    if np.isfinite(probe.norm) and probe.norm < o["epsilon"]:
                        pt, J_t, nan_t = probe, None, None
            if pt is None:
                pt, J_t, nan_t = self.eval_point(x_new, want_jac)
            worse = not np.isfinite(pt.norm) or pt.norm > cur.norm
            if worse and stale:
                # a step from an old Jacobian made things worse: refresh at the current point, retry
                rec.trials.append({"alpha": 1.0, "norm": pt.norm, "rejected": "stale_jacobian"})
                self.J = None
                continue
            if worse and o["globalization"] == "backtracking":
                trials = [(1.0, pt, J_t, nan_t)]
                rec.trials.append({"alpha": 1.0, "norm": pt.norm, "rejected": "backtracking"})
                accepted = None
                a = 1.0
                for _ in range(o["max_backtracks"]):
                    a *= 0.5
                    pb, _, _ = self.eval_point(cur.x + a * dx, False)
                    trials.append((a, pb, None, None))
                    if np.isfinite(pb.norm) and pb.norm <= cur.norm:
                        accepted = trials[-1]
                        break
                    rec.trials.append({"alpha": a, "norm": pb.norm, "rejected": "backtracking"})
                if accepted is None:
                    finite = [t for t in trials if np.isfinite(t[1].norm)]
                    if not finite:
                        raise _Stop(
                            TrimStatus.NAN,
                            f"non-finite residuals at every backtracking trial from iterate {k}",
                        )
                    accepted = min(finite, key=lambda t: t[1].norm)
                rec.alpha, pt, J_t, nan_t = accepted
            elif not np.isfinite(pt.norm):
                bad = np.flatnonzero(~np.isfinite(pt.r))
                rec.trials.append({"alpha": 1.0, "norm": pt.norm, "rejected": "nan"})
                raise _Stop(
                    TrimStatus.NAN,
                    f"non-finite residuals ({_names(bad, self.rnames)}) at the step from iterate {k}",
                )
            rec.step = pt.x - cur.x
            self._update_jacobian(cur, pt, J_t, nan_t)
            return pt

    def _update_jacobian(self, cur: _Point, new: _Point, J_t, nan_t):
        mode = self.o["jacobian_update"]
        if J_t is not None or nan_t is not None:
            self.J, self.J_age, self.J_source, self.jac_nan = J_t, 0, "finite_difference", nan_t
            return
        if mode == "none" or self.J is None:
            self.J = None
            return
        if mode == "broyden":
            dx = new.x - cur.x
            dz2 = float(np.sum((dx / self.xs) ** 2))
            if dz2 > 0:
                dr = new.r - cur.r
                self.J = self.J + np.outer(dr - self.J @ dx, dx / self.xs**2) / dz2
                self.last_jac = self.J
            self.J_source = "broyden"
        else:
            self.J_source = "reused"
        self.J_age += 1
        if new.norm > self.o["refresh_ratio"] * cur.norm:
            self.J = None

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

    # ------------------------------------------------------------------ main loop
    def run(self, callback) -> TrimResult:
        o = self.o
        status, message, exception = None, "", None
        k = 0
        try:
            pt, J, nan_msg = self.eval_point(self.x0, o["max_iterations"] > 0)
            self.cur = pt
            if J is not None or nan_msg is not None:
                self.J, self.J_age, self.J_source, self.jac_nan = J, 0, "finite_difference", nan_msg
            while True:
                rec = self.record(k, self.cur)
                stop_cb = False
                if callback is not None:
                    try:
                        stop_cb = bool(callback(rec))
                    except StopIteration:
                        stop_cb = True
                if not np.isfinite(self.cur.norm):
                    bad = np.flatnonzero(~np.isfinite(self.cur.r))
                    raise _Stop(
                        TrimStatus.NAN, f"non-finite residuals ({_names(bad, self.rnames)}) at iterate {k}"
                    )
                if self.cur.norm < o["epsilon"]:
                    raise _Stop(
                        TrimStatus.CONVERGED,
                        f"converged in {k} iterations: norm {self.cur.norm:.3e} < {o['epsilon']:g}",
                    )
                if stop_cb:
                    raise _Stop(TrimStatus.CALLBACK, f"stopped by the callback at iterate {k}")
                if k >= o["max_iterations"]:
                    raise _Stop(*self._limit_reason(k))
                self.cur = self.take_step(k, rec)
                k += 1
        except _Stop as stop:
            status, message, exception = stop.status, stop.message, stop.exception
        return self.result(status, message, exception, k)

    def _limit_reason(self, k: int) -> tuple[TrimStatus, str]:
        prev = self.history[-2] if len(self.history) >= 2 else None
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
            pt = _Point(self.x0.copy(), np.full(self.m, np.nan), math.nan, None, None)
            best_k = 0
        elif status == TrimStatus.CONVERGED:
            pt, best_k = self.cur, k
        else:
            best_k, pt = self.best
            message += f"; returning the best iterate ({best_k}, norm {pt.norm:.3e})"
        if status == TrimStatus.CONVERGED:
            sing = [h.iteration for h in self.history if h.rank is not None and h.rank < min(self.m, self.n)]
            if sing:
                message += "; note: the Jacobian was rank-deficient"
        opts = {key: val for key, val in self.o.items() if key not in ("strategy", "initial_state")}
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
) -> TrimResult:
    """Trim a problem with the limited Newton method of Friedman & Rand.

    Parameters
    ----------
    problem : TrimProblem
        The problem (variables, residuals, batch ``evaluate``).
    x0 : array_like, shape (n_variables,), optional
        Starting point; default ``problem.initial_guess()``. Moved inside the bounds.
        Bounds (:attr:`Variable.lower`, :attr:`Variable.upper`) clip every step; a
        variable on a bound that the step pushes outward is held there and the step is
        re-solved for the others (``reason="bounds"`` once nothing can move).
    epsilon : float, optional
        Convergence threshold on the residual norm (strict ``<``). Default 1e-3, as
        in the paper.
    max_iterations : int, optional
        Most Newton steps. Default 20 (the paper needs at most about 10).
    jacobian : str or JacobianStrategy, optional
        ``"forward"`` (default, the paper: base + n runs), ``"central"`` or
        ``"forward2"`` (base + 2n runs each), or any registered strategy.
    jacobian_update : {"none", "reuse", "broyden"}, optional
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
    globalization : {"none", "backtracking"}, optional
        ``"backtracking"``: if the new norm is larger than the current one (or not
        finite), halve the step up to ``max_backtracks`` times (one extra run each);
        if none is better, take the best trial. Default ``"none"`` (the paper).
    callback : callable, optional
        ``callback(record)`` with a :class:`TrimIteration` for each iterate; return
        True (or raise ``StopIteration``) to stop (``reason="callback"``).
    limiter : {"componentwise", "uniform", "none"}, optional
        How ``max_step`` limits a step; see :func:`limit_step`. Default
        ``"componentwise"`` (the paper).
    max_step : float or array_like, optional
        Override of every variable's :attr:`Variable.max_step`.
    norm : {"raw", "scaled"}, optional
        Convergence norm: Euclidean norm of the raw residuals (default, the paper) or
        of the residuals divided by :attr:`Residual.scale`.
    rcond : float, optional
        Relative singular-value cutoff of the scaled Newton system. Default 1e-10.
    max_jacobian_age : int, optional
        With reuse/broyden: iterations after which the Jacobian is recomputed
        regardless. Default 5.
    refresh_ratio : float, optional
        With reuse/broyden: recompute the Jacobian after a step that reduced the norm by
        less than this factor. Default 0.5.
    max_backtracks : int, optional
        Most step halvings with ``globalization="backtracking"``. Default 4.
    initial_state : object, optional
        State passed as ``warm_start`` to the first ``evaluate`` call (and to all calls
        when ``warm_start`` is False).
    probe_convergence : bool, optional
        When the linearised model predicts that a step lands inside ``epsilon``, evaluate the
        new base point alone first and skip its perturbation runs if it has converged (saves
        the last iteration's n perturbed runs). Default False (the paper's procedure).

    Returns
    -------
    TrimResult
        ``success``, ``status``/``reason``, ``message``, ``x`` (the solution or the best
        iterate), counters, history, last Jacobian, settled state and outputs.

    Raises
    ------
    ValueError
        For invalid options, an invalid problem definition or a bad ``x0``. Failures of
        the problem itself (exceptions, bad data, non-finite residuals) are reported in
        the result instead.
    """
    if not (epsilon >= 0):
        raise ValueError(f"epsilon must be >= 0, got {epsilon!r}")
    if int(max_iterations) != max_iterations or max_iterations < 0:
        raise ValueError(f"max_iterations must be a non-negative integer, got {max_iterations!r}")
    if int(max_jacobian_age) != max_jacobian_age or max_jacobian_age < 1:
        raise ValueError(f"max_jacobian_age must be an integer >= 1, got {max_jacobian_age!r}")
    if not (0 < refresh_ratio <= 1):
        raise ValueError(f"refresh_ratio must be in (0, 1], got {refresh_ratio!r}")
    if int(max_backtracks) != max_backtracks or max_backtracks < 0:
        raise ValueError(f"max_backtracks must be a non-negative integer, got {max_backtracks!r}")
    if not (rcond >= 0):
        raise ValueError(f"rcond must be >= 0, got {rcond!r}")
    if callback is not None and not callable(callback):
        raise TypeError("callback must be callable")
    opts = {
        "epsilon": float(epsilon),
        "max_iterations": int(max_iterations),
        "strategy": get_jacobian_strategy(jacobian),
        "jacobian_update": _choose("jacobian_update", jacobian_update, JACOBIAN_UPDATES),
        "warm_start": bool(warm_start),
        "globalization": _choose("globalization", globalization, GLOBALIZATIONS),
        "limiter": _choose("limiter", limiter, LIMITERS),
        "max_step": max_step,
        "norm": _choose("norm", norm, NORMS),
        "rcond": float(rcond),
        "max_jacobian_age": int(max_jacobian_age),
        "refresh_ratio": float(refresh_ratio),
        "max_backtracks": int(max_backtracks),
        "initial_state": initial_state,
        "probe_convergence": bool(probe_convergence),
    }
    return _Solver(problem, x0, opts).run(callback)
