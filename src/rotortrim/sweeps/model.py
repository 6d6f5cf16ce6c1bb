"""Sweeps of a model rotortrim did not write: a JSBSim aircraft through its mapping (``sweep --model
jsbsim:NAME``), run by the one engine (:mod:`rotortrim.sweeps.engine`) like the built-in model's: every
executor (serial, processes, Dask), interrupts that keep the finished points, checkpoints, resume, plots.

The axes are flight-condition axes only (the mass and centre of gravity of a JSBSim aircraft are its own
files'). Each point is a hold-mode trim of :class:`rotortrim.adapters.jsbsim.JSBSimTrimProblem`, a fresh
JSBSim exec per trim, as a single trim loads it (one exec reset and reused gives trims 1e-5 apart from the
single trim's, measured on the AH-1S: its reset does not clear every state). Along a chain each point
starts from its solved neighbour's variables (``predictor = "previous"``; nothing else is carried: the
JSBSim state is reset per run, no Jacobian is passed on); a continued trim that fails is repeated from the
mapping's initial values. After a point kept by a resume the chain continues from it as from any solved
neighbour, so a resume gives bit for bit the uninterrupted sweep.

The Dataset has the built-in sweep's form: one column per mapped trim variable and residual (their SI keys,
``units``, ``description``, ``role``), then the point columns; ``rhs_evaluations`` is -1 (a JSBSim run does
not count them).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from rotortrim import signals as S
from rotortrim._version import __version__
from rotortrim.sim.condition import FlightCondition
from rotortrim.sweeps.engine import (
    PointResult,
    PointRunner,
    SweepDefinition,
    SweepResults,
    axes_problems,
    check_options,
    check_resume,
    points_from_dataset,
    run_attrs,
    run_sweep,
    to_dataset,
)
from rotortrim.sweeps.plan import SweepAxis, SweepPlan, axis, plan

__all__ = ["DEFAULT_ALTITUDE_M", "ModelSweep", "define_model", "sweep_model"]

#: The default altitude [m] of a JSBSim sweep (1000 ft: at sea level its aircraft stand on their gear).
DEFAULT_ALTITUDE_M = 304.8


def _mapping_signals(mapping) -> tuple[tuple[S.Signal, ...], tuple[S.Signal, ...]]:
    variables = tuple(S.Signal(v.name, v.to_variable().unit, f"trim variable {v.name} of the {mapping.name} mapping")
                      for v in mapping.variables)
    residuals = tuple(S.Signal(r.name, r.to_residual().unit,
                               f"residual {r.name} of the {mapping.name} mapping (averaged)")
                      for r in mapping.residuals)
    return variables, residuals


@dataclass(frozen=True)
class ModelSweep(SweepDefinition):
    """A sweep of a JSBSim aircraft through its ``mapping`` (picklable); made by :func:`define_model`.

    ``condition`` is the base flight condition (SI), ``epsilon`` the threshold on the norm of the SI
    residuals (m/s^2 and rad/s^2), ``max_iterations`` the most Newton iterations per point; the other
    fields as :class:`~rotortrim.sweeps.engine.SweepDefinition`'s."""

    mapping: Any
    condition: FlightCondition
    plan: SweepPlan
    epsilon: float
    max_iterations: int
    continuation: bool = True
    retry_from_zero: bool = True
    predictor: str = "previous"
    carry_jacobian: bool = False
    branch_check: bool = True
    threads: int | None = None

    @property
    def variable_signals(self) -> tuple[S.Signal, ...]:
        return _mapping_signals(self.mapping)[0]

    @property
    def residual_signals(self) -> tuple[S.Signal, ...]:
        return _mapping_signals(self.mapping)[1]

    @property
    def output_signals(self) -> tuple[S.Signal, ...]:
        return ()

    def drives(self, name: str) -> str:
        return "attitude" if name in {v.name for v in self.mapping.variables if v.attitude} else "control"

    def runner(self) -> _ModelRunner:
        """A runner that trims each point with a fresh JSBSim exec."""
        return _ModelRunner(self)

    def column_attrs(self, name: str) -> dict:
        counted = ("rhs_evaluations", "revolutions")
        return {"missing_value_note": "-1: not counted by the model"} if name in counted else {}

    def attrs(self, results: SweepResults) -> dict:
        m, pl = self.mapping, self.plan
        return {
            "title": f"rotortrim sweep of {m.name} (JSBSim)",
            "rotortrim_version": __version__,
            "aircraft": f"jsbsim:{m.model['aircraft']}",
            "aircraft_source": str(m.source),
            "model": "jsbsim",
            "axes": json.dumps([a.name for a in pl.axes]),
            "trim_variables": json.dumps([s.key for s in self.variable_signals]),
            "trim_residuals": json.dumps([s.key for s in self.residual_signals]),
            "continuation_axis": pl.axes[0].key,
            "chains": int(len(pl.chains)),
            "condition": json.dumps(self.condition.to_dict()),
            "epsilon": float(self.epsilon),
            "continuation": json.dumps({"enabled": bool(self.continuation), "predictor": self.predictor,
                                        "retry_from_zero": bool(self.retry_from_zero),
                                        "branch_check": bool(self.branch_check)}),
            **run_attrs(results),
            "Conventions": "units and descriptions per variable; SI, angles in rad",
        }

    def resume_problems(self, ds) -> list[str]:
        """What differs between the results Dataset ``ds`` and this sweep: the same JSBSim aircraft and mapping (its variables and residuals, by their SI keys such as
        ``pitch_rad``), the axes and values (speeds in m/s, altitudes in m), the base condition and epsilon
        (the threshold on the norm of the SI residuals, m/s^2 and rad/s^2)."""
        a = ds.attrs
        problems = []
        want = f"jsbsim:{self.mapping.model['aircraft']}"
        if a.get("model") != "jsbsim" or a.get("aircraft") != want:
            problems.append(f"aircraft {a.get('aircraft')!r} (this sweep: {want!r})")
        problems += axes_problems(ds, self.plan)
        for what, sigs in (("trim_variables", self.variable_signals), ("trim_residuals", self.residual_signals)):
            had = json.loads(a.get(what) or "null")
            if had != [sig.key for sig in sigs]:
                problems.append(f"{what.replace('_', ' ')} {', '.join(had or [])} (this sweep: "
                                f"{', '.join(sig.key for sig in sigs)})")
        if json.loads(a.get("condition") or "null") != self.condition.to_dict():
            problems.append("another base flight condition")
        if float(a.get("epsilon", math.nan)) != float(self.epsilon):
            problems.append(f"epsilon {a.get('epsilon')} (this sweep: {self.epsilon:g})")
        mode = {"enabled": bool(self.continuation), "predictor": self.predictor,
                "retry_from_zero": bool(self.retry_from_zero), "branch_check": bool(self.branch_check)}
        had = json.loads(a.get("continuation") or "{}")  # keys a file of an older version lacks are not compared
        if any(had[k] != v for k, v in mode.items() if k in had):
            problems.append(f"another continuation mode ({a['continuation']}; this sweep: {json.dumps(mode)})")
        return problems

    def continue_after_kept(self, done: list, point: PointResult, value: float) -> list:
        """A kept ``point`` (at axis-0 ``value``, SI) that converged is a solved neighbour like any: appended
        to ``done`` (its variables, in rad for angles, are all a neighbour hands on here); one that did not
        leaves the chain as it was."""
        return [*done[-1:], (value, np.array(point.x), None)] if point.converged else done


class _ModelRunner(PointRunner):
    """Trims points of a :class:`ModelSweep`: a fresh :class:`~rotortrim.adapters.jsbsim.JSBSimTrimProblem`
    per trim."""

    def __init__(self, definition: ModelSweep):
        from rotortrim.adapters.jsbsim import JSBSimTrimProblem

        self.d = definition
        self._problem = JSBSimTrimProblem

    def trim(self, values, x0, state, jac):
        from rotortrim.solver import solve

        d = self.d
        cond = d.condition.replace(**{a.key: values[a.name] for a in d.plan.axes})
        problem = self._problem(d.mapping, cond)
        return solve(problem, x0, epsilon=d.epsilon, max_iterations=d.max_iterations)

    def point(self, flat: int, res, start: str, elapsed: float) -> PointResult:
        from rotortrim.solver.verdict import judged

        verdict = self.d.mapping.verdict(res.x)
        reason, _, message = judged(res, verdict)
        return PointResult(
            index=flat, x=np.array(res.x, dtype=float), fun=np.array(res.residuals, dtype=float),
            outputs=np.zeros(0), status=reason, message=message, start=start,
            iterations=int(res.nit), simulations=int(res.nsim), rhs_evaluations=-1,
            residual_norm=float(res.residual_norm), elapsed_s=elapsed,
            limits=verdict.text if res.success else "",
        )


def define_model(
    model: str | Any = "ah1s",
    axes: Mapping[str, Any] | Sequence[SweepAxis] = (),
    *,
    condition: FlightCondition | None = None,
    continuation: bool = True,
    retry_from_zero: bool = True,
    branch_check: bool = True,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
) -> ModelSweep:
    """The :class:`ModelSweep` of ``model`` (a mapping name, file or Mapping) over ``axes`` (condition axes, SI
    values) from the base ``condition`` (SI; default hover at 304.8 m), with ``continuation`` and
    ``retry_from_zero``, ``epsilon`` (the norm of the SI residuals) and ``max_iterations`` as
    :func:`sweep_model` takes them, and ``branch_check``; checked before any work."""
    from rotortrim.adapters.jsbsim import jsbsim_mapping

    if isinstance(axes, Mapping):
        axes = [axis(k, v) for k, v in axes.items()]
    axes = [a if isinstance(a, SweepAxis) else axis(*a) for a in axes]
    for a in axes:
        if a.kind != "condition":
            raise ValueError(f"sweep axis {a.name}: a JSBSim model's {a.name} is its own files'; allowed axes: "
                             "speed, climb, lateral_speed, sideslip, altitude")
    epsilon, max_iterations = check_options(epsilon, max_iterations)
    pl = plan(axes)
    base = condition if condition is not None else FlightCondition(altitude_m=DEFAULT_ALTITUDE_M)
    for a in pl.axes:  # every point's condition is valid, before any run
        for v in a.values:
            try:
                base.replace(**{a.key: v})
            except ValueError as exc:
                raise ValueError(f"sweep axis {a.name}: {exc}") from None
    return ModelSweep(mapping=jsbsim_mapping(model), condition=base, plan=pl, epsilon=epsilon,
                      max_iterations=max_iterations, continuation=bool(continuation),
                      retry_from_zero=bool(retry_from_zero), branch_check=bool(branch_check))


def sweep_model(
    model: str | Any = "ah1s",
    axes: Mapping[str, Any] | Sequence[SweepAxis] = (),
    *,
    condition: FlightCondition | None = None,
    continuation: bool = True,
    retry_from_zero: bool = True,
    branch_check: bool = True,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
    executor: str | Any = "serial",
    workers: int | None = None,
    progress: Callable[[int, int, Any], Any] | None = None,
    resume=None,
    checkpoint: Callable[[Any], Any] | None = None,
    checkpoint_s: float = 60.0,
):
    """Trim a JSBSim aircraft at every point of ``axes``; returns an :class:`xarray.Dataset`.

    Parameters
    ----------
    model : str or Mapping
        A built-in mapping name (``"ah1s"``), a mapping file or a :class:`rotortrim.adapters.mapping.Mapping`.
    axes : dict or sequence of SweepAxis
        Flight-condition axes (``speed``, ``climb``, ``lateral_speed`` [m/s], ``sideslip`` [deg],
        ``altitude`` [m]) as for :func:`rotortrim.sweeps.sweep`; the first is continued along.
    condition : FlightCondition, optional
        The fixed part of the condition (default hover at 304.8 m, 1000 ft); no density or temperature
        override (the model has its own atmosphere).
    continuation : bool, optional
        Each point of a chain starts from its solved neighbour's variables (default); False: every point
        from the mapping's initial values, as a single :func:`~rotortrim.adapters.jsbsim.trim_jsbsim`.
    retry_from_zero : bool, optional
        Repeat a continued trim that failed from the mapping's initial values (default True).
    branch_check : bool, optional
        Check continued trims against trims from the mapping's initial values and keep those where the
        continued trim left its branch (default True; :mod:`rotortrim.sweeps.engine`).
    epsilon : float, optional
        Convergence threshold on the norm of the SI residuals. Default 1e-3.
    max_iterations : int, optional
        Most Newton iterations per point. Default 20.
    executor : "serial", "processes" or concurrent.futures.Executor, optional
        What runs the chains (default ``"serial"``; :func:`rotortrim.sweeps.engine.run_sweep`); the results do
        not depend on it.
    workers : int, optional
        Processes of ``"processes"`` (default the local cores).
    progress : callable, optional
        ``progress(done, total, point)`` after each point.
    resume : xarray.Dataset, optional
        An earlier result of this sweep (:func:`rotortrim.sweeps.files.read_results`): its finished points
        are kept and only the missing ones trimmed; ``ValueError`` (before any run) when it is of another
        sweep.
    checkpoint : callable, optional
        ``checkpoint(dataset)`` with the points finished so far, at most every ``checkpoint_s`` seconds
        while points remain (the command line writes its ``--out`` file with it), the finished points alone
        (``to_dataset``'s ``"points"`` layout; ``rotortrim.sweeps.files.grid_dataset`` gives the grid).
    checkpoint_s : float, optional
        Seconds between checkpoints. Default 60.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    SweepInterrupted
        On Ctrl-C or SIGTERM, with every point finished (``exc.dataset``).
    """
    import xarray  # noqa: F401  (the result needs it: missing, it stops the sweep before any run)

    definition = define_model(model, axes, condition=condition, continuation=continuation,
                              retry_from_zero=retry_from_zero, branch_check=branch_check, epsilon=epsilon,
                              max_iterations=max_iterations)
    skip = None
    if resume is not None:
        check_resume(resume, definition)
        skip = points_from_dataset(resume, definition)
    t0 = time.perf_counter()
    results = run_sweep(definition, executor, workers=workers, skip=skip, progress=progress,
                        checkpoint=checkpoint, checkpoint_s=checkpoint_s)
    results.elapsed_s = time.perf_counter() - t0
    return to_dataset(results)
