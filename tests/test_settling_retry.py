"""A trim whose runs do not settle is solved once more with longer runs (rotortrim.problems.front.solve_predicted,
TrimSettings.settling): the step an engineer takes by hand after the diagnosis ``not_settling``.

The case: bell206 at 70 m/s (136 kt, beyond a 206B's never-exceed speed), whose teetering tail rotor flaps into its
+-10 deg stops. With the default runs (2 cold, 2 warm, 1 averaged revolution) the norm stalls and the solver's settling
check (solve(settle_window=4), tests/test_settle_window.py) stops the trim not_settling; with longer runs it converges
to the model's equilibrium, the tail rotor flapping about 14 deg, beyond its stops: the honest answer is "converged
beyond the limits", not a failure.
"""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

import rotortrim
from rotortrim.cli.main import main
from rotortrim.problems import front
from rotortrim.problems import rotorcraft as rc
from rotortrim.problems.rotorcraft import SETTLING_REVOLUTIONS, TrimSettings
from rotortrim.solver.verdict import STATUS_BEYOND_LIMITS


def test_settling_doubles_every_run_and_keeps_the_integrator():
    s = TrimSettings().settling()
    assert (s.cold_revolutions, s.warm_revolutions, s.average_revolutions) == (4, 4, 2)
    assert SETTLING_REVOLUTIONS == (4, 3, 2)
    assert s.small_step_runs == 4 and s.stencil_revolutions == 2
    base = TrimSettings(cold_revolutions=5, warm_revolutions=3, average_revolutions=2, integrator="rk4",
                        steps_per_rev=48, extrapolation="on", extrapolation_degree=2)
    s = base.settling()
    assert (s.cold_revolutions, s.warm_revolutions, s.average_revolutions, s.stencil_revolutions) == (10, 6, 4, 4)
    assert (s.integrator, s.steps_per_rev, s.extrapolation, s.extrapolation_degree) == ("rk4", 48, "on", 2)
    # never beyond a run's longest (limits.INPUTS["trim_revolutions"]): there the settings stay as they are
    s = TrimSettings(cold_revolutions=9000, warm_revolutions=6000, average_revolutions=5000).settling()
    assert (s.cold_revolutions, s.warm_revolutions, s.average_revolutions) == (10000, 10000, 10000)
    top = TrimSettings(cold_revolutions=10000, warm_revolutions=10000, average_revolutions=10000,
                       stencil_revolutions=10000, small_step_revolutions=10000)
    assert top.settling() == top


def test_a_trim_whose_runs_do_not_settle_is_solved_again_and_converges_beyond_its_stops():
    res = rotortrim.trim("bell206", speed_m_s=70.0)
    assert res.success and res.status == STATUS_BEYOND_LIMITS, res.message
    assert "solved again from the best iterate with runs of 4 cold, 4 warm and 2 averaged revolutions" in res.message
    assert res.problem.settings == TrimSettings().settling()
    tail = [lim for lim in res.verdict.limits if lim.name == "tail.flapping"]
    assert tail and all(abs(lim.value) > 10.0 for lim in tail), res.verdict.text  # beyond the +-10 deg stops
    # the first solve stopped by the settling check, before its 20 iterations and with no fallback solve
    m = re.search(r"the runs did not settle, not_settling after (\d+) iterations\)", res.message)
    assert m and int(m.group(1)) < 20 and "after 'broyden'" not in res.message, res.message
    # both solves counted: more than the retry's own (RK3, 36 steps a revolution: 108 right-hand sides each, the
    # twin's counted apart)
    assert res.result.nrev > res.result.history[-1].nrev and res.result.nrhs == res.result.nrev * 108


def test_a_trim_that_converges_is_not_solved_again():
    res = rotortrim.trim("bell206", speed_m_s=30.0)
    assert res.status == 0 and "solved again" not in res.message
    assert res.problem.settings == TrimSettings()


def test_a_second_failure_keeps_the_first_result_and_counts_both(monkeypatch):
    monkeypatch.setattr(rc.TrimSettings, "settling", lambda self: self)  # no second solve: the first alone
    first = rotortrim.trim("bell206", speed_m_s=70.0)
    assert not first.success and "solved again" not in first.message and first.result.reason == "not_settling"
    # a retry that cannot converge: runs of 1 revolution, one iteration to an epsilon no trim reaches
    monkeypatch.setattr(rc.TrimSettings, "settling", lambda self: dataclasses.replace(
        self, cold_revolutions=1, warm_revolutions=1, average_revolutions=1, small_step_revolutions=1))
    real_solve = front.solve

    def solve(problem, x0, **kw):
        if problem.settings.cold_revolutions == 1:
            kw = {**kw, "max_iterations": 1, "epsilon": 1e-12}
        return real_solve(problem, x0, **kw)

    monkeypatch.setattr(front, "solve", solve)
    res = rotortrim.trim("bell206", speed_m_s=70.0)
    assert not res.success and res.diagnosis.kind == "not_settling"
    assert "solved again from the best iterate with runs of 1 cold, 1 warm and 1 averaged revolutions: ended" \
        in res.message
    assert res.problem.settings == TrimSettings()
    assert res.result.nit == first.result.nit < 20  # the first solve's result, kept
    np.testing.assert_array_equal(res.x, first.x)
    assert res.result.nrev > first.result.nrev and res.result.nsim > first.result.nsim  # both solves counted


@pytest.mark.parametrize("flag", ["--json"])
def test_the_command_line_reports_the_runs_that_gave_the_trim(flag, capsys):
    code = main(["trim", "--aircraft", "bell206", "--speed", "70", flag, "-"])
    out = json.loads(capsys.readouterr().out)
    assert code == 3  # converged beyond the limits (rotortrim.solver.verdict)
    assert out["status"] == "beyond_limits"
    runs = {k: out["integrator"][k] for k in ("cold_revolutions", "warm_revolutions", "average_revolutions")}
    assert runs == {"cold_revolutions": 4, "warm_revolutions": 4, "average_revolutions": 2}
