"""A failed trim says why (rotortrim.solver.diagnosis, issue 19 item 3): each diagnosis on a problem whose cause is
known in closed form, the generic solver's result and the built-in model's message."""

from __future__ import annotations

import math

import numpy as np

from rotortrim.solver import Evaluation, Residual, TrimProblem, Variable, solve
from rotortrim.solver.diagnosis import DIAGNOSES, FOLD_RATIO, diagnose


class Rows(TrimProblem):
    """Residual rows of a function; ``step_state`` makes the residual depend on the warm-start state."""

    def __init__(self, fun, variables, n_res=None, state_kick=0.0):
        self.fun = fun
        self.variables = tuple(variables)
        self.residuals = tuple(Residual(f"r{i}") for i in range(n_res or len(self.variables)))
        self.kick = state_kick

    def evaluate(self, X, warm_start=None, stencil=None):
        s = 0.0 if warm_start is None else float(warm_start)
        R = np.array([np.asarray(self.fun(x), dtype=float) for x in X])
        R[:, 0] += self.kick * s
        # the end state of each run: the start's own opposite (a run never settles when kick != 0)
        states = [(-s if warm_start is not None else 1.0) for _ in X]
        return Evaluation(R, states=states)


def test_the_kinds_are_named_in_order():
    assert DIAGNOSES == ("not_settling", "no_equilibrium", "fold", "limiter_cycle", "still_converging", "stagnated")


def test_a_nonzero_least_squares_minimum_is_no_equilibrium():
    """r = (x0^2 + 1, x1): |r| is smallest at x0 = 0 with r0 = 1, where dr0/dx0 = 0: the balance r0 cannot be met."""
    p = Rows(lambda x: [x[0] ** 2 + 1.0, x[1]], [Variable("x0", max_step=1.0), Variable("x1", max_step=1.0)])
    res = solve(p, [0.7, 0.3], max_iterations=30)
    assert not res.success and res.diagnosis is not None
    assert res.diagnosis.kind == "no_equilibrium", res.diagnosis
    # Newton on x0^2 + 1 jumps across x0 = 0 for ever (the residual positive on both sides)
    assert "r0" in res.diagnosis.text and "x0 between" in res.diagnosis.text
    assert res.diagnosis.details["residual_cosine"] > 0.99


def test_a_bound_that_holds_a_variable_is_no_equilibrium_within_the_bounds():
    """r = (x0 - 2, x1 - x0) with x0 <= 1: x0 is held at 1 and r0 = -1 is out of x1's reach."""
    p = Rows(lambda x: [x[0] - 2.0, x[1] - x[0]], [Variable("x0", upper=1.0, max_step=5.0), Variable("x1", max_step=5.0)])
    res = solve(p, [0.0, 0.0], max_iterations=10)
    assert not res.success and res.diagnosis.kind == "no_equilibrium", res.diagnosis
    assert res.diagnosis.details["held"] == ["x0"] and "held at its bound" in res.diagnosis.text


def test_a_newton_two_cycle_across_a_fold_is_no_equilibrium_nearby():
    """f(x) = x^3 - 2x + 2 from x = 0: Newton steps 0 -> 1 -> 0 -> ... exactly (a textbook 2-cycle); f = 2 and 1 at
    its ends, no root between them (|f| has its local minimum 0.911 at x = sqrt(2/3)): no equilibrium nearby."""
    p = Rows(lambda x: [x[0] ** 3 - 2.0 * x[0] + 2.0, x[1]], [Variable("x", max_step=10.0), Variable("y")])
    res = solve(p, [0.0, 0.0], max_iterations=12, limiter="none", jacobian="central")
    assert not res.success and res.diagnosis.kind == "no_equilibrium", res.diagnosis
    assert res.diagnosis.details["period"] == 2 and res.diagnosis.details["residual_cosine"] > 0.99


def test_a_cycle_that_overshoots_a_root_is_a_limiter_cycle():
    """f(x) = sign(x) sqrt|x|: the full Newton step from x lands on -x, for ever (the root 0 between)."""
    p = Rows(lambda x: [math.copysign(math.sqrt(abs(x[0])), x[0]), x[1]], [Variable("x", max_step=10.0),
                                                                             Variable("y")])
    res = solve(p, [0.5, 0.0], max_iterations=10, limiter="none", jacobian="central")
    assert not res.success and res.diagnosis.kind == "limiter_cycle", res.diagnosis
    assert res.diagnosis.details["period"] == 2 and "full Newton steps overshoot" in res.diagnosis.text
    assert res.diagnosis.details["limited"] == [] and "x between" in res.diagnosis.text


def test_a_model_that_does_not_settle_is_found_by_the_probe():
    """The residual carries the run's start state, which flips sign every run: continued from its own end, the
    best iterate's run gives another residual. Without the probe that cause cannot be seen."""
    p = Rows(lambda x: [x[0] - 1.0, x[1]], [Variable("x0"), Variable("x1")], state_kick=0.5)
    probed = solve(p, [0.0, 0.0], max_iterations=6, warm_start=True, probe_failure=True)
    plain = solve(p, [0.0, 0.0], max_iterations=6, warm_start=True)
    assert not probed.success and probed.diagnosis.kind == "not_settling", probed.diagnosis
    assert probed.nsim == plain.nsim + 1  # the probe is one run, counted
    assert plain.diagnosis.kind != "not_settling"


def test_still_converging_at_the_iteration_limit():
    """f = x^3 from 1: Newton divides x by 3/2 each step, the norm by 3.4: more iterations would converge."""
    p = Rows(lambda x: [x[0] ** 3, x[1]], [Variable("x", max_step=10.0), Variable("y")])
    res = solve(p, [1.0, 0.0], max_iterations=4, epsilon=1e-12, limiter="none")
    assert not res.success and res.diagnosis.kind == "still_converging", res.diagnosis
    assert "--max-iterations" in res.diagnosis.text


def test_a_converged_trim_has_no_diagnosis():
    p = Rows(lambda x: [x[0] - 1.0, x[1]], [Variable("x0"), Variable("x1")])
    assert solve(p, [0.0, 0.0]).diagnosis is None


def test_fold_and_no_equilibrium_told_apart_by_where_the_residual_lies():
    """A nearly singular Jacobian: with the residual along its weak direction the minimum is not zero (no
    equilibrium), with it along the strong one the iterate is near a turning point (fold)."""
    J = np.array([[1.0, 1.0], [1.0, 1.0 + 1e-6]])
    common = dict(x_scale=np.ones(2), r_scale=np.ones(2), lower=np.full(2, -9.0), upper=np.full(2, 9.0),
                  variable_names=("a", "b"), variable_units=("", ""), residual_names=("ra", "rb"), epsilon=1e-6)
    weak = np.array([1.0, -1.0]) / math.sqrt(2.0)  # the left singular vector of the small singular value
    strong = np.array([1.0, 1.0]) / math.sqrt(2.0)
    d = diagnose([], np.zeros(2), 0.1 * weak, J, **common)
    assert d.kind == "no_equilibrium" and d.details["singular_ratio"] < FOLD_RATIO
    d = diagnose([], np.zeros(2), 0.1 * strong, J, **common)
    assert d.kind == "fold" and d.details["residual_along_weak_direction"] < 0.01
    # the near-null direction: a and b in opposite senses, named
    assert "+a" in d.text and "-b" in d.text or "-a" in d.text and "+b" in d.text


def test_the_built_in_model_says_why_in_its_message():
    """bell206 in hover with its collective bounded at 3 deg (hover needs about 8): no equilibrium within the
    bounds; the result's message carries the diagnosis and the JSON has it."""
    import dataclasses

    import rotortrim
    from rotortrim.problems.result import RotorcraftTrimResult
    from rotortrim.problems.rotorcraft import SOLVER_DEFAULTS, RotorcraftTrim
    from rotortrim.sim.condition import FlightCondition

    problem = RotorcraftTrim(rotortrim.load_aircraft("bell206"), FlightCondition())
    v = list(problem.variables)
    v[0] = dataclasses.replace(v[0], upper=math.radians(3.0))
    problem.variables = tuple(v)
    res = RotorcraftTrimResult(solve(problem, np.zeros(6), max_iterations=8, **SOLVER_DEFAULTS), problem)
    assert not res.success and res.diagnosis is not None and res.diagnosis.kind == "no_equilibrium", res.message
    assert "diagnosis (no_equilibrium)" in res.message and "collective +3 deg held at its bound" in res.message
    assert res.to_dict()["diagnosis"]["kind"] == "no_equilibrium"


def _history(xs, norms, residuals=None):
    """Iterates as the diagnosis reads them (``x``, ``norm``, ``residuals``, ``limited``, ``condition``)."""
    from types import SimpleNamespace

    res = residuals if residuals is not None else [[n, 0.0] for n in norms]
    return [SimpleNamespace(x=np.asarray(x, dtype=float), norm=float(n), residuals=np.asarray(r, dtype=float),
                            limited=None, condition=10.0) for x, n, r in zip(xs, norms, res, strict=True)]


_PLAIN = dict(x_scale=np.ones(2), r_scale=np.ones(2), lower=np.full(2, -9.0), upper=np.full(2, 9.0),
              variable_names=("a", "b"), variable_units=("", ""), residual_names=("ra", "rb"), epsilon=1e-6)


def test_a_norm_falling_again_after_a_jump_is_not_still_converging():
    """Two steps that each cut the norm by 5, but to above what an earlier iterate reached: the iteration wanders
    (the bell206 at 66.5 m/s, past its tail rotor's fold, was told "allow more iterations"); from the lowest norm
    yet, the same two steps are still converging."""
    xs = [[0.1 * k, 0.01 * k * k] for k in range(6)]
    wandering = [1.0, 0.1, 0.01, 2.0, 0.4, 0.08]
    d = diagnose(_history(xs, wandering), np.asarray(xs[2]), np.array([0.01, 0.0]), None, **_PLAIN)
    assert d.kind == "stagnated", d
    falling = [1.0, 0.5, 2.0, 0.4, 0.08, 0.016]
    d = diagnose(_history(xs, falling), np.asarray(xs[-1]), np.array([0.016, 0.0]), None, **_PLAIN)
    assert d.kind == "still_converging", d


def test_a_five_cycle_is_a_cycle():
    """The iterates repeat with period 5 (the paper's Newton steps at the bell206's tail-rotor fold, 66.4 m/s): a
    cycle, not a wandering iteration, up to MAX_PERIOD; residuals of opposite signs at its last two iterates:
    the steps overshoot a root."""
    from rotortrim.solver.diagnosis import MAX_PERIOD

    assert MAX_PERIOD >= 5
    ring = [[0.0, 0.0], [1.0, 0.2], [0.4, 1.0], [-0.6, 0.7], [-0.5, -0.4]]
    xs = [[3.0, 3.0], [2.0, 2.5], *(ring * 3)]
    norms = [5.0, 3.0, *([0.5, 0.3, 0.4, 0.6, 0.35] * 3)]
    res = [[n, 0.0] for n in norms]
    res[-1] = [-0.35, 0.0]
    d = diagnose(_history(xs, norms, res), np.asarray(ring[1]), np.array([0.3, 0.0]), None, **_PLAIN)
    assert d.kind == "limiter_cycle" and d.details["period"] == 5, d
    assert "a between -0.6 and 1" in d.text  # the span of the cycle's five iterates, not of its last two
    # in the unit a variable is shown in (Variable.display_unit, display_factor: an angle in rad shown in deg)
    d = diagnose(_history(xs, norms, res), np.asarray(ring[1]), np.array([0.3, 0.0]), None,
                 **{**_PLAIN, "variable_units": ("deg", "deg")}, variable_factors=(180.0 / math.pi, 180.0 / math.pi))
    assert f"a between {math.degrees(-0.6):.4g} deg and {math.degrees(1.0):.4g} deg" in d.text, d.text


def test_past_the_fold_of_its_tail_rotor_the_bell206_says_no_equilibrium_is_near():
    """bell206 at 66.5 m/s: its tail rotor's flapping grows without bound in pedal near 6.8 deg (the branch of
    equilibria folds at 66.39 m/s, tests/test_arclength.py), so from a zero guess the paper's Newton steps stall
    at a nonzero minimum of the residual norm with a Jacobian singular in pedal: the diagnosis says so, not
    "still converging". The equilibrium that does exist there lies on another branch: from 11 deg of pedal the
    trim converges with the tail rotor flapping 14 deg against its 10 deg stops, beyond the aircraft's limits."""
    import rotortrim

    r = rotortrim.trim("bell206", speed_m_s=66.5)
    # near the fold the path is round-off's (each step there multiplies a difference by the Jacobian's condition,
    # 1e2-1e3): on another CPU it may leave the fold's minimum for the stopped branch; the answer is honest either way
    if r.success:
        assert not r.within_limits and "tail.flapping" in r.message, r.message
    else:
        assert r.diagnosis is not None and r.diagnosis.kind in ("no_equilibrium", "fold"), r.message
        assert "pedal" in r.diagnosis.text and "fold" in r.diagnosis.text
        assert "allow more iterations" not in r.message
    other = rotortrim.trim("bell206", speed_m_s=66.5, initial={"collective": 12.0, "pedal": 11.0}, prediction="none")
    assert other.success and not other.within_limits and "tail.flapping" in other.message, other.message
    assert other.variables["pedal_deg"] > 10.0  # the stopped branch: 11.0 deg (the fold's minimum near 6.9)


def test_a_variable_says_how_its_values_are_shown():
    """Variable.display_unit and display_factor: the built-in model's angles (rad) are shown in deg, from the one
    table of display units (rotortrim.signals.DISPLAY_UNITS); a factor that is not finite and positive is refused,
    by name."""
    import pytest

    from rotortrim.problems.axes import default_variables
    from rotortrim.signals import DISPLAY_UNITS

    for v in default_variables():
        assert v.unit == "rad" and v.shown_unit == DISPLAY_UNITS["rad"][0] == "deg"
        assert v.display_factor == DISPLAY_UNITS["rad"][1]
    assert Variable("x", unit="m").shown_unit == "m"
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="display_factor"):
            Variable("x", display_factor=bad)
