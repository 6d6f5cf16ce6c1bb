"""The solver pieces a sweep's continuation uses: a given starting Jacobian, and the bounded least squares of
the "box" limiter (ported from SciPy so that the solver does not import scipy.optimize)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from rotortrim.solver import Evaluation, Residual, TrimProblem, Variable, solve
from rotortrim.solver.bvls import bvls


class Counter(TrimProblem):
    """A row function; records the size of every batch."""

    def __init__(self, fun, n):
        self.fun = fun
        self.variables = tuple(Variable(f"x{i}", perturbation=1e-7) for i in range(n))
        self.residuals = tuple(Residual(f"r{i}") for i in range(n))
        self.batches: list[int] = []

    def evaluate(self, X, warm_start=None, stencil=None):
        self.batches.append(len(X))
        return Evaluation(np.array([self.fun(x) for x in X]), rhs_evaluations=len(X))


A = np.array([[4.0, 1.0, 0.5], [1.0, 3.0, -1.0], [0.2, -0.5, 2.0]])
B = np.array([1.0, -2.0, 0.5])


def test_exact_initial_jacobian_solves_a_linear_problem_without_perturbation_runs():
    p = Counter(lambda x: A @ x - B, 3)
    res = solve(p, np.zeros(3), epsilon=1e-12, initial_jacobian=A, probe_convergence=True)
    assert res.success and res.nit == 1
    # the start alone, then the probe of the Newton step: no finite-difference stencil at all
    assert p.batches == [1, 1]
    np.testing.assert_allclose(res.x, np.linalg.solve(A, B), rtol=0, atol=1e-12)
    assert res.history[0].jacobian_source == "initial"
    np.testing.assert_array_equal(res.jac, A)  # the last Jacobian of the solve is the one given


def test_a_wrong_initial_jacobian_is_retried_from_a_fresh_one():
    p = Counter(lambda x: A @ x - B, 3)
    wrong = -A  # every step from it goes uphill: the step must be rejected and the Jacobian refreshed
    res = solve(p, np.zeros(3), epsilon=1e-10, initial_jacobian=wrong)
    assert res.success, res.message
    assert res.history[0].trials and res.history[0].trials[0]["rejected"] == "stale_jacobian"
    # the start alone, the rejected step (evaluated with its stencil: the paper's update differences every
    # new iterate), then the fresh stencil about the start (its 3 perturbed runs; the base is known)
    assert p.batches[:3] == [1, 4, 3]
    np.testing.assert_allclose(res.x, np.linalg.solve(A, B), atol=1e-9)


def test_initial_jacobian_checked_before_any_run():
    p = Counter(lambda x: A @ x - B, 3)
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        solve(p, np.zeros(3), initial_jacobian=np.eye(2))
    with pytest.raises(ValueError, match="finite"):
        solve(p, np.zeros(3), initial_jacobian=np.full((3, 3), np.nan))
    assert p.batches == []


@pytest.mark.parametrize("seed", range(40))
def test_bvls_is_scipy_lsq_linear_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(3, 8))
    n = int(rng.integers(2, m + 1))
    Js = rng.normal(size=(m, n)) * rng.choice([1e-3, 1.0, 30.0], size=n)
    b = rng.normal(size=m) * 10.0
    lim = rng.uniform(0.05, 2.0, size=n)
    ref = lsq_linear(Js, b, bounds=(-lim, lim), method="bvls", tol=1e-12).x
    got = bvls(Js, b, -lim, lim, tol=1e-12)
    np.testing.assert_array_equal(got, ref)
    assert np.all(np.abs(got) <= lim * (1 + 1e-12))  # on a bound up to round-off (the limiter clips)


def test_the_solver_no_longer_imports_scipy_optimize():
    import subprocess
    import sys

    code = "import sys, rotortrim.solver; print('scipy.optimize' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
