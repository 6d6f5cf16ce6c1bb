"""Populations (issue 24): definition keys as sweep axes, sampled definitions (Monte-Carlo, Latin hypercube),
their statistics and the stability output, all through the one sweep engine."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotortrim import sweeps as SW
from rotortrim.aircraft import load_aircraft
from rotortrim.aircraft.errors import DefinitionError
from rotortrim.aircraft.keys import definition_keys, key_limit, resolve_key, with_keys
from rotortrim.cli.main import main
from rotortrim.sweeps.population import Distribution, draw, parse_distribution

G = 9.80665


@pytest.fixture(scope="module")
def bell():
    return load_aircraft("bell206")


# ----------------------------------------------------------------------------------------------- keys


def test_keys_are_named_as_the_toml_writes_them(bell):
    keys = definition_keys(bell)
    assert keys["mass.mass_kg"] == bell.mass.mass_kg
    assert keys["mass.cg_m[0]"] == bell.mass.cg_m[0]
    assert keys["rotor.main.radius_m"] == bell.rotors[0].radius_m
    assert keys["rotor.tail.blade.chord_m"] == bell.rotors[1].blades[0].chord_m
    assert keys["surface.vertical_fin.area_m2"] == next(s.area_m2 for s in bell.surfaces if s.name == "vertical_fin")
    assert keys["fuselage.drag_area_x_m2"] == bell.fuselage.drag_area_x_m2
    assert "rotor.main.blade_count" not in keys  # whole numbers set the layout: not a varying quantity
    # a bare key names the key of the tables an aircraft has once
    assert resolve_key(bell, "mass_kg") == "mass.mass_kg"
    assert resolve_key(bell, "rpm") == "drivetrain.rpm"
    assert resolve_key(bell, "cg_m[0]") == "mass.cg_m[0]"


@pytest.mark.parametrize(("name", "match"), [
    ("mass_kgg", "did you mean mass_kg"),
    ("twist_deg", "ambiguous in bell206: give one of rotor.main.blade.twist_deg, rotor.tail.blade.twist_deg"),
    ("stations", "a whole number"),
    ("rotation", "not a number"),
    ("rotor.main.radius", "did you mean rotor.main.radius_m"),
])
def test_bad_keys_are_refused_with_what_they_may_mean(bell, name, match):
    with pytest.raises(ValueError, match=match):
        resolve_key(bell, name)


def test_a_changed_definition_is_validated_as_the_file(bell):
    ac = with_keys(bell, {"mass.mass_kg": 1300.0, "rotor.main.blade[1].mass_kg": 21.0})
    assert ac.mass.mass_kg == 1300.0
    assert [b.mass_kg for b in ac.rotors[0].blades] == [bell.rotors[0].blades[0].mass_kg, 21.0]
    assert ac.name == bell.name and ac.rotors[1] == bell.rotors[1]
    assert with_keys(bell, {}) is bell
    with pytest.raises(DefinitionError, match="root_cutout_m = 6.0: must be >= 0 and < radius_m = 5.08 m"):
        with_keys(bell, {"rotor.main.root_cutout_m": 6.0})
    assert key_limit("rotor.main.blade[1].mass_kg").name == "rotor.blade.mass_kg"
    assert key_limit("surface.vertical_fin.area_m2").name == "surface.area_m2"


# ----------------------------------------------------------------------------------------------- samples


def test_distributions_and_their_moments():
    n = 20000
    t = draw({"a": "normal:10:2", "b": "uniform:1:3", "c": "truncnormal:0:1:-0.5:2", "d": "list:1,2,5"}, n, seed=4)
    v = np.array(t.values)
    assert abs(v[:, 0].mean() - 10.0) < 4 * 2 / math.sqrt(n) and abs(v[:, 0].std() - 2.0) < 0.05
    assert v[:, 1].min() >= 1.0 and v[:, 1].max() < 3.0 and abs(v[:, 1].mean() - 2.0) < 0.02
    assert v[:, 2].min() >= -0.5 and v[:, 2].max() <= 2.0
    # the truncated normal's mean: mu + sd (phi(a) - phi(b)) / (Phi(b) - Phi(a)), a = -0.5, b = 2
    from statistics import NormalDist

    nd = NormalDist()
    mean = (nd.pdf(-0.5) - nd.pdf(2.0)) / (nd.cdf(2.0) - nd.cdf(-0.5))
    assert abs(v[:, 2].mean() - mean) < 4 / math.sqrt(n)
    assert set(v[:, 3]) == {1.0, 2.0, 5.0}
    for bad in ("uniform:3:1", "normal:1:0", "triangle:0:1", "truncnormal:0:1:2:1", "list:", "uniform:a:b"):
        with pytest.raises(ValueError):
            parse_distribution(bad)


def test_a_seed_gives_the_same_table_and_lhs_fills_every_stratum():
    a = draw({"x": "uniform:0:1", "y": "normal:0:1"}, 10, seed=7, design="lhs")
    b = draw({"x": "uniform:0:1", "y": "normal:0:1"}, 10, seed=7, design="lhs")
    assert a == b
    assert a != draw({"x": "uniform:0:1", "y": "normal:0:1"}, 10, seed=8, design="lhs")
    x = np.array(a.values)[:, 0]
    assert sorted(np.floor(x * 10).astype(int)) == list(range(10))  # one sample in each tenth
    assert Distribution("uniform", (2.0, 4.0)).value(0.5) == 3.0


# ----------------------------------------------------------------------------------------------- sweeps


def test_a_mass_axis_raises_thrust_as_the_balance_says(bell):
    """Hover: main-rotor thrust = weight plus the fuselage's and stabiliser's download in the wake (a few %
    of the thrust on a light helicopter), so dT/dm is g times a little more than 1."""
    ds = SW.sweep(bell, {"speed": [0.0], "mass.mass_kg": [1300.0, 1450.0]}, executor="serial")
    assert list(ds.dims) == ["speed_m_s", "mass.mass_kg"]
    assert (ds["status"].values == "converged").all()
    t = ds["main.thrust_N"].values[0]
    slope = (t[1] - t[0]) / (150.0 * G)
    assert 1.0 < slope < 1.1
    assert (ds["diagnosis"].values == "").all()


def test_a_drag_axis_adds_parasite_power(bell):
    """Forward flight: the parasite power 0.5 rho V^3 f grows by 0.5 rho V^3 df (within 15 %: the trim's
    attitude, inflow and tail rotor change with it); in hover the drag area does nothing (within 0.1 %)."""
    v = 30.0
    ds = SW.sweep(bell, {"speed": [0.0, v], "fuselage.drag_area_x_m2": [0.5, 1.5]}, executor="serial")
    p = ds["total_power_W"].values
    assert abs(p[0, 1] - p[0, 0]) < 1e-3 * p[0, 0]
    closed = 0.5 * 1.225 * v**3 * 1.0
    assert abs((p[1, 1] - p[1, 0]) / closed - 1.0) < 0.15


def test_population_is_bit_for_bit_on_serial_and_processes_and_resumes(bell, tmp_path):
    kw = dict(samples={"mass_kg": "uniform:1300:1450", "cg_m[0]": "truncnormal:0:0.05:-0.1:0.1"}, n_samples=2,
              seed=11, design="lhs")
    serial = SW.sweep(bell, {"speed": [0.0, 10.0]}, executor="serial", **kw)
    pool = SW.sweep(bell, {"speed": [0.0, 10.0]}, executor="processes", workers=2, **kw)
    assert list(serial.dims) == ["speed_m_s", "sample"]
    for k in ("collective_rad", "pitch_rad", "total_power_W", "iterations"):
        np.testing.assert_array_equal(serial[k].values, pool[k].values)
    table = SW.draw({"mass.mass_kg": "uniform:1300:1450", "mass.cg_m[0]": "truncnormal:0:0.05:-0.1:0.1"}, 2,
                    seed=11, design="lhs")
    np.testing.assert_array_equal(serial["mass.mass_kg"].values, np.array(table.values)[:, 0])
    out = tmp_path / "pop.nc"
    SW.write_results(serial, out)
    again = SW.sweep(bell, {"speed": [0.0, 10.0]}, executor="serial", resume=str(out), **kw)
    np.testing.assert_array_equal(again["collective_rad"].values, serial["collective_rad"].values)
    with pytest.raises(ValueError, match="another sample table"):
        SW.sweep(bell, {"speed": [0.0, 10.0]}, executor="serial", resume=str(out), **{**kw, "seed": 12})


def test_hover_of_a_bare_helicopter_is_unstable_in_every_sample(bell):
    """Without stability augmentation a helicopter's hover has an unstable low-frequency oscillation
    (Padfield, Helicopter Flight Dynamics, 2nd ed., section 4.3: the hovering cubic); every sample of the
    bell206's mass and CG envelope has it, so the probability of an unstable hover is 1."""
    ds = SW.sweep(bell, {"speed": [0.0]}, samples={"mass_kg": "uniform:1200:1451", "cg_m[0]": "uniform:-0.1:0.1"},
                  n_samples=2, seed=2, stability=True, executor="serial")
    lam = ds["max_real_eigenvalue_1_s"].values
    assert np.isfinite(lam).all() and (lam > 0).all()
    st = SW.statistics(ds, (0.5,))
    assert float(st["unstable_probability"].values[0]) == 1.0
    assert float(st["converged_fraction"].values[0]) == 1.0
    power = ds["total_power_W"].values[0]
    assert float(st["total_power_W"].sel(quantile=0.5).values[0]) == pytest.approx(np.median(power))


def test_population_alone_starts_every_sample_from_zero(bell):
    d = SW.define(bell, {}, samples={"mass_kg": "list:1300,1400,1451"}, n_samples=3, seed=0)
    assert [a.name for a in d.plan.axes] == ["sample"]
    assert all(len(c) == 1 for c in d.plan.chains)


@pytest.mark.parametrize(("argv", "match"), [
    (["--vary", "mass_kgg=1300,1400"], "--vary mass_kgg: no such real-valued key in bell206; did you mean mass_kg"),
    (["--vary", "mass_kg=-5,1400"], "--vary mass_kg = -5 kg, outside the key's range [0.01, 200000] kg"),
    (["--vary", "rotation=1,2"], "--vary rotation: not a number"),
    (["--vary", "stations=10,12"], "--vary stations: a whole number"),
    (["--vary", "mass_kg"], "expected KEY=VALUES"),
    (["--sample", "mass_kg=uniform:0:1400"], "--sample mass_kg: uniform:0.0:1400.0 reaches 0 kg, outside the "
                                            "key's range"),
    (["--sample", "mass_kg=normal:1400:0"], "sd = 0 must be > 0"),
    (["--sample", "mass_kg=gauss:1400:10"], "expected uniform:LOW:HIGH"),
    (["--seed", "4"], "--seed: for a population only"),
    (["--vary", "rotor.main.root_cutout_m=0.5,6"], "must be >= 0 and < radius_m = 5.08 m"),
])
def test_cli_refuses_bad_keys_and_values_before_work(argv, match, capsys):
    assert main(["sweep", "--speed", "0", "--executor", "serial", *argv]) == 2
    assert match in capsys.readouterr().err


def test_cli_population_writes_its_samples_and_fan_chart(tmp_path, capsys):
    out = tmp_path / "pop.nc"
    argv = ["sweep", "--speed", "0", "--vary", "surface.horizontal_stabilizer.area_m2=0.8,1.2", "--sample",
            "mass_kg=uniform:1300:1450", "--samples", "2", "--seed", "5", "--executor", "serial", "--out", str(out),
            "--plot", str(tmp_path / "fig")]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "sample 0..1 (2)" in text and (tmp_path / "fig" / "fan.png").is_file()
    assert "population: 2 samples (random, seed 5)" in text and "median" in text
    ds = SW.with_samples(SW.read_results(out))
    assert list(ds.dims) == ["speed_m_s", "surface.horizontal_stabilizer.area_m2", "sample"]
    assert ds["mass.mass_kg"].dims == ("sample",)
    assert ((ds["mass.mass_kg"].values >= 1300) & (ds["mass.mass_kg"].values <= 1450)).all()
