"""The one sweep engine: the points of a :class:`~rotortrim.sweeps.plan.SweepPlan` trimmed along their chains,
with continuation, on any executor, kept when interrupted, resumed from a results file.

What is trimmed at a point is a :class:`SweepDefinition`'s business (the built-in model:
:class:`rotortrim.sweeps.rotorcraft.RotorcraftSweep`; a JSBSim aircraft: :class:`rotortrim.sweeps.model.
ModelSweep`); everything else is done here, once, for every definition:

* **Chains and continuation** (:func:`run_chain`): along a chain each point continues from its solved
  neighbour: its variables (extrapolated by the secant of the last two solved points, ``predictor =
  "secant"``, or the last one's, ``"previous"``), the settled state the definition carries (the rotor's
  flap and inflow, ``SettledState``), and the neighbour's Jacobian (``carry_jacobian``). A continued trim
  that does not converge is repeated from a zero guess (``retry_from_zero``: start ``zero_after_failure``),
  so continuation never loses a point that a zero-guess trim finds.
* **Staying on the branch** (``branch_check``): a continued trim may converge to another equilibrium than
  the one a trim from a zero guess finds (measured: an autorotation sweep of the bell206 left its branch at
  2.5 m/s and ended at 16 deg of roll in straight flight). A continued point is therefore checked against a
  trim from a zero guess wherever its correction from the predictor is beyond :data:`BRANCH_JUMP` times
  :data:`BRANCH_SAME` and beyond half the chain's last step (a jump: on a smooth branch the secant's
  correction is of second order in the step), and at least every :data:`BRANCH_CHECK_EVERY` continued
  points; when the two differ by more than :data:`BRANCH_SAME` (0.1 deg
  for an angle), the trim from a zero guess is kept, the point's start is ``zero_branch_check``, its
  message says where the continued trim went, and the chain continues from it. The check's runs count in
  the point's ``simulations``. Where a continued trim jumped from a neighbour within the aircraft's limits to an
  equilibrium beyond them and the trim from zero agrees, no point fails and no walk runs, so the point's message
  says that the trims leave the limits there, with the jump (:func:`_leaving_note`).
* **Executors** (:func:`run_sweep`): ``"serial"`` (this process), ``"processes"`` (a pool of local processes,
  threads shared out so that processes and kernel threads do not oversubscribe the cores) or any
  :class:`concurrent.futures.Executor` (a Dask ``Client.get_executor()``). Chains go out in segments of
  :data:`SEGMENT` points with the continuation carried from one to the next, so the results of every
  executor are bit for bit those of the serial run.
* **Interrupts**: Ctrl-C (or SIGTERM turned into one) raises :class:`SweepInterrupted` carrying every
  finished point; a lost worker ends the sweep with the points it held missing. ``checkpoint`` receives
  the Dataset of the finished points (alone: the ``"points"`` layout) every ``checkpoint_s`` seconds while
  points remain. A pool's workers exit as soon as the process that started them is gone.
* **Resume** (:func:`check_resume`, :func:`points_from_dataset`): an earlier result of the same sweep keeps
  its finished points; only the missing ones are trimmed, continuing after a kept point from where the
  definition says (:meth:`SweepDefinition.continue_after_kept`).
* **Results** (:func:`to_dataset`): an :class:`xarray.Dataset` whose dimensions are the axes (SI keys), with
  every variable's unit and description, the status of every point and the sweep's description.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import math
import numbers
import os
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Self

import numpy as np

from rotortrim import _jit, limits
from rotortrim import signals as S
from rotortrim._checks import as_float, is_real
from rotortrim._longrun import Terminated
from rotortrim.solver.result import TrimStatus
from rotortrim.solver.verdict import REASON_BEYOND_LIMITS
from rotortrim.sweeps.plan import SweepPlan

__all__ = [
    "DONE_STATUSES",
    "EXECUTORS",
    "LAYOUTS",
    "MISSING",
    "SEGMENT",
    "PointResult",
    "PointRunner",
    "SweepDefinition",
    "SweepInterrupted",
    "SweepResults",
    "axes_problems",
    "check_options",
    "check_resume",
    "points_from_dataset",
    "run_chain",
    "run_sweep",
    "to_dataset",
    "trim_set",
]

#: Executors by name (any :class:`concurrent.futures.Executor` is accepted too).
EXECUTORS = ("serial", "processes")
#: Statuses of a point that is finished (kept by a resume): every status of the solver and ``beyond_limits``; a
#: point of any other (``missing``) is run again.
DONE_STATUSES = frozenset({s.reason for s in TrimStatus} | {REASON_BEYOND_LIMITS})
#: Statuses of a point whose trim converged (the residual norm below epsilon): within the aircraft's limits,
#: or beyond one (:mod:`rotortrim.problems.verdict`).
CONVERGED_STATUSES = frozenset({"converged", "beyond_limits"})
#: The status of a point not run.
MISSING = "missing"
#: Points per task: a chain is handed to a pool or cluster in segments of this many points (the
#: continuation carried from one to the next), so that an interrupt loses at most a segment per worker
#: (the serial executor runs the chains point by point, the same way).
SEGMENT = 8


# ----------------------------------------------------------------------------------------------- points


@dataclass
class PointResult:
    """One point's trim as plain data (what a worker sends back).

    ``x`` (variables, their units: rad for angles), ``fun`` (residuals, SI), ``outputs`` (the averaged
    outputs in the order of the definition's :attr:`~SweepDefinition.output_signals`, SI), ``status``,
    ``message``, ``start``, ``iterations``, ``simulations``, ``rhs_evaluations`` and ``revolutions`` (main-rotor
    revolutions simulated; both -1: not counted by the model), ``residual_norm``, ``elapsed_s`` [s] and ``limits`` (the limits of the aircraft a converged trim
    reaches, in words: :attr:`rotortrim.solver.verdict.Verdict.text`; empty within every limit) and ``fold``
    (JSON text of the turning point of the branch this point lies beyond: :func:`fold_report`; empty if none)
    and ``diagnosis`` (why a failed trim failed: a kind of :data:`rotortrim.solver.diagnosis.DIAGNOSES`; empty
    when it converged or the model gives none).
    """

    index: int
    x: np.ndarray
    fun: np.ndarray
    outputs: np.ndarray
    status: str
    message: str
    start: str
    iterations: int
    simulations: int
    rhs_evaluations: int
    residual_norm: float
    elapsed_s: float
    limits: str = ""
    fold: str = ""
    diagnosis: str = ""  # why a failed trim failed (rotortrim.solver.diagnosis kind); empty when converged
    revolutions: int = -1
    carry: dict | None = None  # a resume's: the chain's carry after this point (not a column)

    @property
    def converged(self) -> bool:
        """Whether the point's trim converged (within the aircraft's limits or beyond one)."""
        return self.status in CONVERGED_STATUSES

    @property
    def within_limits(self) -> bool:
        """Whether the point's trim converged and reaches no limit of the aircraft."""
        return self.status == "converged"


class PointRunner:
    """Trims single points of one :class:`SweepDefinition` in one process (made by
    :meth:`SweepDefinition.runner`; it may keep per-process caches, e.g. a packed aircraft per mass).

    Subclasses implement :meth:`trim` and :meth:`point`; the others have working defaults.
    """

    def trim(self, values: Mapping[str, float], x0: np.ndarray | None, state: Any, jac: np.ndarray | None):
        """Trim the point with axis ``values`` (SI) from ``x0`` (None: the definition's zero guess), the
        carried ``state`` (:meth:`warm_state`'s object, or None) and Jacobian ``jac`` (or None); returns the
        trim result (with ``success``, ``x`` and ``jac``), which :meth:`point` and :meth:`settled` read."""
        raise NotImplementedError

    def point(self, flat: int, result, start: str, elapsed_s: float) -> PointResult:
        """The :class:`PointResult` (SI, angles in rad) of a trim ``result`` of point ``flat`` that started
        from ``start`` (``"zero"``, ``"continued"``, ``"zero_after_failure"``) and took ``elapsed_s`` [s]."""
        raise NotImplementedError

    def failed(self, flat: int, message: str, start: str, elapsed_s: float, n_variables: int,
               n_residuals: int, n_outputs: int) -> PointResult:
        """The :class:`PointResult` of point ``flat`` whose trim raised after ``elapsed_s`` [s] from
        ``start``: NaN values (``n_variables``, ``n_residuals`` and ``n_outputs`` of them), status ``error``,
        the exception as its ``message``."""
        return PointResult(
            index=flat, x=np.full(n_variables, math.nan), fun=np.full(n_residuals, math.nan),
            outputs=np.full(n_outputs, math.nan), status="error", message=message, start=start,
            iterations=0, simulations=0, rhs_evaluations=0, residual_norm=math.nan, elapsed_s=elapsed_s,
            revolutions=0,
        )

    def settled(self, result) -> Any:
        """The state of a trim ``result`` carried to the next point (an object with ``state``, an array of
        the model's settled state, and ``sensitivity``), or None when the model carries none (default)."""
        return None

    def warm_state(self, x0: np.ndarray, state: np.ndarray, sensitivity: Any) -> Any:
        """The object :meth:`trim` takes as ``state`` for a start at ``x0`` (the variables' units, rad for
        angles) from the (extrapolated) settled ``state`` (the model's state vector, SI) with the last
        measured ``sensitivity`` (only called when :meth:`settled` carried one)."""
        raise NotImplementedError

    def same_branch(self, values: Mapping[str, float], result, same: np.ndarray) -> tuple[bool | None, int]:
        """A cheap check, made before the engine's trim from a zero guess, of whether the continued trim
        ``result`` of the point ``values`` (SI) is on the branch a zero guess leads to, two trims closer than
        ``same`` (per variable, in its units) being one: ``(True, rhs)`` the same branch, ``(False, rhs)``
        another, ``(None, rhs)`` cannot tell, with the right-hand-side evaluations it cost. Default ``(None,
        0)``: the engine trims from a zero guess."""
        return None, 0

    def trace_fold(self, values: Mapping[str, float], axis: str, done: Sequence[tuple]) -> Any:
        """Walk the chain's branch past its last two solutions ``done`` (``(axis value, x, settled state)``: SI,
        angles in rad) by arclength in (variables, ``axis``) towards the point ``values`` whose trim failed
        (:func:`rotortrim.sweeps.arclength.trace_fold`); returns its :class:`~rotortrim.sweeps.arclength.Fold`,
        or None when the model cannot free that axis (default)."""
        return None


class SweepDefinition:
    """What a sweep trims: the contract between a model and the engine.

    Rules:

    1. A definition is picklable (definitions, numbers and names): it travels to worker processes and,
       with every task, to executors without an initializer (Dask).
    2. :attr:`plan` is the :class:`~rotortrim.sweeps.plan.SweepPlan` (points and chains); it is checked
       before any work, with every point's condition and definition.
    3. :attr:`variable_signals`, :attr:`residual_signals` and :attr:`output_signals` name the Dataset's
       columns in the order of :class:`PointResult`'s ``x``, ``fun`` and ``outputs`` (SI units, angles in
       rad); :meth:`drives` says what each variable drives (``"control"``, ``"attitude"``, ``"condition"``).
    4. :meth:`runner` returns a :class:`PointRunner` for one process; :attr:`threads` (or None) is the
       kernel threads it may use.
    5. The continuation options :attr:`continuation`, :attr:`predictor` (``"secant"`` or ``"previous"``),
       :attr:`carry_jacobian`, :attr:`retry_from_zero` and :attr:`branch_check` are read by
       :func:`run_chain`.
    6. :meth:`attrs` is the Dataset's description (it must let :meth:`resume_problems` recognise the sweep
       in a file); :meth:`resume_problems` lists what differs between a results Dataset and this sweep
       (empty: a resume may keep its points); :meth:`continue_after_kept` says what a chain continues
       from after a kept point (default: a zero start).
    7. :meth:`replace` returns a copy with fields changed (the engine sets ``threads`` for pool workers).
    """

    plan: SweepPlan
    continuation: bool = True
    predictor: str = "secant"
    carry_jacobian: bool = True
    retry_from_zero: bool = True
    branch_check: bool = True
    threads: int | None = None

    @property
    def variable_signals(self) -> tuple[S.Signal, ...]:
        raise NotImplementedError

    @property
    def residual_signals(self) -> tuple[S.Signal, ...]:
        raise NotImplementedError

    @property
    def output_signals(self) -> tuple[S.Signal, ...]:
        raise NotImplementedError

    def drives(self, name: str) -> str:
        """What the trim variable ``name`` drives (default ``"control"``)."""
        return "control"

    def runner(self) -> PointRunner:
        """A :class:`PointRunner` for this process (rule 4)."""
        raise NotImplementedError

    def attrs(self, results: SweepResults) -> dict:
        """The Dataset's attributes for ``results``."""
        raise NotImplementedError

    def column_attrs(self, name: str) -> dict:
        """Extra attributes of the point column ``name`` (``iterations``, ``rhs_evaluations`` ...)."""
        return {}

    def resume_problems(self, ds) -> list[str]:
        """What differs between the results Dataset ``ds`` and this sweep (empty: the same sweep)."""
        raise NotImplementedError

    def continue_after_kept(self, done: list, point: PointResult, value: float) -> list:
        """The solved points a chain continues from (``done``: ``(axis-0 value, x, settled state)``, SI) after
        a point kept by a resume (``point``, at axis-0 ``value`` in the axis's SI unit), which carries no
        settled state or Jacobian.
        Default: ``[]``, the next missing point starts from a zero guess (a model whose continuation needs
        its settled state)."""
        return []

    def replace(self, **changes) -> Self:
        """A copy with the fields ``changes`` changed (every definition is a frozen dataclass)."""
        import dataclasses

        return dataclasses.replace(self, **changes)  # type: ignore[type-var]  # a dataclass by rule 7


# ----------------------------------------------------------------------------------------------- chains


def run_chain(definition: SweepDefinition, chain: Sequence[int], carry: dict | None = None,
              runner: PointRunner | None = None,
              kept: Mapping[int, PointResult] | None = None) -> tuple[list[PointResult], dict]:
    """Trim the points ``chain`` (flat indices, in order) of ``definition``, continuing from ``carry`` (what
    the previous segment of the same chain handed on, None at its start); returns the points trimmed and
    the carry for the next segment: the last two solutions ``(axis-0 value, x, settled state)``, the last
    measured state sensitivity and the last solution's Jacobian (plain arrays: a chain split into segments
    run in different processes gives bit for bit the results of the whole chain run at once). Points in
    ``kept`` (a resume's) are not trimmed; the chain continues after them as
    :meth:`SweepDefinition.continue_after_kept` says. ``runner`` is the process's
    :class:`PointRunner` (default: a new one from ``definition``); values SI, angles in rad."""
    kept = kept or {}
    if runner is None and any(i not in kept or kept[i].carry is not None for i in chain):
        _set_threads(definition.threads)
        runner = definition.runner()
    pl = definition.plan
    axis0 = pl.axes[0].name
    sizes = (len(definition.variable_signals), len(definition.residual_signals), len(definition.output_signals))
    carry = carry or {"done": [], "sensitivity": None, "jac": None, "since_check": 0, "fold": None}
    done = list(carry["done"])  # solved points of this chain: (axis-0 value, x, settled state or None)
    sensitivity, last_jac = carry["sensitivity"], carry["jac"]
    since = int(carry.get("since_check", 0))  # continued points since the last check of the branch
    fold = carry.get("fold")  # the turning point this chain's branch met (JSON text), once found
    last_within = carry.get("last_within")  # whether the chain's last converged point is within the limits
    out = []
    for flat in chain:
        values = pl.values(flat)
        if flat in kept:
            saved = kept[flat].carry
            if saved is not None and runner is not None:  # the chain's own state after it: bit for bit
                c = carry_from_json(saved, runner)
                done, sensitivity, last_jac = c["done"], c["sensitivity"], c["jac"]
                since, fold, last_within = c["since_check"], c["fold"], c["last_within"]
            else:
                done = definition.continue_after_kept(done, kept[flat], values[axis0])
                if kept[flat].converged:
                    last_within = kept[flat].within_limits
            continue
        assert runner is not None  # made above: this point is not kept
        t0 = time.perf_counter()
        start, x0, state, jac = _predict(definition, runner, done, values[axis0], sensitivity, last_jac)
        check, walk = None, (0, 0, 0)
        last_step = np.zeros(0)
        try:
            res = runner.trim(values, x0, state, jac)
            if not res.success and start == "continued" and definition.retry_from_zero:
                res = runner.trim(values, None, None, None)
                start = "zero_after_failure"
            if not res.success and definition.continuation and fold is None and len(done) >= 2:
                fold, passed, walk = _past_the_failure(runner, values, axis0, done)
                if passed is not None:  # the branch goes on through this point: its trim from the branch
                    res, start, fold = passed, "arclength", None
            elif res.success and start == "continued" and definition.branch_check:
                since += 1
                assert x0 is not None  # a continued start has a predictor
                last_step = np.abs(done[-1][1] - done[-2][1]) if len(done) >= 2 else np.zeros_like(x0)
                check = _check_branch(definition, runner, flat, values, x0, last_step, res,
                                      due=since >= BRANCH_CHECK_EVERY)
                if check is not None:
                    since = 0
                    if check[1]:  # the continued trim left the branch: the trim from zero is kept
                        res, start, done = check[0], "zero_branch_check", []
        except Exception as exc:  # a point that cannot be trimmed never stops the others
            out.append(runner.failed(flat, f"{type(exc).__name__}: {exc}", start, time.perf_counter() - t0,
                                     *sizes))
            continue
        st = runner.settled(res)
        if st is not None and st.sensitivity is not None:
            sensitivity = st.sensitivity
        if res.success:
            done = [*done[-1:], (values[axis0], res.x.copy(), st)]
            last_jac = None if res.jac is None else np.array(res.jac)
        point = runner.point(flat, res, start, time.perf_counter() - t0)
        _add_cost(point, *walk)  # the arclength walk's runs are this point's cost too
        if fold is not None and not res.success:
            point.fold = fold
            point.message = f"{point.message}; {json.loads(fold)['text']}"
        if check is not None and not check[1] and last_within and point.converged and not point.within_limits:
            point.message += _leaving_note(definition, axis0, done, values[axis0], res.x, x0, last_step)
        if point.converged:
            last_within = point.within_limits
        if check is not None:  # the check's runs are this point's cost too
            _add_cost(point, *check[2])
            if check[1]:
                point.message = f"{point.message}; {check[1]}"
        out.append(point)
    return out, {"done": done, "sensitivity": sensitivity, "jac": last_jac, "since_check": since, "fold": fold,
                 "last_within": last_within}


def _predict(definition: SweepDefinition, runner: PointRunner, done: Sequence[tuple], value: float,
             sensitivity: Any, last_jac: Any) -> tuple[str, Any, Any, Any]:
    """How a chain's point at axis-0 ``value`` (SI) starts: ``(start, x0, state, jac)``, from a zero guess
    (``"zero"``, all None) or from the chain's last solutions ``done`` (``"continued"``: the variables and the
    settled state extrapolated through the last two by the secant predictor, the last measured
    ``sensitivity`` and Jacobian carried)."""
    if not (definition.continuation and done):
        return "zero", None, None, None
    state = jac = None
    s1, x1, st = done[-1]
    x0 = x1
    internal = None if st is None else st.state
    if definition.predictor == "secant" and len(done) >= 2 and done[-2][0] != s1:
        # first-order predictor: extrapolate the variables and the settled state through the last two
        # solutions along the continuation axis
        s0, xa, st0 = done[-2]
        ratio = (value - s1) / (s1 - s0)
        x0 = x1 + (x1 - xa) * ratio
        if internal is not None and st0 is not None:
            internal = st.state + (st.state - st0.state) * ratio
    if internal is not None:
        # a converged probe run carries no sensitivity: keep the last one measured on this chain
        sens = st.sensitivity if st.sensitivity is not None else sensitivity
        state = runner.warm_state(x0.copy(), internal, sens)
    if definition.carry_jacobian and last_jac is not None:
        jac = last_jac
    return "continued", x0, state, jac


#: A continued point is checked against a trim from a zero guess at least every this many continued points
#: (and wherever its correction from the predictor is a jump).
BRANCH_CHECK_EVERY = 8
#: Per unit of a variable: two trims of one point closer than this are the same trim (the solver's
#: epsilon leaves differences far below it), and a correction from the predictor larger than
#: :data:`BRANCH_JUMP` times it makes the engine check the point against a trim from zero.
BRANCH_SAME = {"rad": math.radians(0.1), "deg": 0.1, "m/s": 0.05, "rad/s": 0.05, "m": 1.0}
BRANCH_SAME_OTHER = 1e-3  # any other unit (a normalised control, say)
BRANCH_JUMP = 10.0


def _same(definition: SweepDefinition) -> np.ndarray:
    """:data:`BRANCH_SAME` of each trim variable of ``definition`` (its unit)."""
    return np.array([BRANCH_SAME.get(sig.unit, BRANCH_SAME_OTHER) for sig in definition.variable_signals])


def _jump(definition: SweepDefinition, x: np.ndarray, x0: np.ndarray, last_step: np.ndarray) -> np.ndarray:
    """Which variables of a continued trim ``x`` moved from its predictor ``x0`` by more than :data:`BRANCH_JUMP`
    times :data:`BRANCH_SAME` and half the chain's last step ``last_step`` (a jump: on a smooth branch the secant's
    correction is of second order in the step); the variables' units."""
    moved = np.abs(np.asarray(x, dtype=float) - x0)
    return moved > np.maximum(BRANCH_JUMP * _same(definition), 0.5 * last_step)


def _add_cost(point: PointResult, simulations: int, rhs_evaluations: int, revolutions: int) -> None:
    """Add runs made for ``point`` besides its trim (its arclength walk's, its branch check's) to its counters; a
    counter that is not counted (-1) on either side stays so."""
    point.simulations += max(simulations, 0)
    if point.rhs_evaluations >= 0 and rhs_evaluations >= 0:
        point.rhs_evaluations += rhs_evaluations
    if point.revolutions >= 0 and revolutions >= 0:
        point.revolutions += revolutions


def _leaving_note(definition: SweepDefinition, axis: str, done: Sequence[tuple], value: float, x: np.ndarray,
                  x0: np.ndarray | None, last_step: np.ndarray) -> str:
    """The text for a continued trim that jumped (:func:`_jump`, as :func:`_check_branch` tells one) from a
    neighbour within the aircraft's limits to an equilibrium beyond them, the trim from a zero guess agreeing (the
    bell206 swept by 1 m/s: pedal 6.2 deg at 66 m/s, 11.2 deg at 67 with its tail rotor on its stops, past the fold
    of its branch at 66.39 m/s): where the trims within the limits end, which no point's status says, as "; "
    and the text to append to its message; else empty. ``done[-2]`` is the neighbour the jump left (``done`` already
    holds this point), ``x0`` the trim's predictor, values in their units."""
    sigs = definition.variable_signals
    if x0 is None or len(done) < 2 or not np.any(_jump(definition, x, x0, last_step)):
        return ""
    moved = np.abs(np.asarray(x, dtype=float) - x0)
    j = int(np.argmax(moved / _same(definition)))
    factor, unit = (180.0 / math.pi, "deg") if sigs[j].unit == "rad" else (1.0, sigs[j].unit)
    return (f"; the trims leave the aircraft's limits with a jump between {axis} {done[-2][0]:.4g} and {value:.4g}: "
            f"continued from its neighbours, this trim moved {moved[j] * factor:.3g} {unit} in {sigs[j].name} from "
            "their prediction (the trim from a zero guess agrees): the branch within the limits ends between them "
            "(a fold of it, or a stop reached), or the continuation left it there")


def _check_branch(definition: SweepDefinition, runner: PointRunner, flat: int, values: Mapping[str, float],
                  x0: np.ndarray, last_step: np.ndarray, res, due: bool):
    """Whether a continued trim ``res`` of point ``flat`` (from the predictor ``x0``; ``last_step`` the change
    between the chain's last two solutions) stayed on the branch that a trim from a zero guess finds: None
    when no check was due (``due``: the periodic one) and the trim did not jump (a correction from the
    predictor beyond :data:`BRANCH_JUMP` times :data:`BRANCH_SAME` and beyond half the last step: on a smooth
    branch the secant's correction is of second order in the step); else ``(reference, why, cost)`` with
    ``why`` empty when the two agree (``reference`` is then the continued trim itself) or the text that says
    where the continued trim went (``reference`` the trim from zero, which the point keeps), and ``cost`` the
    check's (simulations, right-hand sides, revolutions). A periodic check without a jump asks the runner's
    cheap check first (:meth:`PointRunner.same_branch`), and trims from zero only where it cannot vouch for
    the branch. Values in the variables' units."""
    sigs = definition.variable_signals
    same = _same(definition)
    x = np.asarray(res.x, dtype=float)
    jump = _jump(definition, x, x0, last_step)
    if not (due or bool(np.any(jump))):
        return None
    cheap_rhs = 0
    if not np.any(jump):
        verdict, cheap_rhs = runner.same_branch(values, res, same)
        if verdict:
            return res, "", (0, cheap_rhs, 0)
    ref = runner.trim(values, None, None, None)
    other = runner.point(flat, ref, "zero", 0.0)
    cost = (other.simulations, other.rhs_evaluations + cheap_rhs if other.rhs_evaluations >= 0 else -1,
            other.revolutions)
    if not ref.success:  # no reference to check against: the continued trim stands
        return res, "", cost
    diff = np.abs(np.asarray(ref.x, dtype=float) - x)
    if not np.any(diff > same):
        return res, "", cost
    k = int(np.argmax(diff / same))
    factor, unit = (180.0 / math.pi, "deg") if sigs[k].unit == "rad" else (1.0, sigs[k].unit)
    why = (f"branch switch avoided: continued from its neighbour, the trim converged {diff[k] * factor:.3g} "
           f"{unit} away in {sigs[k].name} ({x[k] * factor:.4g} against {float(ref.x[k]) * factor:.4g} {unit} "
           "from a zero guess); the trim from a zero guess is kept and the chain continues from it")
    # the point's trim is now the one from zero: the continued trim it replaces is what the check cost
    replaced = runner.point(flat, res, "continued", 0.0)
    return ref, why, (replaced.simulations, replaced.rhs_evaluations + cheap_rhs if replaced.rhs_evaluations >= 0
                      else -1, replaced.revolutions)


def carry_to_json(carry: dict) -> dict:
    """A chain's carry (:func:`run_chain`) as plain JSON data: arrays as lists of floats (JSON's shortest
    round-trip repr: the same doubles back), a settled state as its ``x``, ``state`` and ``sensitivity``."""
    def arr(a):
        return None if a is None else np.asarray(a, dtype=float).tolist()

    def settled(st):
        return None if st is None else {"x": arr(getattr(st, "x", None)), "state": arr(st.state),
                                        "sensitivity": arr(getattr(st, "sensitivity", None))}

    return {"done": [[float(v), arr(x), settled(st)] for v, x, st in carry.get("done", [])],
            "sensitivity": arr(carry.get("sensitivity")), "jac": arr(carry.get("jac")),
            "since_check": int(carry.get("since_check", 0)), "fold": carry.get("fold"),
            "last_within": carry.get("last_within")}


def carry_from_json(data: dict, runner: PointRunner) -> dict:
    """The carry of :func:`carry_to_json`'s ``data``, its settled states rebuilt by ``runner``
    (:meth:`PointRunner.warm_state`)."""
    def arr(a):
        return None if a is None else np.array(a, dtype=float)

    def settled(st):
        if st is None:
            return None
        return runner.warm_state(arr(st["x"]), arr(st["state"]), arr(st["sensitivity"]))

    return {"done": [(float(v), arr(x), settled(st)) for v, x, st in data["done"]],
            "sensitivity": arr(data["sensitivity"]), "jac": arr(data["jac"]),
            "since_check": int(data["since_check"]), "fold": data["fold"], "last_within": data.get("last_within")}


def _past_the_failure(runner: PointRunner, values: Mapping[str, float], axis: str, done: Sequence[tuple]):
    """After a chain's trim failed at ``values``: walk its branch by arclength from its last two solutions
    (:meth:`PointRunner.trace_fold`). Returns ``(fold, passed, walk)``: the turning point as JSON text
    (:func:`fold_report`) if the branch turns back before this point, the point's trim from the branch if
    the walk passed it instead (else None), and the walk's cost ``(simulations, rhs evaluations, revolutions)``."""
    found = runner.trace_fold(values, axis, done)
    if found is None:
        return None, None, (0, 0, 0)
    walk = tuple(sum(int(getattr(r, k, 0)) for r in found.runs) for k in ("nsim", "nrhs", "nrev"))
    if found.found or found.end is not None:
        return fold_report(axis, found, getattr(runner, "variable_signals", None)), None, walk
    if found.passed is not None:
        a, b = found.passed
        lam = float(values[axis])
        w = (lam - a[-1]) / (b[-1] - a[-1]) if b[-1] != a[-1] else 1.0
        res = runner.trim(values, a[:-1] + w * (b[:-1] - a[:-1]), None, None)
        if res.success:
            return None, res, walk
    return None, None, walk


def fold_report(axis: str, fold: Any, signals: Sequence[S.Signal] | None = None) -> str:
    """JSON text of a turning point: ``{kind, axis, value, variables, near_null, text}`` (SI, angles in rad; the
    ``text`` says where the branch turns and what moves along it there, in display units); ``kind`` ``fold``,
    or ``end`` for a branch the arclength walk could not follow beyond ``value`` (``near_null`` then the
    direction of its last step)."""
    from rotortrim.sweeps.arclength import ARC_HALVINGS

    if not fold.found:
        x, lam = np.asarray(fold.end[:-1], dtype=float), float(fold.end[-1])
        last = fold.path[-1][1] - fold.path[-2][1] if len(fold.path) >= 2 else np.zeros_like(x)
        fold = type(fold)(True, lam, x, fold.path, near_null=last / max(float(np.linalg.norm(last)), 1e-300))
        kind = "end"
    else:
        kind = "fold"
    n = len(fold.x)
    sigs = list(signals) if signals is not None and len(signals) == n else [S.Signal(f"x{j}", "", "") for j in
                                                                           range(n)]
    names = [s.name for s in sigs]
    nn = np.asarray(fold.near_null, dtype=float)
    order = [int(j) for j in np.argsort(-np.abs(nn)) if abs(nn[j]) >= 0.3 * float(np.abs(nn).max())]
    moving = ", ".join(f"{names[j]} ({nn[j]:+.2f}; {fold.x[j] * sigs[j].display_factor:.4g}"
                       f"{' ' + sigs[j].display_unit if sigs[j].display_unit else ''} there)" for j in order)
    if kind == "fold":
        how = ("the branch turns back there" if getattr(fold, "rounded", True) else
               "the branch turns there (the walk reached it, its tangent turning, and could not go round)")
        text = (f"beyond the fold of the branch at {axis} = {fold.value:.4g}: continued by arclength in (variables, "
                f"{axis}), {how} (no trim on it beyond), the variables moving along it at the fold: {moving}")
    else:
        text = (f"beyond where the branch can be followed, {axis} = {fold.value:.4g}: continued by arclength in "
                f"(variables, {axis}), its steps fail beyond there even 1/{2 ** ARC_HALVINGS} as long (the model's "
                f"runs go non-finite or stop converging), the variables moving along it last: {moving}")
    variables = dict(zip(names, map(float, fold.x), strict=True))
    return json.dumps({"kind": kind, "axis": axis, "value": float(fold.value), "variables": variables,
                       "near_null": dict(zip(names, map(float, nn), strict=True)), "text": text})


# --- workers (module level: picklable by reference) -------------------------------------------------------

_WORKER: tuple[SweepDefinition, PointRunner] | None = None


def _set_threads(threads: int | None) -> None:
    if threads:
        _jit.set_threads(threads)  # without loading numba: a one-thread worker may never need it


#: Exit status of a pool worker whose parent is gone (killed with SIGKILL, say): nobody reads it.
ORPHAN_EXIT = 1


def _watch_parent() -> None:
    """In a pool worker: a daemon thread that ends this process as soon as the parent that started it is
    gone (its sentinel pipe closes when it dies, however it dies: a SIGKILL leaves no time to stop the pool),
    so that a killed sweep leaves no workers trimming for nobody. A parent without a sentinel (not a
    multiprocessing child) is watched through ``os.getppid()`` every half second."""
    import multiprocessing
    import multiprocessing.connection

    parent = multiprocessing.parent_process()
    ppid = os.getppid()
    sentinel = getattr(parent, "sentinel", None) if parent is not None else None

    def watch() -> None:
        if sentinel is not None:
            with contextlib.suppress(OSError, ValueError):
                multiprocessing.connection.wait([sentinel])
                os._exit(ORPHAN_EXIT)
        while os.getppid() == ppid:
            time.sleep(0.5)
        os._exit(ORPHAN_EXIT)

    threading.Thread(target=watch, name="rotortrim-parent-watch", daemon=True).start()


def _init_worker(definition: SweepDefinition) -> None:
    """Process-pool initializer: a watch on the parent (:func:`_watch_parent`), the compiled-kernel threads of
    this worker, and its point runner."""
    global _WORKER
    _watch_parent()
    _set_threads(definition.threads)
    _WORKER = (definition, definition.runner())


def _worker_chain(chain: tuple[int, ...], carry: dict | None,
                  kept: dict[int, PointResult]) -> tuple[list[PointResult], dict]:
    """Trim one segment of a chain in a process-pool worker (its definition set by :func:`_init_worker`)."""
    assert _WORKER is not None  # the pool's initializer _init_worker set it
    return run_chain(_WORKER[0], chain, carry, _WORKER[1], kept)


# ----------------------------------------------------------------------------------------------- running


@dataclass
class SweepResults:
    """The points of a sweep as they come in (:func:`run_sweep`), before they become a Dataset.

    Attributes
    ----------
    definition : SweepDefinition
        What the sweep trims.
    points : dict
        Flat index -> :class:`PointResult` of every finished point.
    interrupted : str or None
        Why the sweep stopped before every point was run (``"interrupted"``, a lost worker), else None.
    elapsed_s : float
        Wall time [s].
    executor : str
        What ran the chains.
    carries : dict
        Flat index of a chain's last finished point -> the chain's carry after it (:func:`run_chain`), for the
        chains not finished: what a resume continues such a chain from, bit for bit (:func:`carry_to_json`).
    """

    definition: SweepDefinition
    points: dict[int, PointResult]
    interrupted: str | None = None
    elapsed_s: float = 0.0
    executor: str = "serial"
    meta: dict = field(default_factory=dict)
    carries: dict[int, dict] = field(default_factory=dict)

    @property
    def out_signals(self) -> tuple[S.Signal, ...]:
        """The outputs reported per point (SI)."""
        return self.definition.output_signals


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) during a sweep: :attr:`results` holds every point finished (:attr:`dataset` as a
    Dataset, the others ``missing``); :attr:`terminated` says it was SIGTERM (the command line's exit status
    143, Ctrl-C's 130)."""

    def __init__(self, results: SweepResults, terminated: bool = False):
        super().__init__("sweep terminated" if terminated else "sweep interrupted")
        self.results = results
        self.terminated = terminated

    @property
    def dataset(self):
        """The Dataset of the finished points (:func:`to_dataset`), on the whole grid."""
        return to_dataset(self.results)

    @property
    def points_dataset(self):
        """The Dataset of the finished points alone (:func:`to_dataset` ``layout="points"``): what a
        results file of an interrupted sweep holds, its size that of the points, not of the grid."""
        return to_dataset(self.results, layout="points")


def _local_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def check_options(epsilon: Any, max_iterations: Any) -> tuple[float, int]:
    """A sweep's ``epsilon`` (a number within :data:`rotortrim.limits.INPUTS`' range, the threshold on the
    residual norm in the residuals' SI units) and ``max_iterations`` (a whole number in range), checked
    before any work: ``TypeError`` or ``ValueError`` naming the option, the value and what is allowed (an
    epsilon of 1e9 marked every point converged after 0 iterations). Returns them as float and int."""
    if not is_real(epsilon):
        raise TypeError(f"epsilon = {epsilon!r}: must be a real number, not {type(epsilon).__name__}")
    eps = limits.INPUTS["epsilon"].check(as_float(epsilon), "epsilon")
    if not (is_real(max_iterations) and float(max_iterations).is_integer()):
        raise TypeError(f"max_iterations = {max_iterations!r}: must be a whole number")
    its = int(limits.INPUTS["max_iterations"].check(float(max_iterations), "max_iterations"))
    return eps, its


def run_sweep(
    definition: SweepDefinition,
    executor: str | cf.Executor = "processes",
    *,
    workers: int | None = None,
    skip: Mapping[int, PointResult] | None = None,
    progress: Callable[[int, int, PointResult | None], Any] | None = None,
    checkpoint: Callable[[Any], Any] | None = None,
    checkpoint_s: float = 60.0,
) -> SweepResults:
    """Trim the chains of ``definition.plan`` on ``executor``; returns every point that finished.

    Parameters
    ----------
    definition : SweepDefinition
        The sweep.
    executor : "serial", "processes" or concurrent.futures.Executor
        ``"serial"``: in this process. ``"processes"``: a pool of local processes (``workers`` of them,
        default one per core, at most one per chain), each with ``cores // workers`` compiled-kernel
        threads so that processes and threads do not oversubscribe the cores. An ``Executor``: its
        ``submit`` runs one chain segment per task (each task carries the definition).
    workers : int, optional
        Processes of ``"processes"`` (default the local cores).
    skip : dict, optional
        Points already finished (a resume): flat index -> :class:`PointResult`; the chains skip them and
        continue after them as :meth:`SweepDefinition.continue_after_kept` says.
    progress : callable, optional
        ``progress(done, total, point)`` after every finished point (``point`` None for skipped ones).
    checkpoint : callable, optional
        ``checkpoint(dataset)`` with the Dataset of the points finished so far (``interrupted = "in
        progress"``), at most every ``checkpoint_s`` seconds [s] while points remain; in the ``"points"``
        layout of :func:`to_dataset` (the finished points alone: its size grows with them, not with the
        grid; :func:`rotortrim.sweeps.files.grid_dataset` gives the grid).
    checkpoint_s : float, optional
        Seconds between checkpoints. Default 60.

    Returns
    -------
    SweepResults
        On a lost worker, the points finished with ``interrupted`` saying why.

    Raises
    ------
    SweepInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``), after the pool is shut, with the points finished so far.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, numbers.Integral)
                                or workers < 1):
        raise ValueError(f"workers = {workers!r}: must be a whole number >= 1 or None (one per core)")
    if isinstance(executor, str) and executor not in EXECUTORS:
        raise ValueError(f"executor = {executor!r}: unknown; allowed: {', '.join(EXECUTORS)} or a "
                         "concurrent.futures.Executor")
    if not isinstance(executor, str | cf.Executor):
        raise TypeError(f"executor = {executor!r}: expected {', '.join(EXECUTORS)} or a concurrent.futures.Executor")
    run = _Run(definition, dict(skip or {}), progress, checkpoint, checkpoint_s)
    if executor == "processes" and (len(run.chains) <= 1 or workers == 1):
        executor = "serial"  # one chain: a pool would only add its start-up
    try:
        if executor == "serial":
            _warm_dataset()
            run.serial()
        else:
            run.pool(executor, workers)
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM raised as Terminated (rotortrim._longrun)
        terminated = isinstance(exc, Terminated)
        run.results.interrupted = "terminated" if terminated else "interrupted"
        run.results.elapsed_s = time.perf_counter() - run.t0
        raise SweepInterrupted(run.results, terminated=terminated) from None
    run.results.elapsed_s = time.perf_counter() - run.t0
    return run.results


class _Run:
    """One run of :func:`run_sweep`: the points as they come in, reported and checkpointed."""

    def __init__(self, definition: SweepDefinition, skip: dict[int, PointResult], progress, checkpoint,
                 checkpoint_s: float):
        self.t0 = time.perf_counter()
        self.definition, self.skip = definition, skip
        self.progress, self.checkpoint, self.checkpoint_s = progress, checkpoint, checkpoint_s
        self.points: dict[int, PointResult] = dict(skip)
        self.results = SweepResults(definition=definition, points=self.points)
        self.chains = [ch for ch in definition.plan.chains if any(i not in skip for i in ch)]
        # a resume's carries stay with their points until the chain moves on from them
        self.results.carries = {i: p.carry for i, p in skip.items() if p.carry is not None}
        self.total = definition.plan.size
        self.last_checkpoint = time.perf_counter()
        if progress is not None and skip:
            progress(len(self.points), self.total, None)

    def keep_carry(self, chain: Sequence[int], last: int, carry: dict) -> None:
        """Hold ``carry``, the chain's state after its point ``last``, while the chain is unfinished (the
        carries of earlier points of the chain are dropped)."""
        for i in chain:
            self.results.carries.pop(i, None)
        if last != chain[-1]:
            self.results.carries[last] = carry_to_json(carry)

    def kept(self, seg: Sequence[int]) -> dict[int, PointResult]:
        """The points of ``seg`` a resume keeps."""
        return {i: self.skip[i] for i in seg if i in self.skip}

    def add(self, batch: list[PointResult]) -> None:
        """Take finished points: report each, checkpoint when it is time."""
        for p in batch:
            self.points[p.index] = p
            if self.progress is not None:
                self.progress(len(self.points), self.total, p)
        if self.checkpoint is not None and len(self.points) < self.total and \
                time.perf_counter() - self.last_checkpoint > self.checkpoint_s:
            snapshot = SweepResults(definition=self.definition, points=dict(self.points), interrupted="in progress",
                                    elapsed_s=time.perf_counter() - self.t0, executor=self.results.executor,
                                    carries=dict(self.results.carries))
            self.checkpoint(to_dataset(snapshot, layout="points"))  # grows with the points, not the grid
            self.last_checkpoint = time.perf_counter()

    def serial(self) -> None:
        """Every chain in this process, point by point (each one reported, checkpointed, kept on Ctrl-C)."""
        d = self.definition
        self.results.executor = "serial"
        _set_threads(d.threads)
        runner = d.runner()
        for ch in self.chains:
            carry = None
            for k in range(len(ch)):
                pts, carry = run_chain(d, ch[k: k + 1], carry, runner, self.kept(ch[k: k + 1]))
                self.keep_carry(ch, ch[k], carry)
                self.add(pts)

    def pool(self, executor: str | cf.Executor, workers: int | None) -> None:
        """The chains on a pool of local processes (``executor == "processes"``) or on ``executor``, in
        segments of :data:`SEGMENT` points, each chain's next segment submitted when its last comes back."""
        d = self.definition
        own_pool = isinstance(executor, str)
        pool: cf.Executor
        if isinstance(executor, str):  # own_pool
            import multiprocessing

            cores = _local_cores()
            n = max(1, min(workers or cores, len(self.chains)))
            threads = max(1, cores // n)
            # spawn: a forked child of a process whose OpenMP runtime has started can hang
            pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                          initializer=_init_worker, initargs=(d.replace(threads=threads),))
            self.results.executor = f"processes ({n} x {threads} threads)"
            submit = lambda seg, carry: pool.submit(_worker_chain, seg, carry, self.kept(seg))  # noqa: E731
        else:
            pool = executor
            self.results.executor = type(executor).__name__
            submit = lambda seg, carry: pool.submit(run_chain, d, seg, carry, None, self.kept(seg))  # noqa: E731
        futures: dict = {}
        try:
            # each chain's first segment now; its next one when the previous comes back (with the carry)
            for ch in self.chains:
                futures[submit(ch[:SEGMENT], None)] = (ch, SEGMENT)
            # xarray's first Dataset (0.4-1 s of imports) while the workers trim, on a thread of its own: the
            # workers' next segments are submitted as their last ones come back, not after it
            threading.Thread(target=_warm_dataset, name="rotortrim-warm-dataset", daemon=True).start()
            while futures:
                finished, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
                for fut in finished:
                    self._collect(fut, futures, submit)
        except KeyboardInterrupt:
            for f in futures:
                f.cancel()
            if own_pool:
                _terminate(pool)
                pool.shutdown(wait=False, cancel_futures=True)
                own_pool = False  # shut already
            raise
        finally:
            if own_pool:
                pool.shutdown(wait=True, cancel_futures=True)

    def _collect(self, fut, futures: dict, submit) -> None:
        """Take a finished segment's points and submit the chain's next segment with its carry."""
        ch, k = futures.pop(fut)
        try:
            pts, carry = fut.result()
        except cf.CancelledError:
            return
        except Exception as exc:  # a killed worker (BrokenProcessPool), a lost Dask worker, ...
            self.results.interrupted = f"a worker was lost ({type(exc).__name__}: {exc})"
            return
        self.keep_carry(ch, ch[min(k, len(ch)) - 1], carry)
        self.add(pts)
        if k < len(ch):
            try:
                futures[submit(ch[k: k + SEGMENT], carry)] = (ch, k + SEGMENT)
            except Exception as exc:  # the pool broke meanwhile
                self.results.interrupted = f"a worker was lost ({type(exc).__name__}: {exc})"


def _terminate(pool: cf.Executor) -> None:
    """Stop the pool's worker processes now (after Ctrl-C; they would finish their chains otherwise)."""
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        try:
            proc.terminate()
        except Exception:  # pragma: no cover - already gone
            pass


# ----------------------------------------------------------------------------------------------- dataset


def signal_attrs(sig: S.Signal, **extra) -> dict:
    """A Dataset variable's attributes from its signal: ``units``, ``description``, ``long_name``."""
    return {"units": sig.unit, "description": sig.description, "long_name": sig.name, **extra}


def _warm_dataset() -> None:
    """Import xarray and build one tiny Dataset now, before the work: its first Dataset takes 0.4-1 s of lazy
    imports (pandas, xarray's indexes), which would otherwise fall in the second after a Ctrl-C, when the
    finished points are made into one (:class:`SweepInterrupted`). The sweep's own Dataset needs them anyway."""
    try:
        import xarray as xr
    except ImportError:  # to_dataset says so when it is called
        return
    xr.Dataset({"v": (("a",), np.zeros(1)), "s": (("a",), np.array([""], dtype=object)),
                "c": (("a",), np.zeros(1, dtype=np.int8))}, coords={"a": ("a", np.zeros(1), {"units": "m"})},
               attrs={"k": "v"})


#: :func:`to_dataset`'s layouts: the whole grid, or the finished points alone.
LAYOUTS = ("grid", "points")


def to_dataset(results: SweepResults, layout: str = "grid"):
    """The :class:`xarray.Dataset` of a sweep's ``results``: dimensions the axes (SI keys), coordinates their
    values; per point the trim variables, the residuals and the averaged outputs (SI, angles in rad),
    ``status``, ``converged``, ``within_limits``, ``limits``, ``fold``, ``diagnosis``, ``message``, ``start``, ``iterations``, ``simulations``,
    ``rhs_evaluations``, ``residual_norm`` and ``elapsed_s``. Points not run have ``status = "missing"`` and
    NaN values. Every variable has ``units`` and ``description`` attributes; the Dataset's attributes
    describe the sweep (:meth:`SweepDefinition.attrs`).

    ``layout = "points"``: the finished points alone, along a dimension ``point`` (their flat, C-order
    index in the grid, ascending), the axes' coordinates kept whole, attributes ``layout = "points"`` and
    ``grid_dims`` (the axes' order, JSON): the size of a checkpoint grows with the points finished, not
    with the grid. :func:`rotortrim.sweeps.files.grid_dataset` (and :func:`~rotortrim.sweeps.files.read_results`
    of a file written from it) gives back the grid's Dataset exactly."""
    import xarray as xr

    if layout not in LAYOUTS:
        raise ValueError(f"layout = {layout!r}: allowed: {', '.join(LAYOUTS)}")
    d = results.definition
    p = d.plan
    shape = p.shape
    dims = tuple(a.key for a in p.axes)
    coords = {a.key: (a.key, np.array(a.values), signal_attrs(a.signal)) for a in p.axes}
    n = p.size
    order = np.array(sorted(results.points), dtype=np.int32) if layout == "points" else None
    grid_dims = dims
    if order is not None:  # every variable along "point"; the grid's axes stay as coordinates
        dims, n = ("point",), len(order)
        coords["point"] = ("point", order, {"units": "", "description": "the point's flat (C-order) index in "
                                            "the grid of the axes (grid_dims)", "long_name": "point"})

    def column(get, dtype=float, fill=math.nan):
        arr = np.full(n, fill, dtype=dtype)
        if order is not None:
            for k, i in enumerate(order):
                arr[k] = get(results.points[int(i)])
            return arr
        for i, pt in results.points.items():
            arr[i] = get(pt)
        return arr.reshape(shape)

    if order is not None:
        slots, chosen = np.arange(n), [results.points[int(i)] for i in order]
    else:
        slots, chosen = np.fromiter(results.points, dtype=np.int64, count=len(results.points)), \
            list(results.points.values())

    def columns(field: str, width: int) -> list:
        """The per-point vectors ``field`` (``width`` values each) as ``width`` columns of :func:`column`'s
        shape (NaN where not run), made at once (1,647 points x 60 outputs: a Python call per value cost a
        quarter of a second after the last point)."""
        values = [getattr(pt, field) for pt in chosen]
        if any(np.shape(v) != (width,) for v in values):  # pragma: no cover - every point has its vectors' sizes
            return [column(lambda pt, j=j: getattr(pt, field)[j]) for j in range(width)]
        table = np.full((n, width), math.nan)
        if values:
            table[slots] = np.array(values, dtype=float)
        return [np.ascontiguousarray(table[:, j]).reshape(shape if order is None else (n,)) for j in range(width)]

    data = {}
    for sig, col in zip(d.variable_signals, columns("x", len(d.variable_signals)), strict=True):
        data[sig.key] = (dims, col, signal_attrs(sig, role="trim variable", drives=d.drives(sig.name)))
    for sig, col in zip(d.residual_signals, columns("fun", len(d.residual_signals)), strict=True):
        data[sig.key] = (dims, col, signal_attrs(sig, role="residual"))
    for sig, col in zip(d.output_signals, columns("outputs", len(d.output_signals)), strict=True):
        data[sig.key] = (dims, col, signal_attrs(sig, role="output"))
    f = {s.name: s for s in S.SWEEP_POINT}
    data["status"] = (dims, column(lambda pt: pt.status, object, MISSING), signal_attrs(f["status"]))
    data["converged"] = (dims, column(lambda pt: int(pt.converged), np.int8, 0), signal_attrs(f["converged"]))
    data["within_limits"] = (dims, column(lambda pt: int(pt.within_limits), np.int8, 0),
                             signal_attrs(f["within_limits"]))
    data["limits"] = (dims, column(lambda pt: pt.limits, object, ""), signal_attrs(f["limits"]))
    data["fold"] = (dims, column(lambda pt: pt.fold, object, ""), signal_attrs(f["fold"]))
    data["diagnosis"] = (dims, column(lambda pt: pt.diagnosis, object, ""), signal_attrs(f["diagnosis"]))
    data["message"] = (dims, column(lambda pt: pt.message, object, "not run"), signal_attrs(f["message"]))
    data["start"] = (dims, column(lambda pt: pt.start, object, ""), signal_attrs(f["start"]))
    for name, get in (("iterations", lambda pt: pt.iterations), ("simulations", lambda pt: pt.simulations),
                      ("rhs_evaluations", lambda pt: pt.rhs_evaluations),
                      ("revolutions", lambda pt: pt.revolutions)):
        data[name] = (dims, column(get, np.int32, -1),
                      signal_attrs(f[name], **{"missing_value_note": "-1: not run", **d.column_attrs(name)}))
    data["residual_norm"] = (dims, column(lambda pt: pt.residual_norm), signal_attrs(f["residual_norm"]))
    data["elapsed_s"] = (dims, column(lambda pt: pt.elapsed_s), signal_attrs(f["elapsed"]))
    attrs = d.attrs(results)
    if order is not None:
        attrs |= {"layout": "points", "grid_dims": json_attr(list(grid_dims))}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def run_attrs(results: SweepResults) -> dict:
    """The attributes every sweep Dataset ends with: executor, wall time, counts, interruption."""
    return {
        "executor": results.executor,
        "elapsed_s": float(results.elapsed_s),
        "points": int(results.definition.plan.size),
        "points_finished": int(len(results.points)),
        "points_converged": int(sum(pt.converged for pt in results.points.values())),
        "points_within_limits": int(sum(pt.within_limits for pt in results.points.values())),
        # the turning points the chains met (fold_report), each once
        "folds": json.dumps([json.loads(t) for t in sorted({pt.fold for pt in results.points.values() if pt.fold})]),
        "interrupted": results.interrupted or "",
        "points_sha256": points_checksum(results.points),
        # the unfinished chains' state after their last finished point: a resume continues them bit for bit
        "chain_carries": json.dumps({str(i): c for i, c in sorted(results.carries.items())
                                     if i in results.points}),
    }


def trim_set(ds, role: str) -> list[tuple[str, S.Signal, str]]:
    """``(Dataset key, signal, what it drives)`` of each variable of the sweep Dataset ``ds`` whose ``role``
    attribute is ``role`` (``"trim variable"`` or ``"residual"``), in the Dataset's order; a file written
    before the Dataset named what each variable drives reads the paper's (pitch, roll attitudes)."""
    out = []
    for k, v in ds.data_vars.items():
        a = v.attrs
        if a.get("role") != role:
            continue
        name = str(a.get("long_name", k))
        drives = str(a.get("drives") or ("attitude" if name in ("pitch", "roll") else "control"))
        out.append((k, S.Signal(name, str(a.get("units", "")), str(a.get("description", ""))), drives))
    return out


# ----------------------------------------------------------------------------------------------- resume


def axes_problems(ds, plan: SweepPlan) -> list[str]:
    """What differs between the axes of the results ``ds`` and those of the sweep plan ``plan`` (their
    order, and each axis's values in its SI unit): empty when they are the same."""
    axes = [x.key for x in plan.axes]
    if list(ds.dims) != axes:
        return [f"axes {', '.join(ds.dims)} (this sweep: {', '.join(axes)})"]
    return [f"other values of {x.key}" for x in plan.axes
            if np.asarray(ds[x.key].values, dtype=float).shape != (len(x.values),)
            or not np.array_equal(np.asarray(ds[x.key].values, dtype=float), np.array(x.values))]


def check_resume(ds, definition: SweepDefinition, source: str = "resume") -> None:
    """Raise ``ValueError`` (naming ``source``) unless the results ``ds`` belong to the sweep ``definition``
    (:meth:`SweepDefinition.resume_problems`: the same model, axes and values, trim set, condition ...)."""
    problems = definition.resume_problems(ds)
    if problems:
        raise ValueError(f"{source}: not a result of this sweep: " + "; ".join(problems))
    # the same sweep: its finished points must be whole (a damaged file never resumes as "converged" NaN)
    sigs = (*definition.variable_signals, *definition.residual_signals, *definition.output_signals)
    need = [s.key for s in sigs] + ["status", "message", "start", "iterations", "simulations", "rhs_evaluations",
                                    "residual_norm", "elapsed_s"]
    missing = [k for k in need if k not in ds]
    if missing:
        raise ValueError(f"{source}: a damaged results file: no column {', '.join(missing)}")
    status = np.asarray(ds["status"].values).reshape(-1)
    converged = np.isin(status, list(CONVERGED_STATUSES))
    for s in (*definition.variable_signals, *definition.residual_signals):
        values = np.asarray(ds[s.key].values, dtype=float).reshape(-1)
        bad = np.flatnonzero(converged & ~np.isfinite(values))
        if bad.size:
            raise ValueError(f"{source}: a damaged results file: {s.key} is not a finite number at {bad.size} "
                             f"point(s) it calls converged (flat index {int(bad[0])} first)")
    want = ds.attrs.get("points_sha256")
    if want:  # the finished points as written (a file from before the checksum has none: nothing compared)
        got = points_checksum(points_from_dataset(ds, definition))
        if got != want:
            raise ValueError(f"{source}: its finished points are not those it was written with (points_sha256 "
                             f"{want[:12]}... against {got[:12]}... of its values): edited or damaged; resume "
                             "from an unedited file, or run the sweep again")


def points_checksum(points: Mapping[int, PointResult]) -> str:
    """SHA-256 of the finished points: each point's flat index, status, iterations, variables and residuals
    (the doubles' bytes, NaN made canonical), in flat order; what a resume compares (:func:`check_resume`)."""
    import hashlib

    h = hashlib.sha256()
    for i in sorted(points):
        pt = points[i]
        h.update(f"{i}:{pt.status}:{pt.iterations};".encode())
        for a in (pt.x, pt.fun):
            v = np.asarray(a, dtype="<f8")
            h.update(np.where(np.isnan(v), np.nan, v).astype("<f8").tobytes())
    return h.hexdigest()


def points_from_dataset(ds, definition: SweepDefinition) -> dict[int, PointResult]:
    """The finished points (status in :data:`DONE_STATUSES`) of the sweep Dataset ``ds`` that matches
    ``definition`` (:func:`check_resume`), as :class:`PointResult` s (for a resume; SI, angles in rad)."""
    p = definition.plan
    status = np.asarray(ds["status"].values).reshape(-1)
    got = {}

    def col(name):
        return np.asarray(ds[name].values, dtype=float).reshape(-1) if name in ds else np.full(p.size, math.nan)

    def stack(sigs) -> np.ndarray:
        return np.column_stack([col(s.key) for s in sigs]) if sigs else np.zeros((p.size, 0))

    X = stack(definition.variable_signals)
    F = stack(definition.residual_signals)
    Y = stack(definition.output_signals)
    ints = {k: np.asarray(ds[k].values).reshape(-1) for k in ("iterations", "simulations", "rhs_evaluations")}
    # a file from before the revolutions were counted has no such column: -1, not counted
    ints["revolutions"] = (np.asarray(ds["revolutions"].values).reshape(-1) if "revolutions" in ds
                           else np.full(p.size, -1))
    msg = np.asarray(ds["message"].values).reshape(-1)
    start = np.asarray(ds["start"].values).reshape(-1)
    norm = col("residual_norm")
    el = col("elapsed_s")
    lim = np.asarray(ds["limits"].values).reshape(-1) if "limits" in ds else np.full(p.size, "", dtype=object)
    folds = np.asarray(ds["fold"].values).reshape(-1) if "fold" in ds else np.full(p.size, "", dtype=object)
    diag = np.asarray(ds["diagnosis"].values).reshape(-1) if "diagnosis" in ds else np.full(p.size, "", dtype=object)
    carries = {int(k): v for k, v in json.loads(ds.attrs.get("chain_carries") or "{}").items()}
    for i in range(p.size):
        st = str(status[i])
        if st not in DONE_STATUSES:
            continue
        got[i] = PointResult(index=i, x=X[i].copy(), fun=F[i].copy(), outputs=Y[i].copy(), status=st,
                             message=str(msg[i]), start=str(start[i]), iterations=int(ints["iterations"][i]),
                             simulations=int(ints["simulations"][i]),
                             rhs_evaluations=int(ints["rhs_evaluations"][i]), residual_norm=float(norm[i]),
                             revolutions=int(ints["revolutions"][i]),
                             elapsed_s=float(el[i]), limits=str(lim[i]) if isinstance(lim[i], str) else "",
                             fold=str(folds[i]) if isinstance(folds[i], str) else "",
                             diagnosis=str(diag[i]) if isinstance(diag[i], str) else "", carry=carries.get(i))
    return got


def json_attr(value) -> str:
    """A nested attribute as JSON text (NetCDF attributes are flat)."""
    return json.dumps(value)
