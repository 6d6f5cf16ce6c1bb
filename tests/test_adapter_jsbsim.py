"""JSBSim's AH-1S trimmed in hold mode through rotortrim.adapters.jsbsim (nothing of JSBSim changed).

Checked against the AH-1S's own steady-flight tables (aircraft/ah1s/Systems/steady_flight_data.xml, 1000 ft
column), against a long plain hold (no extrapolation), in JSBSim's own free flight, and through the exported
files (trim tables loaded as a JSBSim system, an initialization file). The full 0..120 kt comparison is
scripts/ah1s_report.py (docs/adapters.md); here two speeds.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim", reason="the JSBSim adapter needs jsbsim (pip install 'rotortrim[jsbsim]')")

from rotortrim.adapters.export_jsbsim import initial_conditions_xml, table_name, trim_tables_xml, write  # noqa: E402
from rotortrim.adapters.jsbsim import (  # noqa: E402
    INTEGRATORS,
    KT_TO_M_S,
    JSBSimTrimProblem,
    free_flight,
    jsbsim_mapping,
    load_fdm,
    read_table_functions,
    trim_jsbsim,
)
from rotortrim.adapters.mapping import MappingError, ModelError, parse_mapping  # noqa: E402
from rotortrim.cli.main import main  # noqa: E402
from rotortrim.sim.condition import FlightCondition  # noqa: E402

ROOT = Path(jsbsim.get_default_root_dir())
ALT_FT = 1000.0
SPEEDS = (0.0, 80.0)
TABLE = {"collective": "fcs/automatic/collective-trim-cmd-norm", "longitudinal": "fcs/automatic/pitch-trim-cmd-norm",
         "lateral": "fcs/automatic/roll-trim-cmd-norm", "pedal": "fcs/automatic/yaw-trim-cmd-norm",
         "pitch": "ap/afcs/automatic/theta-trim-rad", "roll": "ap/afcs/automatic/phi-trim-rad"}
# measured differences ours - table at 0..120 kt (docs/adapters.md): below 0.0015 in collective, longitudinal
# and lateral, 0.013 in pedal, 0.03 deg in attitude; the tolerances leave a margin
TOLERANCE = {"collective": 3e-3, "longitudinal": 3e-3, "lateral": 3e-3, "pedal": 2e-2,
             "pitch": math.radians(0.06), "roll": math.radians(0.06)}


def condition(kt: float) -> FlightCondition:
    return FlightCondition(speed_m_s=kt * KT_TO_M_S, altitude_m=ALT_FT * 0.3048)


@pytest.fixture(scope="module")
def trims():
    out = {}
    for kt in SPEEDS:
        res = trim_jsbsim("ah1s", condition(kt))
        out[kt] = res
    return out


@pytest.fixture(scope="module")
def tables():
    return read_table_functions(ROOT / "aircraft/ah1s/Systems/steady_flight_data.xml")


def test_hold_mode_freezes_the_body_and_runs_are_independent():
    p = JSBSimTrimProblem("ah1s", condition(60.0))
    x = p.initial_guess()
    r1, _ = p.run(x)
    P = p.fdm.get_property_value
    assert [P(k) for k in INTEGRATORS] == [0.0] * 4
    assert P("velocities/u-fps") == pytest.approx(60.0 * KT_TO_M_S / 0.3048, rel=1e-12)
    assert abs(P("attitude/theta-rad")) < 1e-12 and P("position/h-sl-ft") == pytest.approx(ALT_FT, abs=1e-6)
    assert P("propulsion/engine/rotor-rpm") == pytest.approx(324.0, abs=3.0)  # governor keeps running
    p.run(x + 0.2)
    r2, _ = p.run(x)
    np.testing.assert_allclose(r1, r2, rtol=0, atol=1e-12)  # a run depends on its own x only (round-off)


def test_ah1s_trims_from_neutral_controls_and_matches_its_tables(trims, tables):
    for kt, res in trims.items():
        assert res.success, (kt, res.message)
        assert res.residual_norm < 1e-3 and res.nit <= 8
        assert np.all(res.history[0].x == 0.0)  # neutral controls, level attitude
        for name, value in res.x_named.items():
            ref = tables[TABLE[name]](kt, ALT_FT)
            assert value == pytest.approx(ref, abs=TOLERANCE[name]), (kt, name, value, ref)


def test_extrapolated_trim_is_a_steady_state_of_a_long_plain_hold(trims):
    """The trim uses Aitken extrapolation of the governor's slow mode over 60 s; a 600 s plain hold at the
    trimmed controls must give the same small residual (and the rotor at its governed 324 rpm)."""
    m = jsbsim_mapping("ah1s")
    long = dataclasses.replace(m, timing=dataclasses.replace(m.timing, settle_s=600.0, extrapolate="none",
                                                             timeout_s=300.0))
    res = trims[80.0]
    r, out = JSBSimTrimProblem(long, condition(80.0)).run(res.x)
    assert np.linalg.norm(r) < 1e-3
    assert out["rotor_speed_rad_s"] * 30 / math.pi == pytest.approx(324.0, abs=0.01)


def test_released_from_the_trim_it_holds_speed_and_attitude_for_5_s(trims):
    for kt, res in trims.items():
        ff = free_flight(res.problem, res.x, 5.0)
        assert ff["time_s"][-1] == pytest.approx(5.0, abs=0.01)
        assert ff["max_speed_change_kt"] < 1.0, kt
        assert ff["max_attitude_change_deg"] < 1.0, kt


def _derived_root(tmp_path: Path, system: Path) -> tuple[str, str]:
    """A JSBSim root holding the AH-1S plus a copy of it that also loads ``system`` (the package is not
    touched: links to its files)."""
    root = tmp_path / "root"
    (root / "aircraft").mkdir(parents=True)
    for d in ("engine", "systems"):
        os.symlink(ROOT / d, root / d)
    src, dst = ROOT / "aircraft" / "ah1s", root / "aircraft" / "ah1s_rt"
    (dst / "Systems").mkdir(parents=True)
    for f in src.iterdir():
        if f.name not in ("ah1s.xml", "Systems"):
            os.symlink(f, dst / f.name)
    for f in (src / "Systems").iterdir():
        os.symlink(f, dst / "Systems" / f.name)
    os.symlink(system, dst / "Systems" / "rotortrim_trim.xml")
    text = (src / "ah1s.xml").read_text(encoding="utf-8")
    (dst / "ah1s_rt.xml").write_text(text.replace('<system file="trim_control"/>',
                                                  '<system file="trim_control"/>\n  <system file="rotortrim_trim"/>'),
                                     encoding="utf-8")
    return str(root), "ah1s_rt"


def test_exported_tables_load_in_jsbsim_and_trim_it_in_hold_mode(trims, tmp_path):
    m = jsbsim_mapping("ah1s")
    values = np.array([[trims[kt].x] for kt in SPEEDS])  # (speeds, 1 altitude, variables)
    path = tmp_path / "trim.xml"
    write(path, trim_tables_xml(m, SPEEDS, [ALT_FT], values))
    root, name = _derived_root(tmp_path, path)
    fdm = load_fdm(name, root)
    m2 = dataclasses.replace(m, model={"kind": "jsbsim", "aircraft": name, "root": root})
    p = JSBSimTrimProblem(m2, condition(80.0), fdm=fdm)
    p.run(p.initial_guess())  # any hold run: the tables see the held speed and altitude
    tabulated = np.array([fdm.get_property_value(table_name(v)) for v in m.variables])
    np.testing.assert_allclose(tabulated, trims[80.0].x, rtol=0, atol=2e-6)  # 6 decimals in the file
    r, _ = p.run(tabulated)
    assert np.linalg.norm(r) < 1e-2


def test_exported_initial_conditions_load_in_jsbsim(trims, tmp_path):
    m = jsbsim_mapping("ah1s")
    res = trims[80.0]
    path = tmp_path / "ic.xml"
    write(path, initial_conditions_xml(m, condition(80.0), res.x))
    fdm = load_fdm("ah1s")
    assert fdm.load_ic(str(path), False)
    for k, v in m.set_values.items():
        fdm.set_property_value(k, v)
    for var, v in zip(m.variables, res.x, strict=True):
        if var.target:
            fdm.set_property_value(var.target, v)
    assert fdm.run_ic()
    P = fdm.get_property_value
    assert P("attitude/theta-rad") == pytest.approx(res.x_named["pitch"], abs=1e-9)
    assert P("velocities/vg-fps") * 0.3048 == pytest.approx(80.0 * KT_TO_M_S, rel=1e-9)
    assert P("position/h-sl-ft") == pytest.approx(ALT_FT, abs=1e-3)
    for k in INTEGRATORS:
        fdm.set_property_value(k, 0.0)
    acc = []  # a plain hold (no extrapolation): 300 s for the governor's slow mode (~62 s) to die out
    for i in range(round(300.0 / fdm.get_delta_t())):
        fdm.run()
        if i * fdm.get_delta_t() > 298.0:
            acc.append([P(f"accelerations/{a}dot-ft_sec2") * 0.3048 for a in "uvw"]
                       + [P(f"accelerations/{a}dot-rad_sec2") for a in "pqr"])
    assert np.linalg.norm(np.mean(acc, axis=0)) < 1e-2


# ----------------------------------------------------------------------------------------- bad input


def test_bad_mappings_and_models_are_named_errors(tmp_path):
    base = {"model": {"kind": "jsbsim", "aircraft": "ah1s"}, "timing": {"period_s": 0.185},
            "variables": [{"name": "c", "property": "fcs/manual/collective-trim-cmd-norm", "lower": -1, "upper": 1}],
            "residuals": [{"name": "wdot", "property": "accelerations/wdot-ft_sec2", "factor": 0.3048}]}
    # as many residuals as variables: one residual for six variables (or the six accelerations for one
    # variable) "converged" at any of infinitely many points
    with pytest.raises(MappingError, match=r"6 \[\[residuals\]\] for 1 \[\[variables\]\] \(c\): a trim needs as many"):
        parse_mapping({k: v for k, v in base.items() if k != "residuals"})
    with pytest.raises(ModelError, match="no property variables \\('c'\\).property = 'fcs/no-such'"):
        JSBSimTrimProblem(parse_mapping({**base, "variables": [{**base["variables"][0], "property": "fcs/no-such"}]}))
    with pytest.raises(ModelError, match="does not load|no folder"):
        JSBSimTrimProblem(parse_mapping({**base, "model": {"kind": "jsbsim", "aircraft": "no_such_heli"}}))
    broken = tmp_path / "root" / "aircraft" / "broken"
    broken.mkdir(parents=True)
    (broken / "broken.xml").write_text("<fdm_config><metrics></fdm_config>")
    with pytest.raises(ModelError, match="'broken' does not load"):
        load_fdm("broken", str(tmp_path / "root"))
    with pytest.raises(MappingError, match=r"variables\[0\] \(c\)\.lower: missing required key"):
        parse_mapping({**base, "variables": [{"name": "c", "property": "x", "upper": 1}]})
    with pytest.raises(ValueError, match="own atmosphere"):
        JSBSimTrimProblem("ah1s", FlightCondition(density_kg_m3=1.0))
    # a turn: the runs hold the body rates at zero, so it was echoed in the result and flown level
    for turn in ({"bank_deg": 20.0}, {"turn_rate_deg_s": 3.0}):
        with pytest.raises(ValueError, match=r"FlightCondition\.(bank_deg|turn_rate_deg_s) = .*straight flight only"):
            JSBSimTrimProblem("ah1s", FlightCondition(speed_m_s=30.0, altitude_m=304.8, **turn))
    assert main(["trim", "--model", "jsbsim:ah1s", "--speed", "60kt", "--altitude", "1000ft", "--bank", "20"]) == 2
    # at sea level the AH-1S stands on its skids: a flight trim there would balance the ground reaction
    with pytest.raises(ValueError, match="altitude_m = 0: the ah1s stands on its gear"):
        JSBSimTrimProblem("ah1s", FlightCondition(speed_m_s=30.0))


def test_cli_trim_and_export(tmp_path, capsys):
    assert main(["trim", "--model", "jsbsim:ah1s", "--speed", str(40 * KT_TO_M_S), "--altitude", "304.8",
                 "--json", "-"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["converged"] and d["residual_norm"] < 1e-3 and d["units"]["pitch_deg"] == "deg"
    assert set(d["variables"]) == {"collective", "longitudinal", "lateral", "pedal", "pitch_deg", "roll_deg"}
    assert d["status"] == "converged" and d["within_limits"] and d["rotortrim_version"]
    assert main(["trim", "--model", "jsbsim:nope"]) == 2
    assert "no built-in mapping 'nope'" in capsys.readouterr().err
    assert main(["trim", "--model", "fmu:x.fmu"]) == 2
    assert "--mapping: required" in capsys.readouterr().err
    assert main(["trim", "--model", "jsbsim:ah1s", "--density", "1.0"]) == 2
    assert main(["trim", "--model", "ah1s"]) == 2
    bad = tmp_path / "bad.toml"
    bad.write_text('[model]\nkind = "jsbsim"\naircraft = "ah1s"\n[timing]\nperiod_s = 0.2\n'
                   '[[variables]]\nname = "c"\nproperty = "fcs/nope"\nlower = 0\nupper = 1\n'
                   '[[residuals]]\nname = "wdot"\nproperty = "accelerations/wdot-ft_sec2"\n')
    assert main(["trim", "--model", f"jsbsim:{bad}"]) == 2
    assert "no property" in capsys.readouterr().err
    out = tmp_path / "t.xml"
    assert main(["export", "jsbsim", "--model", "jsbsim:ah1s", "--speeds-kt", "60,80", "--out", str(out)]) == 0
    tabs = read_table_functions(out)
    assert set(tabs) == set() and "rotortrim/trim/collective" in out.read_text()  # 1-D tables (one altitude)
    assert main(["export", "jsbsim", "--model", "jsbsim:ah1s", "--speeds-kt", "80,60", "--out", str(out)]) == 2
    assert main(["export", "jsbsim-ic", "--model", "jsbsim:ah1s", "--speed", "20", "--altitude", "100",
                 "--max-iterations", "1", "--out", str(tmp_path / "ic.xml")]) == 1
    assert not (tmp_path / "ic.xml").exists()  # not converged: nothing written
