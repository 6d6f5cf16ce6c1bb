"""docs/own-aircraft.md builds a definition key by key: its TOML blocks, put together, are a valid
aircraft that trims from a zero guess at the speeds the page says."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import rotortrim

PAGE = Path(__file__).resolve().parents[1] / "docs" / "own-aircraft.md"


@pytest.fixture(scope="module")
def tutorial(tmp_path_factory):
    blocks = re.findall(r"```toml\n(.*?)```", PAGE.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 8  # name, mass, drivetrain, main rotor + blade, tail + blade, fuselage, surfaces
    path = tmp_path_factory.mktemp("tutorial") / "uh1h.toml"
    path.write_text("\n".join(blocks), encoding="utf-8")
    return path


def test_the_tutorial_file_loads(tutorial):
    ac = rotortrim.load_aircraft(tutorial)
    assert ac.name == "uh1h_tutorial" and [r.name for r in ac.rotors] == ["main", "tail"]
    assert ac.mass.mass_kg == 2793.0 and ac.rotors[0].radius_m == 7.355


@pytest.mark.parametrize("speed", [0.0, 20.0, 40.0])
def test_the_tutorial_aircraft_trims(tutorial, speed):
    res = rotortrim.trim(tutorial, speed_m_s=speed)
    assert res.success, res.message
    assert res.nit <= 6  # "5 iterations" on the page
    assert res.residual_norm < 1e-3
