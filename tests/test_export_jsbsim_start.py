"""The exported JSBSim start flies (issue 23, item 2).

``rotortrim export jsbsim-ic --script`` trims JSBSim's AH-1S at 60 kt / 1000 ft and writes an initialization
file (``<altitudeMSL>``, TAS and CAS in its header, the rotor spin-up documented) and a JSBSim script that
holds the aircraft while the rotor spins up from JSBSim's 1 rpm and then releases it. JSBSim runs the script
as a user would (``load_script``); 5 s after the release the aircraft is still level.

Measured (jsbsim 1.3.3, 60 kt, 1000 ft, hold 300 s): 5 s after the release the true airspeed changed by
0.0041 kt, the attitude by 0.0029 deg, the altitude by 0.0053 ft. The bounds below (0.05 kt, 0.05 deg, 0.1 ft)
leave a factor 10 for another CPU's trim (the same epsilon, another iterate). The IC released at once, as
before this export documented the spin-up, sinks 23.8 ft in the same 5 s: the test checks that too.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

jsbsim = pytest.importorskip("jsbsim", reason="the JSBSim adapter needs jsbsim (pip install 'rotortrim[jsbsim]')")

from rotortrim.adapters.export_jsbsim import (  # noqa: E402
    DEFAULT_INTEGRATORS,
    SPIN_UP_S,
    start_script_xml,
)
from rotortrim.adapters.jsbsim import KT_TO_M_S, jsbsim_mapping, load_fdm  # noqa: E402
from rotortrim.cli.main import main  # noqa: E402
from rotortrim.sim.condition import FlightCondition  # noqa: E402

FT = 0.3048
BOUND = {"speed_kt": 0.05, "attitude_deg": 0.05, "altitude_ft": 0.1}


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    d = tmp_path_factory.mktemp("start")
    ic, script, js = d / "ic.xml", d / "start.xml", d / "trim.json"
    assert main(["export", "jsbsim-ic", "--model", "jsbsim:ah1s", "--speed", f"{60 * KT_TO_M_S!r}", "--altitude",
                 f"{1000 * FT!r}", "--out", str(ic), "--script", str(script), "--json", str(js)]) == 0
    return ic, script


def _state(fdm) -> dict[str, float]:
    P = fdm.get_property_value
    return {"t": P("simulation/sim-time-sec"), "speed_kt": P("velocities/vtrue-kts"),
            "theta": P("attitude/theta-deg"), "phi": P("attitude/phi-deg"), "psi": P("attitude/psi-deg"),
            "h_ft": P("position/h-sl-ft"), "rpm": P("propulsion/engine/rotor-rpm")}


def _drift(fdm, seconds: float) -> dict[str, float]:
    """Largest change of speed, attitude and altitude over ``seconds`` of JSBSim's run from now."""
    s0 = _state(fdm)
    worst = dict.fromkeys(BOUND, 0.0)
    for _ in range(round(seconds / fdm.get_delta_t())):
        assert fdm.run()
        s = _state(fdm)
        worst["speed_kt"] = max(worst["speed_kt"], abs(s["speed_kt"] - s0["speed_kt"]))
        turn = [(s[a] - s0[a] + 180.0) % 360.0 - 180.0 for a in ("theta", "phi", "psi")]  # psi wraps at 0/360
        worst["attitude_deg"] = max(worst["attitude_deg"], *(abs(v) for v in turn))
        worst["altitude_ft"] = max(worst["altitude_ft"], abs(s["h_ft"] - s0["h_ft"]))
    return worst


def test_the_initial_condition_states_altitude_msl_tas_cas_and_the_spin_up(exported):
    ic, _ = exported
    text = ic.read_text(encoding="utf-8")
    assert "<altitudeMSL unit=\"FT\"> 1000.000000 </altitudeMSL>" in text and "<altitude " not in text
    tas, cas = (float(v) for v in re.search(r"airspeed ([\d.]+) kt TAS .* = ([\d.]+) kt CAS", text).groups())
    assert tas == pytest.approx(60.0, abs=1e-3)
    fdm = load_fdm("ah1s")
    assert fdm.load_ic(str(ic), False) and fdm.run_ic()
    P = fdm.get_property_value
    assert P("velocities/vtrue-kts") == pytest.approx(tas, abs=2e-3)
    assert P("velocities/vc-kts") == pytest.approx(cas, abs=5e-3)  # JSBSim's own CAS: 59.128 kt
    assert P("position/h-sl-ft") == pytest.approx(1000.0, abs=1e-6)
    assert P("propulsion/engine/rotor-rpm") == 1.0  # why the spin-up is needed, stated in the header
    assert f"hold for {SPIN_UP_S:g} s" in text and "1 rpm" in text
    assert all(k in text for k in DEFAULT_INTEGRATORS)


def test_released_at_once_the_initial_condition_sinks(exported):
    """What the issue saw: without the spin-up the rotor runs at 1 rpm and the AH-1S drops."""
    ic, script = exported
    fdm = load_fdm("ah1s")
    assert fdm.load_ic(str(ic), False)
    for line in re.findall(r"^\s+(\S+) = (\S+)$", ic.read_text(encoding="utf-8"), re.M):
        if not line[0].startswith("simulation/"):
            fdm.set_property_value(line[0], float(line[1]))
    assert fdm.run_ic()
    assert _drift(fdm, 5.0)["altitude_ft"] > 10.0


def test_the_start_script_flies_level_for_5_s_after_the_spin_up(exported):
    _, script = exported
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir(), None)
    fdm.set_debug_level(0)
    assert fdm.load_script(str(script))  # the IC by its absolute path, as the export wrote it
    assert fdm.run_ic()
    P = fdm.get_property_value
    released = list(DEFAULT_INTEGRATORS.values())
    assert fdm.run()  # the first frame's event holds the aircraft
    for _ in range(round((SPIN_UP_S + 1.0) / fdm.get_delta_t())):
        if [P(k) for k in DEFAULT_INTEGRATORS] == released:
            break
        assert [P(k) for k in DEFAULT_INTEGRATORS] == [0.0] * 4  # held
        assert fdm.run()
    assert [P(k) for k in DEFAULT_INTEGRATORS] == released
    assert P("simulation/sim-time-sec") == pytest.approx(SPIN_UP_S, abs=2.5 * fdm.get_delta_t())
    assert P("propulsion/engine/rotor-rpm") == pytest.approx(324.0, abs=0.1)  # governed speed reached
    worst = _drift(fdm, 5.0)
    for k, bound in BOUND.items():
        assert worst[k] < bound, (k, worst[k], bound)
    print("drift in 5 s after the release:", worst)


def test_script_refuses_bad_times_and_names_the_key(tmp_path):
    m = jsbsim_mapping("ah1s")
    c = FlightCondition(speed_m_s=30.0, altitude_m=300.0)
    x = [0.0] * len(m.variables)
    with pytest.raises(ValueError, match="spin_up_s = 0"):
        start_script_xml(m, c, x, "ic.xml", spin_up_s=0.0)
    with pytest.raises(ValueError, match="not finite"):
        start_script_xml(m, c, [math.nan] * len(x), "ic.xml")
    text = start_script_xml(m, c, x, "ic.xml")
    assert "--" not in text.split("-->")[0].split("<!--")[1]  # a legal XML comment


def test_cli_script_needs_a_jsbsim_model_and_its_own_file(tmp_path, capsys):
    out = tmp_path / "ic.xml"
    assert main(["export", "jsbsim-ic", "--model", "fmu:x.fmu", "--mapping", "m.toml", "--speed", "10",
                 "--out", str(out), "--script", str(tmp_path / "s.xml")]) == 2
    assert "--script" in capsys.readouterr().err
    assert main(["export", "jsbsim-ic", "--model", "jsbsim:ah1s", "--speed", "10", "--out", str(out),
                 "--script", str(out)]) == 2
    assert "the same file" in capsys.readouterr().err
    assert not out.exists() and not Path(tmp_path / "s.xml").exists()
