"""The cost of a trim counted in main-rotor revolutions (issue 21): the counter, end to end."""

import numpy as np
import pytest

from rotortrim.aircraft import load_aircraft
from rotortrim.problems.front import trim
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.methods import TABLEAUX
from rotortrim.solver import Evaluation, Residual, TrimProblem, Variable, solve
from rotortrim.sweeps import sweep


@pytest.fixture(scope="module")
def bell():
    return load_aircraft("bell206")


def _rhs_per_revolution(res) -> int:
    s = res.problem.settings
    return len(TABLEAUX[s.integrator][1]) * s.steps_per_rev


def test_revolutions_are_the_right_hand_sides_in_whole_revolutions(bell):
    res = trim(bell, FlightCondition(speed_m_s=30.0))
    assert res.success
    # every run is whole revolutions of the main rotor at the settings' steps per revolution
    assert res.revolutions > 0
    assert res.revolutions * _rhs_per_revolution(res) == res.nrhs
    d = res.to_dict(include_history=False)
    assert d["revolutions"] == res.revolutions
    # the history records the running count, ending at or below the total
    counts = [h.nrev for h in res.result.history]
    assert counts == sorted(counts) and counts[-1] <= res.revolutions


def test_sweep_reports_revolutions_per_point(bell):
    ds = sweep(bell, speed=[0.0, 10.0], executor="serial")
    assert "revolutions" in ds
    revs = np.asarray(ds["revolutions"].values)
    rhs = np.asarray(ds["rhs_evaluations"].values)
    assert np.all(revs > 0)
    assert np.array_equal(revs * 108, rhs)  # rk3 (3 stages) x 36 steps per revolution


class _Counted(TrimProblem):
    """A linear problem that says it simulated 2 revolutions per run."""

    variables = (Variable("a"), Variable("b"))
    residuals = (Residual("ra"), Residual("rb"))

    def evaluate(self, X, warm_start=None, stencil=None):
        X = np.atleast_2d(X)
        R = X @ np.array([[2.0, 1.0], [0.5, 3.0]]).T - np.array([1.0, 2.0])
        return Evaluation(residuals=R, revolutions=2 * X.shape[0])


def test_solver_sums_the_problems_revolutions():
    res = solve(_Counted())
    assert res.success
    assert res.nrev == 2 * res.nsim
