"""Aviation units end to end: what the command line reads (knots in every spelling, feet, feet per minute, CAS
and EAS), the airspeed conversions of the standard atmosphere, and the aviation unit system of what it writes
(tables, JSON companions, CSV companion columns, figures)."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from rotortrim import atmosphere as A
from rotortrim import signals as S
from rotortrim.cli import common as C
from rotortrim.cli.main import main

KT = 1852.0 / 3600.0  # m/s, by definition
FT = 0.3048  # m, by definition
FPM = FT / 60.0  # m/s: 0.00508


@pytest.mark.parametrize("text", ["60kt", "60kts", "60KT", "60 KTS", "60knots", "60 Knots", "60kn", "60KTAS"])
def test_knots_in_every_spelling(text):
    rest, kind = S.split_airspeed_kind(text)
    assert kind == "tas" and S.parse_quantity(rest, "m/s") == 60 * KT
    assert C.airspeed()(text) == 60 * KT and C.airspeed()(text).kind == "tas"


def test_feet_and_feet_per_minute_by_definition():
    assert S.parse_quantity("1000ft", "m") == 1000 * FT and S.parse_quantity("1000 FT", "m") == 1000 * FT
    assert S.parse_quantity("500fpm", "m/s") == pytest.approx(500 * 0.00508, rel=1e-15)
    assert S.parse_quantity("500 ft/min", "m/s") == S.parse_quantity("500FPM", "m/s") == 500 * FPM
    assert S.parse_quantity("3000lbs", "kg") == 3000 * 0.45359237


def test_an_unknown_unit_names_the_flag_the_value_and_the_units(capsys):
    assert main(["trim", "--speed", "60furlongs"]) == 2
    err = capsys.readouterr().err
    assert "--speed" in err and "'60furlongs'" in err and "kts" in err and "knots" in err and "KCAS" in err
    assert main(["trim", "--climb", "500fpx"]) == 2
    err = capsys.readouterr().err
    assert "--climb" in err and "fpm" in err and "ft/min" in err


def test_help_says_units_are_accepted(capsys):
    try:
        main(["trim", "--help"])
    except SystemExit:
        pass
    out = " ".join(capsys.readouterr().out.split())
    for word in ("kts", "knots", "KCAS", "fpm", "ft/min", "--units", "aviation"):
        assert word in out, word


# ------------------------------------------------------------------- CAS and EAS from the standard atmosphere
def test_cas_and_eas_are_tas_at_sea_level_isa():
    rho, _, t, _ = A.isa(0.0)
    for v in (10.0, 50.0, 120.0):
        assert A.true_airspeed(v, "cas", rho, t) == pytest.approx(v, rel=1e-9)
        assert A.true_airspeed(v, "eas", rho, t) == pytest.approx(v, rel=1e-9)


def test_eas_keeps_the_dynamic_pressure():
    rho, _, t, _ = A.isa(3048.0)
    tas = A.true_airspeed(100 * KT, "eas", rho, t)
    assert 0.5 * rho * tas**2 == pytest.approx(0.5 * A.RHO0_KG_M3 * (100 * KT) ** 2, rel=1e-12)


def test_cas_keeps_the_impact_pressure_of_the_compressible_pitot_formula():
    """q_c = p [(1 + (gamma-1)/2 M^2)^(gamma/(gamma-1)) - 1] at altitude with the TAS equals the sea-level value
    with the CAS; 100 KCAS at 10,000 ft ISA is 116.2 KTAS (a flight computer's value, 116)."""
    rho, p, t, a = A.isa(3048.0)
    tas = A.true_airspeed(100 * KT, "cas", rho, t)
    g = A.GAMMA_AIR
    qc_alt = p * ((1 + (g - 1) / 2 * (tas / a) ** 2) ** (g / (g - 1)) - 1)
    a0 = A.speed_of_sound(A.T0_K)
    qc_sl = A.P0_PA * ((1 + (g - 1) / 2 * (100 * KT / a0) ** 2) ** (g / (g - 1)) - 1)
    assert qc_alt == pytest.approx(qc_sl, rel=1e-12)
    assert tas / KT == pytest.approx(116.2, abs=0.1)
    back = A.airspeeds(tas, rho, t)
    assert back["cas"] == pytest.approx(100 * KT, rel=1e-12)
    assert back["eas"] < back["cas"]  # the compressibility correction: EAS below CAS at altitude


def test_trim_takes_kcas_at_its_altitude(capsys):
    code = main(["trim", "--speed", "80KCAS", "--altitude", "5000ft", "--max-iterations", "1", "--json", "-"])
    assert code in (0, 1)
    cond = json.loads(capsys.readouterr().out)["condition"]
    rho, _, t, _ = A.isa(5000 * FT)
    assert cond["speed_m_s"] == pytest.approx(A.true_airspeed(80 * KT, "cas", rho, t), rel=1e-12)
    assert cond["altitude_m"] == pytest.approx(1524.0, rel=1e-15)


def test_a_sweep_in_cas_with_several_altitudes_is_refused(capsys):
    assert main(["sweep", "--speed", "0:60:30KCAS", "--altitude", "0,1000", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--speed" in err and "CAS" in err and "--altitude" in err


# ------------------------------------------------------------------------------- the aviation unit system
def test_unit_systems_by_definition():
    assert S.unit_in("aviation", "m/s") == ("kt", 3600 / 1852)
    assert S.unit_in("aviation", "m/s", "climb") == ("fpm", 60 / 0.3048)
    assert S.unit_in("aviation", "m") == ("ft", 1 / 0.3048)
    unit, k = S.unit_in("aviation", "W")
    assert unit == "hp" and 1 / k == pytest.approx(745.69987158227022, rel=1e-15)  # 550 ft lbf/s
    assert S.unit_in("si", "rad") == ("deg", 180 / math.pi)
    with pytest.raises(ValueError, match="allowed: si, aviation"):
        S.unit_in("imperial", "m")


def test_trim_in_aviation_units_echoes_and_companions(capsys):
    code = main(["trim", "--speed", "60kt", "--climb", "500fpm", "--altitude", "1000ft", "--units", "aviation",
                 "--max-iterations", "2", "--json", "-"])
    assert code in (0, 1)
    d = json.loads(capsys.readouterr().out)
    av = d["aviation"]
    assert av["condition"]["speed_kt"] == pytest.approx(60.0, rel=1e-12)
    assert av["condition"]["climb_fpm"] == pytest.approx(500.0, rel=1e-12)
    assert av["condition"]["altitude_ft"] == pytest.approx(1000.0, rel=1e-12)
    assert av["condition"]["cas_kt"] < 60.0 and av["units"]["cas_kt"] == "kt"
    assert av["outputs"]["main.thrust_lbf"] == pytest.approx(d["outputs"]["main.thrust_N"] / 4.4482216152605)
    assert d["condition"]["speed_m_s"] == pytest.approx(60 * KT)  # the SI values stay
    code = main(["trim", "--speed", "60kt", "--units", "aviation", "--max-iterations", "2"])
    out = capsys.readouterr().out
    assert "speed 60 kt TAS" in out and "thrust lbf" in out and "power hp" in out and "altitude 0 ft" in out


def test_sweep_csv_companions_and_resume(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", "--speed", "0,60kt", "--executor", "serial", "--no-progress", "--units", "aviation",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "speed_kt" in text and "power_hp" in text
    df = pd.read_csv(out)
    assert list(df.columns[:2]) == ["speed_m_s", "speed_kt"]
    assert df["speed_kt"].tolist() == pytest.approx([0.0, 60.0], rel=1e-12)
    assert df["main.power_hp"].to_numpy() == pytest.approx(df["main.power_W"].to_numpy() / 745.69987158227022)
    assert df["collective_deg"].to_numpy() == pytest.approx(df["collective_rad"].to_numpy() * 180 / math.pi)
    from rotortrim.sweeps import read_results

    ds = read_results(out)
    assert "speed_kt" not in ds and "main.power_hp" not in ds.data_vars  # companions dropped on reading
    assert main(["sweep", "--speed", "0,60kt", "--executor", "serial", "--no-progress", "--resume", str(out)]) == 0


def test_a_sweep_range_takes_its_unit_in_any_case():
    from rotortrim.sweeps.plan import parse_values

    assert parse_values("0:60:20KTS", "m/s") == pytest.approx([0.0, 20 * KT, 40 * KT, 60 * KT], rel=1e-12)
    assert parse_values("0:2000:1000FT", "m") == pytest.approx([0.0, 1000 * FT, 2000 * FT], rel=1e-12)
    assert parse_values("-1000:0:500FPM", "m/s") == pytest.approx([-1000 * FPM, -500 * FPM, 0.0], rel=1e-12)


# ---------------------------------------------------------------------------- progress bars: tqdm's
def test_the_sweep_progress_bar_is_tqdm(capsys):
    assert main(["sweep", "--speed", "0,10", "--executor", "serial", "--progress"]) == 0
    err = capsys.readouterr().err
    assert "rotortrim sweep: 100%" in err and "2/2" in err and "0 not converged" in err
    assert main(["sweep", "--speed", "0,10", "--executor", "serial", "--no-progress"]) == 0
    assert "rotortrim sweep:" not in capsys.readouterr().err
