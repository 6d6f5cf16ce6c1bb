"""A trim whose runs do not settle is solved once more with longer runs (rotortrim.problems.front.solve_predicted,
TrimSettings.settling): the step an engineer takes by hand after the diagnosis ``not_settling``.

The case: the uh60a in hover with the periodic-state extrapolation turned off (``TrimSettings(extrapolation="off")``).
Its lag dampers let the blades' lag mode e-fold in about 16 main-rotor revolutions (GenHel's damper; docs/model.md),
so runs of 2 cold, 2 warm and 1 averaged revolution do not settle: the norm stalls and the solver's settling check
(solve(settle_window=4), tests/test_settle_window.py) stops the trim not_settling; with runs twice as long it
converges, within the limits.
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


UNSETTLED = {"speed_m_s": 0.0, "settings": TrimSettings(extrapolation="off")}


def test_a_trim_whose_runs_do_not_settle_is_solved_again_and_converges():
    res = rotortrim.trim("uh60a", **UNSETTLED)
    assert res.success and res.status == 0, res.message
    assert "solved again from the best iterate with runs of 4 cold, 4 warm and 2 averaged revolutions" in res.message
    assert res.problem.settings == TrimSettings(extrapolation="off").settling()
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
    first = rotortrim.trim("uh60a", **UNSETTLED)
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
    res = rotortrim.trim("uh60a", **UNSETTLED)
    assert not res.success and res.diagnosis.kind == "not_settling"
    assert "solved again from the best iterate with runs of 1 cold, 1 warm and 1 averaged revolutions: ended" \
        in res.message
    assert res.problem.settings == TrimSettings(extrapolation="off")
    assert res.result.nit == first.result.nit < 20  # the first solve's result, kept
    np.testing.assert_array_equal(res.x, first.x)
    assert res.result.nrev > first.result.nrev and res.result.nsim > first.result.nsim  # both solves counted


@pytest.mark.parametrize("flag", ["--json"])
def test_the_command_line_reports_the_runs_that_gave_the_trim(flag, capsys):
    code = main(["trim", "--aircraft", "uh60a", "--speed", "0", "--extrapolation", "off", flag, "-"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0, out["message"]
    assert out["status"] == "converged"
    runs = {k: out["integrator"][k] for k in ("cold_revolutions", "warm_revolutions", "average_revolutions")}
    assert runs == {"cold_revolutions": 4, "warm_revolutions": 4, "average_revolutions": 2}
