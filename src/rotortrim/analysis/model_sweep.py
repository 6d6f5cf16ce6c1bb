"""Sweeps of a model rotortrim did not write: a JSBSim aircraft through its mapping (``sweep --model jsbsim:NAME``).

The points and chains are those of :func:`rotortrim.problems.sweep.plan` (flight-condition axes only: the
mass and centre of gravity of a JSBSim aircraft are its own files'). Each point is a hold-mode trim of
:class:`rotortrim.adapters.jsbsim.JSBSimTrimProblem` (:func:`rotortrim.adapters.jsbsim.trim_jsbsim`), run
serially in this process (a JSBSim exec loaded per point, as a single trim loads it). Along a chain each point
starts from its solved neighbour's variables (nothing else carried: the JSBSim state is reset per run); a
continued trim that fails is repeated from the mapping's initial values, as in the built-in sweep.

As the built-in sweep does, it never loses a finished point: Ctrl-C (or SIGTERM) between or during points
raises :class:`ModelSweepInterrupted` with the Dataset of every point finished (the others ``missing``);
``checkpoint`` receives that Dataset every ``checkpoint_s`` seconds while it runs; and ``resume``, the
Dataset of an earlier run of the same sweep (same aircraft, axes and values, base condition, mapped
variables and residuals, epsilon), keeps its finished points and trims only the missing ones, continuing
from a kept neighbour.

The results are a Dataset of the built-in sweep's form (:func:`rotortrim.problems.sweep.to_dataset`):
dimensions the axes, one column per mapped trim variable and residual (their SI keys, ``units``,
``description``, ``role``), then ``status``, ``converged``, ``message``, ``start``, ``iterations``,
``simulations``, ``rhs_evaluations`` (-1: a JSBSim run does not count them), ``residual_norm`` and
``elapsed_s``. This module sits in the analysis layer because it joins two layers below it (the sweep's
plan and the adapters).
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
from rotortrim.problems.sweep import MISSING, SweepAxis, axis, plan
from rotortrim.problems.sweep_files import axes_problems
from rotortrim.sim.condition import FlightCondition

__all__ = ["ModelSweepInterrupted", "check_resume", "sweep_model"]

#: The default altitude [m] of a JSBSim sweep (1000 ft: at sea level its aircraft stand on their gear).
DEFAULT_ALTITUDE_M = 304.8


def _signal(name: str, unit: str, description: str) -> S.Signal:
    return S.Signal(name, unit, description)


class ModelSweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) during :func:`sweep_model`: :attr:`dataset` holds every point finished, the others
    ``missing``, and its ``interrupted`` attribute says so."""

    def __init__(self, dataset):
        super().__init__("model sweep interrupted")
        self.dataset = dataset


@dataclass(frozen=True)
class _Kept:
    """A point finished by an earlier run of the same sweep (``resume``), as the Dataset holds it."""

    x: np.ndarray
    residuals: np.ndarray
    reason: str
    success: bool
    nit: int
    nsim: int
    residual_norm: float


def _mapping_signals(mapping) -> tuple[list[S.Signal], list[S.Signal]]:
    variables = [_signal(v.name, v.to_variable().unit, f"trim variable {v.name} of the {mapping.name} mapping")
                 for v in mapping.variables]
    residuals = [_signal(r.name, r.to_residual().unit, f"residual {r.name} of the {mapping.name} mapping (averaged)")
                 for r in mapping.residuals]
    return variables, residuals


def check_resume(ds, mapping, pl, condition: FlightCondition, epsilon: float, source: str = "resume") -> None:
    """Raise ``ValueError`` (naming ``source``) unless ``ds`` is a result of this model sweep: the same JSBSim
    aircraft and ``mapping`` (its variables and residuals, by their SI keys such as ``pitch_rad``), the axes
    and values of the plan ``pl`` (speeds in m/s, altitudes in m), the base ``condition`` and ``epsilon``
    (the threshold on the norm of the SI residuals, m/s^2 and rad/s^2)."""
    a = ds.attrs
    problems = []
    want = f"jsbsim:{mapping.model['aircraft']}"
    if a.get("model") != "jsbsim" or a.get("aircraft") != want:
        problems.append(f"aircraft {a.get('aircraft')!r} (this sweep: {want!r})")
    problems += axes_problems(ds, pl)
    variables, residuals = _mapping_signals(mapping)
    for what, sigs in (("trim_variables", variables), ("trim_residuals", residuals)):
        had = json.loads(a.get(what) or "null")
        if had != [sig.key for sig in sigs]:
            problems.append(f"{what.replace('_', ' ')} {', '.join(had or [])} (this sweep: "
                            f"{', '.join(sig.key for sig in sigs)})")
    if json.loads(a.get("condition") or "null") != condition.to_dict():
        problems.append("another base flight condition")
    if float(a.get("epsilon", math.nan)) != float(epsilon):
        problems.append(f"epsilon {a.get('epsilon')} (this sweep: {epsilon:g})")
    if problems:
        raise ValueError(f"{source}: not a result of this sweep: " + "; ".join(problems))


def _kept_points(ds, mapping) -> dict[int, tuple]:
    """The finished points of ``ds`` (checked by :func:`check_resume`) as :func:`sweep_model` holds them."""
    variables, residuals = _mapping_signals(mapping)
    status = np.asarray(ds["status"].values, dtype=object).reshape(-1)
    flat = {k: np.asarray(ds[k].values).reshape(-1) for k in ("converged", "message", "start", "iterations",
                                                             "simulations", "residual_norm", "elapsed_s")}
    xs = np.stack([np.asarray(ds[sig.key].values, dtype=float).reshape(-1) for sig in variables], axis=1)
    rs = np.stack([np.asarray(ds[sig.key].values, dtype=float).reshape(-1) for sig in residuals], axis=1)
    kept = {}
    for i, st in enumerate(status):
        if str(st) == MISSING:
            continue
        ok = bool(int(flat["converged"][i]))
        item = None if str(st) == "error" else _Kept(
            x=xs[i].copy(), residuals=rs[i].copy(), reason=str(st), success=ok, nit=int(flat["iterations"][i]),
            nsim=int(flat["simulations"][i]), residual_norm=float(flat["residual_norm"][i]))
        kept[i] = (item, str(flat["message"][i]), str(flat["start"][i]), float(flat["elapsed_s"][i]))
    return kept


def sweep_model(
    model: str | Any = "ah1s",
    axes: Mapping[str, Any] | Sequence[SweepAxis] = (),
    *,
    condition: FlightCondition | None = None,
    continuation: bool = True,
    retry_from_zero: bool = True,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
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
        ``altitude`` [m]) as for :func:`rotortrim.problems.sweep.sweep`; the first is continued along.
    condition : FlightCondition, optional
        The fixed part of the condition (default hover at 304.8 m, 1000 ft); no density or temperature
        override (the model has its own atmosphere).
    continuation : bool, optional
        Each point of a chain starts from its solved neighbour's variables (default); False: every point
        from the mapping's initial values, as a single :func:`~rotortrim.adapters.jsbsim.trim_jsbsim`.
    retry_from_zero : bool, optional
        Repeat a continued trim that failed from the mapping's initial values (default True).
    epsilon : float, optional
        Convergence threshold on the norm of the SI residuals. Default 1e-3.
    max_iterations : int, optional
        Most Newton iterations per point. Default 20.
    progress : callable, optional
        ``progress(done, total, None)`` after each point.
    resume : xarray.Dataset, optional
        An earlier result of this sweep (:func:`rotortrim.problems.sweep_files.read_results`): its finished
        points are kept and only the missing ones trimmed; ``ValueError`` (before any run) when it is of
        another sweep (:func:`check_resume`).
    checkpoint : callable, optional
        ``checkpoint(dataset)`` with the points finished so far, at most every ``checkpoint_s`` seconds
        while points remain (the command line writes its ``--out`` file with it).
    checkpoint_s : float, optional
        Seconds between checkpoints. Default 60.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    ModelSweepInterrupted
        On Ctrl-C or SIGTERM, with the Dataset of every point finished.
    """
    import xarray  # noqa: F401  (the result needs it: missing, it stops the sweep before any run)

    from rotortrim.adapters.jsbsim import JSBSimTrimProblem, jsbsim_mapping
    from rotortrim.solver import solve

    if isinstance(axes, Mapping):
        axes = [axis(k, v) for k, v in axes.items()]
    axes = [a if isinstance(a, SweepAxis) else axis(*a) for a in axes]
    for a in axes:
        if a.kind != "condition":
            raise ValueError(f"sweep axis {a.name}: a JSBSim model's {a.name} is its own files'; allowed axes: "
                             "speed, climb, lateral_speed, sideslip, altitude")
    pl = plan(axes)
    base = condition if condition is not None else FlightCondition(altitude_m=DEFAULT_ALTITUDE_M)
    for a in pl.axes:  # every point's condition is valid, before any run
        for v in a.values:
            try:
                base.replace(**{a.key: v})
            except ValueError as exc:
                raise ValueError(f"sweep axis {a.name}: {exc}") from None
    mapping = jsbsim_mapping(model)
    kept: dict[int, tuple] = {}
    if resume is not None:
        check_resume(resume, mapping, pl, base, epsilon)
        kept = _kept_points(resume, mapping)
    t_start = time.perf_counter()
    n = pl.size
    results: dict[int, tuple] = dict(kept)
    last_checkpoint = [time.perf_counter()]

    def dataset(interrupted: str = ""):
        return _dataset(results, mapping, pl, base, epsilon, continuation, retry_from_zero,
                        time.perf_counter() - t_start, interrupted)

    def trim_point(flat: int, prev: np.ndarray | None) -> tuple:
        """(result or None, message, start, elapsed) of point ``flat``, continued from ``prev`` when given."""
        cond = base.replace(**{AX.key: val for AX, val in zip(pl.axes, _values(pl, flat), strict=True)})
        t0 = time.perf_counter()
        start = "zero"
        try:
            # a fresh exec per point: one exec reset and reused gives trims 1e-5 apart from the single
            # trim's (measured on the AH-1S: its reset does not clear every state), a fresh one is exact
            problem = JSBSimTrimProblem(mapping, cond)
            x0 = None
            if continuation and prev is not None:
                x0, start = prev, "continued"
            res = solve(problem, x0, epsilon=epsilon, max_iterations=max_iterations)
            if not res.success and start == "continued" and retry_from_zero:
                res = solve(problem, None, epsilon=epsilon, max_iterations=max_iterations)
                start = "zero_after_failure"
        except Exception as exc:  # a point that cannot be trimmed never stops the others
            return None, f"{type(exc).__name__}: {exc}", start, time.perf_counter() - t0
        return res, res.message, start, time.perf_counter() - t0

    try:
        for chain in pl.chains:
            prev = None  # the last solved point's variables along the chain (kept ones included)
            for flat in chain:
                if flat not in kept:
                    results[flat] = trim_point(flat, prev)
                    if progress is not None:
                        progress(len(results), n, None)
                    if checkpoint is not None and len(results) < n and \
                            time.perf_counter() - last_checkpoint[0] > checkpoint_s:
                        checkpoint(dataset("in progress"))
                        last_checkpoint[0] = time.perf_counter()
                item = results[flat][0]
                if item is not None and item.success:
                    prev = np.array(item.x)
    except KeyboardInterrupt:
        raise ModelSweepInterrupted(dataset("interrupted")) from None
    return dataset()


def _dataset(results, mapping, pl, base, epsilon, continuation, retry_from_zero, elapsed_s, interrupted=""):
    """The Dataset of ``results`` (flat index -> (result or None, message, start, elapsed)); points not in it
    are ``missing``."""
    import xarray as xr

    n = pl.size
    variables, residuals = _mapping_signals(mapping)
    dims = tuple(a.key for a in pl.axes)
    shape = pl.shape

    def column(get, dtype=float, fill=math.nan):
        arr = np.full(n, fill, dtype=dtype)
        for i, item in results.items():
            arr[i] = get(*item)
        return arr.reshape(shape)

    def attrs(sig: S.Signal, **extra) -> dict:
        return {"units": sig.unit, "description": sig.description, "long_name": sig.name, **extra}

    attitude = {v.name for v in mapping.variables if v.attitude}
    data = {}
    for j, sig in enumerate(variables):
        data[sig.key] = (dims, column(lambda r, *_, j=j: math.nan if r is None else r.x[j]),
                         attrs(sig, role="trim variable", drives="attitude" if sig.name in attitude else "control"))
    for j, sig in enumerate(residuals):
        data[sig.key] = (dims, column(lambda r, *_, j=j: math.nan if r is None else r.residuals[j]),
                         attrs(sig, role="residual"))
    f = {s.name: s for s in S.SWEEP_POINT}
    data["status"] = (dims, column(lambda r, *_: "error" if r is None else r.reason, object, MISSING),
                      attrs(f["status"]))
    data["converged"] = (dims, column(lambda r, *_: int(r is not None and r.success), np.int8, 0),
                         attrs(f["converged"]))
    data["message"] = (dims, column(lambda r, msg, *_: msg, object, "not run"), attrs(f["message"]))
    data["start"] = (dims, column(lambda r, msg, start, _: start, object, ""), attrs(f["start"]))
    data["iterations"] = (dims, column(lambda r, *_: 0 if r is None else r.nit, np.int32, -1),
                          attrs(f["iterations"], missing_value_note="-1: not run"))
    data["simulations"] = (dims, column(lambda r, *_: 0 if r is None else r.nsim, np.int32, -1),
                           attrs(f["simulations"], missing_value_note="-1: not run"))
    data["rhs_evaluations"] = (dims, np.full(shape, -1, dtype=np.int32),
                               attrs(f["rhs_evaluations"], missing_value_note="-1: not counted by the model"))
    data["residual_norm"] = (dims, column(lambda r, *_: math.nan if r is None else r.residual_norm),
                             attrs(f["residual_norm"]))
    data["elapsed_s"] = (dims, column(lambda r, msg, start, el: el), attrs(f["elapsed"]))
    coords = {a.key: (a.key, np.array(a.values), attrs(a.signal)) for a in pl.axes}
    ds_attrs = {
        "title": f"rotortrim sweep of {mapping.name} (JSBSim)",
        "rotortrim_version": __version__,
        "aircraft": f"jsbsim:{mapping.model['aircraft']}",
        "aircraft_source": str(mapping.source),
        "model": "jsbsim",
        "axes": json.dumps([a.name for a in pl.axes]),
        "trim_variables": json.dumps([s.key for s in variables]),
        "trim_residuals": json.dumps([s.key for s in residuals]),
        "continuation_axis": pl.axes[0].key,
        "chains": int(len(pl.chains)),
        "condition": json.dumps(base.to_dict()),
        "epsilon": float(epsilon),
        "continuation": json.dumps({"enabled": bool(continuation), "predictor": "previous",
                                    "retry_from_zero": bool(retry_from_zero)}),
        "executor": "serial",
        "elapsed_s": float(elapsed_s),
        "points": int(n),
        "points_finished": int(len(results)),
        "points_converged": int(sum(1 for r, *_ in results.values() if r is not None and r.success)),
        "interrupted": interrupted,
        "Conventions": "units and descriptions per variable; SI, angles in rad",
    }
    return xr.Dataset(data, coords=coords, attrs=ds_attrs)


def _values(pl, flat: int) -> list[float]:
    idx = np.unravel_index(flat, pl.shape)
    return [a.values[i] for a, i in zip(pl.axes, idx, strict=True)]
