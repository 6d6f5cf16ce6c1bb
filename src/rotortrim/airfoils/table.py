"""Airfoil coefficient tables: the container, its interpolation and packing.

An :class:`AirfoilTable` holds the lift, drag and pitching-moment coefficient
tables of one airfoil section as functions of angle of attack (degrees in the
table, radians in the query API) and Mach number. Each coefficient carries its
own alpha and Mach breakpoints, as in C81 files.

:func:`pack_tables` resamples any number of tables onto one common uniform
grid, the layout used by the compiled lookup
:func:`rotortrim.model.airfoil_lookup.airfoil_coefficients`.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from rotortrim import limits

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["AirfoilError", "AirfoilTable", "pack_tables", "wrap_alpha_rad"]

_TWO_PI = 2.0 * math.pi

#: Tolerance (deg) used when checking that a table spans -180..+180 deg.
_ALPHA_COVER_TOL_DEG = 1e-9
#: Absolute tolerance on the coefficients when comparing alpha = -180 and +180 deg.
_PERIODIC_TOL = 1e-6

#: Candidate uniform steps of the packed grid, coarsest first.
ALPHA_STEPS_DEG: tuple[float, ...] = (1.0, 0.5, 0.25, 0.1)
MACH_STEPS: tuple[float, ...] = (0.05, 0.025, 0.01)


class AirfoilError(ValueError):
    """An airfoil file or table is missing, malformed or inconsistent.

    The message names the file (or table source), the line number where it
    applies, what was wrong and what is allowed.

    Parameters
    ----------
    message : str
        Description of the problem.
    path : str or os.PathLike, optional
        File (or ``source``) the problem belongs to; prefixed to the message.
    line : int, optional
        1-based line number in ``path``; prefixed to the message.
    """

    def __init__(self, message: str, path: str | os.PathLike | None = None, line: int | None = None):
        self.path = None if path is None else os.fspath(path)
        self.line = line
        prefix = ""
        if self.path is not None:
            prefix = f"{self.path}: "
            if line is not None:
                prefix = f"{self.path}, line {line}: "
        elif line is not None:
            prefix = f"line {line}: "
        super().__init__(prefix + message)


def wrap_alpha_rad(alpha_rad):
    """Wrap angles of attack into ``[-pi, pi)``.

    Uses the same arithmetic as the compiled lookup, so both give bitwise
    identical wrapped angles; angles already in range are returned unchanged.

    Parameters
    ----------
    alpha_rad : array_like
        Angle(s) of attack [rad].

    Returns
    -------
    numpy.ndarray
        Wrapped angle(s) [rad], same shape as the input.
    """
    a = np.asarray(alpha_rad, dtype=np.float64)
    out = np.array(a, dtype=np.float64, copy=True)
    bad = (a < -math.pi) | (a >= math.pi)
    if np.any(bad):
        w = a[bad] - _TWO_PI * np.floor((a[bad] + math.pi) / _TWO_PI)
        w = np.where(w >= math.pi, w - _TWO_PI, w)
        out[bad] = w
    return out


def _interp_bilinear(alpha_bp, mach_bp, values, alpha_deg, mach):
    """Piecewise-bilinear interpolation of one coefficient table.

    ``alpha_deg`` is used as given (no wrapping; linear extrapolation outside the
    breakpoints, which never happens for tables covering -180..180 deg and
    wrapped input); ``mach`` is clamped to ``[mach_bp[0], mach_bp[-1]]``.
    Inputs must already be broadcast to a common shape.
    """
    na = alpha_bp.size
    i = np.clip(np.searchsorted(alpha_bp, alpha_deg, side="right") - 1, 0, na - 2)
    a0 = alpha_bp[i]
    t = (alpha_deg - a0) / (alpha_bp[i + 1] - a0)
    nm = mach_bp.size
    if nm == 1:
        v0 = values[i, 0]
        v1 = values[i + 1, 0]
        return v0 + t * (v1 - v0)
    m = np.clip(mach, mach_bp[0], mach_bp[-1])
    j = np.clip(np.searchsorted(mach_bp, m, side="right") - 1, 0, nm - 2)
    m0 = mach_bp[j]
    u = (m - m0) / (mach_bp[j + 1] - m0)
    v00 = values[i, j]
    v10 = values[i + 1, j]
    v01 = values[i, j + 1]
    v11 = values[i + 1, j + 1]
    lo = v00 + t * (v10 - v00)
    hi = v01 + t * (v11 - v01)
    return lo + u * (hi - lo)


def _as_vector(x, what: str, source: str) -> np.ndarray:
    try:
        arr = np.array(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise AirfoilError(f"{what} is not numeric ({exc})", source) from None
    if arr.ndim != 1 or arr.size == 0:
        raise AirfoilError(f"{what} must be a non-empty 1-D array, got shape {arr.shape}", source)
    return arr


@dataclass(frozen=True, eq=False)
class AirfoilTable:
    """Tabulated section coefficients of one airfoil, C81 style.

    Each coefficient (lift ``cl``, drag ``cd``, quarter-chord pitching moment
    ``cm``) has its own alpha breakpoints [deg] and Mach breakpoints [-]; the
    value arrays have shape ``(n_alpha, n_mach)``. A single-Mach table (e.g. a
    CSV file) has ``n_mach == 1`` and is Mach independent.

    The arrays are converted to float64 and made read-only on construction.
    Instances compare by identity (``eq=False``: numpy arrays have no scalar
    equality).

    Validation (raises :class:`AirfoilError` naming ``source``): 1-D alpha and
    Mach vectors, strictly increasing; values of matching shape; all finite;
    alpha spanning at least -180..+180 deg; Mach >= 0. A :class:`UserWarning`
    is issued if a coefficient differs between alpha = -180 and +180 deg by
    more than 1e-6 (the wrapped lookup then jumps at 180 deg).

    Attributes
    ----------
    name : str
        Short name of the airfoil (e.g. ``"naca0012"``).
    source : str
        File path it was read from, or ``"builtin:<name>"``.
    cl_alpha_deg, cd_alpha_deg, cm_alpha_deg : numpy.ndarray
        Alpha breakpoints [deg], strictly increasing.
    cl_mach, cd_mach, cm_mach : numpy.ndarray
        Mach breakpoints [-], strictly increasing.
    cl, cd, cm : numpy.ndarray
        Coefficient values [-], shape ``(n_alpha, n_mach)``.
    kind : str
        ``"airfoil"`` (a section: the coefficients' physical ranges are :data:`rotortrim.limits.AIRFOIL`'s
        ``airfoil.*``) or ``"fuselage"`` (a fuselage's coefficient tables in the same form, any of its force
        and moment coefficients within ``fuselage.coefficient``).
    """

    name: str
    source: str
    cl_alpha_deg: np.ndarray
    cl_mach: np.ndarray
    cl: np.ndarray
    cd_alpha_deg: np.ndarray
    cd_mach: np.ndarray
    cd: np.ndarray
    cm_alpha_deg: np.ndarray
    cm_mach: np.ndarray
    cm: np.ndarray
    kind: str = "airfoil"

    if TYPE_CHECKING:
        # the generated __init__ as the type checker should see it: array-likes in, stored as arrays
        def __init__(
            self, name: str, source: str,
            cl_alpha_deg: ArrayLike, cl_mach: ArrayLike, cl: ArrayLike,
            cd_alpha_deg: ArrayLike, cd_mach: ArrayLike, cd: ArrayLike,
            cm_alpha_deg: ArrayLike, cm_mach: ArrayLike, cm: ArrayLike,
            kind: str = "airfoil",
        ) -> None: ...

    def __post_init__(self) -> None:
        src = str(self.source)
        object.__setattr__(self, "source", src)
        object.__setattr__(self, "name", str(self.name))
        for coef in ("cl", "cd", "cm"):
            alpha = _as_vector(getattr(self, f"{coef}_alpha_deg"), f"{coef.upper()} alpha", src)
            mach = _as_vector(getattr(self, f"{coef}_mach"), f"{coef.upper()} Mach", src)
            try:
                vals = np.array(getattr(self, coef), dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise AirfoilError(f"{coef.upper()} values are not numeric ({exc})", src) from None
            if vals.ndim == 1 and mach.size == 1:
                vals = vals.reshape(-1, 1)
            if vals.shape != (alpha.size, mach.size):
                raise AirfoilError(
                    f"{coef.upper()} values have shape {vals.shape}, expected (n_alpha, n_mach) = "
                    f"({alpha.size}, {mach.size})",
                    src,
                )
            _check_axis(alpha, f"{coef.upper()} alpha", "deg", src)
            _check_axis(mach, f"{coef.upper()} Mach", "", src)
            if alpha.size < 2:
                raise AirfoilError(f"{coef.upper()} needs at least 2 alpha breakpoints, got 1", src)
            if alpha[0] > -180.0 + _ALPHA_COVER_TOL_DEG or alpha[-1] < 180.0 - _ALPHA_COVER_TOL_DEG:
                raise AirfoilError(
                    f"{coef.upper()} alpha range {alpha[0]:g}..{alpha[-1]:g} deg does not cover "
                    "-180..+180 deg; the table must span the full circle",
                    src,
                )
            if mach[0] < 0.0:
                raise AirfoilError(f"{coef.upper()} Mach numbers must be >= 0, got {mach[0]:g}", src)
            if not np.all(np.isfinite(vals)):
                k = int(np.flatnonzero(~np.isfinite(vals.ravel()))[0])
                ia, im = divmod(k, mach.size)
                raise AirfoilError(
                    f"{coef.upper()} value at alpha {alpha[ia]:g} deg, Mach {mach[im]:g} is not finite "
                    f"({vals[ia, im]}); only finite numbers are allowed",
                    src,
                )
            _check_range(mach, limits.AIRFOIL["airfoil.mach"], f"{coef.upper()} Mach number", src)
            _check_range(alpha, limits.AIRFOIL["airfoil.alpha_deg"], f"{coef.upper()} alpha", src)
            lim = limits.AIRFOIL["fuselage.coefficient" if self.kind == "fuselage" else f"airfoil.{coef}"]
            if not (np.all(vals >= lim.lo) and np.all(vals <= lim.hi)):
                k = int(np.flatnonzero((vals < lim.lo) | (vals > lim.hi))[0])
                ia, im = divmod(k, mach.size)
                raise AirfoilError(
                    f"{coef.upper()} value {vals[ia, im]:g} at alpha {alpha[ia]:g} deg, Mach {mach[im]:g} is "
                    f"outside the physical range {lim.allowed()} ({lim.why})",
                    src,
                )
            for arr in (alpha, mach, vals):
                arr.setflags(write=False)
            object.__setattr__(self, f"{coef}_alpha_deg", alpha)
            object.__setattr__(self, f"{coef}_mach", mach)
            object.__setattr__(self, coef, vals)
            v_lo = _interp_bilinear(alpha, mach, vals, np.full(mach.size, -180.0), mach)
            v_hi = _interp_bilinear(alpha, mach, vals, np.full(mach.size, 180.0), mach)
            jump = float(np.max(np.abs(v_hi - v_lo)))
            if jump > _PERIODIC_TOL:
                warnings.warn(
                    f"{src}: {coef.upper()} differs by up to {jump:g} between alpha -180 and +180 deg; "
                    "the wrapped lookup will be discontinuous at 180 deg",
                    UserWarning,
                    stacklevel=3,
                )

    # ------------------------------------------------------------------ queries
    @property
    def mach_range(self) -> tuple[float, float]:
        """Smallest and largest Mach breakpoint over the three coefficients [-]."""
        lo = min(self.cl_mach[0], self.cd_mach[0], self.cm_mach[0])
        hi = max(self.cl_mach[-1], self.cd_mach[-1], self.cm_mach[-1])
        return float(lo), float(hi)

    def coefficients(self, alpha_rad, mach) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Interpolate cl, cd, cm at given angles of attack and Mach numbers.

        Piecewise linear in alpha and in Mach (bilinear on each table cell).
        ``alpha_rad`` is first wrapped into ``[-pi, pi)``. Mach is clamped to
        each coefficient's own Mach range (constant extrapolation below the
        first and above the last Mach breakpoint); single-Mach tables are Mach
        independent.

        Parameters
        ----------
        alpha_rad : array_like
            Angle(s) of attack [rad], any value (wrapped).
        mach : array_like
            Mach number(s) [-]; broadcast against ``alpha_rad``.

        Returns
        -------
        cl, cd, cm : numpy.ndarray
            Lift, drag and pitching-moment coefficients [-], of the broadcast
            shape of the inputs (0-d arrays for scalar inputs).
        """
        a, m = np.broadcast_arrays(wrap_alpha_rad(alpha_rad), np.asarray(mach, dtype=np.float64))
        a_deg = np.degrees(a)
        return (
            _interp_bilinear(self.cl_alpha_deg, self.cl_mach, self.cl, a_deg, m),
            _interp_bilinear(self.cd_alpha_deg, self.cd_mach, self.cd, a_deg, m),
            _interp_bilinear(self.cm_alpha_deg, self.cm_mach, self.cm, a_deg, m),
        )

    def coefficients_deg(self, alpha_deg, mach) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Like :meth:`coefficients` but with alpha in degrees and no wrapping.

        Parameters
        ----------
        alpha_deg : array_like
            Angle(s) of attack [deg]; should lie within the table (-180..180).
        mach : array_like
            Mach number(s) [-], clamped to each coefficient's Mach range.

        Returns
        -------
        cl, cd, cm : numpy.ndarray
            Coefficients [-] of the broadcast shape of the inputs.
        """
        a, m = np.broadcast_arrays(
            np.asarray(alpha_deg, dtype=np.float64), np.asarray(mach, dtype=np.float64)
        )
        return (
            _interp_bilinear(self.cl_alpha_deg, self.cl_mach, self.cl, a, m),
            _interp_bilinear(self.cd_alpha_deg, self.cd_mach, self.cd, a, m),
            _interp_bilinear(self.cm_alpha_deg, self.cm_mach, self.cm, a, m),
        )


def _check_range(x: np.ndarray, lim: limits.Limit, what: str, source: str) -> None:
    """AirfoilError naming ``source`` unless every breakpoint of ``x`` lies in ``lim``'s range."""
    bad = ~((x >= lim.lo) & (x <= lim.hi))
    if np.any(bad):
        v = float(x[np.flatnonzero(bad)[0]])
        unit = f" {lim.unit}" if lim.unit else ""
        raise AirfoilError(f"{what} {v:g}{unit} is outside the physical range {lim.allowed()} ({lim.why})", source)


def _check_axis(x: np.ndarray, what: str, unit: str, source: str) -> None:
    if not np.all(np.isfinite(x)):
        raise AirfoilError(f"{what} breakpoints contain non-finite values", source)
    d = np.diff(x)
    if np.any(d <= 0.0):
        k = int(np.flatnonzero(d <= 0.0)[0])
        u = f" {unit}" if unit else ""
        raise AirfoilError(
            f"{what} breakpoints must be strictly increasing; {x[k]:g}{u} is followed by {x[k + 1]:g}{u}",
            source,
        )


def _pick_step(points: np.ndarray, origin: float, steps: Sequence[float]) -> tuple[float, bool]:
    """Largest step in ``steps`` (coarsest first) putting every point on the grid."""
    for step in steps:
        r = (points - origin) / step
        if np.all(np.abs(r - np.round(r)) < 1e-6):
            return float(step), True
    return float(steps[-1]), False


def pack_tables(tables: Sequence[AirfoilTable]) -> tuple[np.ndarray, np.ndarray]:
    """Resample tables onto one common uniform grid for the compiled lookup.

    The grid spans alpha from -180 to +180 deg inclusive and Mach from 0 to
    the largest Mach breakpoint of any table. The alpha step is the largest of
    1, 0.5, 0.25, 0.1 deg that hits every alpha breakpoint (within -180..180)
    of every coefficient of every table; the Mach step is the largest of 0.05,
    0.025, 0.01 hitting every Mach breakpoint. With such steps the resampling
    is exact: bilinear interpolation on the packed grid reproduces
    :meth:`AirfoilTable.coefficients` to rounding. If no candidate hits all
    breakpoints, the finest step (0.1 deg or 0.01) is used and the packed
    lookup then differs from the table inside the cells around the missed
    breakpoints (the grid still reproduces the table at every grid node);
    in that case the Mach grid may end slightly beyond the largest Mach.

    Values outside a table's Mach range are clamped (constant extrapolation),
    as in :meth:`AirfoilTable.coefficients`. The Mach grid always has at
    least two points (0 and one step) so that the lookup can interpolate.

    Parameters
    ----------
    tables : sequence of AirfoilTable
        Tables to pack; index ``k`` in ``data`` is ``tables[k]``.

    Returns
    -------
    grid : numpy.ndarray
        float64[6] = ``[alpha0_rad, dalpha_rad, mach0, dmach, 1/dalpha_rad,
        1/dmach]``: first alpha (-pi) [rad], alpha step [rad], first Mach (0)
        [-], Mach step [-], and the reciprocals of the two steps [1/rad], [-]
        (the compiled lookup multiplies instead of dividing).

    data : numpy.ndarray
        float64[n_tables, n_alpha, n_mach, 3], C-contiguous; last axis is
        (cl, cd, cm) [-]. ``data[k, i, j]`` is the value at alpha
        ``alpha0 + i*dalpha`` and Mach ``mach0 + j*dmach``.
    """
    tables = list(tables)
    if not tables:
        raise AirfoilError("pack_tables needs at least one AirfoilTable, got an empty sequence")
    for t in tables:
        if not isinstance(t, AirfoilTable):
            raise AirfoilError(f"pack_tables expects AirfoilTable objects, got {type(t).__name__}")
    alphas = np.concatenate([getattr(t, f"{c}_alpha_deg") for t in tables for c in ("cl", "cd", "cm")])
    alphas = alphas[(alphas >= -180.0) & (alphas <= 180.0)]
    machs = np.concatenate([getattr(t, f"{c}_mach") for t in tables for c in ("cl", "cd", "cm")])
    da, _ = _pick_step(alphas, -180.0, ALPHA_STEPS_DEG)
    dm, _ = _pick_step(machs, 0.0, MACH_STEPS)
    n_alpha = int(round(360.0 / da)) + 1
    mach_max = float(np.max(machs))
    n_mach = max(2, int(math.ceil(mach_max / dm - 1e-6)) + 1)
    alpha_grid = np.round(-180.0 + da * np.arange(n_alpha), 10)
    mach_grid = np.round(dm * np.arange(n_mach), 10)
    A, M = np.meshgrid(alpha_grid, mach_grid, indexing="ij")
    data = np.empty((len(tables), n_alpha, n_mach, 3), dtype=np.float64)
    for k, t in enumerate(tables):
        cl, cd, cm = t.coefficients_deg(A, M)
        data[k, :, :, 0] = cl
        data[k, :, :, 1] = cd
        data[k, :, :, 2] = cm
    # the reciprocal steps (entries 4, 5) let the compiled lookup multiply instead of divide
    grid = np.array([-math.pi, math.radians(da), 0.0, dm, 1.0 / math.radians(da), 1.0 / dm], dtype=np.float64)
    return grid, data
