"""Sweeps trim each aircraft's own trim set (its declared [trim] set, a given one, autorotation's seven):
every point equals the single trim with that set, and the Dataset, resume check and figure 1 follow the set."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import rotortrim
from rotortrim import sweeps as SW
from rotortrim.aircraft import without_flap_stops
from rotortrim.analysis.paper.experiments import PAPER_SETTINGS, PAPER_SOLVER
from rotortrim.cli.main import main
from rotortrim.problems.axes import DEFAULT_AXES, DEFAULT_RESIDUALS, TrimAxis
from rotortrim.problems.front import trim
from rotortrim.sweeps import check_resume

AUTO_SPEEDS = [15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0]


def _x(ds, result, j):
    """The sweep point ``j``'s variables, read by the single trim ``result``'s variable keys (so a column
    missing or misnamed fails here)."""
    return np.array([ds[s.key].values[j] for s in result.variable_signals])


def _fun(ds, result, j):
    return np.array([ds[s.key].values[j] for s in result.problem.residual_signals])


@pytest.mark.parametrize("name", ["coaxial", "tandem"])
def test_coaxial_and_tandem_sweeps_are_their_single_trims(name):
    speeds = [0.0, 10.0, 20.0]
    zero = SW.sweep(name, speed=speeds, continuation=False)
    cont = SW.sweep(name, speed=speeds, branch_check=False)  # continuation's own saving (no checks)
    assert int(zero["converged"].sum()) == int(cont["converged"].sum()) == len(speeds)
    for j, v in enumerate(speeds):
        r = trim(name, speed_m_s=v)
        assert r.success, (name, v, r.message)
        # the same start (zero) and the same arithmetic: bit for bit
        np.testing.assert_array_equal(_x(zero, r, j), r.x)
        np.testing.assert_array_equal(_fun(zero, r, j), r.fun)
        assert float(zero["total_power_W"].values[j]) == r.outputs["total_power_W"]
        assert int(zero["rhs_evaluations"].values[j]) == r.nrhs
        # continued: another trim below epsilon; measured at most 3e-4 deg apart (coaxial), 9e-5 (tandem)
        assert np.degrees(np.abs(_x(cont, r, j) - r.x)).max() < 0.005, (name, v)
    assert cont["rhs_evaluations"].values[1:].sum() < zero["rhs_evaluations"].values[1:].sum()


def test_a_given_trim_set_names_the_columns_and_equals_the_single_trim():
    """Wings level: sideslip trims the side force instead of the roll attitude (a condition axis, deg)."""
    axes = (*DEFAULT_AXES[:5], TrimAxis("sideslip", "condition", "sideslip_deg", "vdot"))
    ds = SW.sweep("bell206", speed=[30.0], trim_axes=axes, trim_residuals=DEFAULT_RESIDUALS, continuation=False)
    assert "roll_rad" not in ds and ds["sideslip_deg"].attrs["units"] == "deg"
    assert ds["sideslip_deg"].attrs["role"] == "trim variable" and ds["sideslip_deg"].attrs["drives"] == "condition"
    r = trim("bell206", speed_m_s=30.0, axes=axes, residuals=DEFAULT_RESIDUALS)
    assert r.success
    np.testing.assert_array_equal(_x(ds, r, 0), r.x)
    # the trim variable sets the sideslip: it cannot be a sweep axis too
    with pytest.raises(ValueError, match="sweep axis sideslip: the trim variable 'sideslip' solves sideslip_deg"):
        SW.define("bell206", {"speed": [30.0], "sideslip": [0.0, 5.0]}, trim_axes=axes,
                        trim_residuals=DEFAULT_RESIDUALS)
    with pytest.raises(TypeError, match="both or neither"):
        SW.define("bell206", {"speed": [30.0]}, trim_axes=axes)


@pytest.fixture(scope="module")
def autorotation_sweep():
    return SW.sweep("bell206", speed=AUTO_SPEEDS, autorotation=True)


@pytest.fixture(scope="module")
def single_autorotations():
    return {v: rotortrim.trim("bell206", speed_m_s=v, autorotation=True) for v in AUTO_SPEEDS}


def test_autorotation_sweep_points_are_the_single_autorotation_trims(autorotation_sweep, single_autorotations):
    ds = autorotation_sweep
    assert ds["climb_m_s"].attrs["role"] == "trim variable" and ds["climb_m_s"].attrs["units"] == "m/s"
    assert ds["omega_dot_rad_s2"].attrs["role"] == "residual"
    assert int(ds["converged"].sum()) == len(AUTO_SPEEDS)
    assert list(ds["start"].values) == ["zero", *["continued"] * (len(AUTO_SPEEDS) - 1)]
    for j, v in enumerate(AUTO_SPEEDS):
        r = single_autorotations[v]
        assert r.success
        assert abs(float(ds["omega_dot_rad_s2"].values[j])) < 1e-3 and float(ds["residual_norm"].values[j]) < 1e-3
        # two trims below epsilon = 1e-3 from different starts: measured at most 1.7e-3 m/s of descent and
        # 6e-3 deg apart (8 speeds)
        x = _x(ds, r, j)
        assert abs(x[-1] - r.x[-1]) < 5e-3, v
        assert np.degrees(np.abs(x[:-1] - r.x[:-1])).max() < 0.02, v
    # from the same start (autorotation's documented guess) the sweep is the single trim, bit for bit
    zero = SW.sweep("bell206", speed=AUTO_SPEEDS[:2], autorotation=True, continuation=False)
    for j, v in enumerate(AUTO_SPEEDS[:2]):
        np.testing.assert_array_equal(_x(zero, single_autorotations[v], j), single_autorotations[v].x)
    # continuation works with the seventh variable: past the first point, fewer evaluations per point
    assert ds["rhs_evaluations"].values[1:].mean() < zero["rhs_evaluations"].values[1]


def test_autorotation_sweep_slowest_descent_at_the_minimum_power_speed(autorotation_sweep):
    """Energy (as tests/test_autorotation.py): W V_d is about the level-flight power, so the slowest descent
    falls at the speed of least power required; measured both at 25 m/s on this 5 m/s grid."""
    level = SW.sweep("bell206", speed=AUTO_SPEEDS)
    descent = -autorotation_sweep["climb_m_s"].values
    power = level["total_power_W"].values
    assert AUTO_SPEEDS[int(np.argmin(descent))] == AUTO_SPEEDS[int(np.argmin(power))] == 25.0


def test_autorotation_with_the_descent_given_solves_the_rotor_speed():
    ds = SW.sweep("bell206", speed=[30.0], climb=[-7.0], autorotation="rotor_speed", continuation=False)
    r = rotortrim.trim("bell206", speed_m_s=30.0, climb_m_s=-7.0, autorotation="rotor_speed")
    assert r.success and ds["rotor_speed_rad_s"].attrs["drives"] == "drivetrain"
    np.testing.assert_array_equal(ds["rotor_speed_rad_s"].values.reshape(-1), [r.x[-1]])
    with pytest.raises(ValueError, match="sweep axis climb: the trim variable 'climb'.*rotor_speed"):
        SW.define("bell206", {"speed": [30.0], "climb": [-7.0]}, autorotation=True)


def test_resume_refuses_a_file_of_other_variables(autorotation_sweep):
    ctx = SW.define("bell206", {"speed": AUTO_SPEEDS})
    with pytest.raises(ValueError, match=r"trim variables .*climb_m_s \(this sweep: .*roll_rad\)"):
        check_resume(autorotation_sweep, ctx)
    check_resume(autorotation_sweep, SW.define("bell206", {"speed": AUTO_SPEEDS}, autorotation=True))


def test_figure1_draws_the_sets_variables(autorotation_sweep):
    from rotortrim.analysis.sweep_plots import draw_figure1

    fig = draw_figure1(autorotation_sweep)
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert titles[:3] == ["controls", "fuselage attitude", "other trim variables"]
    labels = {line.get_label() for ax in fig.axes for line in ax.get_lines()}
    assert {"climb [m/s]", "|omega_dot|", "collective", "roll"} <= labels
    climb = next(line for ax in fig.axes for line in ax.get_lines() if line.get_label() == "climb [m/s]")
    np.testing.assert_array_equal(climb.get_ydata(), autorotation_sweep["climb_m_s"].values)


def test_cli_autorotation_sweep_and_a_resume_of_other_variables(tmp_path, capsys):
    out = tmp_path / "auto.csv"
    rc = main(["sweep", "--autorotation", "--speed", "15:25:5", "--executor", "serial", "--out", str(out),
               "--no-progress"])
    text = capsys.readouterr().out
    assert rc == 0 and "climb_m_s" in text.splitlines()[3]
    rc = main(["sweep", "--speed", "15:25:5", "--executor", "serial", "--resume", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "--resume" in err and "trim variables" in err


def test_jsbsim_model_sweep_is_its_single_trims(tmp_path, capsys):
    """``sweep --model jsbsim:ah1s``: from the mapping's initial values each point is trim_jsbsim's, bit for bit
    (a fresh JSBSim exec per point); continued, another trim below epsilon for fewer runs."""
    pytest.importorskip("jsbsim", reason="the JSBSim adapter needs jsbsim (pip install 'rotortrim[jsbsim]')")
    from rotortrim.adapters.jsbsim import trim_jsbsim
    from rotortrim.sim.condition import FlightCondition
    from rotortrim.sweeps import sweep_model

    speeds = [10.0, 20.0]
    zero = sweep_model("ah1s", {"speed": speeds}, continuation=False)
    keys = [k for k in zero.data_vars if zero[k].attrs.get("role") == "trim variable"]
    for j, v in enumerate(speeds):
        r = trim_jsbsim("ah1s", FlightCondition(speed_m_s=v, altitude_m=304.8))
        assert r.success and keys == [f"{n}_rad" if u == "rad" else n
                                      for n, u in zip(r.variable_names, r.variable_units, strict=True)]
        np.testing.assert_array_equal([zero[k].values[j] for k in keys], r.x)
    rc = main(["sweep", "--model", "jsbsim:ah1s", "--speed", "10,20", "--out", str(tmp_path / "m.nc"),
               "--no-progress", "--no-branch-check"])
    assert rc == 0 and "pitch_deg" in capsys.readouterr().out
    from rotortrim.sweeps import read_results

    cont = read_results(tmp_path / "m.nc")
    assert list(cont["start"].values) == ["zero", "continued"]
    assert int(cont["simulations"].values[1]) < int(zero["simulations"].values[1])  # measured 21 and 35
    assert float(cont["residual_norm"].values[1]) < 1e-3
    # variables a JSBSim aircraft does not have as a sweep axis: refused before any run, exit 2
    assert main(["sweep", "--model", "jsbsim:ah1s", "--speed", "10", "--mass", "4000"]) == 2
    assert "--mass" in capsys.readouterr().err


def test_an_autorotation_sweep_on_processes_is_the_serial_one_bit_for_bit():
    """The trim set travels with the sweep's definition to the workers (spawned processes)."""
    kw = {"speed": [15.0, 25.0], "altitude": [0.0, 500.0], "autorotation": True}
    a = SW.sweep("bell206", **kw)
    b = SW.sweep("bell206", executor="processes", workers=2, **kw)
    assert b.attrs["executor"].startswith("processes") and int(b["converged"].sum()) == 4
    for k in a.data_vars:
        if k != "elapsed_s":
            x, y = a[k].values, b[k].values
            assert (x == y).all() if x.dtype == object else np.array_equal(x, y, equal_nan=True), k


# ------------------------------------------------------------------ model sweeps: Ctrl-C, checkpoints, resume
@pytest.fixture(scope="module")
def ah1s_full():
    pytest.importorskip("jsbsim", reason="the JSBSim adapter needs jsbsim (pip install 'rotortrim[jsbsim]')")
    from rotortrim.sweeps import sweep_model

    return sweep_model("ah1s", {"speed": [10.0, 20.0]})


def _interrupted_after_first(**kw):
    from rotortrim.sweeps import SweepInterrupted, sweep_model

    def ctrl_c(done, total, _):
        if done == 1:
            raise KeyboardInterrupt

    with pytest.raises(SweepInterrupted) as info:
        sweep_model("ah1s", {"speed": [10.0, 20.0]}, progress=ctrl_c, **kw)
    return info.value.dataset


def test_an_interrupted_model_sweep_keeps_its_points_and_resumes_bit_for_bit(ah1s_full):
    from rotortrim.sweeps import sweep_model

    part = _interrupted_after_first()
    assert list(part["status"].values) == [ah1s_full["status"].values[0], SW.MISSING]
    assert part.attrs["interrupted"] == "interrupted" and part.attrs["points_finished"] == 1
    calls = []
    done = sweep_model("ah1s", {"speed": [10.0, 20.0]}, resume=part, progress=lambda *a: calls.append(a))
    # the kept point is announced first (point None), then only the missing point is trimmed ...
    assert [(done_, total, p is None) for done_, total, p in calls] == [(1, 2, True), (2, 2, False)]
    assert list(done["start"].values) == ["zero", "continued"]  # ... continued from the kept neighbour
    for k in done.data_vars:
        if k != "elapsed_s":
            x, y = done[k].values, ah1s_full[k].values
            assert (x == y).all() if x.dtype == object else np.array_equal(x, y, equal_nan=True), k


def test_a_model_sweep_checkpoints_while_it_runs():
    pytest.importorskip("jsbsim", reason="the JSBSim adapter needs jsbsim (pip install 'rotortrim[jsbsim]')")
    from rotortrim.sweeps import sweep_model

    seen = []
    sweep_model("ah1s", {"speed": [10.0, 20.0]}, checkpoint=seen.append, checkpoint_s=0.0)
    assert len(seen) == 1  # after the first point; the last one is the result itself
    assert seen[0].attrs["interrupted"] == "in progress" and seen[0].attrs["points_finished"] == 1
    # the finished points alone (issue 25: a checkpoint grows with the points, not the grid) ...
    assert seen[0].attrs["layout"] == "points" and seen[0]["point"].values.tolist() == [0]
    from rotortrim.sweeps.files import grid_dataset

    assert list(grid_dataset(seen[0])["status"].values)[1] == SW.MISSING  # ... the grid given back


def test_cli_model_sweep_resume_finishes_the_file_and_refuses_another_sweeps(ah1s_full, tmp_path, capsys):
    from rotortrim.sweeps import read_results, write_results

    part = tmp_path / "part.nc"
    write_results(_interrupted_after_first(), part)
    rc = main(["sweep", "--model", "jsbsim:ah1s", "--speed", "10,20", "--resume", str(part), "--no-progress"])
    assert rc == 0, capsys.readouterr().err
    done = read_results(part)
    assert int(done["converged"].sum()) == 2 and list(done["start"].values) == ["zero", "continued"]
    np.testing.assert_array_equal(done["pitch_rad"].values, ah1s_full["pitch_rad"].values)
    # other speeds, and a sweep of the built-in model: refused before any run, exit 2, naming --resume
    assert main(["sweep", "--model", "jsbsim:ah1s", "--speed", "10,30", "--resume", str(part), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"--resume {part}: not a result of this sweep: other values of speed_m_s" in err
    builtin = tmp_path / "b.nc"
    assert main(["sweep", "--speed", "10,20", "--executor", "serial", "--out", str(builtin), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["sweep", "--model", "jsbsim:ah1s", "--speed", "10,20", "--resume", str(builtin), "--no-progress"]) == 2
    assert "aircraft 'bell206' (this sweep: 'jsbsim:" in capsys.readouterr().err


def test_the_autorotation_sweep_stays_on_the_branch_of_the_single_trims():
    """Continued from hover with runs of 3 cold / 2 warm revolutions in the near-vertical descent (shorter
    than its inflow needs to settle: TrimSettings.descent_*_revolutions), the bell206's autorotation sweep
    left its branch at 2.5 m/s (pitch -10.5 deg against -4.85, descent 13.9 against 15.3 m/s) and carried it
    to 16 deg of roll and 15.5 deg of lateral cyclic at 60 m/s in straight flight. The engine's branch check
    catches the jump, keeps the trim from a zero guess and continues from it: every point is the single
    trim's within 0.1 deg. With the default run lengths the chain stays on the branch by itself. (The hover
    point differs by 2.3 deg of longitudinal cyclic between the two run lengths: in the vertical descent the
    model's inflow has two stable equilibria at the same controls (at the default trim's, 12.2 m/s held from its
    settled state over 40 revolutions, 15.3 m/s reached from a cold start), and the zero-guess trims of the two
    run lengths end at different points. The other branch needs 20-25 deg of flapping, which bell206's +-10 deg
    teeter stops forbid: the check is shown on the rotor without them, and the stock aircraft's sweep below.)
    The short runs are those of the paper's method (a Jacobian every iteration, 3 cold revolutions,
    PAPER_SETTINGS): with the Broyden default of issue 21 the short chain stays on its branch by itself, and the
    check would have nothing to catch."""
    free = without_flap_stops(rotortrim.load_aircraft("bell206"))
    speeds = [float(v) for v in np.arange(0.0, 60.01, 2.5)]
    default = SW.sweep(free, speed=speeds, autorotation=True, branch_check=False)
    assert int(default["converged"].sum()) == len(speeds) and "zero_branch_check" not in list(default["start"].values)
    short = dataclasses.replace(PAPER_SETTINGS, descent_cold_revolutions=3, descent_warm_revolutions=2)
    ds = SW.sweep(free, speed=speeds, autorotation=True, settings=short, **PAPER_SOLVER)
    assert int(ds["converged"].sum()) == len(speeds)
    starts = list(ds["start"].values)
    assert starts[1] == "zero_branch_check" and "branch switch avoided" in str(ds["message"].values[1])
    for j, v in enumerate(speeds):
        for run, settings, opts in ((ds, short, PAPER_SOLVER), (default, None, {})):  # each against its own
            r = trim(free, speed_m_s=v, autorotation=True, settings=settings, **opts)
            assert r.success
            assert np.degrees(np.abs(_x(run, r, j)[:6] - r.x[:6])).max() < 0.1, v  # measured 0.006 deg at most
            assert abs(float(run["climb_m_s"].values[j]) - r.variables["climb_m_s"]) < 0.05, v
    # without the check the continued chain of short runs keeps the other equilibrium
    off = SW.sweep(free, speed=speeds, autorotation=True, branch_check=False, settings=short, **PAPER_SOLVER)
    assert "zero_branch_check" not in list(off["start"].values)
    assert np.degrees(off["roll_rad"].values[-1]) < -10.0 and np.degrees(ds["roll_rad"].values[-1]) > -1.0


def test_the_stock_autorotation_sweep_is_within_its_limits_where_it_converges():
    """bell206 as shipped (teeter stops +-10 deg, travel from docs/sources/limits.md), 0..60 m/s by 5: in hover
    the autorotation needs more teeter than the stops allow, and at 5 m/s the aft cyclic sits at its travel
    (measured -8.07 against -8 deg): neither is called converged, and each says which limit; from 10 m/s every
    point converges within every limit, on one branch (roll within 1 deg of level in straight flight)."""
    speeds = [float(v) for v in np.arange(0.0, 60.01, 5.0)]
    ds = SW.sweep("bell206", speed=speeds, autorotation=True)
    status = [str(s) for s in ds["status"].values]
    assert status[0] != "converged" and "main.flapping" in str(ds["message"].values[0])
    assert status[1] in ("converged", "beyond_limits")  # at the travel's end, to 0.1 deg
    assert status[1] == "converged" or "longitudinal_cyclic" in str(ds["limits"].values[1])
    assert status[2:] == ["converged"] * (len(speeds) - 2), status
    assert ds["within_limits"].values[2:].all()
    assert np.degrees(np.abs(ds["roll_rad"].values[2:])).max() < 1.0
