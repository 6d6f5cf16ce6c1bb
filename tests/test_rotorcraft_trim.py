"""The built-in model's trim problem: result contents, overrides, settled state, bad input."""

import math

import numpy as np
import pytest

from rotortrim.aircraft import load_aircraft
from rotortrim.model.inflow import glauert_inflow
from rotortrim.problems.rotorcraft import RESIDUAL_NAMES, VARIABLE_NAMES, trim
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator

G = 9.80665


@pytest.fixture(scope="module")
def bell():
    return load_aircraft("bell206")


@pytest.fixture(scope="module")
def hover(bell):
    return trim(bell, FlightCondition())


def test_glauert_inflow_closed_forms():
    rho, area, thrust = 1.225, math.pi * 5.08**2, 14000.0
    v_h = math.sqrt(thrust / (2 * rho * area))
    assert glauert_inflow(thrust, rho, area, np.zeros(3)) == pytest.approx(v_h, rel=1e-12)
    # axial climb: v_i = -Vc/2 + sqrt((Vc/2)^2 + v_h^2)
    vc = 5.0
    expect = -vc / 2 + math.sqrt(vc**2 / 4 + v_h**2)
    assert glauert_inflow(thrust, rho, area, np.array([0.0, 0.0, -vc])) == pytest.approx(expect, rel=1e-12)
    # edgewise flight: v_i sqrt(V^2 + v_i^2) = v_h^2
    v = 40.0
    vi = glauert_inflow(thrust, rho, area, np.array([v, 0.0, 0.0]))
    assert vi * math.sqrt(v**2 + vi**2) == pytest.approx(v_h**2, rel=1e-10)
    assert glauert_inflow(-1.0, rho, area, np.zeros(3)) == 0.0


def test_result_contents(hover, bell):
    assert hover.success
    d = hover.to_dict()
    assert set(d["variables"]) == {f"{n}_deg" for n in VARIABLE_NAMES}
    assert set(d["residuals"]) == set(RESIDUAL_NAMES)
    assert d["residual_norm"] < 1e-3 and d["iterations"] == len(d["history"]) - 1
    assert d["simulations"] > 0 and d["rhs_evaluations"] > 0
    out = d["outputs"]
    # trimmed hover: main-rotor thrust carries the weight (the tail surfaces see no air in hover)
    assert out["main.thrust_N"] == pytest.approx(bell.mass.mass_kg * G, rel=0.03)
    assert out["main.power_W"] > 0 and out["tail.power_W"] > 0
    assert out["total_power_W"] == pytest.approx(out["main.power_W"] + out["tail.power_W"])
    # tail-rotor thrust balances the main-rotor torque about the tail arm (hub 6 m aft of the CG)
    assert out["tail.thrust_N"] * 6.0 == pytest.approx(out["main.torque_Nm"], rel=0.1)
    assert np.all(np.isfinite(hover.state))


def test_settled_state_starts_a_trimmed_free_flight(hover, bell):
    """Fed back into the time simulation, the trim holds: the first revolution of free flight barely moves."""
    sim = Simulator(bell)
    r = sim.run(hover.state, hover.controls_rad, FlightCondition(), revolutions=1, average_revolutions=1, hold=False)
    x0, x1 = hover.state, r.state
    assert np.max(np.abs(x1[0:3] - x0[0:3])) < 0.02  # m/s after 0.15 s
    assert np.max(np.abs(x1[3:6] - x0[3:6])) < 0.01  # rad/s
    assert np.linalg.norm(r.accelerations) < 0.05


def test_weight_and_cg_overrides(bell, hover):
    heavy = trim(bell, FlightCondition(), mass_kg=1600.0)
    assert heavy.success
    assert heavy.variables_deg["collective_deg"] > hover.variables_deg["collective_deg"] + 0.3
    assert heavy.to_dict()["outputs"]["main.thrust_N"] == pytest.approx(1600.0 * G, rel=0.03)
    # CG 10 cm forward of the hub: the nose drops and the disc is tilted aft to hold it
    fwd = trim(bell, FlightCondition(), cg_m=(0.1, 0.0, 0.0))
    assert fwd.success
    assert fwd.variables_deg["pitch_deg"] < hover.variables_deg["pitch_deg"]


def test_density_altitude_needs_more_collective(bell, hover):
    high = trim(bell, FlightCondition(altitude_m=2000.0))
    assert high.success
    assert high.variables_deg["collective_deg"] > hover.variables_deg["collective_deg"]
    assert high.to_dict()["outputs"]["main.power_W"] > hover.to_dict()["outputs"]["main.power_W"]


def test_non_convergence_is_explicit(bell):
    r = trim(bell, FlightCondition(speed_m_s=30.0), max_iterations=1)
    assert not r.success
    d = r.to_dict()
    assert d["converged"] is False and d["status"] in ("limiter_active", "max_iterations")
    assert "not converged" in d["message"]
    assert all(math.isfinite(v) for v in d["variables"].values())


def test_bad_initial_guess_names(bell):
    with pytest.raises(ValueError, match="unknown variable.*collective"):
        trim(bell, FlightCondition(), initial_deg={"colective": 5})
    with pytest.raises(ValueError, match="finite"):
        trim(bell, FlightCondition(), initial_deg={"pitch": float("nan")})
