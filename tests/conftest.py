"""Shared fixtures of the model tests: synthetic airfoils, a one-rotor test aircraft, the built-in Bell 206.

The synthetic aircraft are built from TOML text, so every test says in a few keywords what it changes:

    ac = rotor_aircraft(hub="articulated", n_blades=3, hinge_offset_m=0.5, rotation="cw")

Defaults: one rotor, hub at the CG, shaft vertical (thrust up), radius 5 m, 400 rpm, chord 0.3 m, no
twist, no precone, no root cutout, no tip loss (B = 1), 20 stations, the linear zero-drag airfoil, a
uniform blade of 20 kg (I = m L^2/3, S = m L/2 about the hinge, L = R - e), no fuselage, no surfaces.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import settings

from rotortrim.aircraft import load_aircraft, load_aircraft_toml
from rotortrim.sim.simulator import Simulator

# the test rotor
RADIUS_M = 5.0
RPM = 400.0
OMEGA_RAD_S = RPM * 2.0 * math.pi / 60.0
CHORD_M = 0.3
BLADE_MASS_KG = 20.0
LIFT_SLOPE = 2.0 * math.pi
LINEAR_BAND_DEG = 20.0
RHO = 1.225


def _write_airfoil(path: Path, cl: np.ndarray, alpha_deg: np.ndarray) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("alpha_deg,cl,cd,cm\n")
        for a, c in zip(alpha_deg, cl, strict=True):
            fh.write(f"{a:g},{c:.17g},0,0\n")


@pytest.fixture(scope="session")
def linear_airfoil(tmp_path_factory):
    """Thin-airfoil table: cl = 2 pi alpha for |alpha| <= 20 deg, cd = cm = 0 everywhere.

    Outside the band cl = k sin(2 alpha) (continuous at +-20 deg, zero at 0, +-90 and +-180 deg). The
    breakpoints are 1 deg apart, so the packed (linearly interpolated) table is exactly linear in the band.
    ``cl_of(alpha_rad)`` interpolates the same table (for independent numpy reference sums).
    """
    alpha_deg = np.arange(-180.0, 181.0, 1.0)
    a = np.radians(alpha_deg)
    k = LIFT_SLOPE * math.radians(LINEAR_BAND_DEG) / math.sin(math.radians(2 * LINEAR_BAND_DEG))
    cl = np.where(np.abs(alpha_deg) <= LINEAR_BAND_DEG, LIFT_SLOPE * a, k * np.sin(2.0 * a))
    path = tmp_path_factory.mktemp("airfoils") / "linear.csv"
    _write_airfoil(path, cl, alpha_deg)
    return SimpleNamespace(
        path=str(path),
        alpha_deg=alpha_deg,
        cl=cl,
        cl_of=lambda alpha_rad: np.interp(np.degrees(alpha_rad), alpha_deg, cl),
    )


@pytest.fixture(scope="session")
def null_airfoil(tmp_path_factory):
    """An airfoil with cl = cd = cm = 0 everywhere: a rotor in a perfect vacuum (no aerodynamic load at all)."""
    alpha_deg = np.arange(-180.0, 181.0, 5.0)
    path = tmp_path_factory.mktemp("airfoils_null") / "null.csv"
    _write_airfoil(path, np.zeros_like(alpha_deg), alpha_deg)
    return str(path)


def blade_inertia(hinge_offset_m: float = 0.0, mass_kg: float = BLADE_MASS_KG, radius_m: float = RADIUS_M):
    """(I, S) about the hinge of a uniform blade from the hinge to the tip."""
    length = radius_m - hinge_offset_m
    return mass_kg * length**2 / 3.0, mass_kg * length / 2.0


def rotor_toml(
    airfoil: str,
    *,
    hub: str = "teetering",
    n_blades: int = 2,
    hinge_offset_m: float = 0.0,
    flap_spring_Nm_per_rad: float = 0.0,
    precone_deg: float = 0.0,
    rotation: str = "ccw",
    tilt_fwd_deg: float = 0.0,
    cant_right_deg: float = 0.0,
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
    radius_m: float = RADIUS_M,
    root_cutout_m: float | None = None,
    stations: int = 20,
    tip_loss_factor: float = 1.0,
    chord_m: float = CHORD_M,
    twist_deg: float = 0.0,
    blade_mass_kg: float = BLADE_MASS_KG,
    rpm: float = RPM,
    ixz_kgm2: float = 0.0,
    rotor_extra: str = "",
    blade_extra: str = "",
) -> str:
    """TOML text of a one-rotor aircraft (no fuselage, no surfaces) with a uniform blade; ``rotor_extra`` and
    ``blade_extra`` are further TOML lines of the ``[[rotor]]`` and ``[rotor.blade]`` tables."""
    inertia, moment = blade_inertia(hinge_offset_m, blade_mass_kg, radius_m)
    cutout = hinge_offset_m if root_cutout_m is None else root_cutout_m
    x, y, z = (float(c) for c in position_m)
    return f"""
name = "test_rotor"
[mass]
mass_kg = 1000.0
ixx_kgm2 = 1000.0
iyy_kgm2 = 3000.0
izz_kgm2 = 2500.0
ixz_kgm2 = {ixz_kgm2!r}
[drivetrain]
rpm = {rpm!r}
[[rotor]]
name = "main"
position_m = [{x!r}, {y!r}, {z!r}]
tilt_fwd_deg = {tilt_fwd_deg!r}
cant_right_deg = {cant_right_deg!r}
rotation = "{rotation}"
hub = "{hub}"
hinge_offset_m = {hinge_offset_m!r}
flap_spring_Nm_per_rad = {flap_spring_Nm_per_rad!r}
precone_deg = {precone_deg!r}
radius_m = {radius_m!r}
root_cutout_m = {cutout!r}
stations = {stations}
tip_loss_factor = {tip_loss_factor!r}
blade_count = {n_blades}
{rotor_extra}
[rotor.blade]
chord_m = {chord_m!r}
twist_deg = {twist_deg!r}
airfoil = "{airfoil}"
mass_kg = {blade_mass_kg!r}
flap_inertia_kgm2 = {inertia!r}
flap_moment_kgm = {moment!r}
{blade_extra}
"""


@pytest.fixture(scope="session")
def rotor_aircraft(linear_airfoil):
    """Factory: ``rotor_aircraft(**rotor_toml keywords)`` -> Aircraft (default airfoil: the linear one)."""

    def make(airfoil: str | None = None, **kw):
        text = rotor_toml(airfoil or linear_airfoil.path, **kw)
        return load_aircraft_toml(text, source="test_rotor.toml")

    return make


@pytest.fixture(scope="session")
def bell206():
    return load_aircraft("bell206")


@pytest.fixture(scope="session")
def bell206_sim(bell206):
    return Simulator(bell206)


@pytest.fixture(scope="session")
def bare_aircraft(bell206):
    """The Bell 206 mass properties with every rotor, the fuselage and every surface removed."""
    return dataclasses.replace(bell206, rotors=(), fuselage=None, surfaces=())


# ------------------------------------------------------------------------------------------- hypothesis
# Property tests run the same examples on every machine ("ci": derandomized, no example database, no
# deadline: the numba kernels and the 2-core CI box make timings meaningless). HYPOTHESIS_PROFILE=explore
# searches with fresh random examples, more of them.
settings.register_profile("ci", derandomize=True, database=None, deadline=None, max_examples=100,
                          print_blob=True)
settings.register_profile("explore", deadline=None, max_examples=1000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
