"""Sweeps: trim the Cartesian product of flight-condition and aircraft axes, with continuation, on any executor.

A sweep is a set of axes (:class:`SweepAxis`: speed, climb, sideslip, lateral speed, altitude, mass,
centre of gravity), each a list of values; the points are their Cartesian product. The points are trimmed
along **chains**: one chain per combination of the other axes, running along the *first* axis (the
continuation axis, usually speed). Along a chain each point continues from its solved neighbour:

* its variables (extrapolated by the secant of the last two solved points where there are two),
* its settled rotor state (the solver's ``initial_state``: flap and inflow near where they settle, so the
  runs are warm from the start, :class:`~rotortrim.problems.rotorcraft.SettledState`), and
* its Jacobian (the solver's ``initial_jacobian``: the first step needs no finite-difference runs; a step
  from it that does not reduce the residual is retried from a fresh Jacobian).

Every point trims the aircraft's own trim set: the variables and residuals its definition declares
(:func:`~rotortrim.problems.rotorcraft.declared_axes`; the paper's six for most), or the ``trim_axes`` and
``trim_residuals`` given, or, with ``autorotation``, those plus autorotation's seventh (the descent rate, or
the rotor speed at a given descent) as :func:`~rotortrim.problems.rotorcraft.trim` adds them; the seventh
variable is continued along the chain like the others. A "zero guess" is the single trim's own start
(zero; a rotor speed at its reference; autorotation's documented guess), so that a point trimmed from it
is the single trim bit for bit.

A continued trim that does not converge is repeated from a zero guess (``start = zero_after_failure``), so
continuation never loses a point that the paper's zero-guess trim finds. ``continuation=False`` trims
every point from a zero guess, as the paper does.

Chains are independent, so they are the unit of parallel work: :func:`run_sweep` hands them to an
executor (``"serial"``, ``"processes"`` for all local cores, or any :class:`concurrent.futures.Executor`,
e.g. a Dask ``Client.get_executor()``). A chain's arithmetic does not depend on where it runs: the
results of every executor are bit-for-bit those of the serial run.

The results are an :class:`xarray.Dataset` (:func:`to_dataset`) whose dimensions are the axes (SI keys:
``speed_m_s``, ``altitude_m``, ``mass_kg`` ...), every variable with its unit and description from
:mod:`rotortrim.signals`, and every point with its ``status``. :mod:`rotortrim.problems.sweep_files`
writes and reads them (NetCDF, Parquet, CSV).
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotortrim import _jit
from rotortrim import signals as S
from rotortrim._version import __version__
from rotortrim.aircraft.definition import Aircraft
from rotortrim.aircraft.loader import with_overrides
from rotortrim.problems.rotorcraft import (
    AUTOROTATION_AXES,
    AUTOROTATION_FORMS,
    AUTOROTATION_GUESS,
    AUTOROTATION_RESIDUALS,
    AUTOROTATION_ROTOR_SPEED_AXES,
    DEFAULT_AXES,
    DEFAULT_RESIDUALS,
    SOLVER_DEFAULTS,
    RotorcraftTrim,
    RotorcraftTrimResult,
    SettledState,
    TrimAxis,
    TrimSettings,
    autorotating,
    declared_axes,
    initial_vector,
    resolve_aircraft,
    resolve_condition,
)
from rotortrim.sim.condition import FlightCondition, real_number
from rotortrim.sim.simulator import Simulator
from rotortrim.solver import solve

__all__ = [
    "AXES",
    "DONE_STATUSES",
    "EXECUTORS",
    "PointResult",
    "SweepAxis",
    "SweepPlan",
    "SweepResults",
    "axis",
    "parse_values",
    "plan",
    "run_sweep",
    "sweep",
    "to_dataset",
    "trim_set",
]

#: The axes a sweep may vary: name -> (what it sets, the signal). Condition axes set a field of
#: :class:`FlightCondition`; aircraft axes override the definition's mass or centre of gravity.
AXES: dict[str, tuple[str, S.Signal]] = {
    **{s.name: ("condition", s) for s in S.CONDITION if s.name not in ("density", "temperature")},
    **{s.name: ("aircraft", s) for s in S.AIRCRAFT_PARAMETERS},
}
#: Executors by name (any :class:`concurrent.futures.Executor` is accepted too).
EXECUTORS = ("serial", "processes")
#: Statuses of a point that is finished (kept by a resume); every other point is run again.
DONE_STATUSES = frozenset({"converged", "max_iterations", "limiter_active", "singular_jacobian", "bounds",
                           "stalled", "nan", "error", "callback"})
MISSING = "missing"



# ----------------------------------------------------------------------------------------------- axes


@dataclass(frozen=True)
class SweepAxis:
    """One axis of a sweep.

    Attributes
    ----------
    name : str
        The quantity (a key of :data:`AXES`: ``speed``, ``climb``, ``sideslip``, ``lateral_speed``,
        ``altitude``, ``mass``, ``cg_x``).
    values : tuple of float
        Its values, in the SI unit of :attr:`signal` (m/s, deg, m, kg), distinct and finite.
    """

    name: str
    values: tuple[float, ...]

    def __post_init__(self):
        if self.name not in AXES:
            raise ValueError(f"sweep axis {self.name!r}: unknown; allowed: {', '.join(AXES)}")
        vals = tuple(real_number(v, f"sweep axis {self.name} value") for v in self.values)
        if not vals:
            raise ValueError(f"sweep axis {self.name}: no values")
        if len(set(vals)) != len(vals):
            dup = sorted({v for v in vals if vals.count(v) > 1})
            raise ValueError(f"sweep axis {self.name}: repeated value(s) {', '.join(f'{v:g}' for v in dup)}")
        object.__setattr__(self, "values", vals)

    @property
    def signal(self) -> S.Signal:
        """The axis quantity's :class:`~rotortrim.signals.Signal` (name, SI unit, description)."""
        return AXES[self.name][1]

    @property
    def kind(self) -> str:
        """``"condition"`` or ``"aircraft"``."""
        return AXES[self.name][0]

    @property
    def key(self) -> str:
        """The dimension's name: the SI key (``speed_m_s``, ``mass_kg``)."""
        return self.signal.key


def axis(name: str, values: Iterable[float] | float | str) -> SweepAxis:
    """A :class:`SweepAxis` from a name (``speed``, or its key ``speed_m_s``) and values: numbers in the
    axis's SI unit, or a text of :func:`parse_values` (``"0:60:1"``, ``"0:120:10kt"``, ``"0,500,1000ft"``)."""
    key = _axis_name(name)
    if isinstance(values, str):
        values = parse_values(values, AXES[key][1].unit)
    elif isinstance(values, int | float | np.integer | np.floating):
        values = (values,)
    return SweepAxis(key, tuple(values))


def _axis_name(name: str) -> str:
    for k, (_, sig) in AXES.items():
        if name in (k, sig.key):
            return k
    raise ValueError(f"sweep axis {name!r}: unknown; allowed: {', '.join(AXES)} (or their keys "
                     f"{', '.join(s.key for _, s in AXES.values())})")


def parse_values(text: str, unit: str) -> tuple[float, ...]:
    """The values of an axis written in ``text`` as a range ``A:B:S`` (A to B inclusive in steps of S), a list
    ``V1,V2,...`` or a single value, each number optionally with a unit of
    :data:`rotortrim.signals.INPUT_UNITS` (``60kt``, ``1000ft``, ``500fpm``, ``3deg``); a unit on the last
    number alone applies to all (``0:120:10kt``). Returns the values in the SI ``unit``.

    Raises ``ValueError`` for an empty or reversed range, a step of zero, an unknown unit, a repeated value.
    """
    text = text.strip()
    if not text:
        raise ValueError("empty value: expected V, V1,V2,... or A:B:S")
    if ":" in text:
        parts = [p.strip() for p in text.split(":")]
        if len(parts) != 3 or not all(parts):
            raise ValueError(f"{text!r}: a range is A:B:S (start, end inclusive, step), e.g. 0:60:5")
        (a, b, step), factors = zip(*_numbers(parts, unit), strict=True)
        factor = factors[0] if len(set(factors)) == 1 else 1.0
        if factor != 1.0:  # one unit: the range in the unit written, converted at the end
            a, b, step = a / factor, b / factor, step / factor
        if step == 0:
            raise ValueError(f"{text!r}: the step is zero")
        if (b - a) * step < 0:
            raise ValueError(f"{text!r}: reversed range (from {a:g} to {b:g} {unit} the step must be "
                             f"{'negative' if b < a else 'positive'})")
        n = int(math.floor((b - a) / step + 1e-9)) + 1
        if n > 1_000_000:
            raise ValueError(f"{text!r}: {n} values; at most 1,000,000")
        # rounded to 12 significant digits so that 0.1-steps land on 0.3, not 0.30000000000000004
        values = tuple(float(f"{a + k * step:.12g}") * factor for k in range(n))
    else:
        parts = [p.strip() for p in text.split(",")]
        if not all(parts):
            raise ValueError(f"{text!r}: an empty entry in the list")
        values = tuple(v for v, _ in _numbers(parts, unit))
    if len(set(values)) != len(values):
        raise ValueError(f"{text!r}: repeated value(s)")
    return values


def _numbers(parts: list[str], unit: str) -> list[tuple[float, float]]:
    """(number in ``unit``, factor of the unit it was written in) of each of ``parts``; a unit on the last
    part alone applies to every bare number."""
    table = S.INPUT_UNITS.get(unit, {unit: 1.0})
    last = parts[-1]
    shared = None
    for suffix in sorted(table, key=len, reverse=True):
        if last.endswith(suffix) and last[: -len(suffix)].strip():
            shared = suffix
            break
    out = []
    for p in parts:
        text = p + shared if (_is_number(p) and shared) else p
        written = next((sfx for sfx in sorted(table, key=len, reverse=True) if text.endswith(sfx)), None)
        out.append((S.parse_quantity(text, unit), table[written] if written else 1.0))
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# ----------------------------------------------------------------------------------------------- plan


@dataclass(frozen=True)
class SweepPlan:
    """The points of a sweep and its chains.

    Attributes
    ----------
    axes : tuple of SweepAxis
        The axes, the continuation axis first.
    shape : tuple of int
        Values per axis.
    chains : tuple of tuple of int
        The chains: flat indices (C order over :attr:`shape`) of the points, in the order they are trimmed.
    """

    axes: tuple[SweepAxis, ...]
    shape: tuple[int, ...]
    chains: tuple[tuple[int, ...], ...]

    @property
    def size(self) -> int:
        """Number of points."""
        return int(np.prod(self.shape))

    def values(self, flat: int) -> dict[str, float]:
        """``{axis name: value}`` (SI) of the point with flat index ``flat``."""
        idx = np.unravel_index(flat, self.shape)
        return {a.name: a.values[i] for a, i in zip(self.axes, idx, strict=True)}


def plan(axes: Sequence[SweepAxis], chain_length: int | None = None) -> SweepPlan:
    """The :class:`SweepPlan` of ``axes``: one chain along the first axis per combination of the others,
    split into pieces of at most ``chain_length`` points (each piece starts from a zero guess) if given."""
    axes = tuple(axes)
    if not axes:
        raise ValueError("a sweep needs at least one axis")
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise ValueError(f"sweep axes: each axis once; got {', '.join(names)}")
    if chain_length is not None and (isinstance(chain_length, bool) or not isinstance(chain_length, int)
                                     or chain_length < 1):
        raise ValueError(f"chain_length = {chain_length!r}: must be a whole number >= 1 or None")
    shape = tuple(len(a.values) for a in axes)
    flat = np.arange(int(np.prod(shape))).reshape(shape)
    lines = flat.reshape(shape[0], -1).T  # each row: one chain along axis 0
    chains: list[tuple[int, ...]] = []
    for row in lines:
        line = tuple(int(i) for i in row)
        step = chain_length or len(line)
        chains += [line[k: k + step] for k in range(0, len(line), step)]
    return SweepPlan(axes=axes, shape=shape, chains=tuple(chains))


# ----------------------------------------------------------------------------------------------- points


@dataclass
class PointResult:
    """One point's trim as plain data (what a worker sends back).

    ``x`` (variables, their units: rad), ``fun`` (residuals, SI), ``outputs`` (the averaged outputs in
    the order of the sweep's output keys, SI), ``status``, ``message``, ``start``, ``iterations``,
    ``simulations``, ``rhs_evaluations``, ``residual_norm`` and ``elapsed_s`` [s].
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

    @property
    def converged(self) -> bool:
        """Whether the point's trim converged."""
        return self.status == "converged"


@dataclass(frozen=True)
class _Context:
    """Everything a worker needs to trim chains (picklable: definitions, numbers and names)."""

    aircraft: Aircraft
    condition: FlightCondition
    settings: TrimSettings
    plan: SweepPlan
    solver: dict
    continuation: bool
    carry_jacobian: bool
    predictor: str
    retry_from_zero: bool
    threads: int | None = None
    #: the trim set of every point: its variables (what they drive) and residuals (names of averaged outputs)
    trim_axes: tuple[TrimAxis, ...] = DEFAULT_AXES
    trim_residuals: tuple[str, ...] = DEFAULT_RESIDUALS
    #: ``trim(autorotation=...)``'s form (False, ``"descent"`` or ``"rotor_speed"``); the aircraft is then
    #: already the engine-off one (:func:`autorotating`)
    autorotation: bool | str = False
    #: a zero start's guess ``((variable, display value), ...)`` (autorotation: :data:`AUTOROTATION_GUESS`)
    initial: tuple[tuple[str, float], ...] = ()
    #: the residuals' signals (set by :func:`make_context` from the aircraft's outputs)
    residual_sigs: tuple[S.Signal, ...] = ()

    @property
    def variable_signals(self) -> tuple[S.Signal, ...]:
        """The trim variables' signals (name, unit, description), in the order of ``x``."""
        return tuple(a.signal for a in self.trim_axes)


def residual_signals(ctx: _Context) -> tuple[S.Signal, ...]:
    """The residuals' signals of the sweep ``ctx`` (from its aircraft's outputs), in the order of ``fun``."""
    if ctx.residual_sigs:
        return ctx.residual_sigs
    out = _signals_of(ctx.aircraft, ctx.settings)
    return tuple(S.find(out, n) for n in ctx.trim_residuals)


def _signals_of(aircraft: Aircraft, settings: TrimSettings | None) -> tuple[S.Signal, ...]:
    s = settings or TrimSettings()
    return Simulator(aircraft, method=s.integrator, steps_per_rev=s.steps_per_rev).output_signals


def output_signals(aircraft: Aircraft, settings: TrimSettings | None = None,
                   residuals: Sequence[str] = DEFAULT_RESIDUALS) -> tuple[S.Signal, ...]:
    """The averaged outputs a sweep reports for ``aircraft`` with trim ``settings`` when ``residuals`` (names
    of averaged outputs) are its residuals: every output that is not a residual, then the total rotor power,
    in SI."""
    problem = RotorcraftTrim(aircraft, FlightCondition(), settings=settings)
    residual = set(residuals)
    return (*(s for s in problem.simulator.output_signals if s.name not in residual), S.TOTAL_POWER)


class _ChainRunner:
    """Trims the points of chains in one process: one packed aircraft and simulator per (mass, cg)."""

    def __init__(self, ctx: _Context):
        self.ctx = ctx
        self._aircraft: dict[tuple, tuple[Aircraft, Simulator]] = {}
        self.out_signals = output_signals(ctx.aircraft, ctx.settings, ctx.trim_residuals)
        self._nan = None

    def aircraft_for(self, values: Mapping[str, float]) -> tuple[Aircraft, Simulator]:
        mass = values.get("mass")
        cg_x = values.get("cg_x")
        key = (mass, cg_x)
        if key not in self._aircraft:
            base = self.ctx.aircraft
            cg = None if cg_x is None else [cg_x, *base.mass.cg_m[1:]]
            ac = with_overrides(base, mass_kg=mass, cg_m=cg)
            s = self.ctx.settings
            self._aircraft[key] = (ac, Simulator(ac, method=s.integrator, steps_per_rev=s.steps_per_rev))
        return self._aircraft[key]

    def condition_for(self, values: Mapping[str, float]) -> FlightCondition:
        fields = {AXES[n][1].key: v for n, v in values.items() if AXES[n][0] == "condition"}
        return self.ctx.condition.replace(**fields) if fields else self.ctx.condition

    def trim(self, values, x0, state, jac) -> RotorcraftTrimResult:
        ac, sim = self.aircraft_for(values)
        ctx = self.ctx
        problem = RotorcraftTrim(ac, self.condition_for(values), settings=ctx.settings, simulator=sim,
                                 axes=ctx.trim_axes, residuals=ctx.trim_residuals)
        opts = dict(ctx.solver)
        if state is not None:
            opts["initial_state"] = state
        if jac is not None:
            opts["initial_jacobian"] = jac
        if x0 is None:  # trim()'s own start: zero, a rotor speed at its reference, autorotation's guess
            x0 = initial_vector(problem.axes, dict(ctx.initial) or None, sim.packed.omega_ref_rad_s)
        res = solve(problem, x0, **opts)
        return RotorcraftTrimResult(result=res, problem=problem)

    def run_chain(self, chain: Sequence[int], carry: dict | None = None) -> tuple[list[PointResult], dict]:
        """Trim the points ``chain`` (flat indices, in order) continuing from ``carry`` (what the previous
        segment of the same chain handed on, None at its start); returns the points and the carry for the
        next segment: the last two solutions ``(axis-0 value, x, settled state)``, the last measured state
        sensitivity and the last solution's Jacobian (plain arrays: a chain split into segments run in
        different processes gives bit-for-bit the results of the whole chain run at once)."""
        ctx = self.ctx
        axis0 = ctx.plan.axes[0].name
        carry = carry or {"done": [], "sensitivity": None, "jac": None}
        done = list(carry["done"])  # solved points of this chain: (axis-0 value, x, SettledState or None)
        sensitivity, last_jac = carry["sensitivity"], carry["jac"]
        out = []
        for flat in chain:
            values = ctx.plan.values(flat)
            t0 = time.perf_counter()
            x0 = state = jac = None
            start = "zero"
            if ctx.continuation and done:
                start = "continued"
                s1, x1, st = done[-1]
                x0 = x1
                internal = None if st is None else st.state
                if ctx.predictor == "secant" and len(done) >= 2 and done[-2][0] != s1:
                    # first-order predictor: extrapolate the variables and the settled rotor state through
                    # the last two solutions along the continuation axis
                    s0, xa, st0 = done[-2]
                    ratio = (values[axis0] - s1) / (s1 - s0)
                    x0 = x1 + (x1 - xa) * ratio
                    if internal is not None and st0 is not None:
                        internal = st.state + (st.state - st0.state) * ratio
                if internal is not None:
                    # a converged probe run carries no sensitivity: keep the last one measured on this chain
                    sens = st.sensitivity if st.sensitivity is not None else sensitivity
                    state = SettledState(x=x0.copy(), state=internal, sensitivity=sens)
                if ctx.carry_jacobian and last_jac is not None:
                    jac = last_jac
            try:
                res = self.trim(values, x0, state, jac)
                if not res.success and start == "continued" and ctx.retry_from_zero:
                    res = self.trim(values, None, None, None)
                    start = "zero_after_failure"
            except Exception as exc:  # a point that cannot be trimmed never stops the others
                out.append(self._failed(flat, f"{type(exc).__name__}: {exc}", start, time.perf_counter() - t0))
                continue
            st = res.result.state
            if isinstance(st, SettledState) and st.sensitivity is not None:
                sensitivity = st.sensitivity
            if res.success:
                done = [*done[-1:], (values[axis0], res.x.copy(), st if isinstance(st, SettledState) else None)]
                last_jac = None if res.jac is None else np.array(res.jac)
            out.append(self._point(flat, res, start, time.perf_counter() - t0))
        return out, {"done": done, "sensitivity": sensitivity, "jac": last_jac}

    def _point(self, flat: int, res: RotorcraftTrimResult, start: str, elapsed: float) -> PointResult:
        o = res.outputs
        y = np.array([o.get(s.display_key, math.nan) / s.display_factor for s in self.out_signals])
        return PointResult(
            index=flat, x=res.x.copy(), fun=res.fun.copy(), outputs=y, status=res.reason, message=res.message,
            start=start, iterations=res.nit, simulations=res.nfev, rhs_evaluations=res.nrhs,
            residual_norm=res.residual_norm, elapsed_s=elapsed,
        )

    def _failed(self, flat: int, message: str, start: str, elapsed: float) -> PointResult:
        n = len(self.ctx.trim_axes)
        return PointResult(
            index=flat, x=np.full(n, math.nan), fun=np.full(n, math.nan),
            outputs=np.full(len(self.out_signals), math.nan), status="error", message=message, start=start,
            iterations=0, simulations=0, rhs_evaluations=0, residual_norm=math.nan, elapsed_s=elapsed,
        )


# --- workers (module level: picklable by reference) -------------------------------------------------------

_WORKER: _ChainRunner | None = None


def _set_threads(threads: int | None) -> None:
    if threads:
        _jit.set_threads(threads)  # without loading numba: a one-thread worker may never need it


def _init_worker(ctx: _Context) -> None:
    """Process-pool initializer: the compiled-kernel threads of this worker, and its chain runner."""
    global _WORKER
    _set_threads(ctx.threads)
    _WORKER = _ChainRunner(ctx)


def _worker_chain(chain: tuple[int, ...], carry: dict | None) -> tuple[list[PointResult], dict]:
    """Trim one segment of a chain in a process-pool worker (its context set by :func:`_init_worker`)."""
    assert _WORKER is not None  # the pool's initializer _init_worker set it
    return _WORKER.run_chain(chain, carry)


def run_chain(ctx: _Context, chain: tuple[int, ...], carry: dict | None = None) -> tuple[list[PointResult], dict]:
    """Trim one segment ``chain`` of a chain of the sweep ``ctx`` from ``carry`` (see
    :meth:`_ChainRunner.run_chain`) with the context sent along (executors without an initializer: Dask)."""
    _set_threads(ctx.threads)
    return _ChainRunner(ctx).run_chain(chain, carry)


#: Points per task: a chain is handed to the executor in segments of this many points (the continuation
#: carried from one to the next), so that an interrupt loses at most a segment per worker.
SEGMENT = 8


# ----------------------------------------------------------------------------------------------- running


@dataclass
class SweepResults:
    """The points of a sweep as they come in (:func:`run_sweep`), before they become a Dataset.

    Attributes
    ----------
    ctx : _Context
        The sweep's definition.
    points : dict
        Flat index -> :class:`PointResult` of every finished point.
    out_signals : tuple of Signal
        The outputs reported per point (SI).
    interrupted : str or None
        Why the sweep stopped before every point was run (``"interrupted"``, a lost worker), else None.
    elapsed_s : float
        Wall time [s].
    executor : str
        What ran the chains.
    """

    ctx: _Context
    points: dict[int, PointResult]
    out_signals: tuple[S.Signal, ...]
    interrupted: str | None = None
    elapsed_s: float = 0.0
    executor: str = "serial"
    meta: dict = field(default_factory=dict)


def _local_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run_sweep(
    ctx: _Context,
    executor: str | cf.Executor = "processes",
    *,
    workers: int | None = None,
    skip: Mapping[int, PointResult] | None = None,
    progress: Callable[[int, int, PointResult | None], Any] | None = None,
) -> SweepResults:
    """Trim the chains of ``ctx.plan`` on ``executor``; returns every point that finished.

    Parameters
    ----------
    ctx : _Context
        The sweep (see :func:`sweep`).
    executor : "serial", "processes" or concurrent.futures.Executor
        ``"serial"``: in this process. ``"processes"``: a pool of local processes (``workers`` of them,
        default one per core, at most one per chain), each with ``cores // workers`` compiled-kernel
        threads so that processes and threads do not oversubscribe the cores. An ``Executor``: its
        ``submit`` runs one chain per task (each task carries the sweep definition).
    workers : int, optional
        Processes of ``"processes"`` (default the local cores).
    skip : dict, optional
        Points already finished (a resume): flat index -> :class:`PointResult`; the chains skip them.
    progress : callable, optional
        ``progress(done, total, point)`` after every finished point (``point`` None for skipped ones).

    Returns
    -------
    SweepResults
        On Ctrl-C or a lost worker, the points finished so far with ``interrupted`` saying why (the
        caller decides whether to re-raise); a ``KeyboardInterrupt`` is re-raised after the pool is shut.
    """
    t0 = time.perf_counter()
    skip = dict(skip or {})
    points: dict[int, PointResult] = dict(skip)
    chains = []
    for ch in ctx.plan.chains:
        rest = tuple(i for i in ch if i not in skip)
        if rest:
            chains.append(rest)
    total = ctx.plan.size
    out_signals = output_signals(ctx.aircraft, ctx.settings, ctx.trim_residuals)
    results = SweepResults(ctx=ctx, points=points, out_signals=out_signals)

    def add(batch: list[PointResult]) -> None:
        for p in batch:
            points[p.index] = p
            if progress is not None:
                progress(len(points), total, p)

    if progress is not None and skip:
        progress(len(points), total, None)
    if isinstance(executor, str) and executor not in EXECUTORS:
        raise ValueError(f"executor = {executor!r}: unknown; allowed: {', '.join(EXECUTORS)} or a "
                         "concurrent.futures.Executor")
    if not isinstance(executor, str | cf.Executor):
        raise TypeError(f"executor = {executor!r}: expected {', '.join(EXECUTORS)} or a concurrent.futures.Executor")
    if executor == "processes" and (len(chains) <= 1 or workers == 1):
        executor = "serial"  # one chain: a pool would only add its start-up
    if executor == "serial":
        results.executor = "serial"
        runner = _ChainRunner(ctx)
        try:
            for ch in chains:
                carry = None
                for k in range(0, len(ch), SEGMENT):
                    pts, carry = runner.run_chain(ch[k: k + SEGMENT], carry)
                    add(pts)
        except KeyboardInterrupt:
            results.interrupted = "interrupted"
            results.elapsed_s = time.perf_counter() - t0
            raise _Interrupted(results) from None
        results.elapsed_s = time.perf_counter() - t0
        return results

    own_pool = isinstance(executor, str)
    pool: cf.Executor
    if isinstance(executor, str):  # own_pool
        import multiprocessing

        cores = _local_cores()
        n = max(1, min(workers or cores, len(chains)))
        threads = max(1, cores // n)
        ctx_w = _replace(ctx, threads=threads)
        # spawn: a forked child of a process whose OpenMP runtime has started can hang
        pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                      initializer=_init_worker, initargs=(ctx_w,))
        results.executor = f"processes ({n} x {threads} threads)"
        submit = lambda seg, carry: pool.submit(_worker_chain, seg, carry)  # noqa: E731
    else:
        pool = executor
        results.executor = type(executor).__name__
        submit = lambda seg, carry: pool.submit(run_chain, ctx, seg, carry)  # noqa: E731
    futures: dict = {}
    try:
        # each chain's first segment now; its next one when the previous comes back (with the carry)
        for ch in chains:
            futures[submit(ch[:SEGMENT], None)] = (ch, SEGMENT)
        while futures:
            finished, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                ch, k = futures.pop(fut)
                try:
                    pts, carry = fut.result()
                except cf.CancelledError:
                    continue
                except Exception as exc:  # a killed worker (BrokenProcessPool), a lost Dask worker, ...
                    results.interrupted = f"a worker was lost ({type(exc).__name__}: {exc})"
                    continue
                add(pts)
                if k < len(ch):
                    try:
                        futures[submit(ch[k: k + SEGMENT], carry)] = (ch, k + SEGMENT)
                    except Exception as exc:  # the pool broke meanwhile
                        results.interrupted = f"a worker was lost ({type(exc).__name__}: {exc})"
    except KeyboardInterrupt:
        results.interrupted = "interrupted"
        for f in futures:
            f.cancel()
        if own_pool:
            _terminate(pool)
            pool.shutdown(wait=False, cancel_futures=True)
            own_pool = False  # shut already
        results.elapsed_s = time.perf_counter() - t0
        raise _Interrupted(results) from None
    finally:
        if own_pool:
            pool.shutdown(wait=True, cancel_futures=True)
    results.elapsed_s = time.perf_counter() - t0
    return results


def _terminate(pool: cf.Executor) -> None:
    """Stop the pool's worker processes now (after Ctrl-C; they would finish their chains otherwise)."""
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        try:
            proc.terminate()
        except Exception:  # pragma: no cover - already gone
            pass


class _Interrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep, carrying the points finished (:class:`SweepResults`)."""

    def __init__(self, results: SweepResults):
        super().__init__("sweep interrupted")
        self.results = results


SweepInterrupted = _Interrupted


def _replace(ctx: _Context, **changes) -> _Context:
    import dataclasses

    return dataclasses.replace(ctx, **changes)


# ----------------------------------------------------------------------------------------------- dataset


def _attrs(sig: S.Signal, **extra) -> dict:
    return {"units": sig.unit, "description": sig.description, "long_name": sig.name, **extra}


def to_dataset(results: SweepResults):
    """The :class:`xarray.Dataset` of a sweep's ``results`` (:class:`SweepResults`): dimensions the axes (SI keys), coordinates their values;
    per point the trim variables (rad), the residuals (SI), the averaged outputs (SI), ``status``,
    ``converged``, ``message``, ``start``, ``iterations``, ``simulations``, ``rhs_evaluations``,
    ``residual_norm`` and ``elapsed_s``. Points not run have ``status = "missing"`` and NaN values.
    Every variable has ``units`` and ``description`` attributes; the Dataset's attributes describe the
    sweep (aircraft, base condition, settings, solver options, continuation, as JSON text where nested).
    """
    import json

    import xarray as xr

    ctx = results.ctx
    p = ctx.plan
    shape = p.shape
    dims = tuple(a.key for a in p.axes)
    coords = {a.key: (a.key, np.array(a.values), _attrs(a.signal)) for a in p.axes}
    n = p.size
    variables = ctx.variable_signals
    residuals = residual_signals(ctx)
    drives = {a.variable: a.drives for a in ctx.trim_axes}

    def column(get, dtype=float, fill=math.nan):
        arr = np.full(n, fill, dtype=dtype)
        for i, pt in results.points.items():
            arr[i] = get(pt)
        return arr.reshape(shape)

    data = {}
    for j, sig in enumerate(variables):
        data[sig.key] = (dims, column(lambda pt, j=j: pt.x[j]),
                         _attrs(sig, role="trim variable", drives=drives[sig.name]))
    for j, sig in enumerate(residuals):
        data[sig.key] = (dims, column(lambda pt, j=j: pt.fun[j]), _attrs(sig, role="residual"))
    for j, sig in enumerate(results.out_signals):
        data[sig.key] = (dims, column(lambda pt, j=j: pt.outputs[j]), _attrs(sig, role="output"))
    f = {s.name: s for s in S.SWEEP_POINT}
    data["status"] = (dims, column(lambda pt: pt.status, object, MISSING), _attrs(f["status"]))
    data["converged"] = (dims, column(lambda pt: int(pt.converged), np.int8, 0), _attrs(f["converged"]))
    data["message"] = (dims, column(lambda pt: pt.message, object, "not run"), _attrs(f["message"]))
    data["start"] = (dims, column(lambda pt: pt.start, object, ""), _attrs(f["start"]))
    for name, get in (("iterations", lambda pt: pt.iterations), ("simulations", lambda pt: pt.simulations),
                      ("rhs_evaluations", lambda pt: pt.rhs_evaluations)):
        data[name] = (dims, column(get, np.int32, -1), _attrs(f[name], missing_value_note="-1: not run"))
    data["residual_norm"] = (dims, column(lambda pt: pt.residual_norm), _attrs(f["residual_norm"]))
    data["elapsed_s"] = (dims, column(lambda pt: pt.elapsed_s), _attrs(f["elapsed"]))
    ac = ctx.aircraft
    attrs = {
        "title": f"rotortrim sweep of {ac.name}",
        "rotortrim_version": __version__,
        "aircraft": ac.name,
        "aircraft_source": str(ac.source),
        "aircraft_mass_kg": float(ac.mass.mass_kg),
        "aircraft_cg_m": json.dumps(list(ac.mass.cg_m)),
        "axes": json.dumps([a.name for a in p.axes]),
        "trim_variables": json.dumps([s.key for s in variables]),
        "trim_residuals": json.dumps([s.key for s in residuals]),
        "autorotation": str(ctx.autorotation or ""),
        "continuation_axis": p.axes[0].key,
        "chains": int(len(p.chains)),
        "condition": json.dumps(ctx.condition.to_dict()),
        "trim_settings": json.dumps(ctx.settings.to_dict()),
        "solver": json.dumps({k: v for k, v in ctx.solver.items()}),
        "epsilon": float(ctx.solver["epsilon"]),
        "continuation": json.dumps({"enabled": ctx.continuation, "carry_jacobian": ctx.carry_jacobian,
                                    "predictor": ctx.predictor, "retry_from_zero": ctx.retry_from_zero}),
        "executor": results.executor,
        "elapsed_s": float(results.elapsed_s),
        "points": int(n),
        "points_finished": int(len(results.points)),
        "points_converged": int(sum(pt.converged for pt in results.points.values())),
        "interrupted": results.interrupted or "",
        "Conventions": "units and descriptions per variable (rotortrim.signals); SI, angles in rad",
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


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


def points_from_dataset(ds, ctx: _Context) -> dict[int, PointResult]:
    """The finished points (status in :data:`DONE_STATUSES`) of a sweep Dataset that matches ``ctx``, as
    :class:`PointResult` s (for a resume)."""
    p = ctx.plan
    out_signals = output_signals(ctx.aircraft, ctx.settings, ctx.trim_residuals)
    status = np.asarray(ds["status"].values).reshape(-1)
    got = {}

    def col(name):
        return np.asarray(ds[name].values, dtype=float).reshape(-1) if name in ds else np.full(p.size, math.nan)

    X = np.column_stack([col(s.key) for s in ctx.variable_signals])
    F = np.column_stack([col(s.key) for s in residual_signals(ctx)])
    Y = np.column_stack([col(s.key) for s in out_signals])
    ints = {k: np.asarray(ds[k].values).reshape(-1) for k in ("iterations", "simulations", "rhs_evaluations")}
    msg = np.asarray(ds["message"].values).reshape(-1)
    start = np.asarray(ds["start"].values).reshape(-1)
    norm = col("residual_norm")
    el = col("elapsed_s")
    for i in range(p.size):
        st = str(status[i])
        if st not in DONE_STATUSES:
            continue
        got[i] = PointResult(index=i, x=X[i].copy(), fun=F[i].copy(), outputs=Y[i].copy(), status=st,
                             message=str(msg[i]), start=str(start[i]), iterations=int(ints["iterations"][i]),
                             simulations=int(ints["simulations"][i]),
                             rhs_evaluations=int(ints["rhs_evaluations"][i]), residual_norm=float(norm[i]),
                             elapsed_s=float(el[i]))
    return got


# ----------------------------------------------------------------------------------------------- front door


def make_context(
    aircraft: Aircraft | str | os.PathLike = "bell206",
    axes: Mapping[str, Any] | Sequence[SweepAxis] = (),
    *,
    condition: FlightCondition | Mapping | None = None,
    continuation: bool = True,
    carry_jacobian: bool = True,
    predictor: str = "secant",
    retry_from_zero: bool = True,
    chain_length: int | None = None,
    settings: TrimSettings | None = None,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
    trim_axes: Sequence[TrimAxis] | None = None,
    trim_residuals: Sequence[str] | None = None,
    autorotation: bool | str = False,
    **options,
) -> _Context:
    """The definition of a sweep (see :func:`sweep` for the parameters), checked before any work."""
    ac = resolve_aircraft(aircraft)
    t_axes, t_res, initial, autorotation = _trim_set(ac, trim_axes, trim_residuals, autorotation)
    if autorotation:
        ac = autorotating(ac)
    if isinstance(axes, Mapping):
        axes = [axis(k, v) for k, v in axes.items()]
    axes = [a if isinstance(a, SweepAxis) else axis(*a) for a in axes]
    pl = plan(axes, chain_length)
    cond = resolve_condition(condition, {})
    if settings is not None and not isinstance(settings, TrimSettings):
        raise TypeError(f"settings = {settings!r}: expected a TrimSettings")
    settings = settings or TrimSettings()
    if predictor not in ("secant", "previous"):
        raise ValueError(f"predictor = {predictor!r}: allowed: secant, previous")
    for name, flag in (("continuation", continuation), ("carry_jacobian", carry_jacobian),
                       ("retry_from_zero", retry_from_zero)):
        if not isinstance(flag, bool | np.bool_):
            raise TypeError(f"{name} = {flag!r}: must be True or False")
    solver = {**SOLVER_DEFAULTS, "epsilon": epsilon, "max_iterations": max_iterations, **options}
    for bad in ("initial_state", "initial_jacobian", "callback"):
        if bad in solver:
            raise TypeError(f"{bad}: set per point by the sweep, not allowed as an option")
    ctx = _Context(aircraft=ac, condition=cond, settings=settings, plan=pl, solver=solver,
                   continuation=bool(continuation), carry_jacobian=bool(carry_jacobian), predictor=predictor,
                   retry_from_zero=bool(retry_from_zero), trim_axes=t_axes, trim_residuals=t_res,
                   autorotation=autorotation, initial=initial)
    driven = {a.target: a.variable for a in t_axes if a.drives == "condition"}
    for a in pl.axes:
        if a.kind == "condition" and a.key in driven:
            hint = (" (autorotation with the descent given: autorotation='rotor_speed' solves the rotor speed)"
                    if autorotation == "descent" else "")
            raise ValueError(f"sweep axis {a.name}: the trim variable {driven[a.key]!r} solves {a.key} at every "
                             f"point; drop the axis{hint}")
    # the trim set is valid for this aircraft (names of its outputs, a free rotor for a rotor-speed axis)
    try:
        probe = RotorcraftTrim(ac, cond, settings=settings, axes=t_axes, residuals=t_res)
    except ValueError as exc:
        raise ValueError(f"trim set: {exc}") from None
    ctx = _replace(ctx, residual_sigs=probe.residual_signals)
    # every point's condition and aircraft is valid, checked here before any trim
    for a in pl.axes:
        for v in a.values:
            if a.kind == "condition":
                try:
                    cond.replace(**{a.key: v})
                except ValueError as exc:
                    raise ValueError(f"sweep axis {a.name}: {exc}") from None
            else:
                base = ac.mass
                try:
                    with_overrides(ac, mass_kg=v if a.name == "mass" else None,
                                   cg_m=[v, *base.cg_m[1:]] if a.name == "cg_x" else None)
                except Exception as exc:
                    raise ValueError(f"sweep axis {a.name} = {v:g}: {exc}") from None
    # an unknown solver option fails here; types and ranges are checked by the solver at the first point
    import inspect

    known = set(inspect.signature(solve).parameters) - {"problem", "x0"}
    unknown = sorted(set(solver) - known)
    if unknown:
        raise TypeError(f"unknown solver option(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known))}")
    return ctx


def _trim_set(ac: Aircraft, axes, residuals, autorotation):
    """(axes, residuals, zero-start guess, autorotation form) of a sweep of ``ac``: the given ``axes`` and
    ``residuals``, else the aircraft's declared ``[trim]`` set, with autorotation's seventh variable and
    residual (as :func:`rotortrim.problems.rotorcraft.trim` adds them)."""
    if not (isinstance(autorotation, bool | np.bool_) or autorotation in AUTOROTATION_FORMS):
        raise TypeError(f"autorotation = {autorotation!r}: must be True, False or one of "
                        f"{', '.join(repr(f) for f in AUTOROTATION_FORMS)} (what the seventh variable is)")
    if (axes is None) != (residuals is None):
        raise TypeError("trim_axes and trim_residuals: give both or neither")
    if axes is None:
        axes, residuals = declared_axes(ac)
    elif autorotation:
        raise TypeError("autorotation sets the trim axes and residuals: leave trim_axes and trim_residuals out")
    axes = tuple(axes)
    for a in axes:
        if not isinstance(a, TrimAxis):
            raise TypeError(f"trim_axes: {a!r} is not a TrimAxis")
    residuals = tuple(str(r) for r in residuals)
    if not autorotation:
        return axes, residuals, (), False
    form = "rotor_speed" if autorotation == "rotor_speed" else "descent"
    seventh = (AUTOROTATION_ROTOR_SPEED_AXES if form == "rotor_speed" else AUTOROTATION_AXES)[-1]
    guess = tuple((k, float(v)) for k, v in AUTOROTATION_GUESS.items() if not (form == "rotor_speed" and k == "climb"))
    return (*axes, seventh), (*residuals, AUTOROTATION_RESIDUALS[-1]), guess, form


def sweep(
    aircraft: Aircraft | str | os.PathLike = "bell206",
    axes: Mapping[str, Any] | Sequence[SweepAxis] | None = None,
    *,
    condition: FlightCondition | Mapping | None = None,
    continuation: bool = True,
    carry_jacobian: bool = True,
    predictor: str = "secant",
    retry_from_zero: bool = True,
    chain_length: int | None = None,
    executor: str | cf.Executor = "serial",
    workers: int | None = None,
    settings: TrimSettings | None = None,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
    progress: Callable[[int, int, PointResult | None], Any] | None = None,
    resume=None,
    trim_axes: Sequence[TrimAxis] | None = None,
    trim_residuals: Sequence[str] | None = None,
    autorotation: bool | str = False,
    **axes_or_options,
):
    """Trim the Cartesian product of ``axes``; returns an :class:`xarray.Dataset` (:func:`to_dataset`).

    ``rotortrim.sweep("bell206", speed=range(0, 61))`` or ``sweep(axes={"speed": "0:60:1", "altitude":
    [0, 1000, 2000]})``: the first axis is the continuation axis.

    Parameters
    ----------
    aircraft : Aircraft, str or path
        An :class:`Aircraft`, a built-in name or a ``.toml`` definition.
    axes : dict or sequence of SweepAxis, optional
        ``{axis: values}`` with an axis of :data:`AXES` (``speed`` [m/s], ``lateral_speed`` [m/s], ``climb``
        [m/s], ``sideslip`` [deg], ``altitude`` [m], ``mass`` [kg], ``cg_x`` [m]; or their SI keys) and
        values in SI or a text of :func:`parse_values` (``"0:120:10kt"``). Axes may also be keywords
        (``speed=[0, 10, 20]``); the order given is the order of the dimensions.
    condition : FlightCondition or dict, optional
        The fixed part of the flight condition (default hover at sea level).
    continuation : bool, optional
        Each point of a chain starts from its solved neighbour (default); False: from a zero guess.
    carry_jacobian : bool, optional
        With continuation, start from the neighbour's Jacobian too (default True).
    predictor : {"secant", "previous"}, optional
        With continuation, the starting variables: extrapolated through the last two solved points
        (default) or the last one's.
    retry_from_zero : bool, optional
        Repeat a continued trim that failed from a zero guess (default True).
    chain_length : int, optional
        Split the chains into pieces of at most this many points (more parallel work, more zero starts).
    executor : "serial", "processes" or concurrent.futures.Executor, optional
        What runs the chains (default ``"serial"``; see :func:`run_sweep`). The results do not depend on it.
    workers : int, optional
        Processes of ``"processes"`` (default the local cores).
    settings : TrimSettings, optional
        Hold-mode run lengths and integrator.
    epsilon : float, optional
        Convergence threshold on the residual norm (mixed m/s^2 and rad/s^2). Default 1e-3.
    max_iterations : int, optional
        Most Newton iterations per point. Default 20.
    progress : callable, optional
        ``progress(done, total, point)`` after each point.
    resume : xarray.Dataset or path, optional
        An earlier result of this same sweep (same aircraft, axes and trim set): its finished points are
        kept, only the others are run.
    trim_axes, trim_residuals : optional
        Every point's trim variables (:class:`~rotortrim.problems.rotorcraft.TrimAxis`) and residuals (names
        of averaged outputs), as many of each; default the aircraft's ``[trim]`` set
        (:func:`~rotortrim.problems.rotorcraft.declared_axes`: the paper's six for most).
    autorotation : bool or str, optional
        Trim every point in autorotation as ``trim(autorotation=...)`` does: engine off, ``omega_dot`` the
        seventh residual; ``True`` (``"descent"``): the descent rate (``climb_m_s``, m/s) the seventh
        variable, carried along the chains like the others (no ``climb`` axis then); ``"rotor_speed"``: the
        rotor speed (``rotor_speed_rad_s``) solved at the descent of each point (a ``climb`` axis).
    **axes_or_options
        Axes by name (``speed=...``) and solver options of :func:`rotortrim.solver.solve`.

    Returns
    -------
    xarray.Dataset
        Interrupted by Ctrl-C: raises ``KeyboardInterrupt`` whose ``results`` hold the finished points
        (``to_dataset(exc.results)``).
    """
    given = dict(axes or {}) if isinstance(axes, Mapping) or axes is None else None
    kw_axes = {k: axes_or_options.pop(k) for k in list(axes_or_options)
               if k in AXES or k in {s.key for _, s in AXES.values()}}
    if given is None:
        if kw_axes:
            raise TypeError("give the axes either as a sequence of SweepAxis or as a dict/keywords, not both")
        assert axes is not None  # given is None only for a sequence of axes
        axes_arg = axes
    else:
        axes_arg = {**given, **kw_axes}
    ctx = make_context(aircraft, axes_arg, condition=condition, continuation=continuation,
                       carry_jacobian=carry_jacobian, predictor=predictor, retry_from_zero=retry_from_zero,
                       chain_length=chain_length, settings=settings, epsilon=epsilon,
                       max_iterations=max_iterations, trim_axes=trim_axes, trim_residuals=trim_residuals,
                       autorotation=autorotation, **axes_or_options)
    skip = None
    if resume is not None:
        from rotortrim.problems.sweep_files import check_resume, read_results

        ds_old = read_results(resume) if isinstance(resume, str | os.PathLike) else resume
        check_resume(ds_old, ctx, source=str(resume) if isinstance(resume, str | os.PathLike) else "resume")
        skip = points_from_dataset(ds_old, ctx)
    res = run_sweep(ctx, executor, workers=workers, skip=skip, progress=progress)
    return to_dataset(res)
