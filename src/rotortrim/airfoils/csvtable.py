"""Reader for single-Mach airfoil tables in CSV form.

Format: a header row naming at least the columns ``alpha_deg, cl, cd, cm``
(case-insensitive, any order; further columns are ignored), then one row per
angle of attack [deg], strictly increasing and covering -180..+180 deg. Blank
lines and lines starting with ``#`` are ignored. The table has a single Mach
number and is therefore Mach independent.
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np

from .table import AirfoilError, AirfoilTable

__all__ = ["read_csv"]

_REQUIRED = ("alpha_deg", "cl", "cd", "cm")


def read_csv(
    path: str | os.PathLike,
    *,
    mach: float = 0.0,
    name: str | None = None,
    source: str | None = None,
) -> AirfoilTable:
    """Read a single-Mach airfoil table from a CSV file.

    Parameters
    ----------
    path : str or os.PathLike
        CSV file with columns ``alpha_deg, cl, cd, cm``.
    mach : float, optional
        Nominal Mach number [-] of the data (default 0). The table is Mach
        independent; this only sets its single Mach breakpoint, which matters
        for :func:`~rotortrim.airfoils.table.pack_tables` (grid extent).
    name : str, optional
        Table name; defaults to the file stem.
    source : str, optional
        Value for :attr:`AirfoilTable.source`; defaults to the path.

    Returns
    -------
    AirfoilTable
        Table whose cl, cd, cm share the same alpha breakpoints [deg] and have
        shape ``(n_alpha, 1)``.

    Raises
    ------
    AirfoilError
        File missing or unreadable, missing columns, wrong number of fields,
        non-numeric or non-finite values, alphas not strictly increasing or not
        covering -180..180 deg. The message names the file and the line.
    """
    p = Path(os.fspath(path)).expanduser()
    spath = str(p)
    text = _read_text(p)
    if not math.isfinite(mach) or mach < 0.0:
        raise AirfoilError(f"nominal Mach number must be finite and >= 0, got {mach!r}", spath)
    rows = [
        (k + 1, line)
        for k, line in enumerate(text.splitlines())
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not rows:
        raise AirfoilError("file is empty; expected a header row 'alpha_deg,cl,cd,cm' and data rows", spath)
    cols, n_fields = _columns(rows[0], spath)
    data, linenos = _data(rows[1:], cols, n_fields, spath)
    if data.shape[0] < 2:
        raise AirfoilError(f"needs at least 2 data rows, got {data.shape[0]}", spath)
    if data[0, 0] > -180.0 + 1e-9 or data[-1, 0] < 180.0 - 1e-9:
        raise AirfoilError(
            f"alpha_deg runs from {data[0, 0]:g} to {data[-1, 0]:g} deg (lines {linenos[0]}-{linenos[-1]}); "
            "the table must cover -180..+180 deg",
            spath,
        )
    alpha = data[:, 0]
    machs = np.array([float(mach)])
    return AirfoilTable(
        name=name if name is not None else p.stem,
        source=source if source is not None else spath,
        cl_alpha_deg=alpha,
        cl_mach=machs,
        cl=data[:, 1:2],
        cd_alpha_deg=alpha,
        cd_mach=machs,
        cd=data[:, 2:3],
        cm_alpha_deg=alpha,
        cm_mach=machs,
        cm=data[:, 3:4],
    )


def _read_text(p: Path) -> str:
    """The file's text (UTF-8, a byte-order mark dropped); a missing or unreadable file is an AirfoilError."""
    try:
        return p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise AirfoilError("file not found; expected an existing CSV file", str(p)) from None
    except UnicodeDecodeError as exc:
        raise AirfoilError(f"not a UTF-8 text file ({exc.reason})", str(p)) from None
    except OSError as exc:
        raise AirfoilError(f"cannot read the file ({exc.strerror or exc})", str(p)) from None


def _columns(header_row: tuple[int, str], spath: str) -> tuple[list[int], int]:
    """From the header row (line number, text): the positions of the required columns, in ``_REQUIRED``
    order, and the number of fields every row must have."""
    header_lineno, header_line = header_row
    header = [h.strip().lower() for h in next(csv.reader([header_line]))]
    missing = [c for c in _REQUIRED if c not in header]
    if missing:
        raise AirfoilError(
            f"header {header_line.strip()!r} lacks column(s) {', '.join(missing)}; "
            f"required columns are {', '.join(_REQUIRED)} (any order, extra columns ignored)",
            spath,
            header_lineno,
        )
    return [header.index(c) for c in _REQUIRED], len(header)


def _data(rows: list[tuple[int, str]], cols: list[int], n_fields: int, spath: str) -> tuple[np.ndarray, list[int]]:
    """The data rows (line number, text) as an array of alpha [deg], cl, cd, cm (one row each, finite, alpha
    strictly increasing), and their line numbers."""
    data = np.empty((len(rows), 4))
    linenos = []
    for r, (lineno, line) in enumerate(rows):
        fields = next(csv.reader([line]))
        if len(fields) != n_fields:
            raise AirfoilError(
                f"row has {len(fields)} fields, expected {n_fields} as in the header", spath, lineno
            )
        for c, col in enumerate(cols):
            data[r, c] = _value(fields[col].strip(), _REQUIRED[c], spath, lineno)
        if r > 0 and data[r, 0] <= data[r - 1, 0]:
            raise AirfoilError(
                f"alpha_deg must be strictly increasing; {data[r, 0]:g} follows {data[r - 1, 0]:g}",
                spath,
                lineno,
            )
        linenos.append(lineno)
    return data, linenos


def _value(tok: str, column: str, spath: str, lineno: int) -> float:
    """The finite number ``tok`` of ``column`` at line ``lineno``, else an AirfoilError naming them."""
    try:
        v = float(tok)
    except ValueError:
        raise AirfoilError(
            f"{column} value {tok!r} is not a number; only finite decimal numbers are allowed",
            spath,
            lineno,
        ) from None
    if not math.isfinite(v):
        raise AirfoilError(
            f"{column} value {tok!r} is not finite; only finite numbers are allowed",
            spath,
            lineno,
        )
    return v
