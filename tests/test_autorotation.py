"""Autorotation (Friedman & Rand 2008, section IV.E): engine off, the descent rate a seventh trim variable,
the rotor-speed acceleration at the nominal rotor speed the seventh residual (hold mode holds the speed)."""

from __future__ import annotations

import pytest

import rotortrim
from rotortrim.cli.main import main

G = 9.80665
SPEEDS = (15.0, 25.0, 40.0)


@pytest.fixture(scope="module")
def bell():
    return rotortrim.load_aircraft("bell206")


@pytest.fixture(scope="module")
def autorotations(bell):
    return {v: rotortrim.trim(bell, speed_m_s=v, autorotation=True) for v in SPEEDS}


@pytest.fixture(scope="module")
def level(bell):
    return {v: rotortrim.trim(bell, speed_m_s=v) for v in SPEEDS}


def test_forward_flight_autorotation_converges_from_the_documented_guess(autorotations):
    for v, r in autorotations.items():
        assert r.success and r.nit <= 6, (v, r.message)  # measured 3-4 iterations
        assert list(r.variables)[-1] == "climb_m_s" and list(r.residuals)[-1] == "omega_dot_rad_s2"
        assert r.variables["climb_m_s"] < 0.0  # a descent


def test_the_windmilling_main_rotor_drives_the_tail_rotor(autorotations):
    """Engine off and dOmega/dt = 0: the main rotor takes power from the descent and drives the tail rotor
    (negative and positive shaft power). Their reported powers (aerodynamic torque times speed) do not cancel
    exactly, because the drivetrain balances the full shaft torques, the flapping's Coriolis torque included
    (measured: the sum is 2-5 % of the tail rotor's power); the drivetrain equation itself is checked to
    1e-12 in test_model_physics.py."""
    for v, r in autorotations.items():
        assert r.outputs["main.power_W"] < 0.0 < r.outputs["tail.power_W"], v


def test_descent_rate_pays_for_the_level_flight_power(autorotations, level, bell):
    """Energy: the weight descending at V_d supplies what level flight at the same speed needs, W V_d about
    P_level. The rotor works in a slightly different inflow in the descent, so not exactly: measured 0.96-0.99
    of P_level from 15 to 40 m/s; and the slowest descent falls near the minimum-power speed."""
    weight = bell.mass.mass_kg * G
    for v in SPEEDS:
        vd = -autorotations[v].variables["climb_m_s"]
        ratio = weight * vd / level[v].outputs["total_power_W"]
        assert 0.93 < ratio < 1.01, (v, ratio)
    descents = {v: -autorotations[v].variables["climb_m_s"] for v in SPEEDS}
    powers = {v: level[v].outputs["total_power_W"] for v in SPEEDS}
    assert min(descents, key=descents.get) == min(powers, key=powers.get) == 25.0


def test_cli_autorotation(capsys):
    assert main(["trim", "--autorotation", "--speed", "30", "--json", "-"]) == 0
    import json

    d = json.loads(capsys.readouterr().out)
    assert d["converged"] and d["variables"]["climb_m_s"] < -5.0
    assert d["trim_axes"][-1] == {"variable": "climb", "drives": "condition", "target": "climb_m_s",
                                  "balances": "omega_dot"}


def test_autorotation_bad_input(bell):
    with pytest.raises(TypeError, match="autorotation=True sets the axes and residuals"):
        rotortrim.trim(bell, autorotation=True, residuals=("udot", "vdot", "wdot", "pdot", "qdot", "rdot"))
    with pytest.raises(TypeError, match="autorotation = 1: must be True or False"):
        rotortrim.trim(bell, autorotation=1)
