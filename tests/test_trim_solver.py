"""Tests of the generic trim solver (rotortrim.solver) on analytic problems."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotortrim.solver import (
    GLOBALIZATIONS,
    JACOBIAN_METHODS,
    JACOBIAN_UPDATES,
    LIMITERS,
    Evaluation,
    ForwardDifference,
    FunctionProblem,
    Globalization,
    JacobianUpdate,
    Residual,
    TrimProblem,
    TrimStatus,
    TrimStop,
    Variable,
    estimate_jacobian,
    limit_step,
    newton_step,
    register_globalization,
    register_jacobian,
    register_jacobian_update,
    register_limiter,
    solve,
)

# --------------------------------------------------------------------------- helpers


class Recorder(TrimProblem):
    """Wraps a row function and records every evaluate call (X and warm_start)."""

    def __init__(self, fun, variables, residuals=None, states=False):
        self.fun = fun
        self.variables = tuple(variables)
        self.residuals = tuple(residuals or (Residual(f"r{i}") for i in range(len(self.variables))))
        self.calls: list[tuple[np.ndarray, object]] = []
        self.with_states = states

    def evaluate(self, X, warm_start=None, stencil=None):
        self.calls.append((np.array(X, copy=True), warm_start))
        R = np.array([np.asarray(self.fun(x), dtype=float) for x in X])
        states = [("state", tuple(x)) for x in X] if self.with_states else None
        outputs = [{"sum": float(np.sum(x))} for x in X]
        return Evaluation(R, states=states, outputs=outputs, rhs_evaluations=10 * len(X))


def linear_problem():
    A = np.array([[4.0, 1.0, 0.5], [1.0, 3.0, -1.0], [0.2, -0.5, 2.0]])
    b = np.array([1.0, -2.0, 0.5])
    p = Recorder(lambda x: A @ x - b, [Variable("a"), Variable("b"), Variable("c")])
    return p, np.linalg.solve(A, b)


X_STAR = np.array([3.0, -2.0, 1.0])


def g_map(x):
    return np.array(
        [
            x[0] + 0.1 * x[0] ** 3 + 0.5 * np.sin(x[1]),
            x[1] + 0.05 * x[1] ** 3 - 0.3 * x[0] + 0.2 * x[2],
            2.0 * x[2] + 0.3 * np.tanh(x[0]) + 0.1 * x[2] ** 3,
        ]
    )


def g_jac(x):
    return np.array(
        [
            [1.0 + 0.3 * x[0] ** 2, 0.5 * np.cos(x[1]), 0.0],
            [-0.3, 1.0 + 0.15 * x[1] ** 2, 0.2],
            [0.3 / np.cosh(x[0]) ** 2, 0.0, 2.0 + 0.3 * x[2] ** 2],
        ]
    )


def nonlinear_problem(max_step=0.5, perturbation=1e-7):
    g_star = g_map(X_STAR)
    variables = [Variable(f"x{i}", perturbation=perturbation, max_step=max_step) for i in range(3)]
    return Recorder(lambda x: g_map(x) - g_star, variables)


# --------------------------------------------------------------------------- (1) linear


def test_linear_problem_converges_in_one_iteration():
    p, x_true = linear_problem()
    res = solve(p, epsilon=1e-10)
    assert res.success and res.reason == "converged" and res.status == TrimStatus.CONVERGED
    assert res.nit == 1
    np.testing.assert_allclose(res.x, x_true, atol=1e-10)
    assert res.residual_norm < 1e-10
    assert res.ncalls == 2 and res.nsim == 2 * 4 and res.nrhs == 10 * 8
    assert res.x_named == {"a": res.x[0], "b": res.x[1], "c": res.x[2]}
    assert res["x"] is res.x and "x_named" in res.keys()
    assert res.outputs == {"sum": pytest.approx(float(np.sum(res.x)))}
    assert len(res.history) == 2 and res.history[0].iteration == 0 and res.history[0].step is not None


def test_initial_point_already_converged():
    p, x_true = linear_problem()
    res = solve(p, x_true, epsilon=1e-8)
    assert res.success and res.nit == 0 and len(res.history) == 1 and res.ncalls == 1
    np.testing.assert_array_equal(res.x, x_true)


# --------------------------------------------------------------------------- (2) nonlinear + limiter


def test_nonlinear_converges_fast_limiter_bites_then_releases():
    p = nonlinear_problem(max_step=0.5)
    res = solve(p, np.zeros(3), epsilon=1e-12, max_iterations=30)
    assert res.success, res.message
    np.testing.assert_allclose(res.x, X_STAR, atol=1e-11)
    limited = [bool(np.any(h.limited)) for h in res.history if h.limited is not None]
    assert limited[0] and limited[1]  # far from the root the limiter clips
    first_free = limited.index(False)
    assert not any(limited[first_free:])  # ... and once released stays released
    norms = [h.norm for h in res.history[first_free:]]
    # quadratic-ish tail: each unlimited step at least squares the error (up to a constant)
    for a, b in zip(norms[:-1], norms[1:], strict=True):
        assert b < max(10.0 * a**2, 1e-13)
    assert len(norms) <= 5
    # the limiter held every change to max_step
    for h in res.history[:-1]:
        assert np.all(np.abs(h.step) <= 0.5 + 1e-15)


def test_uniform_limiter_keeps_the_direction():
    dx = np.array([2.0, -0.5, 0.1])
    lim, flags = limit_step(dx, np.array([0.5, 1.0, 1.0]), "uniform")
    np.testing.assert_allclose(lim, dx / 4.0)
    assert flags.all()
    lim, flags = limit_step(dx, np.array([0.5, 1.0, 1.0]), "componentwise")
    np.testing.assert_allclose(lim, [0.5, -0.5, 0.1])
    np.testing.assert_array_equal(flags, [True, False, False])
    res = solve(nonlinear_problem(), np.zeros(3), epsilon=1e-10, limiter="uniform", max_iterations=40)
    assert res.success
    np.testing.assert_allclose(res.x, X_STAR, atol=1e-9)
    for h in res.history[:-1]:
        if np.any(h.limited):  # whole step scaled: parallel to the Newton step, largest ratio 1
            ratio = h.step / h.newton_step
            np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)
            assert np.max(np.abs(h.step)) == pytest.approx(0.5)


def test_max_step_override():
    p = nonlinear_problem(max_step=math.inf)
    res = solve(p, np.zeros(3), epsilon=1e-10, max_step=0.25, max_iterations=40)
    assert res.success
    assert all(np.all(np.abs(h.step) <= 0.25 + 1e-15) for h in res.history[:-1])
    assert res.options["max_step"] == [0.25, 0.25, 0.25]


# --------------------------------------------------------------------------- (3) Jacobian accuracy


def test_higher_order_jacobians_are_more_accurate():
    x = np.array([1.3, -0.7, 0.4])
    g0 = g_map(X_STAR)
    h = 1e-3
    p = FunctionProblem(lambda x: g_map(x) - g0, [Variable(f"x{i}", perturbation=h) for i in range(3)])
    exact = g_jac(x)
    err = {}
    for method in ("forward", "central", "forward2"):
        J, r0, ev = estimate_jacobian(p, x, method)
        np.testing.assert_allclose(r0, g_map(x) - g0)
        assert ev.residuals.shape == (JACOBIAN_METHODS[method]().n_runs(3), 3)
        err[method] = np.max(np.abs(J - exact))
    assert err["forward"] > 1e-5  # O(h)
    assert err["central"] < 1e-5 and err["forward2"] < 1e-5  # O(h^2)
    assert err["central"] < err["forward"] / 100 and err["forward2"] < err["forward"] / 30


def test_stencils_stay_inside_bounds():
    vs = [
        Variable("a", lower=0.0, upper=1.0, perturbation=0.1),
        Variable("b", lower=-1.0, upper=1.0, perturbation=0.1),
    ]
    p = FunctionProblem(lambda x: [x[0] ** 2, np.exp(x[1])], vs)
    x = np.array([1.0, -1.0])  # a at its upper bound, b at its lower bound
    for method in ("forward", "central", "forward2"):
        J, _, _ = estimate_jacobian(p, x, method)
        st = JACOBIAN_METHODS[method]().stencil(
            x, np.array([0.1, 0.1]), np.array([0.0, -1.0]), np.array([1.0, 1.0])
        )
        assert np.all(st.X[:, 0] <= 1.0) and np.all(st.X[:, 1] >= -1.0)
        tol = 0.15 if method == "forward" else 0.01
        np.testing.assert_allclose(np.diag(J), [2.0, math.exp(-1.0)], rtol=tol)


def test_jacobian_registry():
    class Backward(ForwardDifference):
        name = "backward"

        def stencil(self, x, h, lower, upper):
            return super().stencil(x, -h, lower, upper)

    try:
        register_jacobian(Backward)
        assert "backward" in JACOBIAN_METHODS
        p, x_true = linear_problem()
        res = solve(p, jacobian="backward", epsilon=1e-10)
        assert res.success and res.options["jacobian"] == "backward"
        X = p.calls[0][0]
        assert np.all(X[1:].sum(axis=1) < X[0].sum())  # perturbations went backwards
    finally:
        JACOBIAN_METHODS.pop("backward", None)
    with pytest.raises(ValueError, match="unknown Jacobian method"):
        solve(linear_problem()[0], jacobian="nope")
    with pytest.raises(ValueError, match="unknown jacobian_update"):
        solve(linear_problem()[0], jacobian_update="nope")


# --------------------------------------------------------------------------- (4) reuse / Broyden


def mildly_nonlinear():
    rng = np.random.default_rng(3)
    n = 5
    A = np.eye(n) * 3.0 + 0.4 * rng.standard_normal((n, n))
    x_true = rng.uniform(-1.0, 1.0, n)

    def f(x):
        return A @ x + 0.05 * x**3 + 0.1 * np.sin(x) - (A @ x_true + 0.05 * x_true**3 + 0.1 * np.sin(x_true))

    return Recorder(f, [Variable(f"x{i}", max_step=2.0) for i in range(n)]), x_true


@pytest.mark.parametrize("update", ["reuse", "broyden"])
def test_jacobian_updates_save_simulations(update):
    p, x_true = mildly_nonlinear()
    full = solve(p, epsilon=1e-10)
    p2, _ = mildly_nonlinear()
    cheap = solve(p2, epsilon=1e-10, jacobian_update=update)
    assert full.success and cheap.success, cheap.message
    np.testing.assert_allclose(cheap.x, x_true, atol=1e-9)
    assert cheap.nsim < 0.6 * full.nsim  # e.g. 30 simulations -> 16-17 here
    sources = {h.jacobian_source for h in cheap.history if h.step is not None}
    assert "finite_difference" in sources and ("reused" if update == "reuse" else "broyden") in sources


def test_refresh_batches_and_warm_start():
    # without warm start a refresh evaluates only the n perturbed runs (the base is known) ...
    p, x_true = mildly_nonlinear()
    res = solve(p, epsilon=1e-10, jacobian_update="reuse", refresh_ratio=0.01)
    assert res.success
    sizes = [len(X) for X, _ in p.calls]
    assert 5 in sizes and set(sizes) <= {1, 5, 6}
    # ... with warm start it re-runs the base in the same batch, so that every run of the
    # difference starts from the same state
    p, _ = mildly_nonlinear()
    p.with_states = True
    res = solve(p, epsilon=1e-10, jacobian_update="reuse", refresh_ratio=0.01, warm_start=True)
    assert res.success
    sizes = [len(X) for X, _ in p.calls]
    assert 5 not in sizes and sizes.count(6) >= 2


def test_stale_jacobian_step_that_fails_is_refreshed():
    # strongly nonlinear: a reused Jacobian from far away overshoots; the solver must refresh, not diverge
    p = nonlinear_problem(max_step=0.5)
    res = solve(
        p,
        np.zeros(3),
        epsilon=1e-10,
        jacobian_update="reuse",
        refresh_ratio=0.99,
        max_jacobian_age=10,
        max_iterations=40,
    )
    assert res.success, res.message
    np.testing.assert_allclose(res.x, X_STAR, atol=1e-8)
    norms = [h.norm for h in res.history]
    assert all(b <= a for a, b in zip(norms[:-1], norms[1:], strict=True))


# --------------------------------------------------------------------------- (5) failures


def log_problem():
    return Recorder(
        lambda x: [np.log(x[0]) - np.log(0.1)] if x[0] > 0 else [math.nan], [Variable("x", unit="m")]
    )


def test_nan_residual_reported_with_finite_best_iterate():
    res = solve(log_problem(), [1.0], epsilon=1e-10)
    assert not res.success and res.reason == "nan" and res.status == 4
    assert np.all(np.isfinite(res.x)) and res.x[0] == 1.0 and res.best_iteration == 0
    assert np.isfinite(res.residual_norm)
    assert "non-finite" in res.message and "best iterate" in res.message
    json.dumps(res.to_dict(), allow_nan=False)


def test_nan_in_perturbed_runs_names_the_variable():
    p = FunctionProblem(
        lambda x: [x[0] - 1.0 if x[0] <= 0.5 else math.nan, x[1] - 2.0], ["a", "b"], x0=[0.5, 0.0]
    )
    res = solve(p)
    assert res.reason == "nan" and "perturbed runs of 'a'" in res.message
    np.testing.assert_array_equal(res.x, [0.5, 0.0])


def test_roundoff_floor_is_reported_as_stalled():
    p = FunctionProblem(lambda x: [x[0] ** 3 - 8.0], ["x"], x0=[1.0])
    assert solve(p, epsilon=1e-13).success
    res = solve(p, epsilon=0.0, max_iterations=50)  # an unreachable epsilon does not spin to the limit
    assert res.reason == "stalled" and res.x[0] == pytest.approx(2.0, rel=1e-15) and res.nit < 20


def test_nan_at_starting_point():
    res = solve(log_problem(), [-1.0])
    assert not res.success and res.reason == "nan" and res.nit == 0
    np.testing.assert_array_equal(res.x, [-1.0])


def test_backtracking_recovers_from_nan_and_overshoot():
    res = solve(log_problem(), [1.0], epsilon=1e-10, globalization="backtracking")
    assert res.success, res.message
    assert res.x[0] == pytest.approx(0.1, rel=1e-9)
    assert any(h.trials for h in res.history)
    # arctan: plain Newton from x0 = 2 diverges; halving the step makes it converge
    p = FunctionProblem(lambda x: [np.arctan(x[0])], ["x"], x0=[2.0])
    # (3 iterations: x = 2, -3.5, 14, -279; at 8 the iterate is about 1e5, where the difference quotient of
    # arctan, h / (1 + x^2) against eps * pi / 2, rounds to zero or not: singular_jacobian by chance)
    plain = solve(p, epsilon=1e-10, max_iterations=3)
    assert not plain.success and plain.reason == "max_iterations"
    assert abs(plain.x[0]) <= 2.0  # the best iterate, not the divergent last one
    bt = solve(p, epsilon=1e-10, globalization="backtracking")
    assert bt.success and abs(bt.x[0]) < 1e-10
    norms = [h.norm for h in bt.history]
    assert all(b <= a for a, b in zip(norms[:-1], norms[1:], strict=True))


def test_iteration_limit_returns_best_iterate():
    p = FunctionProblem(lambda x: [x[0] ** 2], ["x"], x0=[1.0])  # double root: linear convergence
    res = solve(p, epsilon=1e-12, max_iterations=3)
    assert not res.success and res.reason == "max_iterations" and res.status == 1
    assert res.nit == 3 and len(res.history) == 4
    assert res.residual_norm == min(h.norm for h in res.history)
    assert "not converged in 3 iterations" in res.message


def test_limiter_active_until_the_end():
    p = FunctionProblem(lambda x: [x[0] - 100.0], [Variable("x", max_step=1.0)])
    res = solve(p, max_iterations=5)
    assert not res.success and res.reason == "limiter_active"
    assert res.x[0] == pytest.approx(5.0) and "'x'" in res.message


def test_residual_independent_of_all_variables():
    # square: the third variable does nothing and the third residual is a constant
    p = FunctionProblem(
        lambda x: [x[0] - 1.0, x[1] + 2.0, 0.3], ["a", "b", "c"], residuals=["ra", "rb", "const"]
    )
    res = solve(p)
    assert not res.success and res.reason == "singular_jacobian"
    assert "'const'" in res.message and "cannot be changed" in res.message and "'c'" in res.message
    np.testing.assert_allclose(res.x[:2], [1.0, -2.0], atol=1e-12)
    assert res.residual_norm == pytest.approx(0.3)
    assert res.nit == 1 and res.history[0].rank == 2
    # overdetermined: least squares solves what it can, then stops with the same reason
    p = FunctionProblem(lambda x: [x[0] - 1.0, x[1] + 2.0, 0.3], ["a", "b"], residuals=["ra", "rb", "const"])
    res = solve(p)
    assert res.reason == "singular_jacobian" and "'const'" in res.message
    np.testing.assert_allclose(res.x, [1.0, -2.0], atol=1e-12)


def test_identical_columns():
    consistent = FunctionProblem(lambda x: [x[0] + x[1] - 1.0, 2.0 * (x[0] + x[1]) - 2.0], ["a", "b"])
    res = solve(consistent, epsilon=1e-12)
    assert res.success and "rank-deficient" in res.message
    assert res.x.sum() == pytest.approx(1.0) and res.history[0].rank == 1
    assert math.isinf(res.history[0].condition) or res.history[0].condition > 1e12
    inconsistent = FunctionProblem(lambda x: [x[0] + x[1] - 1.0, x[0] + x[1] - 3.0], ["a", "b"])
    res = solve(inconsistent)
    assert not res.success and res.reason == "singular_jacobian"
    assert "'a'" in res.message and "'b'" in res.message
    assert res.x.sum() == pytest.approx(2.0)


def test_bounds_respected():
    vs = [Variable("a", lower=-1.0, upper=3.0), Variable("b", lower=0.0)]
    p = Recorder(lambda x: [x[0] - 5.0, x[1] ** 2 - 4.0], vs)
    res = solve(p, [0.0, 0.0], epsilon=1e-10)
    assert not res.success and res.reason == "bounds" and "'a'" in res.message
    assert res.x[0] == 3.0 and res.x[1] == pytest.approx(2.0, abs=1e-9)
    for X, _ in p.calls:
        assert np.all(X[:, 0] <= 3.0) and np.all(X[:, 0] >= -1.0) and np.all(X[:, 1] >= 0.0)
    with pytest.raises(ValueError, match=r"x0\[a\] = 10: outside the bounds -1\.\.3 of a"):
        solve(p, [10.0, -5.0], max_iterations=0)  # x0 outside is an error, never a silent clip
    res = solve(p, [3.0, 0.0], max_iterations=0)  # on the bounds is inside
    np.testing.assert_array_equal(res.x, [3.0, 0.0])
    # coupled: with a held at its bound, b is re-solved by least squares for the rest
    p = FunctionProblem(lambda x: [x[0] + x[1] - 5.0, x[0] - x[1] - 1.0], [Variable("a", upper=2.0), "b"])
    res = solve(p, epsilon=1e-10)
    assert res.reason == "bounds" and res.x[0] == 2.0 and res.x[1] == pytest.approx(2.0, abs=1e-12)
    assert res.history[1].at_bound[0] and res.history[1].newton_step[0] == 0.0


def test_problem_raising_is_reported():
    class Flaky(TrimProblem):
        variables = (Variable("x"),)
        residuals = (Residual("r"),)
        n = 0

        def evaluate(self, X, warm_start=None, stencil=None):
            self.n += 1
            if self.n > 1:
                raise RuntimeError("simulation blew up")
            return Evaluation(np.asarray(X) ** 2 - 4.0)

    res = solve(Flaky(), [1.0])
    assert not res.success and res.reason == "error" and res.status == 5
    assert "RuntimeError" in res.message and "simulation blew up" in res.message
    assert isinstance(res.exception, RuntimeError)
    assert res.x[0] == 1.0
    json.dumps(res.to_dict(), allow_nan=False)

    class BadShape(Flaky):
        def evaluate(self, X, warm_start=None, stencil=None):
            return Evaluation(np.zeros((1, 3)))

    res = solve(BadShape(), [1.0])
    assert res.reason == "error" and "shape" in res.message


def test_invalid_definitions_raise():
    with pytest.raises(ValueError, match="scale"):
        Variable("x", scale=0.0)
    with pytest.raises(ValueError, match="bounds"):
        Variable("x", lower=1.0, upper=0.0)
    with pytest.raises(ValueError, match="duplicate"):
        solve(FunctionProblem(lambda x: x, ["x", "x"]))
    with pytest.raises(ValueError, match="x0"):
        solve(FunctionProblem(lambda x: x, ["x", "y"]), [1.0])


def test_callback_can_stop():
    seen = []

    def cb(rec):
        seen.append(rec.iteration)
        return rec.iteration == 2

    res = solve(nonlinear_problem(), np.zeros(3), epsilon=1e-12, callback=cb)
    assert res.reason == "callback" and seen == [0, 1, 2] and res.nit == 2


# --------------------------------------------------------------------------- (6) ill-conditioning


HOVER_STAR = np.array([0.05, 0.06, 0.0])


def hover_like(scaled=True, delta=1e-4):
    """Fuselage pitch and longitudinal cyclic tilt the thrust almost alike (columns nearly parallel).

    Thrust is a third variable in newtons on a heavy aircraft (m = 1e5 kg), so its column is
    five orders of magnitude smaller than the angle columns unless the variables are scaled.
    The root is ``HOVER_STAR`` (thrust ``m g / cos(tilt)``).
    """
    g, m, k = 9.81, 1.0e5, 2.0

    def accel(x):
        theta, b1, thrust = x
        tilt = b1 - theta
        return np.array(
            [
                g * np.sin(tilt) + g * delta * np.sin(theta),
                k * tilt + k * delta * theta**2,
                g - thrust / m * np.cos(tilt),
            ]
        )

    x_star = HOVER_STAR.copy()
    x_star[2] = m * g / math.cos(x_star[1] - x_star[0])
    a_star = accel(x_star)
    s = (0.1, 0.1, 1e6) if scaled else (1.0, 1.0, 1.0)
    vs = [
        Variable("theta", "rad", scale=s[0], perturbation=1e-5, max_step=math.radians(5)),
        Variable("b1", "rad", scale=s[1], perturbation=1e-5, max_step=math.radians(5)),
        Variable("thrust", "N", scale=s[2], perturbation=1.0),
    ]
    rs = [Residual("udot", "m/s^2"), Residual("qdot", "rad/s^2"), Residual("wdot", "m/s^2")]
    return FunctionProblem(lambda x: accel(x) - a_star, vs, rs, x0=[0.0, 0.0, 9.0e5]), x_star


def test_ill_conditioned_problem_converges_with_scaling():
    p, x_star = hover_like()
    res = solve(p, epsilon=1e-9)
    assert res.success, res.message
    assert res.nit <= 8
    conds = [h.condition for h in res.history if h.step is not None]
    assert min(conds) > 1e3  # truly ill-conditioned even after scaling
    np.testing.assert_allclose(res.x, x_star, rtol=1e-6)
    # without variable scaling the thrust column (1e-5 m/s^2 per N) is five orders below the
    # angle columns: with a cutoff of 1e-5 it is dropped as noise and the trim fails;
    # scaled, the same cutoff keeps it and the trim converges
    unscaled = solve(hover_like(scaled=False, delta=1e-3)[0], epsilon=1e-9, rcond=1e-5)
    assert not unscaled.success
    assert unscaled.history[0].rank == 2 and unscaled.history[0].condition > 1e6
    scaled = solve(hover_like(delta=1e-3)[0], epsilon=1e-9, rcond=1e-5)
    assert scaled.success and scaled.history[0].rank == 3 and scaled.history[0].condition < 1e6


def test_newton_step_reports_condition_and_rank():
    J = np.array([[1.0, 1.0], [1.0, 1.0 + 1e-6]])
    ns = newton_step(J, np.array([1.0, 2.0]))
    assert ns.rank == 2 and not ns.singular and ns.condition == pytest.approx(4e6, rel=1e-3)
    np.testing.assert_allclose(J @ ns.dx, [-1.0, -2.0], rtol=1e-6)
    ns = newton_step(np.zeros((2, 2)), np.array([1.0, 2.0]))
    assert ns.rank == 0 and ns.singular and np.all(ns.dx == 0) and math.isinf(ns.condition)


# --------------------------------------------------------------------------- (7) batching


@pytest.mark.parametrize(("method", "runs"), [("forward", 4), ("central", 7), ("forward2", 7)])
def test_one_evaluate_call_per_iteration(method, runs):
    p = nonlinear_problem(max_step=0.5)
    res = solve(p, np.zeros(3), jacobian=method, epsilon=1e-10)
    assert res.success
    assert len(p.calls) == res.nit + 1 == res.ncalls
    for (X, _), h in zip(p.calls, res.history, strict=True):
        assert X.shape == (runs, 3)
        np.testing.assert_array_equal(X[0], h.x)  # the base run is the iterate
    assert res.nsim == runs * len(p.calls)


def test_warm_start_passes_the_base_state():
    p = Recorder(nonlinear_problem().fun, nonlinear_problem().variables, states=True)
    res = solve(p, np.zeros(3), epsilon=1e-10, warm_start=True, initial_state="cold")
    assert res.success
    assert p.calls[0][1] == "cold"
    for (_, warm), h in zip(p.calls[1:], res.history[:-1], strict=True):
        assert warm == ("state", tuple(h.x))
    assert res.state == ("state", tuple(res.x))
    p2 = Recorder(p.fun, p.variables, states=True)
    solve(p2, np.zeros(3), epsilon=1e-10)
    assert all(w is None for _, w in p2.calls)


def test_to_dict_is_json():
    res = solve(nonlinear_problem(), np.zeros(3), epsilon=1e-10)
    d = res.to_dict()
    text = json.dumps(d, allow_nan=False)
    back = json.loads(text)
    assert back["success"] is True and back["reason"] == "converged" and back["status"] == 0
    assert back["x"] == pytest.approx(res.x.tolist())
    assert len(back["history"]) == len(res.history)
    np.testing.assert_allclose(back["history"][0]["jacobian"], res.history[0].jacobian)
    assert back["variable_names"] == ["x0", "x1", "x2"]
    assert "history" not in res.to_dict(include_history=False)
    assert "TrimResult(success=True" in repr(res)


def test_trim_package_imports_nothing_else_from_rotortrim():
    code = (
        "import sys, rotortrim.solver; "
        "print([m for m in sys.modules if m.startswith('rotortrim') and not m.startswith('rotortrim.solver')])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    # the package root imports nothing itself (its public names load on first use)
    assert set(eval(out)) == {"rotortrim"}


# --------------------------------------------------------------------------- (8) strategy registries


def test_registries_hold_the_builtin_strategies_and_serve_as_choices():
    import argparse

    assert list(LIMITERS) == ["componentwise", "uniform", "box", "none"]
    assert list(GLOBALIZATIONS) == ["none", "backtracking"]
    assert list(JACOBIAN_UPDATES) == ["none", "reuse", "broyden"]
    parser = argparse.ArgumentParser()
    parser.add_argument("--limiter", choices=LIMITERS)
    parser.add_argument("--globalization", choices=GLOBALIZATIONS)
    parser.add_argument("--jacobian-update", choices=JACOBIAN_UPDATES)
    args = parser.parse_args(
        ["--limiter", "box", "--globalization", "backtracking", "--jacobian-update", "broyden"]
    )
    assert (args.limiter, args.globalization, args.jacobian_update) == ("box", "backtracking", "broyden")
    assert "{componentwise,uniform,box,none}" in parser.format_help()
    with pytest.raises(SystemExit):
        parser.parse_args(["--limiter", "nope"])
    with pytest.raises(ValueError, match="unknown limiter 'nope'; known: componentwise, uniform, box, none"):
        limit_step(np.ones(2), np.ones(2), "nope")
    with pytest.raises(ValueError, match="needs the Jacobian"):
        limit_step(np.array([2.0]), np.array([1.0]), "box")


def test_user_registered_limiter_is_used():
    seen = []

    @register_limiter("half")
    def half(dx, max_step, J, r, x_scale, r_scale):
        seen.append(tuple(None if a is None else a.shape for a in (J, r, x_scale, r_scale)))
        return 0.5 * dx, np.ones(dx.shape, dtype=bool)

    try:
        assert LIMITERS["half"] is half and "half" in LIMITERS
        res = solve(
            nonlinear_problem(max_step=math.inf), np.zeros(3), epsilon=1e-8, limiter="half", max_iterations=60
        )
        assert res.success and res.options["limiter"] == "half"
        assert len(seen) == res.nit and seen[0] == ((3, 3), (3,), (3,), (3,))
        for h in res.history[:-1]:
            np.testing.assert_allclose(h.step, 0.5 * h.newton_step, rtol=1e-12, atol=1e-15)
            assert h.limited.all()
        # through limit_step the Jacobian, residuals and scales may be left out
        np.testing.assert_allclose(limit_step(np.array([1.0, -4.0]), np.ones(2), "half")[0], [0.5, -2.0])
        assert seen[-1] == (None, None, None, None)
        # linear convergence: the residual halves per iteration
        assert 20 < res.nit < 40
    finally:
        LIMITERS.pop("half", None)
    with pytest.raises(ValueError, match="unknown limiter 'half'"):
        solve(nonlinear_problem(), limiter="half")


def test_user_registered_globalization_and_jacobian_update_are_used():
    class ThirdOfTheWay(Globalization):
        """Always take a third of the step, evaluated separately."""

        name = "third"

        def __init__(self, *, max_backtracks=4, **options):
            self.options = options

        def globalize(self, current, dx, trial, evaluate, record):
            record.trials.append({"alpha": 1.0, "norm": trial.norm, "rejected": "third"})
            return 1.0 / 3.0, evaluate(current.x + dx / 3.0)

    class Frozen(JacobianUpdate):
        """Keep the first Jacobian for good."""

        name = "frozen"
        source = "frozen"

        def difference_next(self, age):
            return False

        def update(self, J, dx, dr, x_scale):
            return J

    register_globalization(ThirdOfTheWay)
    register_jacobian_update(Frozen)
    try:
        p, x_true = linear_problem()
        res = solve(p, epsilon=1e-6, globalization="third", jacobian_update="frozen", max_iterations=60)
        assert res.success and res.options["globalization"] == "third"
        np.testing.assert_allclose(res.x, x_true, atol=1e-5)
        # one stencil at x0, then two calls per step (the full trial and the third), no Jacobian after x0
        assert res.ncalls == 1 + 2 * res.nit and res.nsim == 4 + 2 * res.nit
        assert all(h.alpha == pytest.approx(1.0 / 3.0) and h.trials for h in res.history[:-1])
        assert {h.jacobian_source for h in res.history[1:]} == {"frozen"}
        # the strategies got the solver's options
        g = GLOBALIZATIONS["third"](**res.options)
        assert g.options["epsilon"] == 1e-6 and g.options["limiter"] == "componentwise"
    finally:
        GLOBALIZATIONS.pop("third", None)
        JACOBIAN_UPDATES.pop("frozen", None)


def test_a_strategy_can_stop_the_solve():
    class Refuse(Globalization):
        name = "refuse"

        def globalize(self, current, dx, trial, evaluate, record):
            raise TrimStop(TrimStatus.STALLED, "refused")

    register_globalization(Refuse)
    try:
        res = solve(linear_problem()[0], epsilon=1e-10, globalization="refuse")
        assert (
            res.reason == "stalled"
            and res.message.startswith("refused")
            and res.x.tolist() == [0.0, 0.0, 0.0]
        )
    finally:
        GLOBALIZATIONS.pop("refuse", None)


def test_register_checks_its_arguments():
    with pytest.raises(TypeError, match="Globalization subclass"):
        register_globalization(JacobianUpdate)
    with pytest.raises(TypeError, match="JacobianUpdate subclass"):
        register_jacobian_update(lambda: None)
    with pytest.raises(ValueError, match="non-empty string"):
        register_globalization(Globalization)  # no name
    with pytest.raises(ValueError, match="non-empty string"):
        register_limiter("", lambda *a: a)
    with pytest.raises(TypeError, match="callable"):
        register_limiter("x", 3)
    assert "x" not in LIMITERS and "" not in GLOBALIZATIONS


# --------------------------------------------------------------------------- (9) argument checks


@pytest.mark.parametrize(
    ("option", "value", "error", "message"),
    [
        ("max_iterations", math.inf, TypeError, r"max_iterations must be an integer >= 0; got inf \(float\)"),
        ("max_iterations", 2.5, TypeError, r"max_iterations must be an integer >= 0; got 2.5 \(float\)"),
        ("max_iterations", 3.0, TypeError, r"max_iterations must be an integer >= 0; got 3.0"),
        ("max_iterations", True, TypeError, r"max_iterations must be an integer >= 0; got True \(bool\)"),
        ("max_iterations", "20", TypeError, r"max_iterations must be an integer >= 0; got '20' \(str\)"),
        ("max_iterations", -1, ValueError, r"max_iterations must be an integer >= 0; got -1$"),
        ("epsilon", "1e-3", TypeError, r"epsilon must be a finite number >= 0; got '1e-3' \(str\)"),
        ("epsilon", math.nan, ValueError, r"epsilon must be a finite number >= 0; got nan"),
        ("epsilon", math.inf, ValueError, r"epsilon must be a finite number >= 0; got inf"),
        ("epsilon", -1, ValueError, r"epsilon must be a finite number >= 0; got -1"),
        ("epsilon", None, TypeError, r"epsilon must be a finite number >= 0; got None \(NoneType\)"),
        ("epsilon", False, TypeError, r"epsilon must be a finite number >= 0; got False \(bool\)"),
        ("max_jacobian_age", 0, ValueError, r"max_jacobian_age must be an integer >= 1; got 0"),
        ("max_backtracks", 1.5, TypeError, r"max_backtracks must be an integer >= 0; got 1.5"),
        ("refresh_ratio", 0.0, ValueError, r"refresh_ratio must be a number in \(0, 1\]; got 0.0"),
        ("refresh_ratio", "0.5", TypeError, r"refresh_ratio must be a number in \(0, 1\]; got '0.5'"),
        ("rcond", -1e-3, ValueError, r"rcond must be a finite number >= 0; got -0.001"),
        ("warm_start", 1, TypeError, r"warm_start must be True or False; got 1 \(int\)"),
        ("probe_convergence", "yes", TypeError, r"probe_convergence must be True or False; got 'yes'"),
        ("limiter", "nope", ValueError, r"unknown limiter 'nope'; known: componentwise, uniform, box, none"),
        (
            "limiter",
            None,
            TypeError,
            r"limiter must be a name, one of componentwise, uniform, box, none; got None",
        ),
        ("globalization", "armijo", ValueError, r"unknown globalization 'armijo'; known: none, backtracking"),
        (
            "jacobian_update",
            ["reuse"],
            TypeError,
            r"jacobian_update must be a name, one of none, reuse, broyden",
        ),
        ("norm", "max", ValueError, r"unknown norm 'max'; known: raw, scaled"),
        ("jacobian", 5, TypeError, r"jacobian must be a registered name .*; got 5 \(int\)"),
        ("jacobian", "nope", ValueError, r"unknown Jacobian method 'nope'"),
        ("callback", "print", TypeError, r"callback must be callable or None; got 'print' \(str\)"),
        (
            "max_step",
            "0.5",
            TypeError,
            r"max_step must be a number or one number per variable, each > 0 .*; got '0.5' \(str\)",
        ),
        ("max_step", True, TypeError, r"max_step must be a number or .*; got True"),
        ("max_step", -1.0, ValueError, r"max_step must be > 0 \(inf for no limit\); got -1.0"),
        ("max_step", math.nan, ValueError, r"max_step must be > 0 \(inf for no limit\); got nan"),
        (
            "max_step",
            [0.5, 0.5],
            ValueError,
            r"max_step must be a number or one number per variable.* \(3 variables here\); got shape \(2,\)",
        ),
    ],
)
def test_invalid_options_raise_naming_option_value_and_what_is_allowed(option, value, error, message):
    p, _ = linear_problem()
    with pytest.raises(error, match=message):
        solve(p, **{option: value})
    assert p.calls == []  # nothing was evaluated


def test_numpy_scalars_are_accepted():
    p, x_true = linear_problem()
    res = solve(
        p,
        epsilon=np.float64(1e-10),
        max_iterations=np.int64(5),
        rcond=np.float32(1e-10),
        max_jacobian_age=np.int32(3),
        refresh_ratio=np.float64(0.5),
        max_backtracks=np.uint8(2),
        warm_start=np.bool_(False),
        max_step=np.float64(10.0),
    )
    assert res.success and res.nit == 1
    assert type(res.options["max_iterations"]) is int and type(res.options["epsilon"]) is float
    json.dumps(res.to_dict(), allow_nan=False)
    res = solve(linear_problem()[0], epsilon=0, max_iterations=3, max_step=np.array([1.0, 2.0, np.inf]))
    assert res.options["max_step"] == [1.0, 2.0, math.inf]


# --------------------------------------------------------------------------- (10) pinned iteration histories
#
# The iteration history of a small deterministic problem under every limiter x globalization x Jacobian
# update x probe_convergence combination (and warm starts with a state-carrying variant), pinned to the
# values the solver gave before its step logic was split into registered strategies (the pins at epsilon
# 1e-9 of that time are, on the machine that wrote them, a bit-for-bit extension of these at PIN_EPSILON).
# Regenerate (only after a deliberate change of behaviour) with:
#     PYTHONPATH=src python tests/test_trim_solver.py --write-pins
#
# What is pinned, and how (the rule that makes the pins hold on any IEEE-754 machine):
#
# * Decisions exactly: status, message (its numbers masked), iterations, runs, right-hand sides, calls, best
#   iterate, Jacobian source, limited variables, backtracking alphas (powers of 1/2) and why each trial was
#   rejected.
# * Values to a tolerance derived from the problem. Nothing here is exact across machines: numpy's
#   OpenBLAS picks its kernels at run time (OPENBLAS_CORETYPE, FMA or not), so the SVD of the Newton step
#   differs in the last bits. What amplifies those bits is the forward-difference Jacobian: a residual
#   evaluated with a rounding error eps |r| gives a column error eps |r| / h, which reaches the step
#   multiplied by the condition number kappa of the scaled Jacobian. So iterates agree to
#       tol_x = PIN_SAFETY * kappa_max * eps * |r|_max / h_min      (eps = 2.2e-16, double precision)
#   (kappa_max the largest finite condition number of the history, |r|_max its largest residual norm,
#   h_min the smallest perturbation), and residual norms, which move by |J| dx, to |J|_max tol_x. For a
#   converging history tol_x is about 1e-7; the limiter-free histories without backtracking that bounce
#   between two points (kappa to 4e4, norms to 850) are sensitive for real (0.02 apart between OpenBLAS
#   kernels, tol_x 0.07): what they pin is their decisions, and their best iterate up to the ties of the
#   cycle (its points' norms agree within tol_r, so which of them is the smallest is rounding).
# * Every decision sits far from its threshold, so rounding cannot flip it: each pinned history keeps its
#   norms a factor PIN_EPSILON_MARGIN from epsilon (converged: the last below, every earlier one above),
#   each norm ratio between iterates, and of every trial to its iterate, further than PIN_DECISION_MARGIN
#   from 1 (backtracking, stale-Jacobian retries) and from the refresh ratio, and each unlimited step
#   component further than PIN_DECISION_MARGIN from its max_step (the limiter). The margins are many
#   orders of magnitude above tol_x; :func:`test_pinned_decisions_sit_away_from_their_thresholds` checks
#   them on the pins themselves, so a regenerated pin set cannot sit on a threshold either.

PINS = Path(__file__).resolve().parent / "data" / "trim_solver_pins.json"
PIN_LIMITERS = ("componentwise", "uniform", "box", "none")
PIN_GLOBALIZATIONS = ("none", "backtracking")
PIN_UPDATES = ("none", "reuse", "broyden")
PIN_EPSILON = 7e-9  # every converged pinned history stays at least PIN_EPSILON_MARGIN away from it
PIN_PERTURBATION = 1e-6
PIN_SAFETY = 10.0
PIN_EPSILON_MARGIN = 2.0
PIN_DECISION_MARGIN = 1e-4
PIN_REFRESH_RATIO = 0.5  # solve()'s default refresh_ratio


def _pin_fun(x):
    """Root at (1, 0.5, -0.25); the arctan makes plain Newton overshoot from x0 = 4."""
    c1 = 0.5 + 0.05 * 0.5**3 - 0.3 + 0.2 * -0.25
    c2 = 2.0 * -0.25 + 0.3 * math.tanh(1.0) + 0.1 * (-0.25) ** 3
    return np.array(
        [
            math.atan(2.0 * (x[0] - 1.0)) + 0.1 * (x[1] - 0.5),
            x[1] + 0.05 * x[1] ** 3 - 0.3 * x[0] + 0.2 * x[2] - c1,
            2.0 * x[2] + 0.3 * math.tanh(x[0]) + 0.1 * x[2] ** 3 - c2,
        ]
    )


def _pin_variables():
    return [
        Variable("a", max_step=1.5, perturbation=PIN_PERTURBATION),
        Variable("b", max_step=0.4, perturbation=PIN_PERTURBATION, upper=2.0),
        Variable("c", max_step=0.4, perturbation=PIN_PERTURBATION, lower=-1.0),
    ]


class _StatefulPin(TrimProblem):
    """The pin problem with a model state: each run's residual carries a small transient that depends on
    the distance from its warm-start state, and the settled state is the run's own point."""

    def __init__(self):
        self.variables = tuple(_pin_variables())
        self.residuals = tuple(Residual(f"r{i}") for i in range(3))

    def evaluate(self, X, warm_start=None, stencil=None):
        w = np.zeros(3) if warm_start is None else np.asarray(warm_start, dtype=float)
        R = np.array([_pin_fun(x) + 1e-3 * np.tanh(x - w) for x in X])
        return Evaluation(R, states=[np.array(x) for x in X], rhs_evaluations=7 * len(X))


def _pin_cases():
    for lim in PIN_LIMITERS:
        for glob in PIN_GLOBALIZATIONS:
            for upd in PIN_UPDATES:
                for probe in (False, True):
                    yield (
                        f"{lim}/{glob}/{upd}/probe={probe}",
                        dict(limiter=lim, globalization=glob, jacobian_update=upd, probe_convergence=probe),
                    )
    for lim in ("componentwise", "box"):
        for glob in PIN_GLOBALIZATIONS:
            for upd in PIN_UPDATES:
                yield (
                    f"{lim}/{glob}/{upd}/warm",
                    dict(
                        limiter=lim,
                        globalization=glob,
                        jacobian_update=upd,
                        warm_start=True,
                        probe_convergence=True,
                    ),
                )


def _pin_run(options):
    if options.get("warm_start"):
        problem = _StatefulPin()
    else:
        problem = FunctionProblem(_pin_fun, _pin_variables())
    res = solve(problem, [4.0, 0.0, 0.0], epsilon=PIN_EPSILON, max_iterations=25, **options)
    return {
        "status": res.reason,
        "message": res.message,
        "nit": res.nit,
        "nsim": res.nsim,
        "nrhs": res.nrhs,
        "ncalls": res.ncalls,
        "best_iteration": res.best_iteration,
        "x": [h.x.tolist() for h in res.history],
        "norm": [h.norm for h in res.history],
        "alpha": [h.alpha for h in res.history],
        "source": [h.jacobian_source for h in res.history],
        "limited": [None if h.limited is None else h.limited.tolist() for h in res.history],
        "trials": [[(t["alpha"], t["norm"], t["rejected"]) for t in h.trials] for h in res.history],
        "condition": [None if not math.isfinite(h.condition) else h.condition for h in res.history],
        "jacobian_norm": [None if h.jacobian is None else float(np.linalg.norm(h.jacobian, 2))
                          for h in res.history],
        "newton_step": [None if h.newton_step is None else h.newton_step.tolist() for h in res.history],
    }


_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _pin_tolerances(run) -> tuple[float, float]:
    """(tol_x, tol_r) of a pinned history: the rule in the comment at the head of this section."""
    kappa = max([c for c in run["condition"] if c is not None] or [1.0])
    r_max = max(n for n in run["norm"] if math.isfinite(n))
    tol_x = PIN_SAFETY * kappa * np.finfo(float).eps * r_max / PIN_PERTURBATION
    j_max = max([j for j in run["jacobian_norm"] if j is not None] or [1.0])
    return tol_x, j_max * tol_x


def _masked(message: str) -> str:
    """A message with its numbers replaced by '#' (the numbers are values, compared to a tolerance)."""
    return _NUMBER.sub("#", message)


def _message_numbers(message: str) -> list[float]:
    return [float(t) for t in _NUMBER.findall(message)]

def _write_pins():  # pragma: no cover - maintenance helper
    PINS.parent.mkdir(exist_ok=True)
    data = {name: _pin_run(opts) for name, opts in _pin_cases()}
    PINS.write_text(json.dumps(data, indent=0) + "\n")
    print(f"wrote {len(data)} pinned histories to {PINS}")


@pytest.mark.parametrize(("name", "options"), list(_pin_cases()), ids=[n for n, _ in _pin_cases()])
def test_iteration_history_is_pinned(name, options):
    expected = json.loads(PINS.read_text())[name]
    got = json.loads(json.dumps(_pin_run(options)))  # same JSON round trip as the pins
    # decisions: exactly
    for key in ("status", "nit", "nsim", "nrhs", "ncalls", "source", "limited", "alpha"):
        assert got[key] == expected[key], key
    tol_x, tol_r = _pin_tolerances(expected)
    # the best iterate: exactly, unless other iterates tie with it within tol_r (a cycle between two
    # points), when any of the tied iterates is the right answer
    best = expected["norm"][expected["best_iteration"]]
    tied = [k for k, n in enumerate(expected["norm"]) if abs(n - best) <= tol_r]
    assert got["best_iteration"] in tied, "best_iteration"
    assert _masked(got["message"]) == _masked(expected["message"])
    # (the message names the best iterate: the same up to the ties above)
    got["message"] = got["message"].replace(f"best iterate ({got['best_iteration']},",
                                            f"best iterate ({expected['best_iteration']},")
    assert [[(a, r) for a, _, r in t] for t in got["trials"]] == [
        [(a, r) for a, _, r in t] for t in expected["trials"]
    ]
    # values: to the tolerance the problem sets (the rule above)
    if expected["status"] == "converged":
        assert tol_x < 1e-6  # the rule still makes a sharp test of a converging history
    assert len(got["x"]) == len(expected["x"])
    np.testing.assert_allclose(got["x"], expected["x"], rtol=0, atol=tol_x)
    np.testing.assert_allclose(got["norm"], expected["norm"], rtol=0, atol=tol_r)
    for g, e in zip(got["trials"], expected["trials"], strict=True):
        np.testing.assert_allclose([n for _, n, _ in g], [n for _, n, _ in e], rtol=0, atol=tol_r)
    # the message's numbers are norms, iteration counts and epsilon: within the norms' tolerance
    np.testing.assert_allclose(_message_numbers(got["message"]), _message_numbers(expected["message"]),
                               rtol=1e-3, atol=tol_r)


@pytest.mark.parametrize(("name", "options"), list(_pin_cases()), ids=[n for n, _ in _pin_cases()])
def test_pinned_decisions_sit_away_from_their_thresholds(name, options):
    """Each decision of a pinned history is far from its threshold (see the rule above the pins)."""
    pin = json.loads(PINS.read_text())[name]
    norms = pin["norm"]
    if pin["status"] == "converged":
        assert norms[-1] * PIN_EPSILON_MARGIN <= PIN_EPSILON, "the converged norm is near epsilon"
    else:
        assert norms[-1] >= PIN_EPSILON * PIN_EPSILON_MARGIN
    assert all(n >= PIN_EPSILON * PIN_EPSILON_MARGIN for n in norms[:-1]), "an earlier norm is near epsilon"
    margin = PIN_DECISION_MARGIN
    for a, b in zip(norms[:-1], norms[1:], strict=True):
        rho = b / a
        assert abs(rho - 1.0) > margin and abs(rho - PIN_REFRESH_RATIO) > margin * PIN_REFRESH_RATIO, rho
    for n, trials in zip(norms, pin["trials"], strict=True):
        for _, tn, _ in trials:
            assert not math.isfinite(tn) or abs(tn / n - 1.0) > margin, (tn, n)
    max_step = np.array([v.max_step for v in _pin_variables()])
    for step in pin["newton_step"]:
        if step is not None:
            ratio = np.abs(step) / max_step
            assert np.all(np.abs(ratio - 1.0) > margin), ratio
    tol_x, _ = _pin_tolerances(pin)
    if pin["status"] == "converged":  # the margins are far above what rounding moves
        assert margin > 100 * tol_x / min(max_step)


if __name__ == "__main__":  # pragma: no cover
    if "--write-pins" in sys.argv:
        _write_pins()


def test_problem_without_the_stencil_keyword_is_refused_before_any_run():
    class Old(TrimProblem):
        variables = (Variable("a"),)
        residuals = (Residual("r"),)
        calls = 0

        def evaluate(self, X, warm_start=None):
            Old.calls += 1
            return X - 1.0

    with pytest.raises(TypeError, match=r"Old.evaluate must accept the keyword arguments warm_start and stencil"):
        solve(Old())
    assert Old.calls == 0
    with pytest.raises(TypeError, match="problem must be a TrimProblem"):
        solve(lambda x: x)
