"""Sweeps of the built-in model: every point a :class:`~rotortrim.problems.rotorcraft.RotorcraftTrim` of the
sweep's aircraft (its mass and centre of gravity may be axes) at the point's flight condition, trimmed by
the one engine (:mod:`rotortrim.sweeps.engine`: chains, continuation, executors, resume, Dataset).

Every point trims the aircraft's own trim set: the variables and residuals its definition declares
(:func:`~rotortrim.problems.axes.declared_axes`; the paper's six for most), or the ``trim_axes`` and
``trim_residuals`` given, or, with ``autorotation``, those plus autorotation's seventh (the descent rate, or
the rotor speed at a given descent), resolved once by :func:`~rotortrim.problems.axes.resolve_trim_set`
as :func:`~rotortrim.problems.front.trim` resolves them; the seventh variable is continued along the
chain like the others. A "zero guess" is the single trim's own start (zero; a rotor speed at its
reference; autorotation's documented guess), so that a point trimmed from it is the single trim bit for bit.
Along a chain each point continues from its neighbour's variables, its settled rotor state (the solver's
``initial_state``: flap and inflow near where they settle, :class:`~rotortrim.problems.rotorcraft.SettledState`)
and its Jacobian (the solver's ``initial_jacobian``).
"""

from __future__ import annotations

import concurrent.futures as cf
import functools
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from rotortrim import signals as S
from rotortrim._version import __version__
from rotortrim.aircraft.definition import Aircraft
from rotortrim.aircraft.keys import key_limit, resolve_key, with_keys
from rotortrim.aircraft.loader import with_overrides
from rotortrim.aircraft.toml_format import TRIM_CONDITIONS as TRIM_CONDITION_AXES
from rotortrim.problems.axes import DEFAULT_AXES, DEFAULT_RESIDUALS, TrimAxis, resolve_trim_set
from rotortrim.problems.front import initial_vector, resolve_aircraft, resolve_condition, solve_predicted
from rotortrim.problems.predictor import PREDICTIONS, predict
from rotortrim.problems.result import RotorcraftTrimResult
from rotortrim.problems.rotorcraft import SOLVER_DEFAULTS, RotorcraftTrim, SettledState, TrimSettings
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator
from rotortrim.solver import solve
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
from rotortrim.sweeps.plan import AXES, SAMPLE, SweepAxis, SweepPlan, axis, plan
from rotortrim.sweeps.population import Distribution, Samples, draw

__all__ = ["RotorcraftSweep", "define", "output_signals", "sweep"]


def output_signals(aircraft: Aircraft, settings: TrimSettings | None = None,
                   residuals: Sequence[str] = DEFAULT_RESIDUALS) -> tuple[S.Signal, ...]:
    """The averaged outputs a sweep reports for ``aircraft`` with trim ``settings`` when ``residuals`` (names
    of averaged outputs) are its residuals: every output that is not a residual, then the power accounting
    (rotors, drive losses, engines), in SI."""
    problem = RotorcraftTrim(aircraft, FlightCondition(), settings=settings)
    residual = set(residuals)
    return (*(s for s in problem.simulator.output_signals if s.name not in residual), *S.POWER_ACCOUNTING)


@functools.lru_cache(maxsize=32)
def _axis_signals(axes: tuple[TrimAxis, ...]) -> tuple[S.Signal, ...]:
    """The signals of the trim axes ``axes`` (made once per axes: a sweep asks twice a point)."""
    return tuple(a.signal for a in axes)


@dataclass(frozen=True)
class RotorcraftSweep(SweepDefinition):
    """A sweep of the built-in model (picklable: definitions, numbers and names); made by :func:`define`.

    ``condition`` is the base flight condition (SI), ``solver`` the options of every point's
    :func:`rotortrim.solver.solve` (``epsilon`` on the residual norm, mixed m/s^2 and rad/s^2); the other
    fields as :class:`~rotortrim.sweeps.engine.SweepDefinition`'s."""

    aircraft: Aircraft
    condition: FlightCondition
    settings: TrimSettings
    plan: SweepPlan
    solver: dict
    continuation: bool = True
    carry_jacobian: bool = True
    predictor: str = "secant"
    retry_from_zero: bool = True
    branch_check: bool = True
    threads: int | None = None
    #: the trim set of every point: its variables (what they drive) and residuals (names of averaged outputs)
    trim_axes: tuple[TrimAxis, ...] = DEFAULT_AXES
    trim_residuals: tuple[str, ...] = DEFAULT_RESIDUALS
    #: ``trim(autorotation=...)``'s form (False, ``"descent"`` or ``"rotor_speed"``); the aircraft is then
    #: already the engine-off one (:func:`~rotortrim.problems.axes.autorotating`)
    autorotation: bool | str = False
    #: a zero start's guess ``((variable, display value), ...)`` (autorotation: its documented guess)
    initial: tuple[tuple[str, float], ...] = ()
    #: the residuals' and outputs' signals (set by :func:`define` from the aircraft's outputs)
    residual_sigs: tuple[S.Signal, ...] = ()
    output_sigs: tuple[S.Signal, ...] = ()
    #: a population's sample table (the plan's ``sample`` axis indexes its rows; :mod:`rotortrim.sweeps.population`)
    samples: Samples | None = None
    #: every converged point linearised: its largest real eigenvalue an output (``max_real_eigenvalue_1_s``)
    stability: bool = False

    @property
    def variable_signals(self) -> tuple[S.Signal, ...]:
        """The trim variables' signals (name, unit, description), in the order of ``x``."""
        return _axis_signals(tuple(self.trim_axes))

    @property
    def residual_signals(self) -> tuple[S.Signal, ...]:
        """The residuals' signals (from the aircraft's outputs), in the order of ``fun``."""
        if self.residual_sigs:
            return self.residual_sigs
        out = _signals_of(self.aircraft, self.settings)
        return tuple(S.find(out, n) for n in self.trim_residuals)

    @property
    def output_signals(self) -> tuple[S.Signal, ...]:
        """The averaged outputs reported per point (:func:`output_signals`)."""
        return self.output_sigs or output_signals(self.aircraft, self.settings, self.trim_residuals)

    def drives(self, name: str) -> str:
        return {a.variable: a.drives for a in self.trim_axes}[name]

    def runner(self) -> _Runner:
        """A runner with one packed aircraft and simulator per (mass, centre of gravity)."""
        return _Runner(self)

    def attrs(self, results: SweepResults) -> dict:
        ac, p = self.aircraft, self.plan
        return {
            "title": f"rotortrim sweep of {ac.name}",
            "rotortrim_version": __version__,
            "aircraft": ac.name,
            "aircraft_source": str(ac.source),
            "aircraft_mass_kg": float(ac.mass.mass_kg),
            "aircraft_cg_m": json.dumps(list(ac.mass.cg_m)),
            "aircraft_sha256": definition_hash(ac),
            "axes": json.dumps([a.name for a in p.axes]),
            "trim_variables": json.dumps([s.key for s in self.variable_signals]),
            "trim_residuals": json.dumps([s.key for s in self.residual_signals]),
            "autorotation": str(self.autorotation or ""),
            "continuation_axis": p.axes[0].key,
            "chains": int(len(p.chains)),
            "condition": json.dumps(self.condition.to_dict()),
            "trim_settings": json.dumps(self.settings.to_dict()),
            "solver": json.dumps({k: v for k, v in self.solver.items()}),
            "epsilon": float(self.solver["epsilon"]),
            "continuation": self.attrs_continuation(),
            "samples": "" if self.samples is None else self.samples.to_json(),
            "stability": int(self.stability),
            **run_attrs(results),
            "Conventions": "units and descriptions per variable (rotortrim.signals); SI, angles in rad",
        }

    def resume_problems(self, ds) -> list[str]:
        """What differs between the results Dataset ``ds`` and this sweep: the same aircraft (name, mass,
        centre of gravity), axes and values, trim variables and residuals,
        base condition and trim settings."""
        a = ds.attrs
        ac = self.aircraft
        problems = []
        if a.get("aircraft") != ac.name:
            problems.append(f"aircraft {a.get('aircraft')!r} (this sweep: {ac.name!r})")
        elif float(a.get("aircraft_mass_kg", np.nan)) != float(ac.mass.mass_kg) or \
                json.loads(a.get("aircraft_cg_m", "null")) != list(ac.mass.cg_m):
            problems.append("another mass or centre of gravity of the aircraft")
        problems += axes_problems(ds, self.plan)
        # files written before sweeps took the aircraft's trim set have the paper's six
        paper = ["collective_rad", "lateral_cyclic_rad", "longitudinal_cyclic_rad", "pedal_rad", "pitch_rad",
                 "roll_rad"]
        had = json.loads(a.get("trim_variables") or json.dumps(paper))
        want = [s.key for s in self.variable_signals]
        if had != want:
            problems.append(f"trim variables {', '.join(had)} (this sweep: {', '.join(want)})")
        else:
            had_r = json.loads(a.get("trim_residuals") or "null")
            want_r = [s.key for s in self.residual_signals]
            if had_r is not None and had_r != want_r:
                problems.append(f"trim residuals {', '.join(had_r)} (this sweep: {', '.join(want_r)})")
        mine = definition_hash(ac)
        if a.get("aircraft_sha256") and mine and a["aircraft_sha256"] != mine:
            problems.append("another definition of the aircraft (its TOML differs: an edited file)")
        if a.get("condition") and json.loads(a["condition"]) != self.condition.to_dict():
            problems.append("another base flight condition")
        if a.get("trim_settings") and json.loads(a["trim_settings"]) != self.settings.to_dict():
            problems.append("other trim settings")
        mine_s = "" if self.samples is None else self.samples.to_json()
        if str(a.get("samples") or "") != mine_s:
            problems.append("another sample table (other keys, distributions, design, seed or values)")
        if int(a.get("stability") or 0) != int(self.stability):
            problems.append(f"stability {'on' if a.get('stability') else 'off'} (this sweep: "
                            f"{'on' if self.stability else 'off'})")
        problems += _json_problems(a, "solver", json.loads(json.dumps(self.solver)), "solver options")
        problems += _json_problems(a, "continuation", json.loads(self.attrs_continuation()), "continuation")
        return problems

    def attrs_continuation(self) -> str:
        """The ``continuation`` attribute: the continuation mode as JSON text."""
        return json.dumps({"enabled": self.continuation, "carry_jacobian": self.carry_jacobian,
                           "predictor": self.predictor, "retry_from_zero": self.retry_from_zero,
                           "branch_check": self.branch_check})


def definition_hash(aircraft: Aircraft) -> str:
    """SHA-256 of the aircraft's definition as its TOML writes it (what a resume compares: an edited file
    with the same name, mass and centre of gravity is another aircraft)."""
    import hashlib

    from rotortrim.aircraft import aircraft_to_toml

    try:
        text = aircraft_to_toml(aircraft)
    except Exception:  # pragma: no cover - a definition the writer cannot write: no hash, nothing compared
        return ""
    return hashlib.sha256(text.encode()).hexdigest()


def _json_problems(attrs: Mapping, key: str, want: Any, what: str) -> list[str]:
    """``[what differs]`` between the JSON attribute ``key`` of a results file and ``want`` (none when the
    file has no such attribute: written before it was recorded)."""
    if not attrs.get(key):
        return []
    had = json.loads(attrs[key])
    if had == want:
        return []
    if isinstance(had, dict) and isinstance(want, dict):
        diff = sorted(k for k in set(had) | set(want) if had.get(k) != want.get(k))
        return [f"other {what} ({', '.join(f'{k} {had.get(k)!r} against {want.get(k)!r}' for k in diff)})"]
    return [f"other {what}"]


def _signals_of(aircraft: Aircraft, settings: TrimSettings | None) -> tuple[S.Signal, ...]:
    s = settings or TrimSettings()
    return Simulator(aircraft, method=s.integrator, steps_per_rev=s.steps_per_rev).output_signals


#: The arclength walk's corrector converges to this fraction of the sweep's epsilon.
ARC_EPSILON_FRACTION = 0.1


class _Runner(PointRunner):
    """Trims points of a :class:`RotorcraftSweep` in one process: one packed aircraft and simulator per
    (mass, cg)."""

    def __init__(self, ctx: RotorcraftSweep):
        self.ctx = ctx
        self._aircraft: dict[tuple, tuple[Aircraft, Simulator]] = {}
        self.out_signals = ctx.output_signals
        self._out_keys = tuple((sig.display_key, sig.display_factor) for sig in self.out_signals)

    def aircraft_for(self, values: Mapping[str, float]) -> tuple[Aircraft, Simulator]:
        mass = values.get("mass")
        cg_x = values.get("cg_x")
        keys = definition_values(self.ctx, values)
        key = (mass, cg_x, tuple(keys.items()))
        if key not in self._aircraft:
            base = with_keys(self.ctx.aircraft, keys)
            cg = None if cg_x is None else [cg_x, *base.mass.cg_m[1:]]
            ac = with_overrides(base, mass_kg=mass, cg_m=cg)
            s = self.ctx.settings
            self._aircraft[key] = (ac, Simulator(ac, method=s.integrator, steps_per_rev=s.steps_per_rev))
        return self._aircraft[key]

    def condition_for(self, values: Mapping[str, float]) -> FlightCondition:
        fields = {AXES[n][1].key: v for n, v in values.items() if n in AXES and AXES[n][0] == "condition"}
        return self.ctx.condition.replace(**fields) if fields else self.ctx.condition

    def trim(self, values, x0, state, jac) -> RotorcraftTrimResult:
        ac, sim = self.aircraft_for(values)
        ctx = self.ctx
        problem = RotorcraftTrim(ac, self.condition_for(values), settings=ctx.settings, simulator=sim,
                                 axes=ctx.trim_axes, residuals=ctx.trim_residuals)
        carried = {}
        if state is not None:
            carried["initial_state"] = state
        if jac is not None:
            carried["initial_jacobian"] = jac
        if x0 is None:  # trim()'s own start: zero, a rotor speed at its reference, autorotation's guess
            x0 = initial_vector(problem.axes, dict(ctx.initial) or None, sim.packed.omega_ref_rad_s)
        # the quasi-steady prediction from the guess (the continued one: the twin stays on the neighbour's
        # branch), the neighbour's state and Jacobian where there is none
        res, prediction, problem = solve_predicted(problem, x0, dict(ctx.solver), carried)
        return RotorcraftTrimResult(result=res, problem=problem, prediction=prediction)

    def same_branch(self, values, result: RotorcraftTrimResult, same: np.ndarray) -> tuple[bool | None, int]:
        """The quasi-steady twin's answer (:mod:`rotortrim.problems.predictor`): the continued trim started from
        its twin's trim from the continued guess (``result.prediction``); where the twin's trim from the zero
        guess is the same (closer than ``same`` in every variable, in its units), the zero guess leads to the
        branch the continued trim is on, and the engine need not trim from it. (None, cost) where the point had
        no converged prediction or the twin does not converge from zero: the engine then trims from zero."""
        mine = result.prediction
        if mine is None or not mine.converged:
            return None, 0
        ac, sim = self.aircraft_for(values)
        ctx = self.ctx
        problem = RotorcraftTrim(ac, self.condition_for(values), settings=ctx.settings, simulator=sim,
                                 axes=ctx.trim_axes, residuals=ctx.trim_residuals)
        x0 = initial_vector(problem.axes, dict(ctx.initial) or None, sim.packed.omega_ref_rad_s)
        try:
            zero = predict(problem, x0, float(ctx.solver["epsilon"]))
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):  # cannot tell: the engine trims from zero
            return None, 0
        if not zero.converged:
            return None, zero.rhs_evaluations
        return bool(np.all(np.abs(zero.x - mine.x) <= same)), zero.rhs_evaluations

    def settled(self, result: RotorcraftTrimResult) -> SettledState | None:
        st = result.result.state
        return st if isinstance(st, SettledState) else None

    def warm_state(self, x0: np.ndarray, state: np.ndarray, sensitivity: Any) -> SettledState:
        return SettledState(x=x0, state=state, sensitivity=sensitivity)

    @property
    def variable_signals(self) -> tuple[S.Signal, ...]:
        """The trim variables, in the order of ``x``."""
        return tuple(a.signal for a in self.ctx.trim_axes)

    def trace_fold(self, values, axis: str, done):
        """The branch walked by arclength in (variables, ``axis``) past ``done`` towards ``values``
        (:func:`rotortrim.sweeps.arclength.trace_fold`); None for an axis that is not a flight-condition
        quantity the trim can free (mass, centre of gravity) or one the trim already solves."""
        from rotortrim.sweeps.arclength import ArclengthProblem, trace_fold

        if axis not in AXES:  # a definition key or the sample index: nothing the trim can free
            return None
        kind, sig = AXES[axis]
        names = [a.variable for a in self.ctx.trim_axes]
        if kind != "condition" or axis not in TRIM_CONDITION_AXES or axis in names:
            return None
        ac, sim = self.aircraft_for(values)
        ctx = self.ctx
        free = TrimAxis(axis, "condition", sig.key, ctx.trim_axes[0].balances)
        inner = RotorcraftTrim(ac, self.condition_for(values), settings=ctx.settings, simulator=sim,
                               axes=(*ctx.trim_axes, free), residuals=ctx.trim_residuals, extra_variables=1)
        scale = np.array([v.scale for v in inner.variables], dtype=float)
        opts = dict(ctx.solver)
        opts.pop("prediction", None)  # the walk starts from its own tangent's prediction
        # a tenth of the trims' epsilon: at epsilon itself the predictor along the tangent is often "converged"
        # as it stands, and the walk would follow its tangent off the curving branch instead of the branch
        opts["epsilon"] = ARC_EPSILON_FRACTION * float(opts["epsilon"])

        def solve_augmented(z_pred, tangent, ds, state):
            z0 = z_pred - ds * tangent * scale  # the last solution the step is measured from
            problem = ArclengthProblem(inner, z0, tangent, ds)
            if state is not None:
                opts["initial_state"] = np.asarray(state.state if hasattr(state, "state") else state)
            z = np.clip(z_pred, [v.lower for v in inner.variables], [v.upper for v in inner.variables])
            return solve(problem, z, **opts)

        z1 = np.append(done[-2][1], done[-2][0])
        z2 = np.append(done[-1][1], done[-1][0])
        last = done[-1][2]
        return trace_fold(solve_augmented, z1, z2, scale, float(values[axis]),
                          None if last is None else last.state)

    def point(self, flat: int, res: RotorcraftTrimResult, start: str, elapsed: float) -> PointResult:
        o = dict(res.outputs)
        if self.ctx.stability:
            o[S.MAX_REAL_EIGENVALUE.display_key] = max_real_eigenvalue(res) if res.success else math.nan
        y = np.array([o.get(key, math.nan) / factor for key, factor in self._out_keys])
        d = res.diagnosis
        return PointResult(
            index=flat, x=res.x.copy(), fun=res.fun.copy(), outputs=y, status=res.reason, message=res.message,
            start=start, iterations=res.nit, simulations=res.nfev, rhs_evaluations=res.nrhs,
            residual_norm=res.residual_norm, elapsed_s=elapsed, limits=res.verdict.text if res.success else "",
            diagnosis="" if d is None else str(d.kind),
            revolutions=res.revolutions,
        )


def max_real_eigenvalue(res: RotorcraftTrimResult) -> float:
    """The largest real part of the eigenvalues of the linear model at the converged trim ``res``
    (:func:`rotortrim.flight.linear.linearize`) [1/s], the heading's row and column left out (psi feeds
    nothing back: its eigenvalue is zero whatever the aircraft)."""
    from rotortrim.flight.linear import linearize

    problem = res.problem
    model = linearize(problem.simulator, res.state, res.controls_rad, problem.condition)
    keep = [i for i, sig in enumerate(model.state_signals) if sig.name != "psi"]
    a = model.a[np.ix_(keep, keep)]
    return float(np.max(np.linalg.eigvals(a).real))


def definition_values(ctx: RotorcraftSweep, values: Mapping[str, float]) -> dict[str, float]:
    """The definition keys a point of ``ctx`` with axis ``values`` sets: its definition axes' values and its
    sample's row (:attr:`RotorcraftSweep.samples`), full key names, in the file's units."""
    out = {n: float(v) for n, v in values.items() if n not in AXES and n != SAMPLE}
    if SAMPLE in values and ctx.samples is not None:
        out |= ctx.samples.row(int(values[SAMPLE]))
    return out


# ----------------------------------------------------------------------------------------------- front door


def _check_points(ac: Aircraft, cond: FlightCondition, pl: SweepPlan, samples: Samples | None = None) -> None:
    """Every point's condition and aircraft (mass [kg], centre of gravity [m], definition keys, samples) is
    valid: ``ValueError`` naming the axis (or key) and value, before any trim."""
    for a in pl.axes:
        for v in a.values:
            if a.kind == SAMPLE:
                assert samples is not None  # define() makes the sample axis from the table
                row = samples.row(int(v))
                try:
                    for k, x in row.items():
                        _check_value(k, x, f"{k} =")
                    with_keys(ac, row)
                except Exception as exc:
                    raise ValueError(f"sample {int(v)} ({', '.join(f'{k} = {x:g}' for k, x in row.items())}): "
                                     f"{exc}") from None
            elif a.kind == "definition":
                _check_value(a.name, v, f"sweep axis {a.name} =")
                try:
                    with_keys(ac, {a.name: v})
                except Exception as exc:
                    raise ValueError(f"sweep axis {a.name} = {v:g}: {exc}") from None
            elif a.kind == "condition":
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


def _population_axes(ac: Aircraft, axes, samples, n_samples, seed, design,
                     chain_length) -> tuple[list[SweepAxis], Samples | None, int | None]:
    """``define``'s axes (definition keys by their full names), the sample table drawn (or given) and the
    chain length: a sample axis comes last; as the only axis every sample starts from a zero guess."""
    if isinstance(axes, Mapping):
        axes = [axis(k, v) if k in AXES or k in {s.key for _, s in AXES.values()}
                else axis(_definition_axis(ac, k), v) for k, v in axes.items()]
    axes = [a if isinstance(a, SweepAxis) else axis(*a) for a in axes]
    for a in axes:
        if a.kind == SAMPLE:
            raise ValueError("sweep axis sample: made from samples=..., not given as an axis")
        if a.kind == "definition" and resolve_key(ac, a.name) != a.name:
            raise ValueError(f"sweep axis {a.name}: give the key's full name {resolve_key(ac, a.name)}")
    if samples is None:
        if n_samples is not None:
            raise TypeError("n_samples: given without samples (the distributions of the keys)")
        return axes, None, chain_length
    if isinstance(samples, Samples):
        if n_samples is not None and n_samples != len(samples):
            raise ValueError(f"n_samples = {n_samples}: the table given has {len(samples)} samples")
        for k in samples.keys:
            if resolve_key(ac, k) != k:
                raise ValueError(f"samples: key {k}: give its full name {resolve_key(ac, k)}")
        table = samples
    else:
        if not isinstance(samples, Mapping) or not samples:
            raise TypeError(f"samples = {samples!r}: a Samples table or {{key: distribution}}")
        dists = {}
        for k, d in samples.items():
            full = resolve_key(ac, k)
            try:
                dist = d if isinstance(d, Distribution) else _parse(d)
            except ValueError as exc:
                raise ValueError(f"samples {k}: {exc}") from None
            _check_bounds(full, dist)
            dists[full] = dist
        table = draw(dists, 100 if n_samples is None else n_samples, seed=seed, design=design)
    both = sorted(set(table.keys) & {a.name for a in axes})
    if both:
        raise ValueError(f"{', '.join(both)}: both a sweep axis and sampled; give each key once")
    if not axes and chain_length is None:
        chain_length = 1
    return [*axes, SweepAxis(SAMPLE, tuple(float(i) for i in range(len(table))))], table, chain_length


def _definition_axis(ac: Aircraft, name: str) -> str:
    """The full key of the axis ``name`` that is not a condition or aircraft axis: a definition key of ``ac``,
    else ``ValueError`` naming the axes allowed and what the key may mean."""
    try:
        return resolve_key(ac, name)
    except ValueError as exc:
        raise ValueError(f"sweep axis {name!r}: unknown; allowed: {', '.join(AXES)} or a definition key ({exc})") from None


def _check_driven(pl: SweepPlan, t_axes: Sequence[TrimAxis], autorotation) -> None:
    """No condition axis sets what a trim variable solves (``ValueError`` naming both)."""
    driven = {a.target: a.variable for a in t_axes if a.drives == "condition"}
    for a in pl.axes:
        if a.kind == "condition" and a.key in driven:
            hint = (" (autorotation with the descent given: autorotation='rotor_speed' solves the rotor speed)"
                    if autorotation == "descent" else "")
            raise ValueError(f"sweep axis {a.name}: the trim variable {driven[a.key]!r} solves {a.key} at every "
                             f"point; drop the axis{hint}")


def _parse(text) -> Distribution:
    from rotortrim.sweeps.population import parse_distribution

    return parse_distribution(text)


def _check_bounds(key: str, dist: Distribution) -> None:
    """A distribution's bounds within the key's range (:data:`rotortrim.limits.DEFINITION`): ``ValueError``
    naming the key, the value and the range, before any draw."""
    for v in dist.bounds:
        if math.isfinite(v):
            _check_value(key, v, f"samples {key}: {dist.text()} reaches")


def _check_value(key: str, v: float, what: str) -> None:
    """``v`` within the definition ``key``'s range (:data:`rotortrim.limits.DEFINITION`), else ``ValueError``
    ``"{what} {v} ..., outside the key's range [lo, hi] unit (why)"``."""
    lim = key_limit(key)
    if lim is not None and (v < lim.lo or v > lim.hi or (lim.open_lo and v == lim.lo)):
        raise ValueError(f"{what} {v:g} {lim.unit}, outside the key's range {'(' if lim.open_lo else '['}"
                         f"{lim.lo:g}, {lim.hi:g}] {lim.unit} ({lim.why})")


def define(
    aircraft: Aircraft | str | os.PathLike = "bell206",
    axes: Mapping[str, Any] | Sequence[SweepAxis] = (),
    *,
    condition: FlightCondition | Mapping | None = None,
    continuation: bool = True,
    carry_jacobian: bool = True,
    predictor: str = "secant",
    retry_from_zero: bool = True,
    branch_check: bool = True,
    chain_length: int | None = None,
    settings: TrimSettings | None = None,
    epsilon: float = 1e-3,
    max_iterations: int = 20,
    trim_axes: Sequence[TrimAxis] | None = None,
    trim_residuals: Sequence[str] | None = None,
    autorotation: bool | str = False,
    samples: Samples | Mapping[str, Distribution | str] | None = None,
    n_samples: int | None = None,
    seed: int = 0,
    design: str = "random",
    stability: bool = False,
    **options,
) -> RotorcraftSweep:
    """See :func:`sweep` for the parameters (SI units): the :class:`RotorcraftSweep` of them, with every
    point's condition, aircraft and the trim set checked before any work."""
    ac = resolve_aircraft(aircraft)
    if (trim_axes is None) != (trim_residuals is None):
        raise TypeError("trim_axes and trim_residuals: give both or neither")
    try:
        ts = resolve_trim_set(ac, trim_axes, trim_residuals, autorotation)
    except TypeError as exc:  # the resolver names trim()'s keywords
        text = str(exc).replace("axes and residuals", "trim_axes and trim_residuals")
        raise TypeError(text.replace("axes: ", "trim_axes: ", 1)) from None
    ac, t_axes, t_res, initial, autorotation = ts.aircraft, ts.axes, ts.residuals, ts.guess, ts.autorotation
    axes, table, chain_length = _population_axes(ac, axes, samples, n_samples, seed, design, chain_length)
    if not isinstance(stability, bool | np.bool_):
        raise TypeError(f"stability = {stability!r}: must be True or False")
    pl = plan(axes, chain_length)
    cond = resolve_condition(condition, {})
    if settings is not None and not isinstance(settings, TrimSettings):
        raise TypeError(f"settings = {settings!r}: expected a TrimSettings")
    settings = settings or TrimSettings()
    if predictor not in ("secant", "previous"):
        raise ValueError(f"predictor = {predictor!r}: allowed: secant, previous")
    for name, flag in (("continuation", continuation), ("carry_jacobian", carry_jacobian),
                       ("retry_from_zero", retry_from_zero), ("branch_check", branch_check)):
        if not isinstance(flag, bool | np.bool_):
            raise TypeError(f"{name} = {flag!r}: must be True or False")
    epsilon, max_iterations = check_options(epsilon, max_iterations)
    solver = {**SOLVER_DEFAULTS, "epsilon": epsilon, "max_iterations": max_iterations, **options}
    for bad in ("initial_state", "initial_jacobian", "callback"):
        if bad in solver:
            raise TypeError(f"{bad}: set per point by the sweep, not allowed as an option")
    ctx = RotorcraftSweep(aircraft=ac, condition=cond, settings=settings, plan=pl, solver=solver,
                          continuation=bool(continuation), carry_jacobian=bool(carry_jacobian),
                          predictor=predictor, retry_from_zero=bool(retry_from_zero),
                          branch_check=bool(branch_check), trim_axes=t_axes,
                          trim_residuals=t_res, autorotation=autorotation, initial=initial, samples=table,
                          stability=bool(stability))
    _check_driven(pl, t_axes, autorotation)
    # the trim set is valid for this aircraft (names of its outputs, a free rotor for a rotor-speed axis)
    try:
        probe = RotorcraftTrim(ac, cond, settings=settings, axes=t_axes, residuals=t_res)
    except ValueError as exc:
        raise ValueError(f"trim set: {exc}") from None
    ctx = ctx.replace(residual_sigs=probe.residual_signals,
                      output_sigs=output_signals(ac, settings, t_res) + ((S.MAX_REAL_EIGENVALUE,) * bool(stability)))
    _check_points(ac, cond, pl, table)
    # an unknown solver option fails here; types and ranges are checked by the solver at the first point
    import inspect

    known = set(inspect.signature(solve).parameters) - {"problem", "x0"} | {"prediction"}
    unknown = sorted(set(solver) - known)
    if unknown:
        raise TypeError(f"unknown solver option(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known))}")
    if solver.get("prediction", PREDICTIONS[0]) not in PREDICTIONS:
        raise ValueError(f"prediction = {solver['prediction']!r}: unknown; allowed: {', '.join(PREDICTIONS)}")
    return ctx


def sweep(
    aircraft: Aircraft | str | os.PathLike = "bell206",
    axes: Mapping[str, Any] | Sequence[SweepAxis] | None = None,
    *,
    condition: FlightCondition | Mapping | None = None,
    continuation: bool = True,
    carry_jacobian: bool = True,
    predictor: str = "secant",
    retry_from_zero: bool = True,
    branch_check: bool = True,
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
    checkpoint: Callable[[Any], Any] | None = None,
    checkpoint_s: float = 60.0,
    samples: Samples | Mapping[str, Distribution | str] | None = None,
    n_samples: int | None = None,
    seed: int = 0,
    design: str = "random",
    stability: bool = False,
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
        [m/s], ``sideslip`` [deg], ``altitude`` [m], ``mass`` [kg], ``cg_x`` [m]; or their SI keys) or a
        numeric key of the aircraft's definition (``mass_kg``, ``fuselage.drag_area_x_m2``,
        ``rotor.main.blade.twist_deg``: :mod:`rotortrim.aircraft.keys`; values in the key's unit), and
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
    branch_check : bool, optional
        Check continued trims against trims from a zero guess (the first of each chain, after a jump, and
        every few points) and keep the zero-guess trim where the continued one left its branch (default
        True; :mod:`rotortrim.sweeps.engine`).
    chain_length : int, optional
        Split the chains into pieces of at most this many points (more parallel work, more zero starts).
    executor : "serial", "processes" or concurrent.futures.Executor, optional
        What runs the chains (default ``"serial"``; see :func:`run_sweep`). The results do not depend on it.
        ``"processes"`` starts its workers with multiprocessing's spawn: each runs the calling script's top level
        again, its imports included, so a script calls ``sweep`` under ``if __name__ == "__main__":`` and keeps
        its top-level imports to what it needs everywhere.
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
        Every point's trim variables (:class:`~rotortrim.problems.axes.TrimAxis`) and residuals (names
        of averaged outputs), as many of each; default the aircraft's ``[trim]`` set
        (:func:`~rotortrim.problems.axes.declared_axes`: the paper's six for most).
    autorotation : bool or str, optional
        Trim every point in autorotation as ``trim(autorotation=...)`` does: engine off, ``omega_dot`` the
        seventh residual; ``True`` (``"descent"``): the descent rate (``climb_m_s``, m/s) the seventh
        variable, carried along the chains like the others (no ``climb`` axis then); ``"rotor_speed"``: the
        rotor speed (``rotor_speed_rad_s``) solved at the descent of each point (a ``climb`` axis).
    checkpoint : callable, optional
        ``checkpoint(dataset)`` with the points finished so far, at most every ``checkpoint_s`` seconds [s]
        while points remain (the command line writes its ``--out`` file with it), the finished points alone
        (``to_dataset``'s ``"points"`` layout; ``rotortrim.sweeps.files.grid_dataset`` gives the grid).
    checkpoint_s : float, optional
        Seconds between checkpoints. Default 60.
    samples : dict or Samples, optional
        A population (:mod:`rotortrim.sweeps.population`): ``{definition key: distribution}`` (``"mass_kg":
        "uniform:1300:1600"``, ``"cg_m[0]": Distribution("truncnormal", (0, 0.05, -0.1, 0.1))``; keys as
        :mod:`rotortrim.aircraft.keys` names them, values in the key's unit), drawn before any work, or a
        :class:`~rotortrim.sweeps.population.Samples` table; the Dataset gets a ``sample`` dimension (last)
        and each key's values as a coordinate on it. Every draw is checked against the key's range.
    n_samples : int, optional
        How many samples to draw (default 100).
    seed : int, optional
        The draws' seed (``numpy.random.default_rng``); the same seed gives the same samples and trims on any
        executor. Default 0.
    design : {"random", "lhs"}, optional
        Independent draws or a Latin hypercube. Default ``"random"``.
    stability : bool, optional
        Linearise every converged trim (:func:`rotortrim.flight.linear.linearize`) and report its largest
        real eigenvalue (``max_real_eigenvalue_1_s``, 1/s; > 0 unstable). Default False.
    **axes_or_options
        Axes by name (``speed=...``) and solver options of :func:`rotortrim.solver.solve`.

    Returns
    -------
    xarray.Dataset
        Interrupted by Ctrl-C: raises :class:`~rotortrim.sweeps.engine.SweepInterrupted` (a
        ``KeyboardInterrupt``) whose ``results`` hold the finished points (``exc.dataset``).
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
    ctx = define(aircraft, axes_arg, condition=condition, continuation=continuation,
                       carry_jacobian=carry_jacobian, predictor=predictor, retry_from_zero=retry_from_zero,
                       branch_check=branch_check,
                       chain_length=chain_length, settings=settings, epsilon=epsilon,
                       max_iterations=max_iterations, trim_axes=trim_axes, trim_residuals=trim_residuals,
                       autorotation=autorotation, samples=samples, n_samples=n_samples, seed=seed,
                       design=design, stability=stability, **axes_or_options)
    skip = None
    if resume is not None:
        from rotortrim.sweeps.files import read_results

        ds_old = read_results(resume) if isinstance(resume, str | os.PathLike) else resume
        check_resume(ds_old, ctx, source=str(resume) if isinstance(resume, str | os.PathLike) else "resume")
        skip = points_from_dataset(ds_old, ctx)
    res = run_sweep(ctx, executor, workers=workers, skip=skip, progress=progress, checkpoint=checkpoint,
                    checkpoint_s=checkpoint_s)
    from rotortrim.sweeps.population import with_samples

    return with_samples(to_dataset(res))
