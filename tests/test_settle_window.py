"""The solver stops a trim whose runs do not settle (``solve(settle_window=...)``, issue 21 item 5): once the norm
stalls, the best iterate's run continued from its own end state tells a model that has not settled within its runs
from one that converges slowly or has no root; more iterations on unsettled runs cannot converge, so the trim stops
there (status ``not_settling``), and a rotorcraft trim is solved again with longer runs
(:func:`rotortrim.problems.front.solve_predicted`) without the second solve the fallback Jacobian update would take."""

from __future__ import annotations

import numpy as np
import pytest
from test_diagnosis import Rows

import rotortrim
from rotortrim.problems.rotorcraft import SOLVER_DEFAULTS
from rotortrim.solver import TrimStatus, Variable, solve
from rotortrim.solver.newton import STALL_RATIO
from rotortrim.solver.verdict import STATUS_BEYOND_LIMITS


def _kicked():
    """r0 = x0 - 1 + 0.8 s with s the run's start state, which flips sign every run: the Newton step chases the last
    run's kick and the norm stays at 0.8 or more (never half its start, 1)."""
    return Rows(lambda x: [x[0] - 1.0, x[1]], [Variable("x0"), Variable("x1")], state_kick=0.8)


def test_the_status_and_the_default():
    assert TrimStatus.NOT_SETTLING == 10 and TrimStatus.NOT_SETTLING.reason == "not_settling"
    assert STALL_RATIO == 0.5
    assert SOLVER_DEFAULTS["settle_window"] == 4


def test_a_model_that_never_settles_stops_at_its_first_stall_and_skips_the_fallback():
    res = solve(_kicked(), [0.0, 0.0], max_iterations=20, warm_start=True, settle_window=3,
                jacobian_update="broyden", fallback_update="none")
    plain = solve(_kicked(), [0.0, 0.0], max_iterations=20, warm_start=True, jacobian_update="broyden",
                  fallback_update="none")
    assert res.status == TrimStatus.NOT_SETTLING and not res.success
    assert res.diagnosis is not None and res.diagnosis.kind == "not_settling"
    assert res.nit == 3  # the norm never halves: the first window stalls
    assert res.message.startswith("the norm stalled for 3 iterations") and "does not settle" in res.message
    assert "after 'broyden'" not in res.message  # no second solve with the fallback update
    assert plain.nit == 20 and "after 'broyden'" in plain.message and plain.diagnosis.kind != "not_settling"
    assert res.nsim < plain.nsim / 4


def test_the_settling_probe_is_the_diagnosis_probe():
    """One run, counted, whether or not the failure is probed again: the diagnosis takes the check's probe."""
    a = solve(_kicked(), [0.0, 0.0], max_iterations=20, warm_start=True, settle_window=3, probe_failure=True)
    b = solve(_kicked(), [0.0, 0.0], max_iterations=20, warm_start=True, settle_window=3, probe_failure=False)
    assert a.nsim == b.nsim and a.diagnosis.kind == b.diagnosis.kind == "not_settling"
    assert a.diagnosis.details == b.diagnosis.details


def test_a_stall_whose_runs_settle_runs_on_to_its_own_end():
    """r = (x0^2 + 1, x1): a nonzero least-squares minimum, its runs settled: the probes (one per window, counted)
    find nothing and the trim ends as it would without the check."""
    def rows():
        return Rows(lambda x: [x[0] ** 2 + 1.0, x[1]], [Variable("x0", max_step=1.0), Variable("x1", max_step=1.0)])
    res = solve(rows(), [0.7, 0.3], max_iterations=30, settle_window=4)
    plain = solve(rows(), [0.7, 0.3], max_iterations=30)
    assert res.status == plain.status and res.nit == plain.nit == 30
    np.testing.assert_array_equal(res.x, plain.x)
    assert res.diagnosis.kind == plain.diagnosis.kind == "no_equilibrium"
    assert res.nsim > plain.nsim  # its probes


def test_a_converging_trim_never_probes():
    def rows():
        return Rows(lambda x: [x[0] ** 3 - 1.0, x[1] - x[0]], [Variable("x0", max_step=10.0), Variable("x1")])
    res = solve(rows(), [3.0, 0.0], max_iterations=30, epsilon=1e-12, settle_window=2)
    plain = solve(rows(), [3.0, 0.0], max_iterations=30, epsilon=1e-12)
    assert res.success and plain.success and res.nit == plain.nit and res.nsim == plain.nsim
    np.testing.assert_array_equal(res.x, plain.x)


@pytest.mark.parametrize(("value", "error"), [(-1, ValueError), (2.5, TypeError), (True, TypeError), ("4", TypeError)])
def test_bad_windows_are_refused(value, error):
    with pytest.raises(error, match="settle_window"):
        solve(_kicked(), [0.0, 0.0], settle_window=value)


def test_bell206_at_67_m_s_converges_beyond_its_stops():
    """The teetering tail rotor on its stops: before the check the first solve ran 20 Broyden and 20 fallback
    iterations on unsettled runs and the retry from that iterate did not converge (1,813 revolutions)."""
    res = rotortrim.trim("bell206", speed_m_s=67.0)
    assert res.success and res.status == STATUS_BEYOND_LIMITS, res.message
    assert "the runs did not settle, not_settling after" in res.message
    assert "after 'broyden'" not in res.message
