"""Dissimilar blades reach the kernel blade by blade; the trim tab follows Glauert's thin-aerofoil flap theory.

Fast except the tab-versus-pitch test (three warm-started bell206 trims, about a second each).
"""

from __future__ import annotations

import dataclasses
import math
from importlib import resources

import numpy as np
import pytest

import rotortrim
from rotortrim.aircraft import DefinitionError, load_aircraft_toml
from rotortrim.model import layout as L
from rotortrim.model.pack import pack, tab_increments

BELL = resources.files("rotortrim.aircraft.builtin").joinpath("bell206.toml").read_text(encoding="utf-8")


def with_blade(ac, k: int = 0, **fields):
    """``ac`` with blade ``k`` of its main rotor changed by ``fields`` (Blade fields)."""
    r = ac.rotors[0]
    blades = list(r.blades)
    blades[k] = dataclasses.replace(blades[k], **fields)
    return dataclasses.replace(ac, rotors=(dataclasses.replace(r, blades=tuple(blades)), *ac.rotors[1:]))


def with_override(text: str) -> str:
    """bell206's definition with ``text`` as a ``[[rotor.blade_override]]`` of its main rotor."""
    head, main, rest = BELL.split("\n[[rotor]]", 2)
    return f"{head}\n[[rotor]]{main}\n[[rotor.blade_override]]\n{text}\n\n[[rotor]]{rest}"


# --------------------------------------------------------------------------------------- Glauert's tab
def test_tab_increments_closed_forms():
    d = math.radians(2.0)
    # E = 1 turns the whole section: the zero-lift angle moves by the whole deflection, no moment
    assert tab_increments(d, 1.0) == pytest.approx((d, 0.0), abs=1e-15)
    # E = 1/2: theta_h = pi/2, tau = 1/2 + 1/pi, dCm = -delta/2 (Abbott & von Doenhoff, section 8.2)
    dalpha, dcm = tab_increments(d, 0.5)
    assert dalpha == pytest.approx((0.5 + 1 / math.pi) * d, rel=1e-14)
    assert dcm == pytest.approx(-0.5 * d, rel=1e-14)
    # E = 1/4: theta_h = 2 pi/3, tau = 0.609 (the classic 25 % flap effectiveness), dCm = -3 sqrt(3)/8 delta
    dalpha, dcm = tab_increments(d, 0.25)
    assert dalpha / d == pytest.approx(1 / 3 + math.sqrt(3) / (2 * math.pi), rel=1e-14)
    assert dcm / d == pytest.approx(-3 * math.sqrt(3) / 8, rel=1e-14)
    # a small tab: tau -> 4 sqrt(E) / pi, dCm -> -2 sqrt(E) delta (to first order in sqrt(E))
    e = 1e-6
    dalpha, dcm = tab_increments(d, e)
    assert dalpha / d == pytest.approx(4 * math.sqrt(e) / math.pi, rel=1e-5)
    assert dcm / d == pytest.approx(-2 * math.sqrt(e), rel=1e-5)


# ------------------------------------------------------------------------ every per-blade field, per blade
@pytest.mark.parametrize("fields, columns", [
    ({"chord_m": 0.4}, ("st", L.S_CHORD)),
    ({"twist_deg": -6.0}, ("st", L.S_TWIST)),
    ({"airfoil": "naca0012_tn3361"}, ("st", L.S_AF)),
    ({"mass_kg": 50.0}, ("bp", L.B_M)),
    ({"flap_inertia_kgm2": 500.0}, ("bp", L.B_I, L.B_KSTOP)),
    ({"flap_moment_kgm": 100.0}, ("bp", L.B_S)),
    ({"pitch_offset_deg": 0.5}, ("bp", L.B_PITCH0)),
    ({"span_r": (0.0, 1.0), "chord_m": (0.4, 0.3)}, ("st", L.S_CHORD)),
    ({"tab_deg": 3.0, "tab_start_r": 0.7, "tab_end_r": 0.8, "tab_chord_ratio": 0.2}, ("st", L.S_TWIST, L.S_DCM)),
])
def test_an_override_changes_its_blade_only(fields, columns):
    ac = rotortrim.load_aircraft("bell206")
    p0, p1 = pack(ac), pack(with_blade(ac, 1, **fields))
    table, *cols = columns
    a0, a1 = getattr(p0, table), getattr(p1, table)
    # blade 0 and every other rotor are packed exactly as before; blade 1 changes in its columns only
    np.testing.assert_array_equal(a1[0, 0], a0[0, 0])
    np.testing.assert_array_equal(a1[1:], a0[1:])
    other = [c for c in range(a0.shape[-1]) if c not in cols]
    np.testing.assert_array_equal(a1[0, 1][..., other], a0[0, 1][..., other])
    assert np.any(a1[0, 1][..., cols] != a0[0, 1][..., cols])
    # station radii, widths and tip-loss fractions are the rotor's, the same for every blade: tip loss and
    # the hub-arm station count may read blade 0's
    for c in (L.S_R, L.S_DR, L.S_WLIFT):
        np.testing.assert_array_equal(p1.st[0, 1, :, c], p1.st[0, 0, :, c])


def test_tab_packs_over_its_span():
    ac = rotortrim.load_aircraft("bell206")
    r = ac.rotors[0]
    d, e = math.radians(3.0), 0.2
    p0 = pack(ac)
    p1 = pack(with_blade(ac, 1, tab_deg=3.0, tab_start_r=0.7, tab_end_r=0.8, tab_chord_ratio=e))
    dalpha, dcm = tab_increments(d, e)
    st0, st1 = p0.st[0, 1, : r.stations], p1.st[0, 1, : r.stations]
    # the annuli's widths weighted by their shares add up to the tab's span, 0.1 R
    span = 0.1 * r.radius_m
    assert np.sum((st1[:, L.S_TWIST] - st0[:, L.S_TWIST]) * st1[:, L.S_DR]) == pytest.approx(dalpha * span, rel=1e-12)
    assert np.sum(st1[:, L.S_DCM] * st1[:, L.S_DR]) == pytest.approx(dcm * span, rel=1e-12)
    outside = (st1[:, L.S_R] + st1[:, L.S_DR] / 2 <= 0.7 * r.radius_m) | (st1[:, L.S_R] - st1[:, L.S_DR] / 2 >= 0.8 * r.radius_m)
    assert np.all(st1[outside, L.S_DCM] == 0.0) and np.any(~outside)


def test_full_span_tab_acts_on_the_lift_as_a_pitch_offset():
    ac = rotortrim.load_aircraft("bell206")
    base = rotortrim.trim(ac, speed_m_s=30, epsilon=1e-6)

    def one_per_rev(a):
        res = rotortrim.trim(a, speed_m_s=30, initial=base.variables, epsilon=1e-6)
        assert res.success
        h = rotortrim.harmonics(res, n=2, signals=["main.fz", "main.mx"])
        return h.of("main.fz", 1)[0], h.of("main.mx", 1)[0]

    tab = {"tab_start_r": 0.0, "tab_end_r": 1.0}
    # E = 1: the tab is the whole section turned, exactly a pitch offset of the same angle (no moment)
    fz_tab, mx_tab = one_per_rev(with_blade(ac, 0, tab_deg=2.0, tab_chord_ratio=1.0, **tab))
    fz_pitch, mx_pitch = one_per_rev(with_blade(ac, 0, pitch_offset_deg=2.0))
    assert fz_tab == pytest.approx(fz_pitch, rel=1e-9) and mx_tab == pytest.approx(mx_pitch, rel=1e-9)
    # E = 0.25: the lift of a pitch offset of tau delta (Glauert's effectiveness tau = 0.609) and the tab's
    # nose-down moment besides; the moment changes the hub moment (rigid blades: no torsion) and through it
    # the trim a little, so the vertical force agrees to 0.5 % (measured 0.03 %)
    dalpha, _ = tab_increments(math.radians(2.0), 0.25)
    fz_tab, mx_tab = one_per_rev(with_blade(ac, 0, tab_deg=2.0, tab_chord_ratio=0.25, **tab))
    fz_pitch, mx_pitch = one_per_rev(with_blade(ac, 0, pitch_offset_deg=math.degrees(dalpha)))
    assert fz_tab == pytest.approx(fz_pitch, rel=5e-3)
    assert abs(mx_tab - mx_pitch) > 1e-2 * mx_pitch  # the tab's moment reaches the hub (measured 3 %)


# ----------------------------------------------------------------------------------------------- errors
@pytest.mark.parametrize("text, message", [
    ("index = 0\ntab_deg = 2", r"blade_override\[0\]\.tab_end_r = 0\.0: must be > tab_start_r = 0: a tab"),
    ("index = 0\ntab_deg = 2\ntab_start_r = 0.8\ntab_end_r = 0.7\ntab_chord_ratio = 0.2",
     r"tab_end_r = 0\.7: must be > tab_start_r = 0\.8"),
    ("index = 0\ntab_deg = 2\ntab_end_r = 0.8", r"tab_chord_ratio = 0\.0: must be > 0 and < 1 for a tab"),
    ("index = 0\ntab_deg = 25\ntab_end_r = 0.8\ntab_chord_ratio = 0.2", r"tab_deg = 25: is outside the physical range -20\.\.20 deg"),
    ("index = 0\ntab_deg = 2\ntab_end_r = 1.2\ntab_chord_ratio = 0.2", r"tab_end_r = 1\.2: is outside the physical range 0\.\.1 "),
])
def test_tab_errors(text, message):
    with pytest.raises(DefinitionError, match=message):
        load_aircraft_toml(with_override(text), "bad.toml")


def test_tab_loads():
    ac = load_aircraft_toml(with_override("index = 1\ntab_deg = 1.5\ntab_start_r = 0.75\ntab_end_r = 0.85\n"
                                          "tab_chord_ratio = 0.15"), "tab.toml")
    b0, b1 = ac.rotors[0].blades
    assert (b1.tab_deg, b1.tab_start_r, b1.tab_end_r, b1.tab_chord_ratio) == (1.5, 0.75, 0.85, 0.15)
    assert b0.tab_deg == 0.0 and b1.chord_m == b0.chord_m


def test_quasi_steady_override_needs_whole_blade_sampling():
    # the tail rotor (quasi_steady, 2 blades) samples blade k % 2 at azimuth point k: an odd count would weigh
    # one blade more than the other
    head, main, tail = BELL.split("\n[[rotor]]", 2)
    tail = tail.replace("azimuth_points = 4", "azimuth_points = 7", 1)
    tail = tail.replace("[fuselage]", "[[rotor.blade_override]]\nindex = 1\npitch_offset_deg = 1\n\n[fuselage]", 1)
    with pytest.raises(DefinitionError, match=r"azimuth_points = 7: must be a multiple of blade_count = 2"):
        load_aircraft_toml(f"{head}\n[[rotor]]{main}\n[[rotor]]{tail}", "bad.toml")
