"""Why a trim failed, in the problem's own terms (:func:`diagnose`).

A Newton trim that stops short of epsilon has one of a few causes, and each leaves its mark on what the
iteration saw. :func:`diagnose` reads them from the history, the Jacobian at the best iterate (scaled as the
Newton step scales it: ``Js = diag(1/r_scale) J diag(x_scale)``) and, where given, a probe: the best iterate's
run continued from its own end state. The first that applies is the diagnosis (its ``kind``):

``not_settling``
    The probe's residuals differ from the best iterate's by more than :data:`SETTLE_FRACTION` of their norm
    (and by more than epsilon): the averaged accelerations depend on where the run starts, so the model has not
    reached its periodic response within the run (a slow or unstable mode, a limit cycle of the model).
``no_equilibrium``
    The least-squares minimum is not zero. Either variables are held at their bounds and the remaining ones
    cannot reach the residual (its part outside the range of their columns, ``r - Js Js^+ r``, is more than
    :data:`OUTSIDE_FRACTION` of it), or the scaled Jacobian is nearly singular (smallest over largest singular
    value below :data:`FOLD_RATIO`) and the residual lies along its weakest left singular vector (more than
    :data:`OUTSIDE_FRACTION` of it): no change of the variables reduces it; the balances named cannot be met.
``fold``
    The scaled Jacobian is nearly singular but the residual is not along its weak direction: the iterate sits
    near a turning point of the equilibrium branch, where the Newton step along the near-null direction (named
    variables) is unbounded.
``limiter_cycle``
    The iterates repeat with a period of 2 to :data:`MAX_PERIOD` (the distance between ``x_k`` and ``x_{k-p}`` below
    :data:`CYCLE_FRACTION` of the steps between them) without the norm falling, their residuals on opposite
    sides (cosine below :data:`SAME_SIDE`): the limited (or, with no limiter, the full) Newton step overshoots
    a root back and forth. A cycle whose residuals point the same way crosses a nonzero minimum of the norm
    instead (no root between its ends): ``no_equilibrium``.
``still_converging``
    The norm fell by a factor of at least 1/:data:`CONVERGING_RATIO` over each of the last iterations, to the
    lowest of the whole iteration: more iterations would converge. (A norm falling again after a jump, to above an
    earlier iterate's, is the iteration wandering: ``stagnated``.)
``stagnated``
    None of the above: the norm stopped falling (or wanders) without a cycle, a bound or a singular Jacobian.

Each carries a sentence with the numbers (:attr:`Diagnosis.text`) and what to try.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["DIAGNOSES", "Diagnosis", "diagnose", "settling"]

#: The kinds, in the order they are tried.
DIAGNOSES = ("not_settling", "no_equilibrium", "fold", "limiter_cycle", "still_converging", "stagnated")

#: A probe residual differing from the best iterate's by more than this fraction of its (scaled) norm: the
#: model has not settled.
SETTLE_FRACTION = 0.25
#: Smallest over largest singular value of the scaled Jacobian below this: nearly singular (a turning point).
#: Measured (session 13): the final Jacobians of 246 converged trims of the seven built-ins (0..70 m/s by 5, level,
#: 5 m/s of descent and 10 deg of sideslip) stay above 3.0e-3 (the least: coaxial in a 20 m/s descent; tandem at
#: 60-70 m/s 2.2e-2), while the bell206 at 66.5 m/s, past the fold of its tail rotor's flapping, stalls at 5.9e-4
#: (1e-4 called that "still converging").
FOLD_RATIO = 1e-3
#: The part of the scaled residual the variables cannot reach, as a fraction of it, beyond which the
#: least-squares minimum is not zero.
OUTSIDE_FRACTION = 0.5
#: Iterates ``p`` apart closer than this fraction of the steps between them repeat.
CYCLE_FRACTION = 0.2
#: Cycling iterates whose (scaled) residuals have a cosine above this lie on the same side of a nonzero minimum.
SAME_SIDE = 0.5
#: Each of the last iterations reduced the norm by at least this factor: still converging.
CONVERGING_RATIO = 0.7
#: The longest period of a repeating tail of iterates looked for (the bell206 at 66.4 m/s, at the fold of its tail
#: rotor's flapping: a 5-cycle of the paper's Newton steps, the same five iterates to 4 digits).
MAX_PERIOD = 6
#: A component of a singular vector at least this fraction of its largest is named.
_NAMED = 0.3


@dataclass(frozen=True)
class Diagnosis:
    """Why a trim failed: :attr:`kind` (one of :data:`DIAGNOSES`), a sentence (:attr:`text`) and its numbers
    (:attr:`details`)."""

    kind: str
    text: str
    details: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict:
        """``{kind, text, details}``."""
        return {"kind": self.kind, "text": self.text, "details": dict(self.details)}


def _direction(vec: np.ndarray, names: Sequence[str]) -> str:
    """The components of a unit vector that carry weight, as ``+name -name2`` (largest first)."""
    w = np.abs(vec)
    top = float(w.max()) if w.size else 0.0
    idx = [int(i) for i in np.argsort(-w) if top > 0 and w[i] >= _NAMED * top]
    lead = 1.0 if not idx or vec[idx[0]] >= 0 else -1.0
    return ", ".join(f"{'+' if lead * vec[i] >= 0 else '-'}{names[i]} ({lead * vec[i]:+.2f})" for i in idx)


def _quantity(value: float, unit: str, fmt: str = ".4g") -> str:
    """A shown value with its unit."""
    return f"{value:{fmt}}{' ' + unit if unit else ''}"


def _values(vec: np.ndarray, names: Sequence[str], units: Sequence[str]) -> str:
    return ", ".join(f"{n} {_quantity(v, u, '+.3g')}" for n, v, u in zip(names, vec, units, strict=True))


def _span(history: Sequence[Any], p: int, x_scale: np.ndarray, factors: np.ndarray) -> tuple[int, float, float]:
    """The variable that moves most (in its scale) over the last ``p`` iterates, and its least and greatest value
    there (shown: times its ``factors``)."""
    X = np.array([np.asarray(h.x, dtype=float) for h in history[-p:]]) * factors
    j = int(np.argmax((X.max(axis=0) - X.min(axis=0)) / (x_scale * factors)))
    return j, float(X[:, j].min()), float(X[:, j].max())


def _cycle(history: Sequence[Any], xs: np.ndarray) -> tuple[int, int] | None:
    """``(period, iterations in the cycle)`` of a repeating tail of the history, else None."""
    X = [np.asarray(h.x, dtype=float) / xs for h in history]
    N = [float(h.norm) for h in history]
    for p in range(2, MAX_PERIOD + 1):
        if len(X) < 2 * p + 1:
            continue
        reps = 0
        for k in range(len(X) - 1, p - 1, -1):
            travelled = sum(float(np.linalg.norm(X[j + 1] - X[j])) for j in range(k - p, k))
            if travelled > 0 and float(np.linalg.norm(X[k] - X[k - p])) < CYCLE_FRACTION * travelled:
                reps += 1
            else:
                break
        if reps >= p and not min(N[-p:]) < 0.5 * min(N[: len(N) - p]):
            return p, reps
    return None


def settling(r, probe, r_scale, epsilon, residual_names) -> Diagnosis | None:
    """The ``not_settling`` diagnosis where the residuals ``probe`` of a run continued from the end state of the
    run that gave ``r`` differ from ``r`` by more than :data:`SETTLE_FRACTION` of its norm scaled by ``r_scale``
    (both in the residuals' units) and by more than ``epsilon``; else None. ``residual_names`` name the residuals
    in its text."""
    rs_norm = float(np.linalg.norm(r / r_scale))
    if probe is None or not np.all(np.isfinite(probe)):
        return None
    d = np.asarray(probe, dtype=float) - r
    dn = float(np.linalg.norm(d / r_scale))
    if not (dn > SETTLE_FRACTION * rs_norm and float(np.linalg.norm(d)) > epsilon):
        return None
    k = int(np.argmax(np.abs(d / r_scale)))
    return Diagnosis("not_settling", (
        f"the model does not settle: continued from its own end state, the run at the best iterate gives "
        f"{residual_names[k]} {probe[k]:+.3g} against {r[k]:+.3g} (scaled change {dn:.3g}, "
        f"{dn / max(rs_norm, 1e-300):.0%} of the residual): its averaged accelerations depend on where the "
        "run starts (a slow or unstable mode, a limit cycle of the model); try longer runs "
        "(--cold-revolutions, --warm-revolutions, --average-revolutions)"),
        {"probe_residuals": np.asarray(probe, dtype=float).tolist(), "change_scaled": dn})


def _bounded(x, Js, b, held, names, units, residual_names, factors) -> Diagnosis | None:
    if not (held.any() and (~held).any()):
        return None
    free = Js[:, ~held]
    outside = b - free @ np.linalg.lstsq(free, b, rcond=None)[0]
    frac = float(np.linalg.norm(outside)) / max(float(np.linalg.norm(b)), 1e-300)
    if not frac > OUTSIDE_FRACTION:
        return None
    idx = np.flatnonzero(held)
    at = _values((x * factors)[held], [names[i] for i in idx], [units[i] for i in idx])
    return Diagnosis("no_equilibrium", (
        f"no equilibrium within the bounds: {at} held at its bound, the other variables cannot balance "
        f"{_direction(outside, residual_names)} ({frac:.0%} of the residual is out of their reach): "
        "the aircraft needs more than the bounds allow there"),
        {"held": [names[i] for i in idx], "outside_fraction": frac})


def _singular(Js, b, names, residual_names) -> Diagnosis | None:
    m, n = Js.shape
    U, s, Vt = np.linalg.svd(Js)
    if not (s.size and s[0] > 0) or m < n:
        return None
    ratio = float(s[-1] / s[0])
    if not ratio < FOLD_RATIO:
        return None
    bn = max(float(np.linalg.norm(b)), 1e-300)
    along = abs(float(U[:, n - 1] @ b)) / bn
    null = _direction(Vt[-1], names)
    weak = _direction(U[:, n - 1], residual_names)
    details = {"singular_ratio": ratio, "residual_along_weak_direction": along,
               "near_null_direction": Vt[-1].tolist()}
    if along > OUTSIDE_FRACTION:
        return Diagnosis("no_equilibrium", (
            f"no equilibrium reached from this start: the residual norm has a nonzero minimum ({bn:.3g} scaled); "
            f"{along:.0%} of the "
            f"residual lies along the balance the variables cannot move ({weak}), the Jacobian's smallest "
            f"singular value {ratio:.2g} of its largest, its near-null direction {null}: the condition is beyond "
            "a fold of the equilibrium branch; trim a neighbouring condition, or sweep towards this one to see "
            "where the branch turns"), details)
    return Diagnosis("fold", (
        f"near a fold of the equilibrium branch: the Jacobian's smallest singular value is {ratio:.2g} of its "
        f"largest, its near-null direction {null} (the variables move together there without changing the "
        "residuals, so the Newton step along it is unbounded); sweep towards this condition to see where the "
        "branch turns"), details)


def _cycling(history, x_scale, r_scale, names, units, residual_names, factors) -> Diagnosis | None:
    cyc = _cycle(history, x_scale)
    if cyc is None:
        return None
    p, reps = cyc
    ra, rb = (np.asarray(h.residuals, dtype=float) / r_scale for h in history[-2:])
    cos = float(ra @ rb) / max(float(np.linalg.norm(ra) * np.linalg.norm(rb)), 1e-300)
    if cos > SAME_SIDE:
        # the residuals of the last two iterates point the same way: between them |r| has a nonzero minimum
        # (where the Jacobian is singular), not a root the steps overshoot
        k = int(np.argmax(np.abs(ra + rb)))
        j, lo, hi = _span(history, p, x_scale, factors)
        return Diagnosis("no_equilibrium", (
            f"no equilibrium reached from this start: the iteration cycles with period {p} across a fold ({names[j]} "
            f"between {_quantity(lo, units[j])} and {_quantity(hi, units[j])}), its residuals on the same side at "
            f"both ends (cosine {cos:.2f}; {residual_names[k]} {history[-2].residuals[k]:+.3g} and "
            f"{history[-1].residuals[k]:+.3g}): the residual norm has a nonzero minimum between them and the "
            f"balance of {residual_names[k]} cannot be met there; another branch is not ruled out (a sweep from "
            "a neighbouring trim tells; the robustness atlas found some, far from the usual trim: check one so "
            "found against the aircraft's limits), so trim a neighbouring condition, or sweep towards this one to "
            "see where the branch turns"),
            {"period": p, "repeats": reps, "residual_cosine": cos, "variable": names[j]})
    lim = [np.asarray(h.limited, dtype=bool) for h in history[-reps:] if h.limited is not None]
    limited = np.flatnonzero(np.sum(lim, axis=0) >= max(1, len(lim) // 2)) if lim else np.array([], int)
    k, lo, hi = _span(history, p, x_scale, factors)
    who = (f"the limiter clipped {', '.join(names[i] for i in limited)} on most of its steps"
           if limited.size else "the full Newton steps overshoot")
    return Diagnosis("limiter_cycle", (
        f"the iteration cycles with period {p} ({reps} repeating iterates; {names[k]} between "
        f"{_quantity(lo, units[k])} and {_quantity(hi, units[k])}) at a norm near {float(history[-1].norm):.3g}: {who}; "
        "try --limiter none or uniform, a smaller --max-step, --globalization backtracking, or a start from a "
        "neighbouring trim"), {"period": p, "repeats": reps, "limited": [names[i] for i in limited]})


def diagnose(
    history: Sequence[Any],
    x: np.ndarray,
    r: np.ndarray,
    J: np.ndarray | None,
    *,
    x_scale: np.ndarray,
    r_scale: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    variable_names: Sequence[str],
    variable_units: Sequence[str],
    residual_names: Sequence[str],
    epsilon: float,
    probe: np.ndarray | None = None,
    variable_factors: Sequence[float] | None = None,
) -> Diagnosis:
    """The diagnosis of a failed trim (see the module's docstring for the kinds and their tests).

    Parameters
    ----------
    history : sequence of TrimIteration
        The iterates, the starting point first (``x``, ``norm``, ``limited``).
    x, r : ndarray
        The best iterate [variables' units] and its residuals [residuals' units].
    J : ndarray or None
        The Jacobian at (or nearest) the best iterate, shape (m, n).
    x_scale, r_scale : ndarray
        The variables' and residuals' scales (their units), as the Newton step uses them.
    lower, upper : ndarray
        The variables' bounds.
    variable_names, variable_units, residual_names : sequence of str
        Names (and units) for the text; ``variable_units`` the units the variables are shown in.
    epsilon : float
        The convergence threshold (of the residual norm).
    probe : ndarray or None
        The residuals of the best iterate's run continued from its own end state (None: not run).
    variable_factors : sequence of float, optional
        Each variable's shown value over its value (:attr:`Variable.display_factor`: 180/pi for an angle in rad
        shown in deg). Default 1 each.

    Returns
    -------
    Diagnosis
    """
    x = np.asarray(x, dtype=float)
    r = np.asarray(r, dtype=float)
    factors = np.ones(x.size) if variable_factors is None else np.asarray(variable_factors, dtype=float)
    found = settling(r, probe, r_scale, epsilon, residual_names)
    if found is None and J is not None and np.all(np.isfinite(J)):
        Js = np.asarray(J, dtype=float) * x_scale[None, :] / r_scale[:, None]
        b = r / r_scale
        span = upper - lower
        tol = np.where(np.isfinite(span), 1e-9 * span, 0.0)
        held = (x <= lower + tol) | (x >= upper - tol)
        found = (_bounded(x, Js, b, held, variable_names, variable_units, residual_names, factors)
                 or _singular(Js, b, variable_names, residual_names))
    found = found or _cycling(history, x_scale, r_scale, variable_names, variable_units, residual_names, factors)
    if found is not None:
        return found
    norms = [float(h.norm) for h in history]
    if (len(norms) >= 3 and all(b < CONVERGING_RATIO * a for a, b in zip(norms[-3:-1], norms[-2:], strict=True))
            and norms[-1] <= min(norms)):
        rate = norms[-1] / norms[-2]
        return Diagnosis("still_converging", (
            f"still converging (the norm fell by a factor {rate:.2g} in the last iteration, to {norms[-1]:.3g}): "
            "allow more iterations (--max-iterations)"), {"last_ratio": rate})
    best = min((n for n in norms if math.isfinite(n)), default=math.nan)
    conds = [float(h.condition) for h in history if math.isfinite(float(h.condition))]
    spread = f", the Jacobian's condition number between {min(conds):.3g} and {max(conds):.3g}" if conds else ""
    return Diagnosis("stagnated", (
        f"the iteration wanders (norms {best:.3g} at best, {norms[-1] if norms else math.nan:.3g} last{spread}) "
        "without a cycle, a bound or a singular Jacobian at its best iterate: the residuals change faster than "
        "their linearisation predicts (a stalling rotor or surface, a change of wake state, a noisy or "
        "discontinuous model); try a start from a neighbouring trim, a smaller --max-step, or longer runs"),
        {"best_norm": best})
