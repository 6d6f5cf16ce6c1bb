"""Through a turning point of a sweep's branch: pseudo-arclength continuation in (variables, swept parameter).

Natural continuation fixes the swept parameter lambda (a speed, a climb rate) at each point and solves the trim
for the variables x. At a turning point (a fold, a saddle-node) the branch x(lambda) turns back: beyond it, at the
next lambda, there is no trim near the branch, and the trim of that point fails whatever its start. Keller's
pseudo-arclength continuation (Keller 1977, "Numerical solution of bifurcation and nonlinear eigenvalue problems";
Allgower & Georg, *Introduction to Numerical Continuation Methods*, 1990, ch. 2) frees lambda and adds one
equation: the step along the branch's tangent t, in the scaled coordinates z = (x / x_scale, lambda /
lambda_scale),

    t . (z - z_k) - ds = 0,

so that the augmented system (the trim's residuals and this one) stays regular through the fold, where
d lambda / ds changes sign. :func:`trace_fold` walks from the last two solutions of a chain, with the secant as
the tangent, until lambda turns back (a fold: where, by a parabola through the three points around the
extremum of lambda) or passes the failing value (no fold: the branch goes on, and the point is trimmed from it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotortrim.solver import Evaluation, Residual, TrimProblem

__all__ = ["ARC_STEPS", "ArclengthProblem", "Fold", "trace_fold"]

#: Most arclength steps taken from a chain's last solution, and the halvings of a step that fails.
ARC_STEPS = 24
ARC_HALVINGS = 6
#: A step whose solution lies farther from the last one than this many times the step's length (scaled) left the
#: branch: the corrector, free on the hyperplane t . (z - z_k) = ds, ran to another part of the solution set (the
#: bell206 at 66.4 m/s: a step of 0.11 to the branch's fold landed 0.45 m/s back and 4 deg of pedal away, on the
#: stopped tail rotor's branch, and the parabola through it put the fold 0.09 m/s beyond the farthest point reached).
#: It is taken again at a quarter of the length (a step that failed, at half).
ARC_JUMP = 3.0
#: A walk that cannot go on where the parameter's share of its tangent has fallen below this fraction of the
#: first step's is at a fold it could not go round (d lambda / ds -> 0 there).
TURNING = 0.25


class ArclengthProblem(TrimProblem):
    """A trim problem whose last variable is the swept parameter, with the arclength equation appended.

    ``inner`` is the trim problem with the parameter as its last variable (n + 1 variables, n residuals);
    ``z0`` the last solution [the variables' units], ``tangent`` the unit tangent in scaled coordinates
    (``x / scale``), ``ds`` the step along it (scaled). The added residual ``arclength`` is dimensionless.
    """

    def __init__(self, inner: TrimProblem, z0: np.ndarray, tangent: np.ndarray, ds: float):
        self.inner = inner
        self.variables = tuple(inner.variables)
        self.residuals = (*tuple(inner.residuals), Residual("arclength", unit="", scale=1.0))
        self.scale = np.array([v.scale for v in self.variables], dtype=float)
        self.z0 = np.asarray(z0, dtype=float)
        self.tangent = np.asarray(tangent, dtype=float)
        self.ds = float(ds)

    def evaluate(self, X, warm_start=None, stencil=None) -> Evaluation:
        X = np.asarray(X, dtype=float)
        ev = self.inner.evaluate(X, warm_start=warm_start, stencil=stencil)
        if not isinstance(ev, Evaluation):
            ev = Evaluation(residuals=ev)
        R = np.asarray(ev.residuals, dtype=float).reshape(X.shape[0], -1)
        arc = ((X - self.z0[None, :]) / self.scale[None, :]) @ self.tangent - self.ds
        return Evaluation(np.column_stack([R, arc]), states=ev.states, outputs=ev.outputs,
                          rhs_evaluations=ev.rhs_evaluations, simulations=ev.simulations,
                          revolutions=ev.revolutions)


@dataclass
class Fold:
    """Where a branch turns back (``found``) or what the arclength walk found instead.

    ``value`` is the swept parameter at the turning point [its SI unit] (the extremum of a parabola through
    the three solutions around it), ``x`` the variables at the solution nearest it, ``path`` the (lambda, x)
    solutions of the walk, ``passed`` the solution at the failing value when the walk passed it without
    turning (the branch goes on there), ``end`` the last solution of a walk that could not go on (``why``:
    the last failure's message), ``rounded`` False for a fold the walk reached, its tangent turning (the
    parameter's share below :data:`TURNING` of the first step's), but could not go round (``value`` then the
    extreme parameter reached), ``near_null`` the variables' direction along the branch at the fold
    (the tangent's variable part, scaled, unit length): what moves there while the parameter stands still.
    """

    found: bool
    value: float = math.nan
    x: np.ndarray | None = None
    path: list[tuple[float, np.ndarray]] = field(default_factory=list)
    passed: Any = None
    near_null: np.ndarray | None = None
    runs: list[Any] = field(default_factory=list)
    end: np.ndarray | None = None
    why: str = ""
    rounded: bool = True


def _parabola_extremum(s: np.ndarray, lam: np.ndarray) -> float:
    """The extremum of the parabola through three (s, lambda) points (the middle one's lambda if flat)."""
    a, b, _ = np.polyfit(s, lam, 2)
    if a == 0:
        return float(lam[1])
    s_star = -b / (2 * a)
    return float(np.polyval([a, b, _], np.clip(s_star, s.min(), s.max())))


def trace_fold(solve_augmented: Callable[[np.ndarray, np.ndarray, float, Any], Any], z1: np.ndarray,
               z2: np.ndarray, scale: np.ndarray, lam_fail: float, state: Any = None) -> Fold:
    """Walk the branch from its last two solutions ``z1``, ``z2`` (variables then the parameter, their units) by
    pseudo-arclength steps as long as the secant between them, until the parameter turns back or passes
    ``lam_fail``.

    The walk ends without a fold where a step fails even at 1/2^:data:`ARC_HALVINGS` of its length: the
    branch ends there as far as the model can follow it (its runs go non-finite, its trims stop converging;
    :attr:`Fold.end` holds the last solution and :attr:`Fold.why` the last failure's message).

    ``solve_augmented(z_pred, tangent, ds, state)`` solves :class:`ArclengthProblem` from the prediction
    ``z_pred`` (step ``ds`` along the unit ``tangent`` from the last solution, scaled by ``scale``) and returns
    a result with ``success``, ``x`` (the n + 1 values) and a settled ``state`` (or None) to start the next one.
    """
    y1, y2 = z1 / scale, z2 / scale
    sec = y2 - y1
    ds0 = float(np.linalg.norm(sec))
    if not ds0 > 0:
        return Fold(False)
    t = t0 = sec / ds0
    direction = math.copysign(1.0, z2[-1] - z1[-1]) if z2[-1] != z1[-1] else 1.0
    s_path = [0.0, ds0]
    pts = [z1.copy(), z2.copy()]
    runs: list[Any] = []
    cur, ds = z2.copy(), ds0
    t_big = t  # the tangent of the last step of at least 1/16 of the first (a crawl's own steps are noise)
    res = None
    for _ in range(ARC_STEPS):
        res = None
        if ds < ds0 / 2**ARC_HALVINGS:  # crawling: the steps that succeed no longer move along the branch
            break
        jumped = False
        for _halving in range(ARC_HALVINGS + 1):
            pred = (cur / scale + ds * t) * scale
            res = solve_augmented(pred, t, ds, state)
            runs.append(res)
            jumped = bool(res.success) and float(np.linalg.norm(np.asarray(res.x, dtype=float) / scale - cur / scale)) \
                > ARC_JUMP * ds
            if res.success and not jumped:
                break
            ds *= 0.25 if jumped else 0.5
        if res is None or not res.success or jumped or ds < ds0 / 2**ARC_HALVINGS:
            break
        new = np.asarray(res.x, dtype=float)
        step = new / scale - cur / scale
        n = float(np.linalg.norm(step))
        t = step / n if n > 0 else t
        if n >= ds0 / 16:
            t_big = t
        s_path.append(s_path[-1] + n)
        pts.append(new)
        state = getattr(res, "state", None)
        lam = np.array([p[-1] for p in pts])
        if direction * (lam[-1] - lam[-2]) < 0:  # the parameter turned back: the fold lies around pts[-2]
            i = len(pts) - 2
            value = _parabola_extremum(np.array(s_path[i - 1 : i + 2]), lam[i - 1 : i + 2])
            tx = (pts[i + 1] - pts[i - 1]) / scale
            nn = tx[:-1] / max(float(np.linalg.norm(tx[:-1])), 1e-300)
            return Fold(True, value, pts[i][:-1].copy(), [(float(p[-1]), p[:-1]) for p in pts], near_null=nn,
                        runs=runs)
        if direction * (lam[-1] - lam_fail) >= 0:  # passed the failing value on the branch: no fold before it
            return Fold(False, path=[(float(p[-1]), p[:-1]) for p in pts], passed=(pts[-2], pts[-1]), runs=runs)
        cur = new
    return _stopped(pts, t_big, t0, direction, runs, res)


def _stopped(pts, t, t0, direction, runs, res) -> Fold:
    """A walk that cannot go on: at a fold it could not go round if the branch was turning there, else the end
    of what the model lets it follow."""
    path = [(float(p[-1]), p[:-1]) for p in pts]
    why = str(getattr(res, "message", ""))
    if abs(t[-1]) < TURNING * abs(t0[-1]):
        # the walk could not go round, but the branch was turning there: the parameter's share of the tangent
        # fell to a fraction of its start (d lambda / ds -> 0 at a fold)
        k = int(np.argmax([direction * p[-1] for p in pts]))
        nn = t[:-1] / max(float(np.linalg.norm(t[:-1])), 1e-300)
        return Fold(True, float(pts[k][-1]), pts[k][:-1].copy(), path, near_null=nn, runs=runs, why=why,
                    rounded=False)
    return Fold(False, path=path, runs=runs, end=pts[-1].copy(), why=why)
