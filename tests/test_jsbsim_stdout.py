"""JSBSim prints run-time messages on the C-level standard output (an aircraft's ``<output>`` file that cannot
be opened: ``ERROR: unable to open the file ...``); they go to standard error, so that ``--json -`` parses."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

jsbsim = pytest.importorskip("jsbsim", reason="the JSBSim adapter needs jsbsim (pip install 'rotortrim[jsbsim]')")

from rotortrim.adapters.jsbsim import KT_TO_M_S, JSBSimTrimProblem, messages_to_stderr  # noqa: E402
from rotortrim.cli.main import main  # noqa: E402
from rotortrim.sim.condition import FlightCondition  # noqa: E402

ROOT = Path(jsbsim.get_default_root_dir())
MAPPING = Path(__file__).resolve().parents[1] / "src/rotortrim/adapters/data/ah1s.toml"
OUTPUT = ('<output name="/nonexistent-rotortrim-folder/log.csv" type="CSV" rate="10">'
          "<property>velocities/u-fps</property></output>\n")


@pytest.fixture(scope="module")
def noisy_root(tmp_path_factory):
    """A JSBSim root whose AH-1S logs to a CSV in a folder that does not exist (JSBSim says so on stdout)."""
    root = tmp_path_factory.mktemp("jsbsim-root")
    shutil.copytree(ROOT / "aircraft" / "ah1s", root / "aircraft" / "ah1s")
    for folder in ("engine", "systems"):
        (root / folder).symlink_to(ROOT / folder)
    xml = root / "aircraft" / "ah1s" / "ah1s.xml"
    xml.write_text(xml.read_text(encoding="utf-8").replace("</fdm_config>", OUTPUT + "</fdm_config>"),
                   encoding="utf-8")
    mapping = root / "noisy.toml"
    text = MAPPING.read_text(encoding="utf-8").replace('aircraft = "ah1s"', f'aircraft = "ah1s"\nroot = "{root}"', 1)
    mapping.write_text(text, encoding="utf-8")
    return mapping


def test_the_message_goes_to_stderr_in_a_run(noisy_root, capfd):
    p = JSBSimTrimProblem(str(noisy_root), FlightCondition(speed_m_s=60 * KT_TO_M_S, altitude_m=304.8))
    p.run(p.initial_guess())
    out, err = capfd.readouterr()
    assert out == "" and "unable to open the file" in err, (out, err)


def test_messages_to_stderr_restores_stdout(capfd):
    import os

    with messages_to_stderr():
        os.write(1, b"diagnostic\n")
    os.write(1, b"result\n")
    out, err = capfd.readouterr()
    assert (out, err) == ("result\n", "diagnostic\n")  # the block's own C-level output: stderr


def test_trim_json_on_stdout_parses_with_a_noisy_aircraft(noisy_root, capfd):
    code = main(["trim", "--model", f"jsbsim:{noisy_root}", "--speed", "60kt", "--altitude", "1000ft",
                 "--max-iterations", "1", "--json", "-"])
    out, err = capfd.readouterr()
    assert code in (0, 1)  # one iteration: converged or not, the document is written
    doc = json.loads(out)
    assert doc["variables"] and "unable to open the file" in err
