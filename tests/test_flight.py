"""Flight from trim: release, SCAS, pilot inputs, the linear model at trim and its agreement with the
time simulation (Friedman & Rand 2008, fig. 5 on our model)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotortrim
from rotortrim import signals as S
from rotortrim.flight.free import Doublet, InputHistory, Scas, Step, fly
from rotortrim.flight.linear import LINEAR_STATES, linearize


@pytest.fixture(scope="module")
def hover():
    res = rotortrim.trim("bell206")
    assert res.success
    return res


@pytest.fixture(scope="module")
def cruise():
    res = rotortrim.trim("bell206", speed_m_s=30.0)
    assert res.success
    return res


@pytest.fixture(scope="module")
def lin_hover(hover):
    return rotortrim.linearize(hover)


@pytest.fixture(scope="module")
def lin_cruise(cruise):
    return rotortrim.linearize(cruise)


def _rev_mean(f, values):
    """Moving mean over one main-rotor revolution (removes the rotor's n/rev exactly)."""
    n = f.meta["steps_per_rev"]
    c = np.cumsum(np.vstack([np.zeros((1, values.shape[1])), values]), axis=0)
    out = (c[n:] - c[:-n]) / n
    return f.time_s[n - 1 :][: len(out)] - 0.5 * n * f.dt_s, out


# ------------------------------------------------------------------------------------------------ release


def test_hold_keeps_the_trim_until_the_release(hover):
    f = rotortrim.fly(hover, duration_s=0.5, hold_s=1.0)
    held = f.history[~f.released, : L_BODY]
    # in hold mode the body states do not move at all: exactly the trim's
    assert np.array_equal(held, np.tile(hover.state[:L_BODY], (held.shape[0], 1)))
    assert f.hold_s == pytest.approx(1.0, abs=f.dt_s) and f.duration_s == pytest.approx(0.5, abs=f.dt_s)
    # constant controls with no SCAS and no input: the trim's, every step
    assert np.array_equal(f.controls, np.tile(hover.controls_rad, (len(f.time_s), 1)))


L_BODY = 12


@pytest.mark.xfail(strict=True, reason=(
    "since the model-fidelity merge (rotor wash following the skewed wake, on in bell206) the 30 m/s trim has "
    "a slow real unstable root, Re = +0.166 1/s (linear doubling 4.2 s, simulated 2.3 s), while its release "
    "stays below 20 deg/s for 12 s; without the wash the root is stable (measured); to be resolved in the "
    "fidelity/flight issues"))
def test_released_hover_diverges_without_scas_and_cruise_does_not(hover, cruise, lin_hover, lin_cruise):
    """Fig. 5 (left): the hover is unstable; an unstable eigenvalue exactly where the release diverges."""
    fh = rotortrim.fly(hover, duration_s=12.0)
    fc = rotortrim.fly(cruise, duration_s=12.0)
    t20 = fh.first_exceeds_s(20.0)
    assert t20 is not None and t20 <= 12.0  # measured 4.1 s
    assert fc.first_exceeds_s(20.0) is None  # measured peak 13.5 deg/s (the 2/rev included)
    assert any(e.real > 0.05 for e in lin_hover.eigenvalues)
    assert all(e.real < 1e-6 for e in lin_cruise.eigenvalues)


@pytest.mark.xfail(strict=True, reason=(
    "since the model-fidelity merge the simulated release grows faster than the linear model says: doubling "
    "1.62 s simulated against 3.61 s linear at 36 steps/rev (1.82 s at 72: not the hub-acceleration lag); "
    "without the rotor wash 2.3 s against 3.57 s; before the merge they agreed within 30 %"))
def test_time_to_double_agrees_with_the_simulation(hover, lin_hover):
    """The growth of the unstable modes' coordinate in the simulated release (revolution means, left
    eigenvectors) doubles within 30 % of ln 2 / Re(lambda)."""
    f = rotortrim.fly(hover, duration_s=8.0)
    t, xm = _rev_mean(f, f.history[:, :9] - hover.state[:9])
    lam, vl = np.linalg.eig(lin_hover.a.T)  # left eigenvectors of A
    k = int(np.argmax(lam.real))
    z = np.abs(xm @ vl[:, k])
    m = (t > 2.0) & (t < 6.0)  # after the release transient, before the non-linear range
    slope = np.polyfit(t[m], np.log(z[m]), 1)[0]
    t2_sim = math.log(2) / slope
    t2_lin = math.log(2) / lam[k].real
    assert t2_sim == pytest.approx(t2_lin, rel=0.3)


@pytest.mark.parametrize("which", ["lin_hover", "lin_cruise"])
def test_damping_derivatives_have_their_known_signs(which, request):
    lm = request.getfixturevalue(which)
    for name in ("Xu", "Zw", "Mq", "Lp", "Nr"):
        assert lm.derivative(name) < 0, name
    # the controls' primary derivatives (docs/conventions.md): collective up -> more thrust (Z < 0), lateral
    # cyclic right -> roll right, longitudinal cyclic forward -> nose down, pedal -> nose left
    assert lm.derivative("Z_collective") < 0 and lm.derivative("L_lateral_cyclic") > 0
    assert lm.derivative("M_longitudinal_cyclic") < 0 and lm.derivative("N_pedal") < 0


def test_linear_model_rows_and_names(lin_cruise):
    lm = lin_cruise
    assert lm.state_names == tuple(s.key for s in S.BODY_STATES[:9])
    assert lm.input_names == ("collective_rad", "lateral_cyclic_rad", "longitudinal_cyclic_rad", "pedal_rad")
    assert np.all(lm.a[:, 8] == 0.0)  # no force depends on the heading
    # straight level flight: theta' = q cos(phi) - r sin(phi), so the kinematic rows are exact
    phi = lm.x0[6]
    assert lm.a[7, 4] == pytest.approx(math.cos(phi), rel=1e-8)
    assert lm.a[7, 5] == pytest.approx(-math.sin(phi), rel=1e-8)
    # gravity: du/dtheta = -g cos(theta) exactly (the air velocity is a state, forces do not see attitude)
    assert lm.a[0, 7] == pytest.approx(-9.80665 * math.cos(lm.x0[7]), rel=1e-4)
    names = {m.name for m in lm.modes}
    assert "heading" in names and names <= {"phugoid", "pitch", "heave", "Dutch roll", "roll subsidence", "spiral",
                                            "yaw", "heading"}
    d = lm.to_dict()
    assert d["units"]["Xu_1_s"] == "1/s" and d["units"]["Lu_rad_m_s"] == "rad/(m s)"


def test_statespace_has_the_signal_names(lin_cruise):
    control = pytest.importorskip("control")
    ss = lin_cruise.to_statespace()
    assert isinstance(ss, control.StateSpace)
    assert list(ss.state_labels) == list(lin_cruise.state_names)
    assert list(ss.input_labels) == list(lin_cruise.input_names)


def test_linear_step_response_matches_the_simulation(cruise, lin_cruise):
    """A 0.5 deg collective step at 30 m/s: the linear model's w and q over the first second follow the
    non-linear flight's (revolution means, minus the flight without the step)."""
    step = Step("collective", 0.5, start_s=0.0)
    f0 = rotortrim.fly(cruise, duration_s=1.2, hold_s=0.5)
    f1 = rotortrim.fly(cruise, duration_s=1.2, hold_s=0.5, inputs=[step])
    t, d = _rev_mean(f1, f1.history[:, :9] - f0.history[:, :9])
    m = (t >= 0.0) & (t <= 1.0)
    t = t[m] - t[m][0]
    du = np.zeros((len(t), 4))
    du[:, 0] = math.radians(0.5)
    lin = lin_cruise.response(t, du)
    for j in (2, 4):  # w, q
        peak = np.max(np.abs(d[m][:, j]))
        assert np.max(np.abs(lin[:, j] - d[m][:, j])) <= 0.25 * peak, LINEAR_STATES[j].name


# --------------------------------------------------------------------------------------------- SCAS, inputs


def test_scas_signs_oppose_the_rates(lin_hover):
    k = Scas.paper().matrix()
    b = lin_hover.b
    # d(rate dot)/d(rate) of the feedback alone: B K is negative on the diagonal (damping) for each axis
    bk = b[3:6] @ k
    assert bk[0, 0] < 0 and bk[1, 1] < 0 and bk[2, 2] < 0


def test_pilot_inputs_reach_the_controls(hover):
    f = rotortrim.fly(hover, duration_s=1.0, hold_s=0.2, inputs=[
        Step("pedal", 1.0, start_s=0.5), Doublet("lateral_cyclic", 0.5, start_s=0.1, width_s=0.2)])
    u = np.degrees(f.controls - hover.controls_rad)
    t = f.time_s
    assert np.allclose(u[t < 0.5 - f.dt_s, 3], 0.0) and np.allclose(u[t > 0.5 + f.dt_s, 3][:-1], 1.0)
    assert np.allclose(u[(t > 0.12) & (t < 0.28), 1], 0.5) and np.allclose(u[(t > 0.32) & (t < 0.48), 1], -0.5)
    assert np.allclose(u[t > 0.52, 1], 0.0)


def test_input_history_file(tmp_path, hover):
    p = tmp_path / "in.csv"
    p.write_text("# a ramp on the collective\nt_s,collective_deg\n0,0\n1,1\n", encoding="utf-8")
    h = InputHistory.from_csv(p)
    np.testing.assert_allclose(np.degrees(h.deltas(np.array([-1.0, 0.5, 2.0]))[:, 0]), [0.0, 0.5, 1.0])
    (tmp_path / "bad.csv").write_text("t_s,elevator_deg\n0,1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="unknown column 'elevator_deg'"):
        InputHistory.from_csv(tmp_path / "bad.csv")
    (tmp_path / "back.csv").write_text("t_s,pedal_deg\n0,1\n2,1\n1,0\n", encoding="utf-8")
    with pytest.raises(ValueError, match="must increase.*row 4"):
        InputHistory.from_csv(tmp_path / "back.csv")


def test_flight_csv_has_every_state_with_its_unit(tmp_path, hover):
    f = rotortrim.fly(hover, duration_s=0.2, hold_s=0.1)
    keys, data = f.csv_columns()
    assert keys[0] == "t_s"
    assert all(s.key in keys for s in f.state_signals)
    assert all(s.key in keys for s in S.CONTROLS)
    f.to_csv(tmp_path / "f.csv")
    assert (tmp_path / "f.csv").read_text().splitlines()[0] == ",".join(keys)


def test_bad_flight_arguments(hover):
    with pytest.raises(ValueError, match="duration_s = 0"):
        rotortrim.fly(hover, duration_s=0)
    with pytest.raises(TypeError, match="scas"):
        rotortrim.fly(hover, scas=("a", 1, 1))
    with pytest.raises(ValueError, match="signs"):
        Scas(0.1, 1, 1, signs=(2, 1, 1))
    with pytest.raises(ValueError, match="unknown"):
        Step("throttle", 1.0)


# ----------------------------------------------------------------- fig. 5 with the SCAS: what our model does


@pytest.mark.xfail(strict=True, reason="on this model the paper's gains leave the hover oscillations about "
                   "neutral (closed-loop Re(lambda) = +0.001 and +0.014 1/s) and the airframe's 2/rev vibration "
                   "rectifies into a mean roll/pitch acceleration: measured peak 4.4 deg/s (revolution mean "
                   "2.0 deg/s) in 12 s")
def test_paper_scas_holds_the_hover_rates_below_1_deg_s(hover):
    f = rotortrim.fly(hover, duration_s=12.0, scas=Scas.paper())
    _, r = _rev_mean(f, f.rates_deg_s)
    assert np.max(np.abs(r[f.time_s[: len(r)] >= 0])) < 1.0


@pytest.mark.xfail(strict=True, reason="measured at hover with the paper's SCAS: departures of 7 m/s and 7.5 deg "
                   "in 10 s (30 m/s: 2.9 m/s, 4 deg): the held trim is not the free flight's mean equilibrium on "
                   "this model (see test_paper_scas_holds_the_hover_rates_below_1_deg_s)")
@pytest.mark.parametrize("which", ["hover", "cruise"])
def test_paper_scas_holds_the_trim(which, request):
    res = request.getfixturevalue(which)
    d = rotortrim.fly(res, duration_s=10.0, scas=Scas.paper()).deviations()
    assert d["velocity_m_s"] <= 0.5 and max(d["phi_deg"], d["theta_deg"]) <= 0.5


def test_closed_loop_with_the_paper_scas_is_about_neutral(lin_hover):
    """Why the SCAS claims above fail on our model: with kp, kq, kr = 0.1, 1, 1 the two unstable hover
    oscillations (Re = +0.18 1/s) are brought to about neutral, not made stable."""
    open_loop = max(e.real for e in lin_hover.eigenvalues)
    closed = max(m.eigenvalue.real for m in lin_hover.closed_loop_modes(Scas.paper()))
    assert open_loop > 0.1 and abs(closed) < 0.05


def test_fly_takes_the_trims_simulator(cruise):
    f = fly(cruise.problem.simulator, cruise.state, cruise.controls_rad, cruise.problem.condition, duration_s=0.1)
    g = rotortrim.fly(cruise, duration_s=0.1)
    assert np.array_equal(f.history, g.history)
    lm = linearize(cruise.problem.simulator, cruise.state, cruise.controls_rad, cruise.problem.condition)
    assert np.array_equal(lm.a, rotortrim.linearize(cruise).a)
