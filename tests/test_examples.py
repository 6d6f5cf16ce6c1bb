"""Every example notebook runs top to bottom (a notebook that raises fails the suite)."""

from __future__ import annotations

from pathlib import Path

import pytest

# optional extras a notebook needs (skipped with the reason when missing)
REQUIRES = {"02_jsbsim_ah1s": ["jsbsim"], "03_speed_sweep_power": ["xarray"]}
EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.ipynb"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_notebook_runs(path, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    for module in REQUIRES.get(path.stem, []):
        pytest.importorskip(module)
    monkeypatch.chdir(tmp_path)  # whatever a notebook writes lands here
    nb = nbformat.read(path, as_version=4)
    # a hang guard, not a speed test: each notebook runs in well under a minute
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
    images = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if "image/png" in o.get("data", {})]
    assert images, "a notebook tells its story with at least one figure"
