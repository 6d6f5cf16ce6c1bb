"""A sweep's CSV is read as it is by other tools (``pandas.read_csv(path)``, no options) and its metadata lives
in a sidecar written with it (both or neither); resume still reads it, and the earlier format."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from rotortrim import sweeps as SW
from rotortrim.sweeps import files


@pytest.fixture(scope="module")
def two_points():
    return SW.sweep("bell206", speed=[0.0, 10.0], continuation=False)


def test_pandas_reads_the_csv_without_options(two_points, tmp_path):
    path = files.write_results(two_points, tmp_path / "s.csv")
    df = pd.read_csv(path)
    assert df.shape == (2, len(two_points.data_vars) + 1)  # one row per point; the axis then every variable
    assert list(df.columns[:2]) == ["speed_m_s", "collective_rad"]
    np.testing.assert_array_equal(df["speed_m_s"].to_numpy(), [0.0, 10.0])
    np.testing.assert_array_equal(df["collective_rad"].to_numpy(), two_points["collective_rad"].values)  # %.17g
    assert list(df["status"]) == list(two_points["status"].values)


def test_the_sidecar_describes_the_columns_and_the_content(two_points, tmp_path):
    path = files.write_results(two_points, tmp_path / "s.csv")
    side = files.csv_sidecar(path)
    assert side.name == "s.csv-metadata.json"
    doc = json.loads(side.read_text(encoding="utf-8"))
    assert doc["url"] == "s.csv"
    cols = {c["name"]: c for c in doc["tableSchema"]["columns"]}
    assert cols["collective_rad"]["rotortrim:units"] == "rad"
    assert set(pd.read_csv(path).columns) <= set(cols)


def test_resume_reads_the_pair_back(two_points, tmp_path):
    back = files.read_results(files.write_results(two_points, tmp_path / "s.csv"))
    np.testing.assert_array_equal(back["collective_rad"].values, two_points["collective_rad"].values)
    assert back.attrs["points_sha256"] == two_points.attrs["points_sha256"]
    assert back["collective_rad"].attrs["units"] == "rad"


def test_a_csv_without_its_sidecar_or_with_another_ones_is_refused(two_points, tmp_path):
    path = files.write_results(two_points, tmp_path / "s.csv")
    side = files.csv_sidecar(path)
    path.write_text(path.read_text(encoding="utf-8").replace("converged", "convergeD", 1), encoding="utf-8")
    with pytest.raises(ValueError, match="SHA-256 differs"):
        files.read_results(path)
    side.unlink()
    with pytest.raises(ValueError, match="no metadata sidecar"):
        files.read_results(path)


def test_the_earlier_format_with_its_metadata_line_still_reads(two_points, tmp_path):
    path = files.write_results(two_points, tmp_path / "s.csv")
    side = files.csv_sidecar(path)
    meta = json.loads(side.read_text(encoding="utf-8"))["rotortrim-sweep"]
    old = tmp_path / "old.csv"
    old.write_text("# rotortrim-sweep " + json.dumps(meta) + "\n" + path.read_text(encoding="utf-8"),
                   encoding="utf-8")
    back = files.read_results(old)
    np.testing.assert_array_equal(back["collective_rad"].values, two_points["collective_rad"].values)


def test_a_failed_write_leaves_both_old_files(two_points, tmp_path, monkeypatch):
    path = files.write_results(two_points, tmp_path / "s.csv")
    side = files.csv_sidecar(path)
    before = (path.read_bytes(), side.read_bytes())
    changed = two_points.copy(deep=True)
    changed["collective_rad"].values[:] = 0.0
    real = pd.DataFrame.to_csv

    def interrupted(self, *a, **k):  # interrupted while the new content is being made
        real(self, *a, **k)
        raise KeyboardInterrupt

    monkeypatch.setattr(pd.DataFrame, "to_csv", interrupted)
    with pytest.raises(KeyboardInterrupt):
        files.write_results(changed, path)
    assert (path.read_bytes(), side.read_bytes()) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv", "s.csv-metadata.json"]


def test_atomic_write_files_writes_neither_when_the_second_fails(tmp_path):
    from rotortrim._io import atomic_write_files

    a, b = tmp_path / "a.txt", tmp_path / "b.txt"

    def fail(fh):
        fh.write("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write_files([(a, lambda fh: fh.write("first")), (b, fail)])
    assert list(tmp_path.iterdir()) == []
    atomic_write_files([(a, lambda fh: fh.write("first")), (b, lambda fh: fh.write("second"))])
    assert (a.read_text(), b.read_text()) == ("first", "second")


# ------------------------------------------------------------------------- NetCDF: the CF conventions
def test_netcdf_follows_the_cf_conventions(two_points, tmp_path):
    import xarray as xr

    cfx = pytest.importorskip("cf_xarray")
    path = files.write_results(two_points, tmp_path / "s.nc")
    with xr.open_dataset(path, engine="scipy") as f:
        ds = f.load()
    assert ds.attrs["Conventions"] == "CF-1.8"
    assert ds["pitch_rad"].attrs["standard_name"] == "platform_pitch"
    assert ds.cf["platform_pitch"].name == "pitch_rad"  # cf-xarray finds it by its standard name
    assert ds["collective_rad"].attrs["units"] == "rad" and ds["collective_rad"].attrs["long_name"] == "collective"
    assert ds["iterations"].attrs["units"] == "1" and "units" not in ds["status"].attrs
    assert "platform_roll" in ds.cf.standard_names and cfx is not None
    back = files.read_results(path)  # and back as the other formats give it
    assert back["iterations"].attrs["units"] == "" and "standard_name" not in back["pitch_rad"].attrs
    assert "Conventions" not in back.attrs


def test_altitude_axis_has_its_standard_name(tmp_path):
    import xarray as xr

    pytest.importorskip("cf_xarray")
    ds = SW.sweep("bell206", altitude=[0.0, 500.0], continuation=False)
    path = files.write_results(ds, tmp_path / "a.nc")
    with xr.open_dataset(path, engine="scipy") as f:
        assert f.cf["altitude"].name == "altitude_m" and f["altitude_m"].attrs["units"] == "m"


def test_a_csv_whose_sidecar_cannot_be_written_is_refused_before_any_work(tmp_path, capsys):
    from rotortrim.cli.main import main

    (tmp_path / "s.csv-metadata.json").mkdir()
    assert main(["sweep", "--speed", "0", "--executor", "serial", "--no-progress", "--out",
                 str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "s.csv-metadata.json" in err and "not a regular file" in err
    assert not (tmp_path / "s.csv").exists()
