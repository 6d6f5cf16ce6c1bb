"""The solver stops a trim whose runs do not settle (``solve(settle_window=...)``, issue 21 item 5): once the norm
stalls, the best iterate's run continued from its own end state tells a model that has not settled within its runs
from one that converges slowly or has no root; more iterations on unsettled runs cannot converge, so the trim stops
there (status ``not_settling``), and a rotorcraft trim is solved again with longer runs
(:func:`rotortrim.problems.front.solve_predicted`) without the second solve the fallback Jacobian update would take.
Also here: the bell206 past its tail rotor's stops, whose quasi-static flap harmonics no longer creep there."""

from __future__ import annotations

import re

import numpy as np
import pytest
from test_diagnosis import Rows

import rotortrim
from rotortrim.problems.rotorcraft import SOLVER_DEFAULTS, TrimSettings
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


def test_a_lagging_rotor_without_extrapolation_stops_early_and_is_solved_again():
    """The uh60a at 60 kt with the periodic-state extrapolation off: its lag mode (e-folding in about 16
    revolutions) leaves 2-revolution runs unsettled; the check stops the first solve, no fallback solve follows,
    and the longer runs converge."""
    res = rotortrim.trim("uh60a", speed_m_s=60.0 * 0.514444, settings=TrimSettings(extrapolation="off"))
    assert res.success and res.status == 0, res.message
    m = re.search(r"the runs did not settle, not_settling after (\d+) iterations\)", res.message)
    assert m and int(m.group(1)) < 20 and "after 'broyden'" not in res.message, res.message


@pytest.mark.parametrize("speed", [67.0, 70.0])
def test_bell206_past_its_tail_rotor_stops_settles_without_a_retry(speed):
    """The teetering tail rotor on its +-10 deg stops: its quasi-static flap harmonics relax with the stops'
    stiffness in harmonic coordinates (rotortrim.model.rotor.quasi_static_flap_rates), so the default runs settle
    and the trim converges, beyond the stops, with no second solve (with the stops' mean stiffness on every harmonic
    the beta_1s harmonic crept for about 30 revolutions: 67 m/s failed after 1,813 revolutions, 70 m/s took 809)."""
    res = rotortrim.trim("bell206", speed_m_s=speed)
    assert res.success and res.status == STATUS_BEYOND_LIMITS, res.message
    assert "solved again" not in res.message and "after 'broyden'" not in res.message, res.message
    tail = [lim for lim in res.verdict.limits if lim.name == "tail.flapping"]
    assert tail and all(abs(lim.value) > 10.0 for lim in tail), res.verdict.text
