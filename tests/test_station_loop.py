"""The blade-element station loop (rotortrim.model.rotor.blade_element_sums, section_loads): each station's loads
against their textbook form, and the loop's sums against a plain per-station reference, on a bell206 main-rotor
blade (its packed stations and tables) at states that send stations into every branch: ordinary inflow angles,
reverse flow (U_T < 0), inflow beyond 33 deg, and a start index past the blade's root.

The section loads (Johnson, *Helicopter Theory* (1980), section 5.1; Leishman, *Principles of Helicopter
Aerodynamics* (2006), section 3.3): with q = rho |U|^2 / 2, the lift dL = q c dr c_l normal to U and the drag
dD = q c dr c_d along it give the forces along the section's tangential and normal directions,
F_t = (-dL U_P - dD U_T) / |U| and F_n = (dL U_T - dD U_P) / |U|, and the pitching moment q c^2 dr c_m.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotortrim.aircraft import load_aircraft
from rotortrim.model import layout as L
from rotortrim.model.airfoil_lookup import airfoil_coefficients
from rotortrim.model.rotor import blade_element_sums, section_loads
from rotortrim.sim.simulator import Simulator


def _textbook(ut, up, cl, cd, cm, chord, dr, wlift, dcm, a_snd, rho):
    umag = math.hypot(ut, up)
    mach = umag / a_snd
    cm = cm + dcm / math.sqrt(max(1.0 - mach * mach, 0.0975))
    q = 0.5 * rho * umag * umag
    lift = q * chord * dr * cl * wlift
    drag = q * chord * dr * cd
    return (-lift * up - drag * ut) / umag, (lift * ut - drag * up) / umag, q * chord * chord * dr * cm


@pytest.mark.parametrize("dcm", [0.0, -0.004])
def test_section_loads_are_the_textbook_forces(dcm):
    rng = np.random.default_rng(21)
    for _ in range(200):
        ut, up = rng.uniform(-250.0, 250.0), rng.uniform(-60.0, 60.0)
        cl, cd, cm = rng.uniform(-1.5, 1.5), rng.uniform(0.006, 0.3), rng.uniform(-0.1, 0.1)
        chord, dr, wlift = rng.uniform(0.1, 0.6), rng.uniform(0.05, 0.5), rng.uniform(0.0, 1.0)
        rho, a_snd = rng.uniform(0.7, 1.3), rng.uniform(300.0, 345.0)
        umag = math.hypot(ut, up)
        got = section_loads(ut, up, umag, cl, cd, cm, chord, dr, wlift, dcm, 1.0 / a_snd, 0.5 * rho)
        want = _textbook(ut, up, cl, cd, cm, chord, dr, wlift, dcm, a_snd, rho)
        scale = 0.5 * rho * umag * umag * chord * dr * (abs(cl) + cd + chord * abs(cm))
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13 * scale)


@pytest.fixture(scope="module")
def blade():
    """The bell206 main rotor's first blade: its station rows and the packed airfoil tables."""
    rp, bp, st, sp, fp, mp, dp, af_data, af_grid = Simulator(load_aircraft("bell206")).model
    n = int(rp[0, L.R_NST])
    return st[0, 0], n, af_data, af_grid


def _reference(st_ib, j0, j1, e, theta, a_t, b_t, a_w, b_w, om, cb, beta_dot, rho, a_snd, af_data, af_grid, tl):
    """The loop's sums, station by station, with numpy's arctan2 for the inflow angle."""
    sums = np.zeros(5)
    for j in range(j0, j1):
        s = st_ib[j, L.S_R] - e
        ut = om * (e + s * cb) - a_t - s * b_t
        up = -(a_w + s * (b_w - beta_dot))
        if ut * ut + up * up < 1e-12:
            continue
        umag = math.hypot(ut, up)
        alpha = theta + st_ib[j, L.S_TWIST] - float(np.arctan2(up, ut))
        cl, cd, cm = airfoil_coefficients(af_data, af_grid, int(st_ib[j, L.S_AF]), alpha, umag / a_snd)
        ft, fn, mp = _textbook(ut, up, cl, cd, cm, st_ib[j, L.S_CHORD], st_ib[j, L.S_DR], tl[j], st_ib[j, L.S_DCM],
                               a_snd, rho)
        sums += (ft, fn, s * ft, s * fn, mp)
    return sums


# (a_t, b_t, a_w, b_w): the air velocity's tangential and normal parts U.e_t = a_t + s b_t - om (e + s cb),
# U.w = a_w + s (b_w - beta_dot) along the blade (rotortrim.model.rotor.blade_air_velocity)
STATES = {
    "hover, inflow 10 m/s": (0.0, 0.0, 10.0, 0.0),
    "advancing, 60 m/s": (-60.0, 0.0, 6.0, 0.2),
    "retreating at 100 m/s: reverse flow inboard": (100.0, 0.0, 6.0, -0.2),
    "steep climb: inflow beyond 33 deg inboard": (0.0, 0.0, 45.0, 1.5),
    "descending through the disc, inflow beyond 33 deg inboard": (10.0, -0.5, -60.0, -3.0),
}


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("j0", [0, 3])
def test_the_loop_sums_its_stations(blade, state, j0):
    st_ib, n, af_data, af_grid = blade
    a_t, b_t, a_w, b_w = STATES[state]
    tl = np.linspace(1.0, 0.7, st_ib.shape[0])  # tip-loss weights, not all one
    scr = np.zeros(7 * st_ib.shape[0])
    args = (st_ib, j0, n, 0.1, math.radians(8.0), a_t, b_t, a_w, b_w, 41.0, math.cos(0.05), 0.3, 1.1, 335.0,
            af_data, af_grid, tl)
    got = np.array(blade_element_sums(j0, n, st_ib, *args[3:], scr))
    want = _reference(*args)
    # every station of the case's kind was reached (the loop's second pass included)
    s = st_ib[j0:n, L.S_R] - 0.1
    ut = 41.0 * (0.1 + s * math.cos(0.05)) - a_t - s * b_t
    up = -(a_w + s * (b_w - 0.3))
    if "reverse" in state:
        assert np.any(ut < 0.0)
    if "beyond 33" in state:
        assert np.any(np.abs(up) > 0.66 * ut)
    scale = np.abs(want).max()
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * scale)
