"""Reproduction of Friedman & Rand, *A Highly Robust Trim Procedure for Rotorcraft Simulations* (AIAA 2008-6361)
on the built-in model.

Each function runs one of the paper's experiments on our model and returns a :class:`PaperResult`: the data,
what the paper claims, what we measured, the individual checks (pass/fail) and a method that draws the
figure (matplotlib, Agg, PNG written atomically). :func:`reproduce` runs them all and writes the figures, a
text summary and a JSON summary.

============  =====================================================================================
``fig1``      :func:`speed_sweep`: trim at 0..50 m/s (5 m/s steps), the six trim states, the residual
              norm and the main-rotor power (power bucket) versus speed
``fig2``      :func:`convergence` at hover from a zero guess: variables and residuals per iteration
``fig3``      :func:`convergence` at 50 m/s from a zero guess
``fig4``      :func:`swapped_guesses`: 50 m/s started from the trimmed solution with the values of
              pitch and roll exchanged, of lateral and longitudinal cyclic exchanged, and both
``fig7``      :func:`epsilon_sweep`: iterations versus epsilon = 1 .. 1e-10 at hover and 50 m/s
``robustness``  :func:`robustness`: climb, descent, sideslip, sideways and combined velocities and
              every speed 0..50 m/s, all from a zero guess, no continuation
``physics``   :func:`hover_physics`: thrust versus weight and figure of merit of the trimmed hover
============  =====================================================================================

Every trim starts from a zero guess (or the stated swapped solution) and uses the library's defaults
(:func:`rotortrim.problems.rotorcraft.trim`: forward-difference Jacobian every iteration, "box" limiter
of 5 deg per variable, warm starts, 6 cold / 3 warm revolutions averaged over the last one) unless a
result says otherwise.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rotortrim import signals as S
from rotortrim._io import atomic_write, atomic_write_text
from rotortrim.aircraft import Aircraft, load_aircraft
from rotortrim.model import layout as L
from rotortrim.problems.rotorcraft import RESIDUAL_NAMES, VARIABLE_NAMES, TrimSettings, trim
from rotortrim.sim.condition import FlightCondition
from rotortrim.solver.result import to_jsonable

__all__ = [
    "CLAIM_EPSILON",
    "CLAIM_MAX_ITERATIONS",
    "EPSILONS",
    "PAPER",
    "ROBUSTNESS_CASES",
    "SWEEP_SPEEDS",
    "PaperResult",
    "convergence",
    "epsilon_sweep",
    "hover_physics",
    "reproduce",
    "robustness",
    "speed_sweep",
    "summary_text",
    "swapped_guesses",
]

PAPER = "Friedman & Rand, A Highly Robust Trim Procedure for Rotorcraft Simulations, AIAA 2008-6361"

#: The paper's convergence threshold on sqrt(u'^2 + v'^2 + w'^2 + p'^2 + q'^2 + r'^2).
CLAIM_EPSILON = 1e-3
#: Our acceptance target for a trim from a zero guess (the paper: 4 at hover, 3-5 at 50 m/s).
CLAIM_MAX_ITERATIONS = 6
#: Figure 7's thresholds: every decade from 1 to 1e-10.
EPSILONS = tuple(10.0**-k for k in range(0, 11))
#: Figure 1's speeds [m/s].
SWEEP_SPEEDS = tuple(float(v) for v in range(0, 55, 5))
#: Figure 4: tolerance on the solution [deg] and the tight epsilon used to compare solutions.
SWAP_TOLERANCE_DEG = 0.01
SWAP_EPSILON = 1e-6
#: Figure 7's comparison setting: longer warm runs (closer to the paper's ~10-revolution runs).
COMPARISON_SETTINGS = TrimSettings(warm_revolutions=6)

#: Robustness cases beyond the speed sweep: (label, FlightCondition keywords). All from a zero guess.
ROBUSTNESS_CASES: tuple[tuple[str, dict[str, float]], ...] = (
    ("hover, climb 5 m/s", {"climb_m_s": 5.0}),
    ("hover, descent 5 m/s", {"climb_m_s": -5.0}),
    ("30 m/s, sideslip +10 deg", {"speed_m_s": 30.0, "sideslip_deg": 10.0}),
    ("30 m/s, sideslip -10 deg", {"speed_m_s": 30.0, "sideslip_deg": -10.0}),
    ("20 m/s, climb 5 m/s", {"speed_m_s": 20.0, "climb_m_s": 5.0}),
    ("30 m/s, descent 5 m/s", {"speed_m_s": 30.0, "climb_m_s": -5.0}),
    ("sideways 10 m/s (to the right)", {"lateral_speed_m_s": 10.0}),
    ("20 m/s + 5 m/s right + climb 3 m/s", {"speed_m_s": 20.0, "lateral_speed_m_s": 5.0, "climb_m_s": 3.0}),
)

# the paper's symbols
VARIABLE_LABELS = {
    "collective": r"$\theta_0$ collective",
    "lateral_cyclic": r"$\theta_{1c}$ lateral cyclic",
    "longitudinal_cyclic": r"$\theta_{1s}$ longitudinal cyclic",
    "pedal": r"$\theta_{0TR}$ tail collective",
    "pitch": r"$\theta_F$ pitch",
    "roll": r"$\phi_F$ roll",
}
RESIDUAL_LABELS = {
    "udot": r"$\dot u$ [m/s$^2$]",
    "vdot": r"$\dot v$ [m/s$^2$]",
    "wdot": r"$\dot w$ [m/s$^2$]",
    "pdot": r"$\dot p$ [rad/s$^2$]",
    "qdot": r"$\dot q$ [rad/s$^2$]",
    "rdot": r"$\dot r$ [rad/s$^2$]",
}
_RESIDUAL_KEYS = {s.name: s.key for s in S.ACCELERATIONS}


# ----------------------------------------------------------------------------------------------- results


@dataclass
class PaperResult:
    """One of the paper's results reproduced on our model.

    Attributes
    ----------
    key : str
        ``"fig1"`` ... ``"fig7"``, ``"robustness"``, ``"physics"`` (also the figure's file name).
    title : str
        One line.
    paper : str
        What the paper shows.
    target : str
        Our acceptance target on our model.
    measured : str
        What we got, in a sentence or two.
    checks : dict of str to bool
        The individual checks; the result passes when all pass.
    notes : list of str
        Settings used, deviations from the paper and other remarks.
    data : dict
        The numbers (JSON-serialisable after :func:`rotortrim.solver.result.to_jsonable`).
    elapsed_s : float
        Wall time of the experiment.
    """

    key: str
    title: str
    paper: str
    target: str
    measured: str
    checks: dict[str, bool]
    notes: list[str] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)
    elapsed_s: float = 0.0
    _draw: Callable[[PaperResult, Any], None] | None = field(default=None, repr=False, compare=False)

    @property
    def passed(self) -> bool:
        return bool(self.checks) and all(bool(v) for v in self.checks.values())

    @property
    def has_figure(self) -> bool:
        return self._draw is not None

    def figure(self):
        """The figure as a :class:`matplotlib.figure.Figure` (no pyplot, no global backend change)."""
        if self._draw is None:
            raise ValueError(f"{self.key} has no figure")
        from matplotlib.figure import Figure

        fig = Figure(figsize=(13.0, 4.6), layout="constrained")
        self._draw(self, fig)
        return fig

    def plot(self, path: str | os.PathLike, dpi: int = 110) -> Path:
        """Draw the figure into the PNG file ``path`` (written atomically); returns the path."""
        fig = self.figure()
        atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=dpi), binary=True)
        return Path(path)

    def to_dict(self, include_data: bool = True) -> dict:
        d = {
            "key": self.key,
            "title": self.title,
            "passed": self.passed,
            "paper": self.paper,
            "target": self.target,
            "measured": self.measured,
            "checks": {k: bool(v) for k, v in self.checks.items()},
            "notes": list(self.notes),
            "elapsed_s": self.elapsed_s,
        }
        if include_data:
            d["data"] = to_jsonable(self.data)
        return d

    def summary_lines(self) -> list[str]:
        lines = [f"{self.key:<11} {self.title}: {'PASS' if self.passed else 'FAIL'}"]
        lines.append(f"  paper:    {self.paper}")
        lines.append(f"  target:   {self.target}")
        lines.append(f"  measured: {self.measured}")
        for name, ok in self.checks.items():
            lines.append(f"  [{'x' if ok else ' '}] {name}")
        for note in self.notes:
            lines.append(f"  note: {note}")
        return lines


# ----------------------------------------------------------------------------------------------- helpers


def _aircraft(aircraft: Aircraft | str | os.PathLike | None) -> Aircraft:
    if aircraft is None:
        return load_aircraft("bell206")
    if isinstance(aircraft, Aircraft):
        return aircraft
    return load_aircraft(aircraft)


def _main_rotor(ac: Aircraft) -> str:
    return ac.rotors[0].name


def _trim(ac: Aircraft, condition: FlightCondition, include_history: bool = True, **kw) -> dict:
    return trim(ac, condition, **kw).to_dict(include_history=include_history)


def _write_text(path: str | os.PathLike, text: str) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, text)


def _history_series(d: dict) -> dict:
    """Per-iteration series of a trim dict (with history)."""
    hist = d["history"]
    return {
        "iteration": [h["iteration"] for h in hist],
        "variables_deg": {n: [h["variables"][f"{n}_deg"] for h in hist] for n in VARIABLE_NAMES},
        "residuals": {n: [h["residuals"][_RESIDUAL_KEYS[n]] for h in hist] for n in RESIDUAL_NAMES},
        "residual_norm": [h["residual_norm"] for h in hist],
        # step k (from iterate k to k+1): which variables the limiter cut
        "limited": [list(h["limited"]) for h in hist if h["limited"] is not None],
    }


def _first_below(norms: Sequence[float], eps: float) -> int | None:
    for k, v in enumerate(norms):
        if v < eps:
            return k
    return None


def _fmt_steps(steps: Sequence[int]) -> str:
    return ", ".join(str(s) for s in steps) if steps else "none"


def _deg(d: dict) -> dict[str, float]:
    return {n: d["variables"][f"{n}_deg"] for n in VARIABLE_NAMES}


# ----------------------------------------------------------------------------------------------- fig 2, 3


def convergence(
    speed_m_s: float = 0.0,
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    max_iterations: int = 20,
    key: str | None = None,
    **trim_options,
) -> PaperResult:
    """Figures 2 (hover) and 3 (50 m/s): trim from a zero guess, variables and residuals per iteration.

    Checks: converged below ``epsilon`` (1e-3) in at most :data:`CLAIM_MAX_ITERATIONS` (6) iterations; the
    limiter cuts the first step and no longer the last one (the paper: inactive after about 3 iterations).
    """
    t0 = time.perf_counter()
    ac = _aircraft(aircraft)
    d = _trim(ac, FlightCondition(speed_m_s=speed_m_s), epsilon=epsilon, max_iterations=max_iterations, **trim_options)
    s = _history_series(d)
    n = d["iterations"]
    limited_steps = [k for k, names in enumerate(s["limited"]) if names]
    paper_its = "4" if speed_m_s == 0 else "3-5"
    where = "hover" if speed_m_s == 0 else f"{speed_m_s:g} m/s"
    checks = {
        f"converged below {epsilon:g}": bool(d["converged"]) and d["residual_norm"] < epsilon,
        f"at most {CLAIM_MAX_ITERATIONS} iterations": bool(d["converged"]) and n <= CLAIM_MAX_ITERATIONS,
        "limiter active on the first step": n > 0 and 0 in limited_steps,
        "limiter inactive on the last step": n > 0 and (n - 1) not in limited_steps,
    }
    off_from = (max(limited_steps) + 1) if limited_steps else 0
    measured = (
        f"{'converged' if d['converged'] else 'NOT converged'} in {n} iterations, norm {d['residual_norm']:.2e} "
        f"(from {s['residual_norm'][0]:.3g}); limiter active on steps {_fmt_steps(limited_steps)}, inactive from "
        f"step {off_from}; {d['simulations']} runs, {d['rhs_evaluations']} right-hand-side evaluations"
    )
    data = {
        "speed_m_s": speed_m_s,
        "epsilon": epsilon,
        "converged": d["converged"],
        "iterations": n,
        "residual_norm": d["residual_norm"],
        "simulations": d["simulations"],
        "rhs_evaluations": d["rhs_evaluations"],
        "variables_deg": _deg(d),
        "limited_steps": limited_steps,
        "series": s,
        "outputs": d["outputs"],
        "status": d["status"],
    }
    notes = [] if not trim_options else [f"solver options: {trim_options}"]
    return PaperResult(
        key=key or ("fig2" if speed_m_s == 0 else "fig3"),
        title=f"convergence from a zero guess, {where}",
        paper=f"{where}: converged to 1e-3 in {paper_its} iterations from an all-zero guess",
        target=f"norm < {epsilon:g} in <= {CLAIM_MAX_ITERATIONS} iterations; limiter active early, inactive at the end",
        measured=measured,
        checks=checks,
        notes=notes,
        data=data,
        elapsed_s=time.perf_counter() - t0,
        _draw=_draw_convergence,
    )


def _draw_convergence(r: PaperResult, fig) -> None:
    s = r.data["series"]
    it = s["iteration"]
    ax1, ax2, ax3 = fig.subplots(1, 3)
    for name in VARIABLE_NAMES:
        ax1.plot(it, s["variables_deg"][name], "o-", label=VARIABLE_LABELS[name])
    ax1.set(xlabel="iteration", ylabel="trim variable [deg]", title="trim variables")
    ax1.legend(fontsize=7)
    for name in RESIDUAL_NAMES:
        ax2.plot(it, s["residuals"][name], "o-", label=RESIDUAL_LABELS[name])
    ax2.set(xlabel="iteration", ylabel="averaged acceleration", title="residuals (body accelerations)")
    ax2.legend(fontsize=7)
    ax3.semilogy(it, s["residual_norm"], "ko-", label="residual norm")
    ax3.axhline(r.data["epsilon"], color="r", ls="--", label=f"epsilon = {r.data['epsilon']:g}")
    for k in r.data["limited_steps"]:
        ax3.axvspan(k, k + 1, color="orange", alpha=0.2, lw=0)
    ax3.set(xlabel="iteration", ylabel="norm", title="residual norm (shaded: limited step)")
    ax3.legend(fontsize=7)
    for ax in (ax1, ax2, ax3):
        ax.set_xticks(it)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{r.key}: {r.title} ({'PASS' if r.passed else 'FAIL'})")


# ----------------------------------------------------------------------------------------------- fig 4

SWAPS: tuple[tuple[str, tuple[tuple[str, str], ...]], ...] = (
    ("pitch <-> roll", (("pitch", "roll"),)),
    ("lateral <-> longitudinal cyclic", (("lateral_cyclic", "longitudinal_cyclic"),)),
    ("both swaps", (("pitch", "roll"), ("lateral_cyclic", "longitudinal_cyclic"))),
)


def swapped_guesses(
    speed_m_s: float = 50.0,
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = SWAP_EPSILON,
    tolerance_deg: float = SWAP_TOLERANCE_DEG,
    max_iterations: int = 20,
    **trim_options,
) -> PaperResult:
    """Figure 4: 50 m/s started from the trimmed solution with values exchanged between pairs of variables.

    The reference is the trim from a zero guess at ``epsilon`` (1e-6). Each case starts from that solution
    with the *converged values* exchanged: initial pitch = trimmed roll and initial roll = trimmed pitch
    (paper's Fig. 4a); initial lateral cyclic = trimmed longitudinal cyclic and vice versa (Fig. 4b); and both
    at once. Collective and pedal start at their trimmed values. Checks: every case converges (to
    ``epsilon``) to the reference within ``tolerance_deg`` (0.01 deg) in every variable.
    """
    t0 = time.perf_counter()
    ac = _aircraft(aircraft)
    fc = FlightCondition(speed_m_s=speed_m_s)
    opts = dict(epsilon=epsilon, max_iterations=max_iterations, **trim_options)
    ref = _trim(ac, fc, **opts)
    sol = _deg(ref)
    cases = []
    for label, pairs in SWAPS:
        init = dict(sol)
        for a, b in pairs:
            init[a], init[b] = sol[b], sol[a]
        d = _trim(ac, fc, initial_deg=init, **opts)
        final = _deg(d)
        dev = {n: final[n] - sol[n] for n in VARIABLE_NAMES}
        s = _history_series(d)
        cases.append(
            {
                "label": label,
                "swapped": [list(p) for p in pairs],
                "initial_deg": init,
                "distance_from_solution_deg": max(abs(init[n] - sol[n]) for n in VARIABLE_NAMES),
                "converged": d["converged"],
                "iterations": d["iterations"],
                "iterations_to_1e-3": _first_below(s["residual_norm"], CLAIM_EPSILON),
                "residual_norm": d["residual_norm"],
                "variables_deg": final,
                "deviation_deg": dev,
                "max_deviation_deg": max(abs(v) for v in dev.values()),
                "series": s,
            }
        )
    checks = {f"reference converged below {epsilon:g}": bool(ref["converged"])}
    for c in cases:
        checks[f"{c['label']}: converged below {epsilon:g}"] = bool(c["converged"])
        checks[f"{c['label']}: same solution within {tolerance_deg:g} deg"] = (
            bool(c["converged"]) and c["max_deviation_deg"] <= tolerance_deg
        )
    measured = "; ".join(
        f"{c['label']}: {c['iterations']} iterations to {epsilon:g} ({c['iterations_to_1e-3']} to 1e-3), "
        f"max deviation {c['max_deviation_deg']:.1e} deg"
        for c in cases
    )
    notes = [
        f"reference: zero guess, {ref['iterations']} iterations to {epsilon:g}; solution [deg] "
        + ", ".join(f"{n} {v:.3f}" for n, v in sol.items()),
        "the swaps exchange the converged values between the pairs (collective and pedal start at their "
        "trimmed values); the starting points lie "
        + ", ".join(f"{c['distance_from_solution_deg']:.2f}" for c in cases)
        + " deg (largest variable) from the solution",
    ]
    if trim_options:
        notes.append(f"solver options: {trim_options}")
    return PaperResult(
        key="fig4",
        title=f"{speed_m_s:g} m/s from swapped guesses",
        paper="50 m/s, initial pitch and roll (Fig. 4a) or lateral and longitudinal cyclic (Fig. 4b) exchanged: "
        "the same solution as from zero, in 4 iterations",
        target=f"every case converges to the zero-guess solution within {tolerance_deg:g} deg (epsilon {epsilon:g})",
        measured=measured,
        checks=checks,
        notes=notes,
        data={"speed_m_s": speed_m_s, "epsilon": epsilon, "tolerance_deg": tolerance_deg,
              "reference": {"variables_deg": sol, "iterations": ref["iterations"],
                            "residual_norm": ref["residual_norm"], "converged": ref["converged"]},
              "cases": cases},
        elapsed_s=time.perf_counter() - t0,
        _draw=_draw_swapped,
    )


def _draw_swapped(r: PaperResult, fig) -> None:
    cases = r.data["cases"]
    fig.set_size_inches(13.0, 7.0)
    axes = fig.subplots(2, len(cases), squeeze=False)
    ref = r.data["reference"]["variables_deg"]
    colors = {}
    for j, c in enumerate(cases):
        s = c["series"]
        it = s["iteration"]
        ax = axes[0, j]
        for name in VARIABLE_NAMES:
            (ln,) = ax.plot(it, s["variables_deg"][name], "o-", color=colors.get(name), label=VARIABLE_LABELS[name])
            colors[name] = ln.get_color()
            ax.axhline(ref[name], color=colors[name], ls=":", lw=0.8)
        ax.set(title=f"{c['label']}", xlabel="iteration", ylabel="trim variable [deg]")
        ax.set_xticks(it)
        ax.grid(alpha=0.3)
        if j == 0:
            ax.legend(fontsize=7)
        ax = axes[1, j]
        ax.semilogy(it, s["residual_norm"], "ko-")
        ax.axhline(CLAIM_EPSILON, color="orange", ls="--", label="1e-3")
        ax.axhline(r.data["epsilon"], color="r", ls="--", label=f"{r.data['epsilon']:g}")
        ax.set(xlabel="iteration", ylabel="residual norm",
               title=f"max deviation {c['max_deviation_deg']:.1e} deg")
        ax.set_xticks(it)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"fig4: {r.title}, dotted: zero-guess solution ({'PASS' if r.passed else 'FAIL'})")


# ----------------------------------------------------------------------------------------------- fig 7


def epsilon_sweep(
    speeds: Sequence[float] = (0.0, 50.0),
    epsilons: Sequence[float] = EPSILONS,
    *,
    aircraft: Aircraft | str | None = None,
    max_iterations: int = 30,
    comparison: bool = True,
    **trim_options,
) -> PaperResult:
    """Figure 7: iterations versus epsilon (1 .. 1e-10) at hover and 50 m/s, one trim per epsilon.

    The checked curves use the library's default settings (plus ``trim_options``). With ``comparison`` the
    sweep is repeated with 6-revolution warm runs (:data:`COMPARISON_SETTINGS`) for reference (not checked).
    Checks, per speed: every epsilon reached (achieved norm < epsilon, recorded), and iterations
    non-decreasing as epsilon shrinks.
    """
    t0 = time.perf_counter()
    ac = _aircraft(aircraft)
    variants: dict[str, dict] = {"default": dict(trim_options)}
    if comparison:
        variants["warm_revolutions=6"] = {**trim_options, "settings": COMPARISON_SETTINGS}
    curves: dict[str, dict[str, dict]] = {}
    for vname, opts in variants.items():
        curves[vname] = {}
        for v in speeds:
            fc = FlightCondition(speed_m_s=v)
            rows = []
            for eps in epsilons:
                d = _trim(ac, fc, include_history=False, epsilon=eps, max_iterations=max_iterations, **opts)
                rows.append({"epsilon": eps, "converged": d["converged"], "iterations": d["iterations"],
                             "residual_norm": d["residual_norm"], "variables_deg": _deg(d),
                             "simulations": d["simulations"], "rhs_evaluations": d["rhs_evaluations"],
                             "status": d["status"]})
            its = [r["iterations"] for r in rows]
            reached = all(r["converged"] and r["residual_norm"] < r["epsilon"] for r in rows)
            monotone = all(b >= a for a, b in zip(its, its[1:], strict=False))
            i3 = min(range(len(rows)), key=lambda i: abs(math.log10(rows[i]["epsilon"] / CLAIM_EPSILON)))
            change = max(abs(rows[-1]["variables_deg"][n] - rows[i3]["variables_deg"][n]) for n in VARIABLE_NAMES)
            curves[vname][f"{v:g}"] = {"speed_m_s": v, "rows": rows, "iterations": its, "reached": reached,
                                     "monotone": monotone, "variable_change_deg": change}
    checks = {}
    for key, c in curves["default"].items():
        where = "hover" if c["speed_m_s"] == 0 else f"{key} m/s"
        checks[f"{where}: every epsilon down to {min(epsilons):g} reached"] = c["reached"]
        checks[f"{where}: iterations non-decreasing as epsilon shrinks"] = c["monotone"]
    measured = "; ".join(
        f"{'hover' if c['speed_m_s'] == 0 else key + ' m/s'}: iterations {c['iterations']} for epsilon "
        f"{max(epsilons):g}..{min(epsilons):g}, achieved {c['rows'][-1]['residual_norm']:.1e}"
        for key, c in curves["default"].items()
    )
    all_reached = all(c["reached"] for c in curves["default"].values())
    notes = [
        "checked curves: the library's default settings (forward differences, 3 warm revolutions)"
        + (f" with solver options {trim_options}" if trim_options else "")
        + (f", which reach {min(epsilons):g} within {max_iterations} iterations, so no other setting was needed"
           if all_reached else f", which do NOT reach every epsilon within {max_iterations} iterations"),
        "below about 1e-3 convergence is linear, not quadratic: each warm run leaves a transient proportional "
        "to the last step, so the residual falls by a roughly constant factor per iteration",
    ]
    paper_max = 9
    for key, c in curves["default"].items():
        where = "hover" if c["speed_m_s"] == 0 else f"{key} m/s"
        most = max(c["iterations"])
        verdict = (f"within the paper's at most {paper_max}" if most <= paper_max
                   else f"DEVIATION: more than the paper's at most {paper_max}")
        notes.append(
            f"{where}: {min(c['iterations'])}..{most} iterations ({verdict}; the paper's range 3..9 reaches "
            f"1e-15); the six variables change by at most {c['variable_change_deg']:.1e} deg from "
            f"epsilon 1e-3 to {min(epsilons):g}"
        )
    if comparison:
        comp = curves["warm_revolutions=6"]
        notes.append(
            "comparison (dashed, not checked) with 6-revolution warm runs: "
            + "; ".join(f"{'hover' if c['speed_m_s'] == 0 else k + ' m/s'} {c['iterations']}" for k, c in comp.items())
        )
    return PaperResult(
        key="fig7",
        title="iterations versus epsilon",
        paper="hover and 50 m/s, epsilon 1 .. 1e-15: 3 to 9 iterations, the trim states practically unchanged",
        target=f"epsilon {max(epsilons):g} .. {min(epsilons):g} each reached (norm recorded), iterations "
        "non-decreasing as epsilon shrinks",
        measured=measured,
        checks=checks,
        notes=notes,
        data={"epsilons": list(epsilons), "max_iterations": max_iterations, "curves": curves,
              "variants": {k: {kk: repr(vv) for kk, vv in v.items()} for k, v in variants.items()}},
        elapsed_s=time.perf_counter() - t0,
        _draw=_draw_epsilon,
    )


def _draw_epsilon(r: PaperResult, fig) -> None:
    ax1, ax2 = fig.subplots(1, 2)
    eps = r.data["epsilons"]
    for vname, curves in r.data["curves"].items():
        ls = "-" if vname == "default" else "--"
        for key, c in curves.items():
            where = "hover" if c["speed_m_s"] == 0 else f"{key} m/s"
            lab = f"{where} ({vname})"
            ax1.semilogx(eps, c["iterations"], "o" + ls, label=lab)
            ax2.loglog(eps, [row["residual_norm"] for row in c["rows"]], "o" + ls, label=lab)
    ax2.loglog(eps, eps, "k:", label="norm = epsilon")
    for ax in (ax1, ax2):
        ax.invert_xaxis()
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    ax1.set(xlabel="epsilon", ylabel="iterations", title="iterations to converge")
    ax2.set(xlabel="epsilon", ylabel="achieved residual norm", title="achieved norm (below the dotted line)")
    fig.suptitle(f"fig7: {r.title} ({'PASS' if r.passed else 'FAIL'})")


# ----------------------------------------------------------------------------------------------- fig 1


def speed_sweep(
    speeds: Sequence[float] = SWEEP_SPEEDS,
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    max_iterations: int = 20,
    **trim_options,
) -> PaperResult:
    """Figure 1: trim at every speed from a zero guess; six trim states, residual norm and power vs speed.

    Checks: every speed converged below ``epsilon``; the main-rotor power has a bucket (its minimum lies at
    an interior speed, below both the hover and the top-speed values).
    """
    t0 = time.perf_counter()
    ac = _aircraft(aircraft)
    main = _main_rotor(ac)
    rows = []
    for v in speeds:
        d = _trim(ac, FlightCondition(speed_m_s=v), include_history=False, epsilon=epsilon,
                  max_iterations=max_iterations, **trim_options)
        o = d["outputs"]
        rows.append({"speed_m_s": v, "converged": d["converged"], "iterations": d["iterations"],
                     "residual_norm": d["residual_norm"], "variables_deg": _deg(d),
                     "main_power_W": o.get(f"{main}.power_W", math.nan),
                     "total_power_W": o.get("total_power_W", math.nan),
                     "main_thrust_N": o.get(f"{main}.thrust_N", math.nan), "outputs": o})
    power = [r["main_power_W"] for r in rows]
    kmin = min(range(len(power)), key=lambda i: power[i])
    bucket = 0 < kmin < len(power) - 1 and power[kmin] < power[0] and power[kmin] < power[-1]
    all_conv = all(r["converged"] and r["residual_norm"] < epsilon for r in rows)
    checks = {
        f"every speed converged below {epsilon:g}": all_conv,
        "main-rotor power bucket (interior minimum)": bucket,
    }
    worst = max(rows, key=lambda r: r["residual_norm"])
    measured = (
        f"{sum(r['converged'] for r in rows)}/{len(rows)} speeds converged, iterations "
        f"{[r['iterations'] for r in rows]}, largest norm {worst['residual_norm']:.1e} at {worst['speed_m_s']:g} m/s; "
        f"main-rotor power {power[0] / 1e3:.1f} kW at {rows[0]['speed_m_s']:g} m/s, minimum "
        f"{power[kmin] / 1e3:.1f} kW at {rows[kmin]['speed_m_s']:g} m/s, {power[-1] / 1e3:.1f} kW at "
        f"{rows[-1]['speed_m_s']:g} m/s"
    )
    return PaperResult(
        key="fig1",
        title=f"speed sweep {speeds[0]:g}..{speeds[-1]:g} m/s",
        paper="hover .. 50 m/s: the six trim states vary smoothly, all residual accelerations < 1e-3",
        target=f"every speed converges from a zero guess below {epsilon:g}; a power bucket in main-rotor power",
        measured=measured,
        checks=checks,
        notes=["every speed trimmed from a zero guess, no continuation"],
        data={"epsilon": epsilon, "main_rotor": main, "rows": rows, "min_power_speed_m_s": rows[kmin]["speed_m_s"]},
        elapsed_s=time.perf_counter() - t0,
        _draw=_draw_sweep,
    )


def _draw_sweep(r: PaperResult, fig) -> None:
    rows = r.data["rows"]
    v = [row["speed_m_s"] for row in rows]
    fig.set_size_inches(13.0, 8.0)
    (a1, a2), (a3, a4) = fig.subplots(2, 2)
    for name in ("collective", "lateral_cyclic", "longitudinal_cyclic", "pedal"):
        a1.plot(v, [row["variables_deg"][name] for row in rows], "o-", label=VARIABLE_LABELS[name])
    a1.set(xlabel="speed [m/s]", ylabel="[deg]", title="controls")
    for name in ("pitch", "roll"):
        a2.plot(v, [row["variables_deg"][name] for row in rows], "o-", label=VARIABLE_LABELS[name])
    a2.set(xlabel="speed [m/s]", ylabel="[deg]", title="fuselage attitude")
    a3.semilogy(v, [row["residual_norm"] for row in rows], "ko-", label="residual norm")
    a3.axhline(r.data["epsilon"], color="r", ls="--", label=f"epsilon = {r.data['epsilon']:g}")
    a3.set(xlabel="speed [m/s]", ylabel="norm", title="residual norm at the trim")
    a4.plot(v, [row["main_power_W"] / 1e3 for row in rows], "o-", label=f"{r.data['main_rotor']} rotor")
    a4.plot(v, [row["total_power_W"] / 1e3 for row in rows], "s--", label="all rotors")
    a4.set(xlabel="speed [m/s]", ylabel="power [kW]", title="rotor power (power bucket)")
    for ax in (a1, a2, a3, a4):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"fig1: {r.title}, zero initial guess at every speed ({'PASS' if r.passed else 'FAIL'})")


# ----------------------------------------------------------------------------------------------- robustness


def robustness(
    cases: Sequence[tuple[str, dict[str, float]]] | None = None,
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    max_iterations: int = 20,
    speeds: Sequence[float] = SWEEP_SPEEDS,
    **trim_options,
) -> PaperResult:
    """Climb, descent, sideslip, sideways and combined velocities (:data:`ROBUSTNESS_CASES`) and every speed
    of ``speeds``, each from a zero guess with no continuation. Check: every case converges."""
    t0 = time.perf_counter()
    ac = _aircraft(aircraft)
    all_cases = list(ROBUSTNESS_CASES if cases is None else cases)
    all_cases += [(f"level flight {v:g} m/s", {"speed_m_s": float(v)}) for v in speeds]
    rows = []
    for label, kw in all_cases:
        d = _trim(ac, FlightCondition(**kw), include_history=False, epsilon=epsilon,
                  max_iterations=max_iterations, **trim_options)
        rows.append({"case": label, "condition": kw, "converged": d["converged"], "iterations": d["iterations"],
                     "simulations": d["simulations"], "rhs_evaluations": d["rhs_evaluations"],
                     "residual_norm": d["residual_norm"], "status": d["status"], "variables_deg": _deg(d)})
    n_ok = sum(bool(r["converged"]) for r in rows)
    its = [r["iterations"] for r in rows if r["converged"]]
    checks = {"every case converged from a zero guess": n_ok == len(rows)}
    failed = [r["case"] for r in rows if not r["converged"]]
    measured = (
        f"{n_ok}/{len(rows)} cases converged"
        + (f" (failed: {', '.join(failed)})" if failed else "")
        + (f", {min(its)}..{max(its)} iterations, {sum(its)} in all; at most "
           f"{max(r['rhs_evaluations'] for r in rows)} right-hand-side evaluations per trim" if its else "")
    )
    return PaperResult(
        key="robustness",
        title="robustness from a zero guess",
        paper="robust for climb, descent and combined velocities, insensitive to the initial guess (some "
        "extreme climbs/descents needed a better guess)",
        target="every case converges from a zero guess below 1e-3, no continuation",
        measured=measured,
        checks=checks,
        data={"epsilon": epsilon, "rows": rows},
        elapsed_s=time.perf_counter() - t0,
    )


def robustness_table(r: PaperResult) -> str:
    """Plain-text table of a :func:`robustness` result."""
    head = ("case", "converged", "iterations", "simulations", "rhs evals", "norm", "status")
    body = [(row["case"], "yes" if row["converged"] else "NO", str(row["iterations"]), str(row["simulations"]),
             str(row["rhs_evaluations"]), f"{row['residual_norm']:.2e}", row["status"]) for row in r.data["rows"]]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]

    def line(cells):
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths, strict=True)))

    out = [line(head), line(["-" * w for w in widths])] + [line(b) for b in body]
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------------------------- physics


def hover_physics(
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    thrust_tolerance: float = 0.03,
    fm_range: tuple[float, float] = (0.6, 0.8),
    **trim_options,
) -> PaperResult:
    """Sanity of the trimmed hover: main-rotor thrust versus weight, figure of merit.

    FM = T^1.5 / sqrt(2 rho A) / P_main with A = pi R^2 of the main rotor. Checks: |T/W - 1| <=
    ``thrust_tolerance`` (3 %; the fuselage download, the tail-rotor thrust and the shaft tilt account for
    the rest); FM within ``fm_range`` (0.6..0.8, a typical full-scale rotor).
    """
    t0 = time.perf_counter()
    ac = _aircraft(aircraft)
    fc = FlightCondition()
    d = _trim(ac, fc, include_history=False, epsilon=epsilon, **trim_options)
    rotor = ac.rotors[0]
    o = d["outputs"]
    rho = float(fc.environment()[L.E_RHO])
    g = 9.80665
    weight = ac.mass.mass_kg * g
    thrust = o[f"{rotor.name}.thrust_N"]
    power = o[f"{rotor.name}.power_W"]
    area = math.pi * rotor.radius_m**2
    ideal = max(thrust, 0.0) ** 1.5 / math.sqrt(2.0 * rho * area)
    fm = ideal / power if power > 0 else math.nan
    ratio = thrust / weight
    checks = {
        f"main-rotor thrust within {thrust_tolerance:.0%} of the weight": bool(d["converged"])
        and abs(ratio - 1.0) <= thrust_tolerance,
        f"figure of merit in {fm_range[0]:g}..{fm_range[1]:g}": bool(d["converged"]) and fm_range[0] <= fm <= fm_range[1],
    }
    measured = (
        f"T = {thrust:.0f} N vs W = {weight:.0f} N (T/W = {ratio:.4f}); P_main = {power / 1e3:.1f} kW, "
        f"ideal {ideal / 1e3:.1f} kW, FM = {fm:.3f}; collective {d['variables']['collective_deg']:.2f} deg"
    )
    return PaperResult(
        key="physics",
        title="trimmed hover, physics sanity",
        paper="(not in the paper) the trimmed state is the model's real hover",
        target=f"|T/W - 1| <= {thrust_tolerance:g}; FM in {fm_range[0]:g}..{fm_range[1]:g}",
        measured=measured,
        checks=checks,
        notes=[f"A = pi R^2, R = {rotor.radius_m:g} m; rho = {rho:.4f} kg/m^3 (ISA sea level); "
               f"m = {ac.mass.mass_kg:g} kg, g = {g}"],
        data={"thrust_N": thrust, "weight_N": weight, "thrust_over_weight": ratio, "main_power_W": power,
              "ideal_power_W": ideal, "figure_of_merit": fm, "rho_kg_m3": rho, "disc_area_m2": area,
              "converged": d["converged"], "variables_deg": _deg(d), "outputs": o},
        elapsed_s=time.perf_counter() - t0,
    )


# ----------------------------------------------------------------------------------------------- all


def summary_text(results: Sequence[PaperResult], header: str = "") -> str:
    lines = [header] if header else []
    for r in results:
        lines += r.summary_lines()
        lines.append("")
    n_pass = sum(r.passed for r in results)
    lines.append(f"overall: {'PASS' if n_pass == len(results) else 'FAIL'} ({n_pass}/{len(results)} results pass)")
    return "\n".join(lines) + "\n"


def reproduce(
    out_dir: str | os.PathLike = "out/paper",
    *,
    aircraft: Aircraft | str | None = None,
    progress: Callable[[str], Any] | None = None,
) -> dict:
    """Run every experiment and write ``fig1.png``, ``fig2.png``, ``fig3.png``, ``fig4.png``, ``fig7.png``,
    ``robustness.txt``, ``summary.txt`` and ``summary.json`` into ``out_dir`` (each file atomically).

    Returns the summary: ``passed`` (all results pass), ``results`` (key -> :meth:`PaperResult.to_dict`
    without data), ``files``, ``text`` (the text summary), ``elapsed_s``, ``aircraft``.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ac = _aircraft(aircraft)
    say = progress or (lambda msg: None)
    steps: list[tuple[str, Callable[[], PaperResult]]] = [
        ("fig1: speed sweep", lambda: speed_sweep(aircraft=ac)),
        ("fig2: hover from zero", lambda: convergence(0.0, aircraft=ac)),
        ("fig3: 50 m/s from zero", lambda: convergence(50.0, aircraft=ac)),
        ("fig4: 50 m/s from swapped guesses", lambda: swapped_guesses(50.0, aircraft=ac)),
        ("fig7: iterations versus epsilon", lambda: epsilon_sweep(aircraft=ac)),
        ("robustness", lambda: robustness(aircraft=ac)),
        ("physics: trimmed hover", lambda: hover_physics(aircraft=ac)),
    ]
    results: list[PaperResult] = []
    files: list[str] = []
    for label, fn in steps:
        say(f"{label} ...")
        r = fn()
        results.append(r)
        if r.has_figure:
            path = out / f"{r.key}.png"
            r.plot(path)
            files.append(str(path))
        say(f"{label}: {'PASS' if r.passed else 'FAIL'} ({r.elapsed_s:.1f} s)")
    rob = next(r for r in results if r.key == "robustness")
    _write_text(out / "robustness.txt", f"{rob.title} ({ac.name})\n\n" + robustness_table(rob))
    files.append(str(out / "robustness.txt"))
    header = f"{PAPER}\nreproduced on {ac.name} ({ac.source})\n"
    text = summary_text(results, header)
    _write_text(out / "summary.txt", text)
    files.append(str(out / "summary.txt"))
    passed = all(r.passed for r in results)
    elapsed = time.perf_counter() - t0
    full = {
        "paper": PAPER,
        "aircraft": ac.name,
        "passed": passed,
        "elapsed_s": elapsed,
        "results": {r.key: r.to_dict(include_data=True) for r in results},
    }
    json_path = out / "summary.json"
    files.append(str(json_path))
    full["files"] = files
    payload = json.dumps(to_jsonable(full), indent=1, allow_nan=False)
    _write_text(json_path, payload + "\n")
    return {
        "paper": PAPER,
        "aircraft": ac.name,
        "passed": passed,
        "elapsed_s": elapsed,
        "results": {r.key: r.to_dict(include_data=False) for r in results},
        "files": files,
        "text": text,
    }
