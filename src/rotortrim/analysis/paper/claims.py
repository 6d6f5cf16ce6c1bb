"""The paper's claims, checked against the data of :mod:`.experiments`.

Each ``assess_*`` function takes an experiment's data and returns a :class:`PaperResult`: what the paper
claims, our acceptance target, what was measured, the individual pass/fail checks and the thresholds they
used (``criteria``), as plain data. It runs nothing and writes nothing.

The public functions of the same name without ``assess_`` (:func:`convergence`, :func:`swapped_guesses`,
:func:`epsilon_sweep`, :func:`speed_sweep`, :func:`robustness`, :func:`hover_physics`) run the experiment
and assess it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from rotortrim.aircraft import Aircraft
from rotortrim.solver.result import to_jsonable

from . import experiments as E
from .experiments import CLAIM_EPSILON, EPSILONS, SWAP_EPSILON, SWEEP_SPEEDS

__all__ = [
    "CLAIM_MAX_ITERATIONS",
    "KNOWN_DIFFERENCES",
    "FM_RANGE",
    "PAPER",
    "PAPER_MAX_ITERATIONS_FIG7",
    "SWAP_TOLERANCE_DEG",
    "THRUST_TOLERANCE",
    "AUTOROTATION_DESCENT_M_S",
    "AUTOROTATION_MAX_ITERATIONS",
    "PaperResult",
    "assess_autorotation",
    "assess_convergence",
    "assess_epsilon_sweep",
    "assess_hover_physics",
    "assess_robustness",
    "assess_speed_sweep",
    "assess_swapped_guesses",
    "autorotation",
    "convergence",
    "epsilon_sweep",
    "hover_physics",
    "robustness",
    "speed_sweep",
    "swapped_guesses",
]

PAPER = "Friedman & Rand, A Highly Robust Trim Procedure for Rotorcraft Simulations, AIAA 2008-6361"

#: Our acceptance target for a trim from a zero guess (the paper: 4 at hover, 3-5 at 50 m/s).
CLAIM_MAX_ITERATIONS = 6
#: Figure 4: tolerance on the solution [deg].
SWAP_TOLERANCE_DEG = 0.01
#: Figure 7: the paper's largest iteration count (3 to 9 iterations for epsilon 1 .. 1e-15).
PAPER_MAX_ITERATIONS_FIG7 = 9
#: Hover physics: |T/W - 1| allowed (the download of the fuselage and stabiliser in the rotor wash, the
#: tail-rotor thrust and the shaft tilt take the rest; a helicopter's download is a few per cent of its weight,
#: Leishman, Principles of Helicopter Aerodynamics, ch. 6 on hover performance; bell206 measures 4.0 %).
THRUST_TOLERANCE = 0.06
#: Hover physics: the figure of merit of a typical full-scale rotor.
FM_RANGE = (0.6, 0.8)


#: Result key -> (the start of the checks that fail on our model for a known reason, the reason in one
#: paragraph): :func:`rotortrim.analysis.paper.report.summary_text` says so under the overall verdict, so a
#: reader of ``rotortrim paper`` learns why it ends FAIL (docs/validation.md, section 5, has the measurements).
KNOWN_DIFFERENCES: dict[str, tuple[str, str]] = {
    "fig5": ("released hover without SCAS",
             "the paper's released hover reaches -150 deg/s within 12 s; ours grows as its linear model says "
             "(an unstable oscillation doubling every 3.6 s) from a small start, and first passes 20 deg/s at "
             "21.3 s released at the trim's mean state as the paper released it (15.5-21.3 s over six release "
             "azimuths) and at 22.3 s on the periodic orbit. Reaching -150 deg/s in 12 s would take a start "
             "about 10 times larger or a doubling time of 1.6-1.9 s, a more unstable aircraft than ours; the "
             "paper gives neither its disturbance nor its eigenvalues. Every SCAS claim of the figure passes. "
             "Measurements: docs/validation.md, section 5."),
}


@dataclass
class PaperResult:
    """One of the paper's results reproduced on our model: the experiment's data and the checks of the claim.

    Attributes
    ----------
    key : str
        ``"fig1"`` ... ``"fig7"``, ``"robustness"``, ``"physics"`` (also the figure's file name).
    experiment : str
        The experiment of :mod:`.experiments` that made :attr:`data` (``"convergence"`` for
        ``run_convergence`` ...); :mod:`.figures` draws by it.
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
        The experiment's data (:mod:`.experiments`), plain and JSON-serialisable.
    criteria : dict
        The thresholds the checks used (units in the keys).
    elapsed_s : float
        Wall time of the experiment [s].
    """

    key: str
    experiment: str
    title: str
    paper: str
    target: str
    measured: str
    checks: dict[str, bool]
    notes: list[str] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)
    criteria: dict[str, Any] = field(default_factory=dict)
    elapsed_s: float = 0.0

    @property
    def passed(self) -> bool:
        """Whether there are checks and every one passed."""
        return bool(self.checks) and all(bool(v) for v in self.checks.values())

    def to_dict(self, include_data: bool = True) -> dict:
        """The result as plain JSON data (``criteria`` and ``data`` through :func:`~rotortrim.solver.result.to_jsonable`).

        Parameters
        ----------
        include_data : bool, optional
            Whether to include :attr:`data` (the experiment's data, large with histories). Default True.

        Returns
        -------
        dict
            ``key``, ``experiment``, ``title``, ``passed``, ``paper``, ``target``, ``measured``, ``checks``,
            ``criteria`` (units in the keys), ``notes``, ``elapsed_s`` [s] and, with ``include_data``,
            ``data``.
        """
        d = {
            "key": self.key,
            "experiment": self.experiment,
            "title": self.title,
            "passed": self.passed,
            "paper": self.paper,
            "target": self.target,
            "measured": self.measured,
            "checks": {k: bool(v) for k, v in self.checks.items()},
            "criteria": to_jsonable(self.criteria),
            "notes": list(self.notes),
            "elapsed_s": self.elapsed_s,
        }
        if include_data:
            d["data"] = to_jsonable(self.data)
        return d

    def summary_lines(self) -> list[str]:
        """Text lines for a summary: key, title and PASS/FAIL, the paper, the target, what was measured,
        one ``[x]``/``[ ]`` line per check and one line per note."""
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


def _fmt_steps(steps: Sequence[int]) -> str:
    return ", ".join(str(s) for s in steps) if steps else "none"


def _where(speed_m_s: float) -> str:
    return "hover" if speed_m_s == 0 else f"{speed_m_s:g} m/s"


def _options_note(data: dict) -> list[str]:
    opts = data.get("trim_options") or {}
    return [f"solver options: {', '.join(f'{k}={v}' for k, v in opts.items())}"] if opts else []


def _timed(run, assess) -> PaperResult:
    t0 = time.perf_counter()
    r = assess(run())
    r.elapsed_s = time.perf_counter() - t0
    return r


# ----------------------------------------------------------------------------------------------- fig 2, 3


def assess_convergence(data: dict, key: str | None = None,
                       max_iterations: int = CLAIM_MAX_ITERATIONS) -> PaperResult:
    """Figures 2 and 3 from :func:`.experiments.run_convergence`'s data.

    Checks: converged below its epsilon (1e-3) in at most ``max_iterations`` (6) iterations; the limiter
    cuts the first step and no longer the last one (the paper: inactive after about 3 iterations).

    Parameters
    ----------
    data : dict
        The data of :func:`.experiments.run_convergence` (speed in ``speed_m_s`` [m/s]; ``epsilon`` and
        ``residual_norm`` in the residuals' mixed units, m/s^2 and rad/s^2).
    key : str, optional
        The result's key; default ``"fig2"`` at hover, ``"fig3"`` otherwise.
    max_iterations : int, optional
        Most iterations the claim allows. Default :data:`CLAIM_MAX_ITERATIONS` (6).

    Returns
    -------
    PaperResult
    """
    d = data
    n = d["iterations"]
    eps = d["epsilon"]
    limited_steps = d["limited_steps"]
    speed = d["speed_m_s"]
    paper_its = "4" if speed == 0 else "3-5"
    where = _where(speed)
    checks = {
        f"converged below {eps:g}": bool(d["converged"]) and d["residual_norm"] < eps,
        f"at most {max_iterations} iterations": bool(d["converged"]) and n <= max_iterations,
        "limiter active on the first step": n > 0 and 0 in limited_steps,
        "limiter inactive on the last step": n > 0 and (n - 1) not in limited_steps,
    }
    off_from = (max(limited_steps) + 1) if limited_steps else 0
    measured = (
        f"{'converged' if d['converged'] else 'NOT converged'} in {n} iterations, norm {d['residual_norm']:.2e} "
        f"(from {d['series']['residual_norm'][0]:.3g}); limiter active on steps {_fmt_steps(limited_steps)}, "
        f"inactive from step {off_from}; {d['simulations']} runs, {d['rhs_evaluations']} right-hand-side "
        "evaluations"
    )
    return PaperResult(
        key=key or ("fig2" if speed == 0 else "fig3"),
        experiment="convergence",
        title=f"convergence from a zero guess, {where}",
        paper=f"{where}: converged to 1e-3 in {paper_its} iterations from an all-zero guess",
        target=f"norm < {eps:g} in <= {max_iterations} iterations; limiter active early, inactive at the end",
        measured=measured,
        checks=checks,
        notes=_options_note(d),
        data=d,
        criteria={"epsilon": eps, "max_iterations": max_iterations},
    )


def convergence(
    speed_m_s: float = 0.0,
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    max_iterations: int = 20,
    key: str | None = None,
    **trim_options,
) -> PaperResult:
    """Figures 2 (hover) and 3 (50 m/s): :func:`.experiments.run_convergence` assessed by
    :func:`assess_convergence` (at most :data:`CLAIM_MAX_ITERATIONS` iterations).

    Parameters
    ----------
    speed_m_s : float, optional
        Forward speed [m/s]. Default 0 (hover).
    aircraft : Aircraft, str or None, optional
        An :class:`Aircraft`, a built-in name or a definition path; ``None`` (default) is bell206.
    epsilon : float, optional
        Convergence threshold on the residual norm (mixed m/s^2 and rad/s^2). Default
        :data:`~.experiments.CLAIM_EPSILON` (1e-3).
    max_iterations : int, optional
        The solver's iteration cap (the claim checks :data:`CLAIM_MAX_ITERATIONS`). Default 20.
    key : str, optional
        The result's key; default ``"fig2"`` at hover, ``"fig3"`` otherwise.
    **trim_options
        Further options of :func:`rotortrim.problems.front.trim`.

    Returns
    -------
    PaperResult
        With :attr:`PaperResult.elapsed_s` [s] set.
    """
    return _timed(lambda: E.run_convergence(speed_m_s, aircraft=aircraft, epsilon=epsilon,
                                            max_iterations=max_iterations, **trim_options),
                  lambda d: assess_convergence(d, key=key))


# ----------------------------------------------------------------------------------------------- fig 4


def assess_swapped_guesses(data: dict, tolerance_deg: float = SWAP_TOLERANCE_DEG) -> PaperResult:
    """Figure 4 from :func:`.experiments.run_swapped_guesses`'s data.

    Checks: the reference and every case converge (to the data's epsilon, 1e-6), every case to the
    reference within ``tolerance_deg`` (0.01 deg) in every variable.

    Parameters
    ----------
    data : dict
        The data of :func:`.experiments.run_swapped_guesses` (variables in ``*_deg`` keys [deg]).
    tolerance_deg : float, optional
        Largest deviation from the reference solution [deg] in any variable. Default
        :data:`SWAP_TOLERANCE_DEG` (0.01).

    Returns
    -------
    PaperResult
    """
    ref = data["reference"]
    cases = data["cases"]
    eps = data["epsilon"]
    checks = {f"reference converged below {eps:g}": bool(ref["converged"])}
    for c in cases:
        checks[f"{c['label']}: converged below {eps:g}"] = bool(c["converged"])
        checks[f"{c['label']}: same solution within {tolerance_deg:g} deg"] = (
            bool(c["converged"]) and c["max_deviation_deg"] <= tolerance_deg
        )
    measured = "; ".join(
        f"{c['label']}: {c['iterations']} iterations to {eps:g} ({c['iterations_to_1e-3']} to 1e-3), "
        f"max deviation {c['max_deviation_deg']:.1e} deg"
        for c in cases
    )
    swapped = {n for c in cases for pair in c["swapped"] for n in pair}
    others = [n for n in ref["variables_deg"] if n not in swapped]
    notes = [
        f"reference: zero guess, {ref['iterations']} iterations to {eps:g}; solution [deg] "
        + ", ".join(f"{n} {v:.3f}" for n, v in ref["variables_deg"].items()),
        f"the swaps exchange the converged values between the pairs ({' and '.join(others) or 'no other variable'} "
        f"start{'s' if len(others) == 1 else ''} at {'its' if len(others) == 1 else 'their'} trimmed values); "
        "the starting points lie "
        + ", ".join(f"{c['distance_from_solution_deg']:.2f}" for c in cases)
        + " deg (largest variable) from the solution",
        *_options_note(data),
    ]
    return PaperResult(
        key="fig4",
        experiment="swapped_guesses",
        title=f"{data['speed_m_s']:g} m/s from swapped guesses",
        paper="50 m/s, initial pitch and roll (Fig. 4a) or lateral and longitudinal cyclic (Fig. 4b) exchanged: "
        "the same solution as from zero, in 4 iterations",
        target=f"every case converges to the zero-guess solution within {tolerance_deg:g} deg (epsilon {eps:g})",
        measured=measured,
        checks=checks,
        notes=notes,
        data=data,
        criteria={"epsilon": eps, "tolerance_deg": tolerance_deg},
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
    """Figure 4: :func:`.experiments.run_swapped_guesses` assessed by :func:`assess_swapped_guesses`.

    Parameters
    ----------
    speed_m_s : float, optional
        Forward speed [m/s]. Default 50.
    aircraft : Aircraft, str or None, optional
        An :class:`Aircraft`, a built-in name or a definition path; ``None`` (default) is bell206.
    epsilon : float, optional
        Convergence threshold on the residual norm (mixed m/s^2 and rad/s^2) of the reference and of every
        case. Default :data:`~.experiments.SWAP_EPSILON` (1e-6).
    tolerance_deg : float, optional
        Largest deviation from the reference solution [deg]. Default :data:`SWAP_TOLERANCE_DEG` (0.01).
    max_iterations : int, optional
        The solver's iteration cap per trim. Default 20.
    **trim_options
        Further options of :func:`rotortrim.problems.front.trim`.

    Returns
    -------
    PaperResult
        With :attr:`PaperResult.elapsed_s` [s] set.
    """
    return _timed(lambda: E.run_swapped_guesses(speed_m_s, aircraft=aircraft, epsilon=epsilon,
                                                max_iterations=max_iterations, **trim_options),
                  lambda d: assess_swapped_guesses(d, tolerance_deg=tolerance_deg))


# ----------------------------------------------------------------------------------------------- fig 7


def assess_epsilon_sweep(data: dict, paper_max_iterations: int = PAPER_MAX_ITERATIONS_FIG7) -> PaperResult:
    """Figure 7 from :func:`.experiments.run_epsilon_sweep`'s data.

    Checks, per speed of the ``"default"`` curves: every epsilon reached (achieved norm < epsilon), and
    iterations non-decreasing as epsilon shrinks. The paper's largest count (``paper_max_iterations``) and
    the comparison curves are reported in the notes, not checked.

    Parameters
    ----------
    data : dict
        The data of :func:`.experiments.run_epsilon_sweep` (``epsilons`` and norms in the residuals' mixed
        units, m/s^2 and rad/s^2; speeds in ``speed_m_s`` [m/s]).
    paper_max_iterations : int, optional
        The paper's largest iteration count, for the notes. Default :data:`PAPER_MAX_ITERATIONS_FIG7` (9).

    Returns
    -------
    PaperResult
    """
    epsilons = data["epsilons"]
    max_iterations = data["max_iterations"]
    curves = data["curves"]
    default = curves["default"]
    trim_options = dict(data["variants"]["default"])
    checks = {}
    for c in default.values():
        where = _where(c["speed_m_s"])
        checks[f"{where}: every epsilon down to {min(epsilons):g} reached"] = c["reached"]
        checks[f"{where}: iterations non-decreasing as epsilon shrinks"] = c["monotone"]
    measured = "; ".join(
        f"{_where(c['speed_m_s'])}: iterations {c['iterations']} for epsilon "
        f"{max(epsilons):g}..{min(epsilons):g}, achieved {c['rows'][-1]['residual_norm']:.1e}"
        for c in default.values()
    )
    all_reached = all(c["reached"] for c in default.values())
    settings = E.PAPER_SETTINGS
    opts = ", ".join(f"{k}={v}" for k, v in trim_options.items())
    notes = [
        f"checked curves: the paper's method (a forward-difference Jacobian every iteration, "
        f"{settings.warm_revolutions} warm revolutions)"
        + (f" with solver options {opts}" if opts else "")
        + (f", which reach {min(epsilons):g} within {max_iterations} iterations, so no other setting was needed"
           if all_reached else f", which do NOT reach every epsilon within {max_iterations} iterations"),
        "below about 1e-3 convergence is linear, not quadratic: each warm run leaves a transient proportional "
        "to the last step, so the residual falls by a roughly constant factor per iteration",
    ]
    for c in default.values():
        where = _where(c["speed_m_s"])
        most = max(c["iterations"])
        verdict = (f"within the paper's at most {paper_max_iterations}" if most <= paper_max_iterations
                   else f"DEVIATION: more than the paper's at most {paper_max_iterations}")
        notes.append(
            f"{where}: {min(c['iterations'])}..{most} iterations ({verdict}; the paper's range "
            f"3..{paper_max_iterations} reaches 1e-15); the six variables change by at most "
            f"{c['variable_change_deg']:.1e} deg from epsilon 1e-3 to {min(epsilons):g}"
        )
    for vname, comp in curves.items():
        if vname == "default":
            continue
        notes.append(
            f"comparison (dashed, not checked) with {vname}: "
            + "; ".join(f"{_where(c['speed_m_s'])} {c['iterations']}" for c in comp.values())
        )
    return PaperResult(
        key="fig7",
        experiment="epsilon_sweep",
        title="iterations versus epsilon",
        paper=f"hover and 50 m/s, epsilon 1 .. 1e-15: 3 to {paper_max_iterations} iterations, the trim states "
        "practically unchanged",
        target=f"epsilon {max(epsilons):g} .. {min(epsilons):g} each reached (norm recorded), iterations "
        "non-decreasing as epsilon shrinks",
        measured=measured,
        checks=checks,
        notes=notes,
        data=data,
        criteria={"epsilons": list(epsilons), "paper_max_iterations": paper_max_iterations},
    )


def epsilon_sweep(
    speeds: Sequence[float] = (0.0, 50.0),
    epsilons: Sequence[float] = EPSILONS,
    *,
    aircraft: Aircraft | str | None = None,
    max_iterations: int = 30,
    comparison: bool = True,
    **trim_options,
) -> PaperResult:
    """Figure 7: :func:`.experiments.run_epsilon_sweep` assessed by :func:`assess_epsilon_sweep`.

    Parameters
    ----------
    speeds : sequence of float, optional
        Forward speeds [m/s]. Default hover and 50.
    epsilons : sequence of float, optional
        Convergence thresholds on the residual norm (mixed m/s^2 and rad/s^2), one trim each, largest
        first (the monotonicity check follows their order). Default :data:`~.experiments.EPSILONS`
        (1 .. 1e-10).
    aircraft : Aircraft, str or None, optional
        An :class:`Aircraft`, a built-in name or a definition path; ``None`` (default) is bell206.
    max_iterations : int, optional
        The solver's iteration cap per trim. Default 30.
    comparison : bool, optional
        Whether to repeat the sweep with :data:`~.experiments.COMPARISON_SETTINGS` (reported, not checked).
        Default True.
    **trim_options
        Further options of :func:`rotortrim.problems.front.trim`.

    Returns
    -------
    PaperResult
        With :attr:`PaperResult.elapsed_s` [s] set.
    """
    return _timed(lambda: E.run_epsilon_sweep(speeds, epsilons, aircraft=aircraft, max_iterations=max_iterations,
                                              comparison=comparison, **trim_options),
                  assess_epsilon_sweep)


# ----------------------------------------------------------------------------------------------- fig 1


def assess_speed_sweep(data: dict) -> PaperResult:
    """Figure 1 from :func:`.experiments.run_speed_sweep`'s data.

    Checks: every speed converged below the data's epsilon; the main-rotor power has a bucket (its minimum
    lies at an interior speed, below both the hover and the top-speed values).

    Parameters
    ----------
    data : dict
        The data of :func:`.experiments.run_speed_sweep` (``speed_m_s`` [m/s], ``main_power_W`` [W]).

    Returns
    -------
    PaperResult
    """
    rows = data["rows"]
    eps = data["epsilon"]
    power = [r["main_power_W"] for r in rows]
    kmin = min(range(len(power)), key=lambda i: power[i])
    bucket = 0 < kmin < len(power) - 1 and power[kmin] < power[0] and power[kmin] < power[-1]
    all_conv = all(r["converged"] and r["residual_norm"] < eps for r in rows)
    checks = {
        f"every speed converged below {eps:g}": all_conv,
        "main-rotor power bucket (interior minimum)": bucket,
    }
    worst = max(rows, key=lambda r: r["residual_norm"])
    measured = (
        f"{sum(r['converged'] for r in rows)}/{len(rows)} speeds converged, iterations "
        f"{[r['iterations'] for r in rows]}, largest norm {worst['residual_norm']:.1e} at "
        f"{worst['speed_m_s']:g} m/s; main-rotor power {power[0] / 1e3:.1f} kW at {rows[0]['speed_m_s']:g} m/s, "
        f"minimum {power[kmin] / 1e3:.1f} kW at {rows[kmin]['speed_m_s']:g} m/s, {power[-1] / 1e3:.1f} kW at "
        f"{rows[-1]['speed_m_s']:g} m/s"
    )
    return PaperResult(
        key="fig1",
        experiment="speed_sweep",
        title=f"speed sweep {rows[0]['speed_m_s']:g}..{rows[-1]['speed_m_s']:g} m/s",
        paper="hover .. 50 m/s: the six trim states vary smoothly, all residual accelerations < 1e-3",
        target=f"every speed converges from a zero guess below {eps:g}; a power bucket in main-rotor power",
        measured=measured,
        checks=checks,
        notes=["every speed trimmed from a zero guess, no continuation", *_options_note(data)],
        data=data,
        criteria={"epsilon": eps},
    )


def speed_sweep(
    speeds: Sequence[float] = SWEEP_SPEEDS,
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    max_iterations: int = 20,
    **trim_options,
) -> PaperResult:
    """Figure 1: :func:`.experiments.run_speed_sweep` assessed by :func:`assess_speed_sweep`.

    Parameters
    ----------
    speeds : sequence of float, optional
        Forward speeds [m/s], each trimmed from a zero guess. Default :data:`~.experiments.SWEEP_SPEEDS`
        (0, 5, ..., 50).
    aircraft : Aircraft, str or None, optional
        An :class:`Aircraft`, a built-in name or a definition path; ``None`` (default) is bell206.
    epsilon : float, optional
        Convergence threshold on the residual norm (mixed m/s^2 and rad/s^2). Default
        :data:`~.experiments.CLAIM_EPSILON` (1e-3).
    max_iterations : int, optional
        The solver's iteration cap per trim. Default 20.
    **trim_options
        Further options of :func:`rotortrim.problems.front.trim`.

    Returns
    -------
    PaperResult
        With :attr:`PaperResult.elapsed_s` [s] set.
    """
    return _timed(lambda: E.run_speed_sweep(speeds, aircraft=aircraft, epsilon=epsilon,
                                            max_iterations=max_iterations, **trim_options),
                  assess_speed_sweep)


# ----------------------------------------------------------------------------------------------- robustness


def assess_robustness(data: dict) -> PaperResult:
    """The robustness table from :func:`.experiments.run_robustness`'s data. Check: every case converges.

    Parameters
    ----------
    data : dict
        The data of :func:`.experiments.run_robustness`.

    Returns
    -------
    PaperResult
    """
    rows = data["rows"]
    n_ok = sum(bool(r["converged"]) for r in rows)
    its = [r["iterations"] for r in rows if r["converged"]]
    failed = [r["case"] for r in rows if not r["converged"]]
    measured = (
        f"{n_ok}/{len(rows)} cases converged"
        + (f" (failed: {', '.join(failed)})" if failed else "")
        + (f", {min(its)}..{max(its)} iterations, {sum(its)} in all; at most "
           f"{max(r['rhs_evaluations'] for r in rows)} right-hand-side evaluations per trim" if its else "")
    )
    return PaperResult(
        key="robustness",
        experiment="robustness",
        title="robustness from a zero guess",
        paper="robust for climb, descent and combined velocities, insensitive to the initial guess (some "
        "extreme climbs/descents needed a better guess)",
        target=f"every case converges from a zero guess below {data['epsilon']:g}, no continuation",
        measured=measured,
        checks={"every case converged from a zero guess": n_ok == len(rows)},
        notes=_options_note(data),
        data=data,
        criteria={"epsilon": data["epsilon"]},
    )


def robustness(
    cases: Sequence[tuple[str, dict[str, float]]] | None = None,
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    max_iterations: int = 20,
    speeds: Sequence[float] = SWEEP_SPEEDS,
    **trim_options,
) -> PaperResult:
    """Robustness: :func:`.experiments.run_robustness` assessed by :func:`assess_robustness`.

    Parameters
    ----------
    cases : sequence of (str, dict), optional
        ``(label, FlightCondition keywords)`` pairs, the keywords in their keys' units (``climb_m_s`` [m/s],
        ``sideslip_deg`` [deg] ...). Default :data:`~.experiments.ROBUSTNESS_CASES`.
    aircraft : Aircraft, str or None, optional
        An :class:`Aircraft`, a built-in name or a definition path; ``None`` (default) is bell206.
    epsilon : float, optional
        Convergence threshold on the residual norm (mixed m/s^2 and rad/s^2). Default
        :data:`~.experiments.CLAIM_EPSILON` (1e-3).
    max_iterations : int, optional
        The solver's iteration cap per trim. Default 20.
    speeds : sequence of float, optional
        Level-flight speeds [m/s] added to the cases. Default :data:`~.experiments.SWEEP_SPEEDS`.
    **trim_options
        Further options of :func:`rotortrim.problems.front.trim`.

    Returns
    -------
    PaperResult
        With :attr:`PaperResult.elapsed_s` [s] set.
    """
    return _timed(lambda: E.run_robustness(cases, aircraft=aircraft, epsilon=epsilon,
                                           max_iterations=max_iterations, speeds=speeds, **trim_options),
                  assess_robustness)


# ----------------------------------------------------------------------------------------------- physics


def assess_hover_physics(
    data: dict,
    thrust_tolerance: float = THRUST_TOLERANCE,
    fm_range: tuple[float, float] = FM_RANGE,
) -> PaperResult:
    """Hover sanity from :func:`.experiments.run_hover_physics`'s data.

    Checks: |T/W - 1| <= ``thrust_tolerance`` (6 %; the download in the rotor wash, the tail-rotor thrust and the
    shaft tilt account for the rest); FM within ``fm_range`` (0.6..0.8, a typical full-scale rotor).

    Parameters
    ----------
    data : dict
        The data of :func:`.experiments.run_hover_physics` (``thrust_N`` [N], ``weight_N`` [N],
        ``main_power_W`` [W] ...).
    thrust_tolerance : float, optional
        Largest |T/W - 1| (dimensionless). Default :data:`THRUST_TOLERANCE` (0.03).
    fm_range : (float, float), optional
        Allowed figure of merit (dimensionless), inclusive. Default :data:`FM_RANGE` (0.6, 0.8).

    Returns
    -------
    PaperResult
    """
    d = data
    conv = bool(d["converged"])
    ratio, fm = d["thrust_over_weight"], d["figure_of_merit"]
    checks = {
        f"main-rotor thrust within {thrust_tolerance:.0%} of the weight": conv and abs(ratio - 1.0) <= thrust_tolerance,
        f"figure of merit in {fm_range[0]:g}..{fm_range[1]:g}": conv and fm_range[0] <= fm <= fm_range[1],
    }
    measured = (
        f"T = {d['thrust_N']:.0f} N vs W = {d['weight_N']:.0f} N (T/W = {ratio:.4f}); P_main = "
        f"{d['main_power_W'] / 1e3:.1f} kW, ideal {d['ideal_power_W'] / 1e3:.1f} kW, FM = {fm:.3f}; "
        f"collective {d['variables_deg']['collective']:.2f} deg"
    )
    return PaperResult(
        key="physics",
        experiment="hover_physics",
        title="trimmed hover, physics sanity",
        paper="(not in the paper) the trimmed state is the model's real hover",
        target=f"|T/W - 1| <= {thrust_tolerance:g}; FM in {fm_range[0]:g}..{fm_range[1]:g}",
        measured=measured,
        checks=checks,
        notes=[f"A = pi R^2, R = {d['radius_m']:g} m; rho = {d['rho_kg_m3']:.4f} kg/m^3 (ISA sea level); "
               f"m = {d['mass_kg']:g} kg, g = {d['gravity_m_s2']}", *_options_note(d)],
        data=d,
        criteria={"thrust_tolerance": thrust_tolerance, "figure_of_merit_range": list(fm_range)},
    )


def hover_physics(
    *,
    aircraft: Aircraft | str | None = None,
    epsilon: float = CLAIM_EPSILON,
    thrust_tolerance: float = THRUST_TOLERANCE,
    fm_range: tuple[float, float] = FM_RANGE,
    **trim_options,
) -> PaperResult:
    """Hover physics: :func:`.experiments.run_hover_physics` assessed by :func:`assess_hover_physics`.

    Parameters
    ----------
    aircraft : Aircraft, str or None, optional
        An :class:`Aircraft`, a built-in name or a definition path; ``None`` (default) is bell206.
    epsilon : float, optional
        Convergence threshold on the residual norm (mixed m/s^2 and rad/s^2). Default
        :data:`~.experiments.CLAIM_EPSILON` (1e-3).
    thrust_tolerance : float, optional
        Largest |T/W - 1| (dimensionless). Default :data:`THRUST_TOLERANCE` (0.03).
    fm_range : (float, float), optional
        Allowed figure of merit (dimensionless), inclusive. Default :data:`FM_RANGE` (0.6, 0.8).
    **trim_options
        Further options of :func:`rotortrim.problems.front.trim`.

    Returns
    -------
    PaperResult
        With :attr:`PaperResult.elapsed_s` [s] set.
    """

    return _timed(lambda: E.run_hover_physics(aircraft=aircraft, epsilon=epsilon, **trim_options),
                  lambda d: assess_hover_physics(d, thrust_tolerance=thrust_tolerance, fm_range=fm_range))


# ------------------------------------------------------------------------------------- fig. 5: free flight

#: Fig. 5's thresholds: divergence without SCAS, rates with it [deg/s]; trim holding: speed [m/s], attitude [deg].
DIVERGED_DEG_S = 20.0
SCAS_RATE_DEG_S = 1.0
HOLD_SPEED_M_S = 0.5
HOLD_ATTITUDE_DEG = 0.5


def _t20_text(t20: float | None, duration_s: float) -> str:
    return f"at {t20:.1f} s" if t20 is not None else f"not reached in {duration_s:g} s"


def assess_free_flight(data: dict) -> PaperResult:
    """Fig. 5 from :func:`.experiments.run_free_flight`'s data. Checks: without SCAS, released at the trim's
    mean state (as the paper) and on the periodic orbit, some rate exceeds :data:`DIVERGED_DEG_S` within the
    run; the linear model has an unstable eigenvalue; with the paper's SCAS every revolution-mean rate stays
    below :data:`SCAS_RATE_DEG_S` (the rotor's n/rev vibration of the rates left out); with the SCAS,
    velocity within :data:`HOLD_SPEED_M_S` and roll and pitch within :data:`HOLD_ATTITUDE_DEG` of the trim
    over the window, at each speed."""
    d = data
    mean, orbit, on = "no SCAS, mean state", "no SCAS, orbit", "SCAS 0.1, 1, 1"
    t20 = d["first_above_20_deg_s_at_s"]
    within = f"a rate beyond {DIVERGED_DEG_S:g} deg/s within {d['duration_s']:g} s"
    checks = {
        f"released hover without SCAS at the trim's mean state (the paper's release): {within}":
            t20[mean] is not None and t20[mean] <= d["duration_s"],
        f"released hover without SCAS on the periodic orbit: {within}":
            t20[orbit] is not None and t20[orbit] <= d["duration_s"],
        "the linear model at hover has an unstable eigenvalue": max(e[0] for e in d["open_loop"]) > 0,
        f"with the paper's SCAS every rate (revolution mean) below {SCAS_RATE_DEG_S:g} deg/s":
            d["peak_mean_rate_deg_s"][on] < SCAS_RATE_DEG_S,
    }
    for v, dev in d["deviations"].items():
        checks[f"with the SCAS at {v} m/s: speed within {HOLD_SPEED_M_S:g} m/s and attitude within "
               f"{HOLD_ATTITUDE_DEG:g} deg for {d['hold_window_s']:g} s"] = (
            dev["velocity_m_s"] <= HOLD_SPEED_M_S and max(dev["phi_deg"], dev["theta_deg"]) <= HOLD_ATTITUDE_DEG)
    checks = {k: bool(d["converged"]) and v for k, v in checks.items()}
    dev_text = "; ".join(f"{v} m/s: {x['velocity_m_s']:.2f} m/s, roll {x['phi_deg']:.2f}, pitch {x['theta_deg']:.2f} deg"
                         for v, x in d["deviations"].items())
    az = d["mean_release_by_azimuth"]
    n20 = sum(a["first_above_20_deg_s_at_s"] is not None for a in az)
    measured = (f"no SCAS, mean-state release: 20 deg/s {_t20_text(t20[mean], d['duration_s'])} (peak "
                f"{d['peak_rate_deg_s'][mean]:.1f} deg/s; from {len(az)} release azimuths over a blade passage: "
                f"peaks {min(a['peak_rate_deg_s'] for a in az):.1f}-{max(a['peak_rate_deg_s'] for a in az):.1f} "
                f"deg/s, beyond 20 deg/s in {n20} of {len(az)}); no SCAS, orbit release: 20 deg/s "
                f"{_t20_text(t20[orbit], d['duration_s'])} (peak {d['peak_rate_deg_s'][orbit]:.1f} deg/s); SCAS: peak "
                f"{d['peak_rate_deg_s'][on]:.2f} deg/s, revolution mean {d['peak_mean_rate_deg_s'][on]:.2f} deg/s; "
                f"departures with the SCAS: {dev_text}; largest Re(lambda) open loop "
                f"{max(e[0] for e in d['open_loop']):.3f} 1/s, closed loop {max(e[0] for e in d['closed_loop']):.3f} 1/s")
    return PaperResult(
        key="fig5", experiment="free_flight", title="trimmed hover released into free flight, without and with SCAS",
        paper="the released hover diverges (about -150 deg/s within 12 s); with kp, kq, kr = 0.1, 1, 1 the rates "
        "stay within 0.5 deg/s",
        target=f"no SCAS: a rate > {DIVERGED_DEG_S:g} deg/s within 12 s; SCAS: rates < {SCAS_RATE_DEG_S:g} deg/s "
        f"for 12 s; the trim holds to {HOLD_SPEED_M_S:g} m/s and {HOLD_ATTITUDE_DEG:g} deg for 10 s at 0 and 30 m/s",
        measured=measured, checks=checks,
        notes=[f"held {d['hold_s']:g} s as the paper, then released at the trim's mean state (the held body states, "
               "as the paper) or onto the trim's periodic orbit (rotortrim.fly's default); the blades see the "
               "body's own acceleration in free flight (solved exactly); the SCAS feeds back the rates' mean over "
               "the last revolution; the divergence within 12 s fails on our model in both releases: "
               "docs/validation.md, section 5"],
        data=d, criteria={"diverged_deg_s": DIVERGED_DEG_S, "scas_rate_deg_s": SCAS_RATE_DEG_S,
                          "hold_speed_m_s": HOLD_SPEED_M_S, "hold_attitude_deg": HOLD_ATTITUDE_DEG})


def free_flight(*, aircraft: Aircraft | str | None = None, epsilon: float = CLAIM_EPSILON) -> PaperResult:
    """Fig. 5: :func:`.experiments.run_free_flight` assessed by :func:`assess_free_flight`.

    Parameters
    ----------
    aircraft : Aircraft, str or None, optional
        The aircraft (default bell206).
    epsilon : float, optional
        Trim convergence threshold on the residual norm (mixed m/s^2 and rad/s^2) before the release.
    """
    return _timed(lambda: E.run_free_flight(aircraft=aircraft, epsilon=epsilon), assess_free_flight)



# ----------------------------------------------------------------------------------------------- fig 6

#: Fig. 6: the paper's hover autorotation descent [m/s] (its figure converges to about -14 to -16 m/s).
AUTOROTATION_DESCENT_M_S = (14.0, 16.0)
#: Fig. 6: vertical autorotation descends at 1.5 to 1.9 times the hover induced velocity (momentum theory
#: with the empirical vortex-ring/turbulent-wake curve and the profile power; Leishman 2006, sec. 2.14-2.16).
AUTOROTATION_VH_RATIO = (1.5, 1.9)
#: Fig. 6: our cap on the iterations (the paper: about 10, 6 more than its powered hover; ours start from a
#: 12 m/s guess on a model whose inflow switches to the empirical curve, measured 13 on bell206).
AUTOROTATION_MAX_ITERATIONS = 16


def assess_autorotation(data: dict) -> PaperResult:
    """Fig. 6 from :func:`.experiments.run_autorotation`'s data. Checks: converged below its epsilon in at
    most :data:`AUTOROTATION_MAX_ITERATIONS`; the descent within :data:`AUTOROTATION_DESCENT_M_S` [m/s] (the
    paper's) and within :data:`AUTOROTATION_VH_RATIO` times the hover induced velocity; the main rotor drives
    the tail rotor (negative and positive shaft power)."""
    d = data
    vd = -d["climb_m_s"]
    ratio = vd / d["hover_induced_velocity_m_s"]
    lo, hi = AUTOROTATION_DESCENT_M_S
    rlo, rhi = AUTOROTATION_VH_RATIO
    ok = bool(d["converged"])
    checks = {
        f"converged below {d['epsilon']:g} in at most {AUTOROTATION_MAX_ITERATIONS} iterations":
            ok and d["residual_norm"] < d["epsilon"] and d["iterations"] <= AUTOROTATION_MAX_ITERATIONS,
        f"descent {lo:g} to {hi:g} m/s": ok and lo <= vd <= hi,
        f"descent {rlo:g} to {rhi:g} times the hover induced velocity": ok and rlo <= ratio <= rhi,
        "the main rotor drives the tail rotor": ok and d["main_power_W"] < 0.0 < d["tail_power_W"],
    }
    measured = (f"{'converged' if ok else 'NOT converged'} in {d['iterations']} iterations ({d['iterations'] - d['hover_iterations']:+d} "
                f"on the powered hover's {d['hover_iterations']}), norm {d['residual_norm']:.2e}; descent "
                f"{vd:.2f} m/s = {ratio:.2f} v_h (v_h = {d['hover_induced_velocity_m_s']:.2f} m/s)")
    return PaperResult(
        key="fig6", experiment="autorotation", title="autorotation trim in hover: descent velocity per iteration",
        paper="the descent velocity converges to about -14 to -16 m/s in about 10 iterations, 6 more than the "
        "powered hover",
        target=f"converged in <= {AUTOROTATION_MAX_ITERATIONS} iterations; descent {lo:g}-{hi:g} m/s and "
        f"{rlo:g}-{rhi:g} v_h",
        measured=measured, checks=checks,
        notes=[f"from the documented guess {d['initial']} (display units); the inflow in the vortex-ring and "
               "turbulent-wake states is Leishman's empirical curve (docs/model.md)"],
        data=d, criteria={"descent_m_s": list(AUTOROTATION_DESCENT_M_S), "vh_ratio": list(AUTOROTATION_VH_RATIO),
                          "max_iterations": AUTOROTATION_MAX_ITERATIONS})


def autorotation(*, aircraft: Aircraft | str | None = None, epsilon: float = CLAIM_EPSILON) -> PaperResult:
    """Fig. 6: :func:`.experiments.run_autorotation` assessed by :func:`assess_autorotation`.

    Parameters
    ----------
    aircraft : Aircraft, str or None, optional
        The aircraft (default bell206).
    epsilon : float, optional
        Trim convergence threshold on the residual norm (mixed m/s^2 and rad/s^2).
    """
    return _timed(lambda: E.run_autorotation(aircraft=aircraft, epsilon=epsilon), assess_autorotation)
