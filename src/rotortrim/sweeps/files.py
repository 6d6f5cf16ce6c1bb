"""A sweep's results files: NetCDF (xarray, SciPy's NetCDF-3 writer), Parquet (pyarrow) and CSV, by extension.

Every file is written atomically: to a temporary file beside the target, renamed onto it only when
complete, removed on any error (:func:`rotortrim._io.atomic_write` for the writers that take a file object;
the same rule by hand for those that want a path). Values are SI (angles in rad), every column's unit is
in its key; the sweep's description (aircraft, axes, settings) travels with the file, so that
:func:`read_results` gives back the same Dataset and ``--resume`` can check that a file belongs to the
sweep it is asked to finish (:func:`rotortrim.sweeps.engine.check_resume`). This module is file I/O
alone: it imports nothing of the engine.

* ``.nc``: the Dataset itself (``engine="scipy"``: no HDF5 library needed), attributes and per-variable
  ``units``/``description`` included, following the CF conventions (``Conventions = "CF-1.8"``): every
  variable has ``units`` (UDUNITS spellings; ``1`` for a dimensionless number, none for text) and
  ``long_name``, and ``standard_name`` where the CF table has one for the quantity
  (:data:`rotortrim.signals.CF_STANDARD_NAMES`: altitude, air_density, platform_pitch ...).
* ``.parquet``: one row per point (the axes first), the Dataset's attributes and every column's unit and
  description in the schema metadata.
* ``.csv``: one row per point under one header line of keys (``pandas.read_csv(path)`` reads it as it is);
  the attributes and every column's unit and description in a sidecar, ``PATH-metadata.json`` (the name
  CSV on the Web gives a table's metadata: ``envelope.csv`` -> ``envelope.csv-metadata.json``), which also
  holds the CSV's SHA-256. Both files are written together (:func:`rotortrim._io.atomic_write_files`: both or
  neither); :func:`read_results` refuses a CSV whose sidecar is missing or belongs to another content. A CSV
  of the earlier format (its first line ``# rotortrim-sweep {JSON}``, no sidecar) is still read.

A checkpoint or an interrupted sweep is written in the points layout
(:func:`rotortrim.sweeps.engine.to_dataset` ``layout="points"``): the finished points alone, so that the
file grows with them and not with the grid; NetCDF keeps that Dataset, CSV and Parquet have one row per
finished point (its flat index ``point``, then its axes) and the axes' values in their metadata.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim._io import atomic_write_files, atomic_write_path

__all__ = ["FORMATS", "csv_sidecar", "file_format", "grid_dataset", "read_results", "write_results"]

#: File extension -> format.
FORMATS = {".nc": "netcdf", ".nc4": "netcdf", ".netcdf": "netcdf", ".parquet": "parquet", ".pq": "parquet",
           ".csv": "csv"}
_CSV_MAGIC = "# rotortrim-sweep "  # the first line of the earlier CSV format (metadata inline)
_SIDECAR_SUFFIX = "-metadata.json"
_TEXT = ("status", "message", "start", "limits", "fold", "diagnosis")


def file_format(path: str | os.PathLike) -> str:
    """The format of ``path`` from its extension (:data:`FORMATS`); ``ValueError`` naming the allowed ones."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise ValueError(f"{str(path)!r}: unknown results format {ext or '(no extension)'!r}; allowed: "
                         f"{', '.join(FORMATS)}")
    return FORMATS[ext]


def csv_sidecar(path: str | os.PathLike) -> Path:
    """The metadata sidecar of the CSV ``path``: ``PATH-metadata.json`` beside it."""
    path = Path(path)
    return path.with_name(path.name + _SIDECAR_SUFFIX)


def _sidecar(meta: dict[str, Any], csv_name: str, csv_text: str) -> str:
    """The sidecar's JSON: a CSV on the Web table description (``url``, the columns' names, titles and
    units) around rotortrim's own metadata and the CSV's SHA-256."""
    import hashlib

    columns = [{"name": k, "titles": k, **({"rotortrim:units": u["units"]} if u["units"] else {}),
                **({"dc:description": u["description"]} if u["description"] else {})}
               for k, u in meta["columns"].items()]
    doc = {"@context": "http://www.w3.org/ns/csvw", "url": csv_name, "tableSchema": {"columns": columns},
           "rotortrim-sweep": meta, "csv_sha256": hashlib.sha256(csv_text.encode("utf-8")).hexdigest()}
    return json.dumps(doc, indent=1) + "\n"


_CF = "CF-1.8"


def _cf(ds):
    """A copy of ``ds`` with the CF conventions' attributes: ``Conventions``, ``units`` ``1`` on a
    dimensionless number and none on text, ``long_name`` where missing, ``standard_name`` from
    :data:`rotortrim.signals.CF_STANDARD_NAMES` (by the signal's name: the key without its unit)."""
    from rotortrim.signals import CF_STANDARD_NAMES, UNIT_SUFFIX

    out = ds.copy()
    out.attrs["Conventions"] = _CF
    suffixes = sorted({"_" + s for s in UNIT_SUFFIX.values() if s}, key=len, reverse=True)
    for k, v in {**out.coords, **out.data_vars}.items():
        attrs = dict(v.attrs)
        name = next((str(k)[: -len(s)] for s in suffixes if str(k).endswith(s)), str(k))
        attrs.setdefault("long_name", name)
        if v.dtype.kind in "OUS":
            attrs.pop("units", None)
        elif not attrs.get("units"):
            attrs["units"] = "1"
        if name in CF_STANDARD_NAMES:
            attrs["standard_name"] = CF_STANDARD_NAMES[name]
        out[k].attrs = attrs
    return out


def _from_cf(ds):
    """The Dataset of a NetCDF file written with :func:`_cf`: the units as the other formats have them."""
    if ds.attrs.get("Conventions") != _CF:
        return ds
    del ds.attrs["Conventions"]
    for v in {**ds.coords, **ds.data_vars}.values():
        if v.attrs.get("units") == "1" or "units" not in v.attrs:
            v.attrs["units"] = ""
        v.attrs.pop("standard_name", None)
    return ds


def _units(ds) -> dict[str, dict[str, str]]:
    return {k: {"units": str(v.attrs.get("units", "")), "description": str(v.attrs.get("description", ""))}
            for k, v in {**ds.coords, **ds.data_vars}.items()}


def _table(ds):
    """One row per point (axes first, C order), as a pandas DataFrame; a Dataset in the points layout
    (:func:`grid_dims` not empty): one row per finished point, its flat index ``point`` first, then its axes'
    values."""
    grid = _grid_dims(ds)
    if not grid:
        df = ds.to_dataframe().reset_index()
        cols = [*ds.dims, *(k for k in ds.data_vars)]
        return df[cols]
    df = ds.drop_dims(grid).to_dataframe().reset_index()
    where = np.unravel_index(np.asarray(ds["point"].values, dtype=np.int64), [int(ds.sizes[d]) for d in grid])
    for k, d in enumerate(grid):
        df.insert(1 + k, d, np.asarray(ds[d].values)[where[k]])
    return df[["point", *grid, *(k for k in ds.data_vars)]]


def _grid_dims(ds) -> list[str]:
    """The axes of a Dataset in the points layout (``attrs["grid_dims"]``); empty for a grid's Dataset."""
    if ds.attrs.get("layout") != "points":
        return []
    dims = json.loads(ds.attrs["grid_dims"])
    if not isinstance(dims, list) or "point" not in ds.dims or any(d not in ds.dims for d in dims):
        raise ValueError(f"a points layout with damaged grid_dims {ds.attrs['grid_dims']!r}")
    return [str(d) for d in dims]


#: What a point not run holds, by variable (the rest: NaN, or -1 for an integer count; see to_dataset).
_FLAGS = ("converged", "within_limits")  # 0/1 columns (int8), 0 at a point not run
_COUNTS = ("iterations", "simulations", "rhs_evaluations", "revolutions")  # int32, -1 at a point not run
_NOT_RUN = {"status": "missing", "message": "not run", **{k: 0 for k in _FLAGS}}


def grid_dataset(ds):
    """The grid's Dataset of ``ds``, a Dataset in the points layout (:func:`rotortrim.sweeps.engine.to_dataset`
    ``layout="points"``): every variable on the axes, the points not finished as ``to_dataset`` makes them
    (status ``missing``, NaN values, -1 counts); a grid's Dataset is returned as it is.

    Raises ``ValueError`` for a point index outside the grid or given twice.
    """
    import xarray as xr

    grid = _grid_dims(ds)
    if not grid:
        return ds
    shape = [int(ds.sizes[d]) for d in grid]
    n = int(np.prod(shape, dtype=np.int64))
    idx = np.asarray(ds["point"].values, dtype=np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= n or np.unique(idx).size != idx.size):
        raise ValueError(f"point indices outside the grid of {n} points or given twice")
    data = {}
    for k, v in ds.data_vars.items():
        values = np.asarray(v.values)
        if values.dtype.kind in "OUS":
            full = np.full(n, _NOT_RUN.get(k, ""), dtype=object)
        elif values.dtype.kind in "iu":
            full = np.full(n, _NOT_RUN.get(k, -1), dtype=values.dtype)
        else:
            full = np.full(n, np.nan, dtype=values.dtype)
        full[idx] = values
        data[k] = (grid, full.reshape(shape), dict(v.attrs))
    coords = {d: (d, np.asarray(ds[d].values), dict(ds[d].attrs)) for d in grid}
    attrs = {k: v for k, v in ds.attrs.items() if k not in ("layout", "grid_dims")}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_results(ds, path: str | os.PathLike, units: str = "si") -> Path:
    """Write a sweep's Dataset to ``path`` (format by extension: ``.nc``, ``.parquet``, ``.csv``), atomically.

    Parameters
    ----------
    ds : xarray.Dataset
        :func:`rotortrim.sweeps.engine.to_dataset` output.
    path : str or path-like
        The file; its folder must exist.
    units : str, optional
        A unit system of :data:`rotortrim.signals.UNIT_SYSTEMS`; other than ``"si"`` (the default), a CSV or
        Parquet file has, after each column whose unit that system changes, a companion column in its unit
        (``speed_m_s`` then ``speed_kt``, ``main.power_W`` then ``main.power_hp``; listed as ``companions``
        in the metadata and dropped by :func:`read_results`). The SI columns stay as they are.

    Returns
    -------
    Path
        The file written.
    """
    fmt = file_format(path)
    if fmt == "netcdf":
        out = _cf(ds)
        for k in _TEXT:  # NetCDF-3 has no variable-length strings: fixed-width characters
            out[k] = out[k].astype(str)
        return atomic_write_path(path, lambda tmp: out.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT"))
    grid = _grid_dims(ds)
    dims = grid or list(ds.dims)
    meta: dict[str, Any] = {"attrs": {k: v for k, v in ds.attrs.items()}, "columns": _units(ds), "dims": dims,
                            "shape": [int(ds.sizes[d]) for d in dims]}
    if grid:  # the finished points alone: the axes' values travel in the metadata
        meta["axes"] = {d: np.asarray(ds[d].values, dtype=float).tolist() for d in grid}
    df = _table(ds)
    if units != "si":
        df, meta["companions"] = _with_companions(df, meta["columns"], units)
        meta["columns"].update({k: {"units": u, "description": f"{c}: the column before it in {u}"}
                                for k, (c, u) in meta["companions"].items()})
    if fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(df, preserve_index=False)
        fields = []
        for f in table.schema:
            u = meta["columns"].get(f.name, {})
            fields.append(f.with_metadata({b"units": u.get("units", "").encode(),
                                           b"description": u.get("description", "").encode()}))
        schema = pa.schema(fields, metadata={**(table.schema.metadata or {}),
                                             b"rotortrim_sweep": json.dumps(meta).encode()})
        table = table.cast(schema)
        return atomic_write_path(path, lambda tmp: pq.write_table(table, tmp))
    text = df.to_csv(index=False, float_format="%.17g", lineterminator="\n")
    side = _sidecar(meta, Path(path).name, text)
    _, written = atomic_write_files([(csv_sidecar(path), lambda fh: fh.write(side)), (path, lambda fh: fh.write(text))])
    return written


def read_results(path: str | os.PathLike):
    """Read the results file ``path`` written by :func:`write_results` back into the sweep's Dataset (SI units),
    on the whole grid: a file of the finished points alone (a checkpoint, an interrupted sweep: the points
    layout) is given back as the grid (:func:`grid_dataset`), its other points missing.

    Raises ``ValueError`` naming the file for one that is not a rotortrim sweep (or cannot be parsed),
    ``FileNotFoundError`` for a missing one.
    """
    import xarray as xr

    path = Path(path)
    fmt = file_format(path)
    if not path.is_file():
        raise FileNotFoundError(f"{str(path)!r}: no such file")
    try:
        if fmt == "netcdf":
            with xr.open_dataset(path, engine="scipy") as f:
                ds = _from_cf(f.load())
            for k in _TEXT:
                if k in ds:
                    ds[k] = ds[k].astype(object)
            if "status" not in ds or "continuation_axis" not in ds.attrs:
                raise ValueError("not a rotortrim sweep (no status variable or sweep attributes)")
            return grid_dataset(ds)
        if fmt == "parquet":
            import pyarrow.parquet as pq

            table = pq.read_table(path)
            raw = (table.schema.metadata or {}).get(b"rotortrim_sweep")
            if raw is None:
                raise ValueError("not a rotortrim sweep (no rotortrim_sweep metadata)")
            meta = json.loads(raw)
            df = table.to_pandas()
        else:
            meta, df = _read_csv(path)
    except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as exc:
        # a file that is not what its extension says (xarray's NetCDF-3 reader raises TypeError), damaged
        # metadata (missing keys, wrong types): the file is named, no traceback
        raise ValueError(f"{str(path)!r}: cannot read it as sweep results: {' '.join(str(exc).split())}") from None
    try:
        return _from_table(_drop_companions(df, meta), meta, path)
    except ValueError:
        raise
    except (KeyError, TypeError, AttributeError, IndexError) as exc:
        raise ValueError(f"{str(path)!r}: cannot read it as sweep results: damaged metadata "
                         f"({type(exc).__name__}: {exc})") from None


def _with_companions(df, columns: dict[str, dict[str, str]], units: str):
    """``df`` with a companion column after each column whose unit the system ``units`` changes, and the
    companions (name -> (the column it accompanies, its unit))."""
    from rotortrim.signals import UNIT_SUFFIX, companion_suffix, unit_in

    out = df.copy()
    companions: dict[str, tuple[str, str]] = {}
    for k in list(df.columns):
        si = columns.get(k, {}).get("units", "")
        if not si or df[k].dtype.kind not in "fiu" or si not in UNIT_SUFFIX:
            continue
        suffix = UNIT_SUFFIX[si]
        name = k[: -len(suffix) - 1] if suffix and k.endswith("_" + suffix) else k
        shown, factor = unit_in(units, si, name)
        if shown == si:
            continue
        new = f"{name}_{companion_suffix(shown)}"
        out.insert(out.columns.get_loc(k) + 1, new, df[k].to_numpy(dtype=float) * factor)
        companions[new] = (k, shown)
    return out, companions


def _drop_companions(df, meta: dict):
    """A table read back without the companion columns :func:`write_results` added (its ``units``)."""
    extra = [k for k in meta.get("companions", {}) if k in df.columns]
    for k in extra:
        meta["columns"].pop(k, None)
    return df.drop(columns=extra)


def _read_csv(path: Path):
    """The metadata and the table of a sweep's CSV: from its sidecar (:func:`csv_sidecar`, checked against
    the CSV's SHA-256), or from the first line of a CSV of the earlier format."""
    import hashlib
    import io

    import pandas as pd

    raw = path.read_bytes()
    text = raw.decode("utf-8")
    options = {"keep_default_na": False, "na_values": ["nan", "NaN", ""]}
    if text.startswith(_CSV_MAGIC):  # the earlier format: the metadata on the first line
        first, _, rest = text.partition("\n")
        return json.loads(first[len(_CSV_MAGIC):]), pd.read_csv(io.StringIO(rest), **options)
    side = csv_sidecar(path)
    if not side.is_file():
        raise ValueError(f"not a rotortrim sweep: no metadata sidecar {str(side)!r} beside it (a sweep's CSV is "
                         "written with one)")
    doc = json.loads(side.read_text(encoding="utf-8"))
    if not isinstance(doc, dict) or "rotortrim-sweep" not in doc:
        raise ValueError(f"its sidecar {str(side)!r} is not a rotortrim sweep's metadata")
    if doc.get("csv_sha256") != hashlib.sha256(raw).hexdigest():
        raise ValueError(f"its sidecar {str(side)!r} describes another content (SHA-256 differs): the CSV was "
                         "edited or the two files do not belong together")
    return doc["rotortrim-sweep"], pd.read_csv(io.StringIO(text), **options)


def _from_table(df, meta: dict, path: Path):
    import xarray as xr

    dims = meta["dims"]
    if meta.get("attrs", {}).get("layout") == "points":
        return _from_points_table(df, meta, path)
    try:
        df = df.set_index(dims)
        ds = xr.Dataset.from_dataframe(df)
    except (KeyError, ValueError) as exc:
        raise ValueError(f"{str(path)!r}: the axes {dims} do not index the rows: {exc}") from None
    return _typed(ds, meta, path)


def _from_points_table(df, meta: dict, path: Path):
    """The grid's Dataset of a table of finished points (the points layout), checked against the axes'
    values in the metadata."""
    import xarray as xr

    dims, axes = meta["dims"], meta["axes"]
    try:
        pts = xr.Dataset.from_dataframe(df.set_index("point").drop(columns=dims))
        pts = pts.assign_coords({d: (d, np.asarray(axes[d], dtype=float)) for d in dims})
    except (KeyError, ValueError) as exc:
        raise ValueError(f"{str(path)!r}: the finished points' table does not read: {exc}") from None
    shape = [len(axes[d]) for d in dims]
    if shape != meta["shape"]:
        raise ValueError(f"{str(path)!r}: the axes' values do not span the sweep's grid {meta['shape']}")
    idx = np.asarray(pts["point"].values, dtype=np.int64)
    where = np.unravel_index(idx, shape) if idx.size and idx.min() >= 0 and idx.max() < np.prod(shape) else None
    if where is None or any(not np.array_equal(np.asarray(df[d], dtype=float), np.asarray(axes[d])[where[k]])
                            for k, d in enumerate(dims)):
        raise ValueError(f"{str(path)!r}: a row's axes do not match its point index in the grid")
    pts["point"] = pts["point"].astype(np.int32)
    for k, u in meta["columns"].items():
        if k in pts.variables:
            pts[k].attrs.update(u)
    pts.attrs.update(meta["attrs"])
    for k in _TEXT:
        if k in pts:
            pts[k] = pts[k].astype(object).where(pts[k].notnull(), "")
    for k in _COUNTS:
        if k in pts:
            pts[k] = pts[k].astype(np.int32)
    for k in _FLAGS:
        if k in pts:
            pts[k] = pts[k].astype(np.int8)
    for k in pts.data_vars:  # a column of whole numbers alone (0.0 at every point) reads as integers
        if k not in (*_TEXT, *_COUNTS, *_FLAGS):
            pts[k] = pts[k].astype(np.float64)
    return grid_dataset(pts)


def _typed(ds, meta: dict, path: Path):
    """A grid's Dataset read from a table: its grid checked, units, text, integer columns and attributes
    restored."""
    dims = meta["dims"]
    if [int(ds.sizes[d]) for d in dims] != meta["shape"]:
        raise ValueError(f"{str(path)!r}: the rows do not fill the sweep's grid {meta['shape']}")
    for k, u in meta["columns"].items():
        if k in ds.variables:
            ds[k].attrs.update(u)
    for k in _TEXT:
        if k in ds:
            ds[k] = ds[k].astype(object).where(ds[k].notnull(), "")
    for k in _COUNTS:
        if k in ds:
            ds[k] = ds[k].fillna(-1).astype(np.int32)
    for k in ("converged", "within_limits"):
        if k in ds:
            ds[k] = ds[k].fillna(0).astype(np.int8)
    ds.attrs.update(meta["attrs"])
    return ds
