"""Control mixing, declared trim sets, the coaxial and tandem built-ins and their rotor-rotor interference.

Model runs are short hold-mode runs (a few revolutions) and zero-guess trims at a few speeds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import rotortrim
from rotortrim.aircraft import DefinitionError, aircraft_to_toml, load_aircraft, load_aircraft_toml
from rotortrim.cli.main import main
from rotortrim.model import layout as L
from rotortrim.model.inflow import disc_overlap
from rotortrim.model.pack import pack, packed_mixing
from rotortrim.problems.configuration import ConfigurationError

BELL = load_aircraft("bell206")
BELL_TEXT = aircraft_to_toml(BELL)


def _with_tail_mixing(text: str, new: str) -> str:
    """bell206's TOML with the tail rotor's mixing line replaced by ``new``."""
    old = "mixing = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]"
    assert text.count(old) == 1
    return text.replace(old, new)


def _run(ac, **kw):
    kw.setdefault("revolutions", 3)
    kw.setdefault("average_revolutions", 1)
    return rotortrim.simulate(ac, record=False, **kw)


# ------------------------------------------------------------------------------------------ the layout


def test_layout_columns_fit():
    assert L.R_LAG == L.R_MIXT + 2 * 3 * L.N_U and L.P_SCHN == L.P_MIXN + 1
    assert L.R_WVORTEX == L.R_LAG + 2 and L.P_WVORTEX == L.P_SCHT + L.SCHEDULE_POINTS**2
    assert L.R_PHM == L.R_BLKV + 1 and L.R_BLK == L.R_WTAB + L.N_WAKE_TABLE and L.N_SP == L.P_WTAB + L.N_WAKE_TABLE
    # the Peters-He block, then the quasi-static relaxation's stop flag (R_QSISO), close the row
    assert L.N_RP == L.R_PHGS + L.PH_MAXS**2 + 1 and L.R_QSISO == L.N_RP - 1 and L.R_PHGS == L.R_PHGC + L.PH_MAXC**2
    rp = pack(BELL).rp
    # identity rows of the main rotor (one term each), the pedal on the tail rotor's collective, no offsets, no
    # rotor wash
    np.testing.assert_array_equal(packed_mixing(rp[0])[1], np.eye(3, 4))
    np.testing.assert_array_equal(rp[0, L.R_MIXN:L.R_MIXN + 3], [1, 1, 1])
    np.testing.assert_array_equal(packed_mixing(rp[1])[1], [[0, 0, 0, 1], [0] * 4, [0] * 4])
    np.testing.assert_array_equal(rp[1, L.R_MIXN:L.R_MIXN + 3], [1, 0, 0])
    assert np.all(rp[:, L.R_MIX0:L.R_MIX0 + 3] == 0.0) and np.all(rp[:, L.R_IWASH] == -1)
    # any matrix packs and unpacks exactly
    m = ((0.5, 0.0, -2.0, 1.0), (0.0,) * 4, (3.0, 1.0, 1.0, 1.0))
    rotor = dataclasses.replace(BELL.rotors[0], mixing=m, mixing_offset_deg=(1.0, -2.0, 0.5))
    off, got = packed_mixing(pack(dataclasses.replace(BELL, rotors=(rotor,), fuselage=None, surfaces=())).rp[0])
    np.testing.assert_array_equal(got, m)
    np.testing.assert_allclose(off, np.radians([1.0, -2.0, 0.5]), rtol=1e-15)


# ------------------------------------------------------------------------------------------ mixing


def test_shorthand_is_the_identity_mixing():
    """collective_control/cyclic write exactly the rows the built-in spells out: the same definition."""
    text = BELL_TEXT.replace("mixing = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]\n", "")
    text = _with_tail_mixing(text, 'collective_control = "pedal"\ncyclic = false')
    assert load_aircraft_toml(text, BELL.source) == BELL


def test_mixing_matrix_scales_the_controls_exactly():
    """Twice the mixing with half the controls is the same blade pitch bit for bit (a power of two): the run
    is identical, so the matrix, not the old fixed wiring, reaches the blades."""
    doubled = dataclasses.replace(BELL, rotors=tuple(
        dataclasses.replace(r, mixing=tuple(tuple(2.0 * g for g in row) for row in r.mixing)) for r in BELL.rotors))
    u = {"collective": 9.0, "lateral_cyclic": 0.5, "longitudinal_cyclic": -1.0, "pedal": 6.0}
    a = _run(BELL, speed_m_s=20, controls_deg=u)
    b = _run(doubled, speed_m_s=20, controls_deg={k: v / 2 for k, v in u.items()})
    np.testing.assert_array_equal(a.averages, b.averages)


def test_mixing_offset_adds_to_the_blade_pitch():
    """An offset of 2 deg of collective is 2 deg more collective (to rounding)."""
    main_r = dataclasses.replace(BELL.rotors[0], mixing_offset_deg=(2.0, 0.0, 0.0))
    off = dataclasses.replace(BELL, rotors=(main_r, BELL.rotors[1]))
    a = _run(BELL, controls_deg={"collective": 10.0, "pedal": 6.0})
    b = _run(off, controls_deg={"collective": 8.0, "pedal": 6.0})
    np.testing.assert_allclose(b.averages, a.averages, rtol=1e-9, atol=1e-9)


def test_surface_deflection_is_an_incidence_change():
    """A stabiliser turned 3 deg by the controls carries the loads of one rigged at 3 deg more incidence (the
    deflected frame against the packed one: equal to rounding)."""
    stab = BELL.surfaces[0]
    elevator = dataclasses.replace(BELL, surfaces=(dataclasses.replace(stab, mixing=(0.0, 0.0, 0.5, 0.0)),
                                                   *BELL.surfaces[1:]))
    rigged = dataclasses.replace(BELL, surfaces=(dataclasses.replace(stab, incidence_deg=3.0), *BELL.surfaces[1:]))
    # the stick moves the main rotor too: compare the stabiliser's own loads at the same rotor input
    a = _run(elevator, speed_m_s=30, controls_deg={"collective": 6.0, "longitudinal_cyclic": 6.0})
    b = _run(rigged, speed_m_s=30, controls_deg={"collective": 6.0, "longitudinal_cyclic": 6.0})
    keys = [f"horizontal_stabilizer.{c}" for c in ("fx", "fz", "my")]
    np.testing.assert_allclose([a.average(k) for k in keys], [b.average(k) for k in keys], rtol=1e-9)
    assert abs(a.average("horizontal_stabilizer.fz")) > 100.0  # it does lift: the comparison is not 0 = 0


# ------------------------------------------------------------------------------------------ coaxial


def test_coaxial_differential_collective_yaws_left_with_no_net_collective():
    ac = load_aircraft("coaxial")
    rp = pack(ac).rp
    pedal_on_collective = np.array([packed_mixing(row)[1][0, L.U_PED] for row in rp])
    assert pedal_on_collective.sum() == 0.0 and pedal_on_collective[0] < 0  # differential: no net collective
    base = _run(ac, revolutions=6, controls_deg={"collective": 6.0})
    yaw = _run(ac, revolutions=6, controls_deg={"collective": 6.0, "pedal": 0.5})
    d = {k: yaw.average(k) - base.average(k) for k in ("upper.mz", "lower.mz", "rdot", "upper.thrust",
                                                       "lower.thrust")}
    # the upper rotor turns counter-clockwise from above: less of its torque (and more of the cw lower rotor's)
    # reacts nose right, so the nose goes left (-r, body z down), as a positive pedal does on every built-in
    assert d["upper.mz"] < 0 and d["lower.mz"] < 0 and d["rdot"] < -0.1
    # the thrust moves from one rotor to the other; the sum changes far less than either
    assert abs(d["upper.thrust"] + d["lower.thrust"]) < 0.25 * abs(d["upper.thrust"])


def test_disc_overlap_closed_forms():
    assert disc_overlap(1.0, 1.0, 0.0) == 1.0 and disc_overlap(1.0, 1.0, 2.0) == 0.0
    assert disc_overlap(2.0, 1.0, 0.5) == 1.0 and disc_overlap(1.0, 2.0, 0.5) == 0.25
    # two unit circles a radius apart: lens = 2 pi/3 - sqrt(3)/2
    assert disc_overlap(1.0, 1.0, 1.0) == pytest.approx((2 * math.pi / 3 - math.sqrt(3) / 2) / math.pi, rel=1e-12)


def _balances(res, ac):
    """(sum F + m g) / m - (udot, vdot, wdot) and I^-1 sum M - (pdot, qdot, rdot) of a trim in straight flight,
    summed from the component loads (rotors, fuselage, surfaces): zero when the loads and the residuals agree."""
    o, r, v = res.outputs, res.residuals, res.variables
    names = [x.name for x in ac.rotors] + (["fuselage"] if ac.fuselage else []) + [s.name for s in ac.surfaces]
    f = sum(np.array([o[f"{n}.f{c}_N"] for c in "xyz"]) for n in names)
    m = sum(np.array([o[f"{n}.m{c}_Nm"] for c in "xyz"]) for n in names)
    th, ph = math.radians(v["pitch_deg"]), math.radians(v["roll_deg"])
    g = 9.80665 * np.array([-math.sin(th), math.sin(ph) * math.cos(th), math.cos(ph) * math.cos(th)])
    mass = ac.mass.mass_kg
    inertia = np.diag([ac.mass.ixx_kgm2, ac.mass.iyy_kgm2, ac.mass.izz_kgm2])
    inertia[0, 2] = inertia[2, 0] = -ac.mass.ixz_kgm2
    lin = f / mass + g - np.array([r["udot_m_s2"], r["vdot_m_s2"], r["wdot_m_s2"]])
    ang = np.linalg.solve(inertia, m) - np.array([r["pdot_rad_s2"], r["qdot_rad_s2"], r["rdot_rad_s2"]])
    return lin, ang, f, m


@pytest.mark.parametrize("name", ["coaxial", "tandem"])
@pytest.mark.parametrize("speed", [0.0, 20.0, 40.0])
def test_configuration_trims_from_zero_guess(name, speed):
    ac = load_aircraft(name)
    res = rotortrim.trim(ac, speed_m_s=speed)
    assert res.success, res.message
    assert res.nit <= 12
    lin, ang, f, m = _balances(res, ac)
    # the accelerations are the loads' sum over the mass and inertia (rounding of a revolution's average)
    assert np.abs(lin).max() < 1e-6 and np.abs(ang).max() < 1e-7
    # and they are trimmed: the components' loads balance the weight to the trim tolerance (1e-3 m/s^2)
    assert np.linalg.norm(f) / ac.mass.mass_kg == pytest.approx(9.80665, rel=2e-4)


def test_coaxial_interference_in_hover():
    """The lower rotor works in the upper rotor's wake: more flow through it, and the pair needs the induced power
    that momentum theory gives for the coaxial (docs/aircraft.md, rotor-rotor interference)."""
    ac = load_aircraft("coaxial")
    f = ac.rotors[1].wash_factor
    # the documented factor: equal thrusts, one uniform inflow per rotor -> kappa_int = 1.281 (Leishman)
    assert (1 + (f + math.sqrt(f * f + 4)) / 2) / 2 == pytest.approx(1.281, abs=5e-4)
    iso = dataclasses.replace(ac, rotors=(ac.rotors[0], dataclasses.replace(ac.rotors[1], wash_rotor="",
                                                                            wash_factor=0.0)))
    co, alone = rotortrim.trim(ac), rotortrim.trim(iso)
    assert co.success and alone.success
    o, oi = co.outputs, alone.outputs
    rho_a2 = 2 * 1.225 * math.pi * ac.rotors[0].radius_m ** 2
    vu, vl, tu, tl = o["upper.inflow_m_s"], o["lower.inflow_m_s"], o["upper.thrust_N"], o["lower.thrust_N"]
    # the flow through the lower disc (its own induced velocity plus the upper rotor's wash) exceeds the upper's
    assert f * vu + vl > 1.2 * vu
    # the lower rotor's momentum balance with the wash as a climb through its disc (the kernel's mechanism)
    assert tl == pytest.approx(rho_a2 * vl * (f * vu + vl), rel=1e-4)
    assert tu == pytest.approx(rho_a2 * vu * vu, rel=1e-4)
    # the power increase over two isolated rotors is the induced-power increase of momentum theory (profile
    # power barely changes): within 5 %
    p_ind = tu * vu + tl * (f * vu + vl)
    p_ind_iso = oi["upper.thrust_N"] * oi["upper.inflow_m_s"] + oi["lower.thrust_N"] * oi["lower.inflow_m_s"]
    dp = o["total_power_W"] - oi["total_power_W"]
    assert dp == pytest.approx(p_ind - p_ind_iso, rel=0.05)
    assert p_ind / p_ind_iso == pytest.approx(1.25, abs=0.03)  # 1.281 at equal thrusts; torque balance splits them


def test_tandem_rear_rotor_washed_where_the_wake_reaches():
    """The rear rotor's share of the front rotor's wake grows as the wake skews back over it."""
    ac = load_aircraft("tandem")
    shares = []
    for v in (0.0, 20.0):
        base = _run(ac, revolutions=4, speed_m_s=v, controls_deg={"collective": 7.0})
        dry = _run(dataclasses.replace(ac, rotors=(ac.rotors[0], dataclasses.replace(
            ac.rotors[1], wash_rotor="", wash_factor=0.0))), revolutions=4, speed_m_s=v, controls_deg={"collective": 7.0})
        shares.append(dry.average("rear.thrust") - base.average("rear.thrust"))
    assert shares[0] > 0 and shares[1] > shares[0]  # the wash costs the rear rotor thrust, more in forward flight


# ------------------------------------------------------------------------------------------ bad input


def test_mixing_of_the_wrong_shape_is_named():
    text = BELL_TEXT.replace("mixing = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]",
                             "mixing = [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]")
    with pytest.raises(DefinitionError, match=r"rotor\[1\] \(tail\)\.mixing.*row 0 has 3 entries.*4 controls"):
        load_aircraft_toml(text, "bad.toml")
    with pytest.raises(DefinitionError, match="mixing.*wrong shape"):
        load_aircraft_toml(_with_tail_mixing(BELL_TEXT, "mixing = [[0.0, 0.0, 0.0, 1.0]]"), "bad.toml")
    with pytest.raises(DefinitionError, match="collective_control.*not both"):
        load_aircraft_toml(_with_tail_mixing(BELL_TEXT, "mixing = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0], "
                                             '[0.0, 0.0, 0.0, 0.0]]\ncollective_control = "pedal"'), "bad.toml")


def test_unknown_control_names_are_named():
    with pytest.raises(DefinitionError, match="controls.*unknown control 'peddle'.*did you mean 'pedal'"):
        load_aircraft_toml(BELL_TEXT.replace('"longitudinal_cyclic", "pedal"]\n', '"longitudinal_cyclic", "peddle"]\n', 1),
                           "bad.toml")
    with pytest.raises(DefinitionError, match=r"trim\.variables.*unknown name 'yaw'"):
        load_aircraft_toml(BELL_TEXT.replace('"pedal", "pitch", "roll"]', '"pedal", "pitch", "yaw"]'), "bad.toml")


def test_counts_that_differ_are_named():
    text = BELL_TEXT.replace('residuals = ["udot", "vdot", "wdot", "pdot", "qdot", "rdot"]',
                             'residuals = ["udot", "vdot", "wdot", "pdot", "qdot"]')
    with pytest.raises(DefinitionError, match=r"trim\.residuals.*5 residuals for 6 trim variables"):
        load_aircraft_toml(text, "bad.toml")


def _dead_pedal_text() -> str:
    """bell206 with its pedal wired to nothing: the tail rotor's collective fixed at 6 deg by an offset."""
    tail = dataclasses.replace(BELL.rotors[1], mixing=((0.0,) * 4,) * 3, mixing_offset_deg=(6.0, 0.0, 0.0))
    return aircraft_to_toml(dataclasses.replace(BELL, rotors=(BELL.rotors[0], tail)))


def test_a_variable_that_moves_nothing_is_named_after_the_first_jacobian():
    ac = load_aircraft_toml(_dead_pedal_text(), "dead.toml")
    with pytest.raises(ConfigurationError, match="pedal moves none of the residuals") as info:
        rotortrim.trim(ac)
    assert info.value.variables == ("pedal",)


def test_cli_exit_status_2_for_bad_configurations(tmp_path, capsys):
    dead = tmp_path / "dead.toml"
    dead.write_text(_dead_pedal_text(), encoding="utf-8")
    assert main(["trim", "--aircraft", str(dead)]) == 2
    err = capsys.readouterr().err
    assert "pedal" in err and "first Jacobian" in err
    bad = tmp_path / "bad.toml"
    bad.write_text(_with_tail_mixing(BELL_TEXT, "mixing = [[0.0, 1.0]]"), encoding="utf-8")
    assert main(["trim", "--aircraft", str(bad)]) == 2
    assert "mixing" in capsys.readouterr().err


def test_aircraft_show_prints_controls_mixing_and_trim_set(capsys):
    assert main(["aircraft", "show", "coaxial"]) == 0
    out = capsys.readouterr().out
    assert "controls: collective, lateral_cyclic, longitudinal_cyclic, pedal" in out
    assert "collective = 1 collective + 1 pedal" in out and "collective = 1 collective - 1 pedal" in out
    assert "trim variables: collective (balances wdot)" in out and "trim residuals: udot, vdot" in out


def test_declared_trim_set_is_used():
    """A file that trims the collective and the attitudes only, with the rest fixed, at zero lateral and pedal:
    the trim solves for the declared four against four residuals."""
    text = BELL_TEXT.replace('variables = ["collective", "lateral_cyclic", "longitudinal_cyclic", "pedal", "pitch", '
                             '"roll"]', 'variables = ["collective", "longitudinal_cyclic", "pitch"]')
    text = text.replace('residuals = ["udot", "vdot", "wdot", "pdot", "qdot", "rdot"]',
                        'residuals = ["udot", "wdot", "qdot"]')
    text = text.replace('balances = ["wdot", "pdot", "qdot", "rdot", "udot", "vdot"]',
                        'balances = ["wdot", "qdot", "udot"]')
    ac = load_aircraft_toml(text, "longitudinal.toml")
    res = rotortrim.trim(ac, speed_m_s=30)
    assert list(res.variables) == ["collective_deg", "longitudinal_cyclic_deg", "pitch_deg"]
    assert list(res.residuals) == ["udot_m_s2", "wdot_m_s2", "qdot_rad_s2"]
    assert res.success and res.residual_norm < 1e-3


def test_controls_in_another_order_mean_the_same_aircraft():
    """The mixing columns follow the file's controls: the same wiring written in another order loads to the
    same definition, and is written back in the file's order."""
    order = ["pedal", "collective", "longitudinal_cyclic", "lateral_cyclic"]
    perm = [3, 0, 2, 1]  # column j of the new order = column perm[j] of CONTROLS order
    main_r, tail = BELL.rotors
    text = BELL_TEXT.replace('controls = ["collective", "lateral_cyclic", "longitudinal_cyclic", "pedal"]',
                             "controls = [" + ", ".join(f'"{c}"' for c in order) + "]")
    for r in (main_r, tail):
        old = "mixing = [" + ", ".join("[" + ", ".join(repr(g) for g in row) + "]" for row in r.mixing) + "]"
        new = "mixing = [" + ", ".join("[" + ", ".join(repr(row[j]) for j in perm) + "]" for row in r.mixing) + "]"
        assert text.count(old) >= 1
        text = text.replace(old, new, 1)
    ac = load_aircraft_toml(text, BELL.source)
    assert ac.controls == tuple(order) and ac.rotors == BELL.rotors
    assert load_aircraft_toml(aircraft_to_toml(ac), BELL.source) == ac


def test_an_aircraft_without_a_default_control_must_declare_its_trim():
    text = BELL_TEXT.replace('controls = ["collective", "lateral_cyclic", "longitudinal_cyclic", "pedal"]',
                             'controls = ["collective", "lateral_cyclic", "longitudinal_cyclic"]')
    text = _with_tail_mixing(text, "mixing = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]")
    text = text.replace("mixing = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]",
                        "mixing = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]")
    for _ in BELL.surfaces:
        text = text.replace("mixing = [0.0, 0.0, 0.0, 0.0]", "mixing = [0.0, 0.0, 0.0]", 1)
    with pytest.raises(DefinitionError, match=r"trim\.variables.*'pedal' is not one of the aircraft's controls"):
        load_aircraft_toml(text, "three.toml")
