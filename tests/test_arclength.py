"""Sweeps through a turning point (issue 19, item 2): pseudo-arclength continuation finds where a branch turns back
(closed form) and a sweep reports the fold instead of a bare failure beyond it."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rotortrim.solver import Evaluation, Residual, TrimProblem, Variable, solve
from rotortrim.sweeps.arclength import ArclengthProblem, trace_fold


class Parabola(TrimProblem):
    """F(x, lam) = x^2 - (1 - lam): the branch x = sqrt(1 - lam) turns back at lam = 1 (x = 0)."""

    variables = (Variable("x", scale=0.1), Variable("lam", scale=0.1))
    residuals = (Residual("F"),)

    def evaluate(self, X, warm_start=None, stencil=None):
        X = np.asarray(X, dtype=float)
        return Evaluation((X[:, 0] ** 2 - (1.0 - X[:, 1]))[:, None])


def _walk(lam1, lam2, lam_fail):
    inner = Parabola()
    scale = np.array([0.1, 0.1])

    def solve_augmented(z_pred, tangent, ds, state):
        z0 = z_pred - ds * tangent * scale
        return solve(ArclengthProblem(inner, z0, tangent, ds), z_pred, epsilon=1e-12, limiter="none")

    z1 = np.array([math.sqrt(1 - lam1), lam1])
    z2 = np.array([math.sqrt(1 - lam2), lam2])
    return trace_fold(solve_augmented, z1, z2, scale, lam_fail)


def test_the_fold_of_a_parabola_is_found_where_it_is():
    fold = _walk(0.8, 0.9, 1.05)
    assert fold.found
    assert fold.value == pytest.approx(1.0, abs=2e-3)  # the parabola through three points around the extremum
    assert abs(fold.x[0]) < 0.15  # the solution nearest the fold
    assert abs(fold.near_null[0]) == pytest.approx(1.0)  # only x moves along the branch there
    # past the fold the walk follows the lower branch x = -sqrt(1 - lam), each point on the curve
    for lam, x in fold.path:
        assert x[0] ** 2 == pytest.approx(1.0 - lam, abs=1e-9)
    assert fold.path[-1][1][0] < 0


def test_no_fold_before_the_failing_value_passes_it():
    """The branch goes on past lam = 0.5: the walk passes it and says where (the two solutions around it)."""
    fold = _walk(0.2, 0.3, 0.5)
    assert not fold.found and fold.passed is not None
    a, b = fold.passed
    assert a[-1] < 0.5 <= b[-1]


def test_a_step_that_jumps_off_the_branch_is_taken_again_shorter():
    """A corrector that converges far from its step (on the hyperplane, at another part of the solution set) left
    the branch: the walk takes that step again at a quarter of its length and never puts the far point on its path,
    so the fold is still found where it is. Here the first step's solve is made to land 1.5 away (a point of the
    curve x^2 = 1 - lam, on the hyperplane's far side), beyond ARC_JUMP times its length."""
    from types import SimpleNamespace

    from rotortrim.sweeps.arclength import ARC_JUMP

    inner = Parabola()
    scale = np.array([0.1, 0.1])
    steps = []

    def solve_augmented(z_pred, tangent, ds, state):
        steps.append(ds)
        if len(steps) == 1:
            far = np.array([-math.sqrt(1.0 - 0.2), 0.2])
            assert np.linalg.norm((far - z_pred) / scale) > ARC_JUMP * ds
            return SimpleNamespace(success=True, x=far, state=None)
        z0 = z_pred - ds * tangent * scale
        return solve(ArclengthProblem(inner, z0, tangent, ds), z_pred, epsilon=1e-12, limiter="none")

    lam1, lam2 = 0.8, 0.9
    fold = trace_fold(solve_augmented, np.array([math.sqrt(1 - lam1), lam1]), np.array([math.sqrt(1 - lam2), lam2]),
                      scale, 1.05)
    assert steps[1] == pytest.approx(steps[0] / 4)  # the jumped step again, a quarter as long
    assert fold.found and fold.value == pytest.approx(1.0, abs=2e-3)
    assert all(lam > 0.5 for lam, _ in fold.path)  # the far point is not on the walk's path


@pytest.fixture(scope="module")
def past_the_fold():
    pytest.importorskip("xarray")
    import rotortrim

    return rotortrim.sweep("bell206", speed_m_s=[66.0, 70.0, 74.0, 78.0])


def test_a_sweep_reports_where_its_branch_turns(past_the_fold):
    """bell206 towards 78 m/s: past 66.4 m/s its tail rotor rests on its +-10 deg teeter stops (70 m/s converges
    there, beyond the aircraft's limits), and near 73 m/s the branch of equilibria turns back, the pedal the variable
    moving along it (the tail rotor's authority used up): the 74 and 78 m/s points fail, and the arclength walk past
    the last trim (70 m/s) finds the turning point between it and the failing speed and says so."""
    ds = past_the_fold
    speeds = [float(v) for v in ds["speed_m_s"].values]
    status = dict(zip(speeds, (str(s) for s in ds["status"].values), strict=True))
    assert status[66.0] == "converged" and status[70.0] == "beyond_limits"
    assert "tail.flapping" in str(ds["limits"].values[speeds.index(70.0)])
    assert all(status[v] not in ("converged", "beyond_limits") for v in (74.0, 78.0))
    folds = json.loads(ds.attrs["folds"])
    assert len(folds) == 1 and folds[0]["axis"] == "speed" and folds[0]["kind"] == "fold"
    assert 70.0 < folds[0]["value"] < 74.0
    assert max(folds[0]["near_null"], key=lambda k: abs(folds[0]["near_null"][k])) == "pedal"
    msg = str(ds["message"].values[speeds.index(74.0)])
    assert "continued by arclength in (variables, speed)" in msg
    assert all(json.loads(str(ds["fold"].values[speeds.index(v)])) == folds[0] for v in (74.0, 78.0))
    assert all(str(f) == "" for v, f in zip(speeds, ds["fold"].values, strict=True) if v < 74.0)
    # the walk's runs are the failing point's cost: more than its trim from zero alone
    import rotortrim

    alone = rotortrim.trim("bell206", speed_m_s=74.0)
    assert not alone.success
    assert int(ds["simulations"].values[speeds.index(74.0)]) > alone.nfev


def test_past_the_stop_the_sweep_converges_beyond_it_without_a_walk():
    """Between 66 and 69 m/s the tail rotor reaches its stops: the 69 m/s point, continued, converges with the tail
    rotor beyond them (its quasi-static flap harmonics settle on the stops within the default runs), no second
    solve with longer runs and no walk."""
    pytest.importorskip("xarray")
    import rotortrim

    ds = rotortrim.sweep("bell206", speed_m_s=[66.0, 69.0])
    status = [str(v) for v in ds["status"].values]
    assert status == ["converged", "beyond_limits"]
    assert "tail.flapping" in str(ds["limits"].values[1])
    assert "solved again" not in str(ds["message"].values[1])
    assert json.loads(ds.attrs["folds"]) == []


def test_the_fold_of_the_bell206_tail_rotor_is_found_before_the_failing_speed():
    """bell206 walked from its trims at 66.2 and 66.3 m/s towards 66.4: its tail rotor's flapping grows without bound
    in pedal there and the branch turns back at 66.39 m/s (pedal 6.8 deg). The walk's second step past the turn
    converged 0.45 m/s back and 4 deg of pedal away, on the stopped tail rotor's branch, and put the fold at 66.48
    m/s, beyond the point the report says lies beyond it; taken again shorter, the walk goes round the fold and finds
    it between the last trim and 66.4 m/s. (The walk itself, as the engine runs it for a failing point: the trims of
    66.4 m/s, near the fold's minimum, take a path round-off decides.)"""
    from rotortrim.sweeps.engine import _past_the_failure
    from rotortrim.sweeps.rotorcraft import define

    definition = define("bell206", {"speed": [66.2, 66.3, 66.4]})
    runner = definition.runner()
    done = []
    for v in (66.2, 66.3):
        res = runner.trim({"speed": v}, None, None, None)
        assert res.success and res.within_limits
        done.append((v, res.x.copy(), runner.settled(res)))
    fold, passed, walk = _past_the_failure(runner, {"speed": 66.4}, "speed", done)
    assert passed is None and fold is not None and walk[2] > 0
    f = json.loads(fold)
    assert f["kind"] == "fold" and 66.3 < f["value"] <= 66.4, f
    assert max(f["near_null"], key=lambda k: abs(f["near_null"][k])) == "pedal"
    assert "beyond the fold of the branch at speed = 66.3" in f["text"], f["text"]


def test_a_sweep_says_where_its_trims_leave_the_limits_with_a_jump():
    """bell206 by 1 m/s from 65 to 68: the 66 m/s trim is within the limits (pedal 6.2 deg); the 67 m/s one,
    continued, jumps 4.6 deg of pedal from its neighbours' prediction onto the tail rotor's stops, beyond the limits,
    and the trim from a zero guess agrees, so no point fails and no walk runs: the point's message says that the
    trims leave the limits between 66 and 67 m/s (the branch within them folds at 66.39 m/s); the points after it,
    continued along the stopped branch, say nothing more."""
    pytest.importorskip("xarray")
    import rotortrim

    ds = rotortrim.sweep("bell206", speed_m_s=[65.0, 66.0, 67.0, 68.0])
    status = [str(v) for v in ds["status"].values]
    assert status == ["converged", "converged", "beyond_limits", "beyond_limits"]
    msgs = [str(m) for m in ds["message"].values]
    assert "the trims leave the aircraft's limits with a jump between speed 66 and 67" in msgs[2], msgs[2]
    assert "in pedal" in msgs[2] and "the trim from a zero guess agrees" in msgs[2]
    assert all("leave the aircraft's limits" not in m for m in (msgs[0], msgs[1], msgs[3]))


def test_the_jump_out_of_the_limits_is_told_across_a_segment_boundary():
    """The chain's last status travels with its continuation from one segment to the next (engine.SEGMENT = 8
    points): bell206 from 59 to 68 m/s by 1, the jump out of the limits at 67 m/s the first point of the second
    segment; the pool's messages are the serial run's, the note in both."""
    pytest.importorskip("xarray")
    import rotortrim
    from rotortrim.sweeps.engine import SEGMENT

    speeds = [59.0 + k for k in range(10)]
    assert speeds.index(67.0) == SEGMENT
    serial = rotortrim.sweep("bell206", speed_m_s=speeds, executor="serial")
    pool = rotortrim.sweep("bell206", speed_m_s=speeds, executor="processes", workers=2)
    a, b = ([str(m) for m in ds["message"].values] for ds in (serial, pool))
    assert a == b
    assert "leave the aircraft's limits with a jump between speed 66 and 67" in a[SEGMENT], a[SEGMENT]
