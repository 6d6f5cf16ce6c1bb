"""A sweep's results files: NetCDF (xarray, SciPy's NetCDF-3 writer), Parquet (pyarrow) and CSV, by extension.

Every file is written atomically: to a temporary file beside the target, renamed onto it only when
complete, removed on any error (:func:`rotortrim._io.atomic_write` for the writers that take a file object;
the same rule by hand for those that want a path). Values are SI (angles in rad), every column's unit is
in its key; the sweep's description (aircraft, axes, settings) travels with the file, so that
:func:`read_results` gives back the same Dataset and ``--resume`` can check that a file belongs to the
sweep it is asked to finish (:func:`check_resume`).

* ``.nc``: the Dataset itself (``engine="scipy"``: no HDF5 library needed), attributes and per-variable
  ``units``/``description`` included.
* ``.parquet``: one row per point (the axes first), the Dataset's attributes and every column's unit and
  description in the schema metadata.
* ``.csv``: one row per point; the first line is ``# rotortrim-sweep {JSON}`` with the attributes and the
  units (read it back with ``pandas.read_csv(path, comment=None, skiprows=1)``).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim._io import atomic_write, atomic_write_path

__all__ = ["FORMATS", "check_resume", "file_format", "read_results", "write_results"]

#: File extension -> format.
FORMATS = {".nc": "netcdf", ".nc4": "netcdf", ".netcdf": "netcdf", ".parquet": "parquet", ".pq": "parquet",
           ".csv": "csv"}
_CSV_MAGIC = "# rotortrim-sweep "
_TEXT = ("status", "message", "start")


def file_format(path: str | os.PathLike) -> str:
    """The format of ``path`` from its extension (:data:`FORMATS`); ``ValueError`` naming the allowed ones."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise ValueError(f"{str(path)!r}: unknown results format {ext or '(no extension)'!r}; allowed: "
                         f"{', '.join(FORMATS)}")
    return FORMATS[ext]


def _units(ds) -> dict[str, dict[str, str]]:
    return {k: {"units": str(v.attrs.get("units", "")), "description": str(v.attrs.get("description", ""))}
            for k, v in {**ds.coords, **ds.data_vars}.items()}


def _table(ds):
    """One row per point (axes first, C order), as a pandas DataFrame."""
    df = ds.to_dataframe().reset_index()
    cols = [*ds.dims, *(k for k in ds.data_vars)]
    return df[cols]


def write_results(ds, path: str | os.PathLike) -> Path:
    """Write a sweep's Dataset to ``path`` (format by extension: ``.nc``, ``.parquet``, ``.csv``), atomically.

    Parameters
    ----------
    ds : xarray.Dataset
        :func:`rotortrim.problems.sweep.to_dataset` output.
    path : str or path-like
        The file; its folder must exist.

    Returns
    -------
    Path
        The file written.
    """
    fmt = file_format(path)
    if fmt == "netcdf":
        out = ds.copy()
        for k in _TEXT:  # NetCDF-3 has no variable-length strings: fixed-width characters
            out[k] = out[k].astype(str)
        return atomic_write_path(path, lambda tmp: out.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT"))
    meta: dict[str, Any] = {"attrs": {k: v for k, v in ds.attrs.items()}, "columns": _units(ds), "dims": list(ds.dims),
            "shape": [int(ds.sizes[d]) for d in ds.dims]}
    df = _table(ds)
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
    text = _CSV_MAGIC + json.dumps(meta, separators=(",", ":")) + "\n"
    return atomic_write(path, lambda fh: (fh.write(text), df.to_csv(fh, index=False, float_format="%.17g",
                                                                    lineterminator="\n")))


def read_results(path: str | os.PathLike):
    """Read the results file ``path`` written by :func:`write_results` back into the sweep's Dataset (SI units).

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
                ds = f.load()
            for k in _TEXT:
                if k in ds:
                    ds[k] = ds[k].astype(object)
            if "status" not in ds or "continuation_axis" not in ds.attrs:
                raise ValueError("not a rotortrim sweep (no status variable or sweep attributes)")
            return ds
        if fmt == "parquet":
            import pyarrow.parquet as pq

            table = pq.read_table(path)
            raw = (table.schema.metadata or {}).get(b"rotortrim_sweep")
            if raw is None:
                raise ValueError("not a rotortrim sweep (no rotortrim_sweep metadata)")
            meta = json.loads(raw)
            df = table.to_pandas()
        else:
            import pandas as pd

            with open(path, encoding="utf-8") as fh:
                first = fh.readline()
            if not first.startswith(_CSV_MAGIC):
                raise ValueError(f"not a rotortrim sweep (the first line does not start with {_CSV_MAGIC.strip()!r})")
            meta = json.loads(first[len(_CSV_MAGIC):])
            df = pd.read_csv(path, skiprows=1, keep_default_na=False, na_values=["nan", "NaN", ""])
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"{str(path)!r}: cannot read it as sweep results: {exc}") from None
    return _from_table(df, meta, path)


def _from_table(df, meta: dict, path: Path):
    import xarray as xr

    dims = meta["dims"]
    try:
        df = df.set_index(dims)
        ds = xr.Dataset.from_dataframe(df)
    except (KeyError, ValueError) as exc:
        raise ValueError(f"{str(path)!r}: the axes {dims} do not index the rows: {exc}") from None
    if [int(ds.sizes[d]) for d in dims] != meta["shape"]:
        raise ValueError(f"{str(path)!r}: the rows do not fill the sweep's grid {meta['shape']}")
    for k, u in meta["columns"].items():
        if k in ds.variables:
            ds[k].attrs.update(u)
    for k in _TEXT:
        if k in ds:
            ds[k] = ds[k].astype(object).where(ds[k].notnull(), "")
    for k in ("iterations", "simulations", "rhs_evaluations"):
        if k in ds:
            ds[k] = ds[k].fillna(-1).astype(np.int32)
    if "converged" in ds:
        ds["converged"] = ds["converged"].fillna(0).astype(np.int8)
    ds.attrs.update(meta["attrs"])
    return ds


def axes_problems(ds, plan) -> list[str]:
    """What differs between the axes of the results ``ds`` and those of the sweep plan ``plan`` (their
    order, and each axis's values in its SI unit): empty when they are the same."""
    axes = [x.key for x in plan.axes]
    if list(ds.dims) != axes:
        return [f"axes {', '.join(ds.dims)} (this sweep: {', '.join(axes)})"]
    return [f"other values of {x.key}" for x in plan.axes
            if np.asarray(ds[x.key].values, dtype=float).shape != (len(x.values),)
            or not np.array_equal(np.asarray(ds[x.key].values, dtype=float), np.array(x.values))]


def check_resume(ds, ctx, source: str = "resume") -> None:
    """Raise ``ValueError`` (naming ``source``) unless the results ``ds`` belong to the sweep ``ctx``: the same
    aircraft (name, mass, centre of gravity), axes and values, trim variables and residuals, base condition and
    trim settings."""
    a = ds.attrs
    ac = ctx.aircraft
    problems = []
    if a.get("aircraft") != ac.name:
        problems.append(f"aircraft {a.get('aircraft')!r} (this sweep: {ac.name!r})")
    elif float(a.get("aircraft_mass_kg", np.nan)) != float(ac.mass.mass_kg) or \
            json.loads(a.get("aircraft_cg_m", "null")) != list(ac.mass.cg_m):
        problems.append("another mass or centre of gravity of the aircraft")
    problems += axes_problems(ds, ctx.plan)
    from rotortrim.problems.sweep import residual_signals

    # files written before sweeps took the aircraft's trim set have the paper's six
    paper = ["collective_rad", "lateral_cyclic_rad", "longitudinal_cyclic_rad", "pedal_rad", "pitch_rad", "roll_rad"]
    had = json.loads(a.get("trim_variables") or json.dumps(paper))
    want = [s.key for s in ctx.variable_signals]
    if had != want:
        problems.append(f"trim variables {', '.join(had)} (this sweep: {', '.join(want)})")
    else:
        had_r = json.loads(a.get("trim_residuals") or "null")
        want_r = [s.key for s in residual_signals(ctx)]
        if had_r is not None and had_r != want_r:
            problems.append(f"trim residuals {', '.join(had_r)} (this sweep: {', '.join(want_r)})")
    if a.get("condition") and json.loads(a["condition"]) != ctx.condition.to_dict():
        problems.append("another base flight condition")
    if a.get("trim_settings") and json.loads(a["trim_settings"]) != ctx.settings.to_dict():
        problems.append("other trim settings")
    if problems:
        raise ValueError(f"{source}: not a result of this sweep: " + "; ".join(problems))
