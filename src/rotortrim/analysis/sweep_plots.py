"""Figures of a sweep (:func:`rotortrim.sweeps.engine.to_dataset`): the paper's figure 1, power required,
flapping and inflow against the continuation axis, and a contour map for two-axis sweeps.

Matplotlib's object API on the Agg canvas (no pyplot); labels and units from :mod:`rotortrim.signals`
(values converted from the Dataset's SI to the display units: deg for angles, kW for power). A sweep with
more axes than the one plotted draws one line per combination of the others (at most :data:`MAX_LINES`,
evenly chosen). Points that did not converge are drawn hollow.
"""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import numpy as np

from rotortrim import signals as S
from rotortrim.analysis.style import COLORS, caption, new_figure, save_figure, styled
from rotortrim.sweeps.engine import trim_set

__all__ = ["MAX_LINES", "draw_contour", "draw_fan", "draw_figure1", "draw_flapping", "draw_power", "plot_sweep"]

#: Most lines per panel (one per combination of the axes not plotted).
MAX_LINES = 8
#: Line styles of the series of one panel where its colours tell the lines (the other axes' values) apart.
LINESTYLES = ("-", "--", ":", "-.")
_AXIS_SIGNALS = {s.key: s for s in (*S.CONDITION, *S.AIRCRAFT_PARAMETERS)}


def _axis_unit(key: str, units: str) -> tuple[str, float]:
    """The unit an axis ``key`` is shown in in the unit system ``units`` and the factor from its own."""
    sig = _AXIS_SIGNALS.get(key)
    if sig is None:
        return "", 1.0
    return S.unit_in(units, sig.unit, sig.name)


def _axis_label(key: str, units: str = "si") -> str:
    sig = _AXIS_SIGNALS.get(key)
    if sig is None:
        return key
    shown, _ = _axis_unit(key, units)
    return f"{sig.name.replace('_', ' ')} [{shown}]" if shown else sig.name.replace("_", " ")


def _lines(ds, x: str, units: str = "si"):
    """(label, selection) per combination of the dimensions other than ``x`` (at most MAX_LINES)."""
    others = [d for d in ds.dims if d != x]
    combos = list(itertools.product(*(range(ds.sizes[d]) for d in others)))
    if len(combos) > MAX_LINES:
        keep = np.unique(np.linspace(0, len(combos) - 1, MAX_LINES).round().astype(int))
        combos = [combos[k] for k in keep]
    out = []
    for c in combos:
        sel = dict(zip(others, c, strict=True))
        label = ", ".join(f"{_AXIS_SIGNALS[d].name if d in _AXIS_SIGNALS else d} "
                          f"{float(ds[d].values[i]) * _axis_unit(d, units)[1]:.4g} {_axis_unit(d, units)[0]}".strip()
                          for d, i in sel.items())
        out.append((label, sel))
    return out


def _plot(ax, ds, x: str, key: str, factor: float = 1.0, label: str = "", style: str = "-", series: int = 0,
          units: str = "si", **kw):
    """One variable against ``x`` for every line; hollow markers where the point did not converge. With one
    line the colour tells the series (``series``: its place in the panel) apart; with several (the other
    axes' values) the colour tells the line and the line style (:data:`LINESTYLES`) the series."""
    handles = []
    lines = _lines(ds, x, units)
    xfactor = _axis_unit(x, units)[1]
    for i, (line_label, sel) in enumerate(lines):
        sub = ds.isel(sel)
        xs = np.asarray(sub[x].values, dtype=float) * xfactor
        ys = np.asarray(sub[key].values, dtype=float) * factor
        conv = np.asarray(sub["converged"].values).astype(bool)
        lab = ", ".join(t for t in (label, line_label) if t)
        look = {"linestyle": "-", **({"marker": "."} if "." in style else {}), **kw}
        if len(lines) > 1:
            look.update(color=COLORS[i % len(COLORS)], linestyle=LINESTYLES[series % len(LINESTYLES)])
        else:
            look.setdefault("color", COLORS[series % len(COLORS)])
        (h,) = ax.plot(xs, ys, label=lab or None, **look)
        if (~conv).any():
            ax.plot(xs[~conv], ys[~conv], "o", mfc="none", color=h.get_color(), ms=7)
        handles.append(h)
    return handles


def _title(ds, what: str) -> str:
    n = int(np.prod([ds.sizes[d] for d in ds.dims]))
    return (f"{ds.attrs.get('aircraft', '')}: {what} ({int(ds['converged'].sum())}/{n} points converged, "
            f"epsilon {float(ds.attrs.get('epsilon', np.nan)):g})")


def _groups(items, key) -> list[tuple[str, list]]:
    """``items`` grouped by ``key(item)``, in the order of first appearance."""
    groups: dict[str, list] = {}
    for it in items:
        groups.setdefault(key(it), []).append(it)
    return list(groups.items())


@styled
def draw_figure1(ds, x: str | None = None, units: str = "si"):
    """The paper's figure 1 from a sweep Dataset ``ds``: its trim variables (whatever the trim set: controls
    and attitudes [deg], others such as the descent rate [m/s] in a panel of their own) and its residuals
    (absolute, log scale, one panel per unit: m/s^2, rad/s^2) against the dimension ``x`` (default the
    first; ``units``: its unit system, :data:`rotortrim.signals.UNIT_SYSTEMS`)."""
    x = x or list(ds.dims)[0]
    titles = {"control": "controls", "attitude": "fuselage attitude"}
    top = _groups(trim_set(ds, "trim variable"), lambda it: it[2] if it[2] in titles else "other")
    bottom = _groups(trim_set(ds, "residual"), lambda it: it[1].unit)
    ncols = max(len(top), len(bottom), 1)
    fig = new_figure(6.5 * ncols, 8.5)
    axes = fig.subplots(2, ncols, squeeze=False)
    for ax, (group, items) in zip(axes[0], top, strict=False):
        for j, (key, sig, _) in enumerate(items):
            name = sig.name.replace("_", " ")
            unit = f" [{sig.display_unit}]" if group == "other" else ""
            _plot(ax, ds, x, key, sig.display_factor, name + unit, "-", series=j, units=units, marker=".")
        shown = sorted({sig.display_unit or "-" for _, sig, _ in items})  # "-": dimensionless (a JSBSim control)
        ax.set(xlabel=_axis_label(x, units), ylabel=f"[{', '.join(shown)}]",
               title=titles.get(group, "other trim variables"))
    for ax, (unit, items) in zip(axes[1], bottom, strict=False):
        for j, (key, sig, _) in enumerate(items):
            _plot(ax, ds.assign({key: np.abs(ds[key]).where(np.abs(ds[key]) > 0)}), x, key, 1.0, f"|{sig.name}|",
                  ".-", series=j, units=units)
        ax.set_yscale("log")
        ax.axhline(float(ds.attrs.get("epsilon", 1e-3)), color="k", ls="--", lw=1, label="epsilon")
        ax.set(xlabel=_axis_label(x, units), ylabel=f"|residual| [{unit}]", title="residuals at the trim")
    for row, used in ((axes[0], len(top)), (axes[1], len(bottom))):
        for ax in row[:used]:
            ax.legend()
        for ax in row[used:]:
            ax.set_visible(False)
    fig.suptitle(_title(ds, "trim variables and residuals (Friedman & Rand figure 1)"))
    caption(fig, "What to see: the trim controls and attitudes change smoothly along the axis, and every "
            "residual stays below epsilon (dashed) where the trim converged; hollow circles did not converge.")
    return fig


def _rotors(ds) -> list[str]:
    return [k.removesuffix(".power_W") for k in ds.data_vars if k.endswith(".power_W")]


def _power_unit(units: str) -> tuple[str, float]:
    return ("kW", 1e-3) if units == "si" else S.unit_in(units, S.TOTAL_POWER.unit)


@styled
def draw_power(ds, x: str | None = None, units: str = "si"):
    """Power required [kW; hp in the aviation ``units``] of the sweep Dataset ``ds`` against the dimension
    ``x`` (default the first): each rotor's shaft power and the total; each series its own line style where
    the colours tell the other axes' values apart."""
    x = x or list(ds.dims)[0]
    shown, factor = _power_unit(units)
    fig = new_figure(8.0, 5.5)
    ax = fig.subplots()
    rotors = _rotors(ds)
    for j, r in enumerate(rotors):
        _plot(ax, ds, x, f"{r}.power_W", factor, f"{r} rotor", "-", series=j + 1, units=units, marker=".")
    _plot(ax, ds, x, S.TOTAL_POWER.key, factor, "total", "-", series=0, units=units, lw=2.4)
    ax.set(xlabel=_axis_label(x, units), ylabel=f"power required [{shown}]", title="rotor shaft power")
    ax.legend()
    fig.suptitle(_title(ds, "power required"))
    caption(fig, "What to see: the power bucket: induced power falls as speed rises, profile and parasite "
            "power grow, so the total (thick) has a minimum, the speed for best endurance." if x == "speed_m_s"
            else f"What to see: how each rotor's shaft power and their total (thick) change with {_axis_label(x)}.")
    return fig


@styled
def draw_flapping(ds, x: str | None = None, units: str = "si"):
    """Flapping (coning, cos and sin harmonics) [deg] and inflow [m/s; ft/s in the aviation ``units``] of each
    rotor of the sweep Dataset ``ds`` against the dimension ``x`` (default the first)."""
    x = x or list(ds.dims)[0]
    rotors = _rotors(ds)
    fig = new_figure(13.0, 4.5 * max(1, len(rotors)))
    axes = fig.subplots(max(1, len(rotors)), 2, squeeze=False)
    flap = {s.name.removeprefix("ROTOR."): s for s in S.ROTOR_OUTPUTS}
    for i, r in enumerate(rotors):
        for j, name in enumerate(("beta0", "beta1c", "beta1s")):
            sig = flap[name]
            _plot(axes[i, 0], ds, x, f"{r}.{sig.key.removeprefix('ROTOR.')}", sig.display_factor, name, "-",
                  series=j, units=units, marker=".")
        axes[i, 0].set(xlabel=_axis_label(x, units), ylabel=f"flapping [{flap['beta0'].display_unit}]",
                       title=f"{r} rotor flapping")
        sig = flap["inflow"]
        shown, factor = S.unit_in(units, sig.unit, "inflow")
        _plot(axes[i, 1], ds, x, f"{r}.{sig.key.removeprefix('ROTOR.')}", factor, "inflow", "-", units=units,
              marker=".")
        axes[i, 1].set(xlabel=_axis_label(x, units), ylabel=f"induced velocity [{shown}]",
                       title=f"{r} rotor inflow")
    for ax in axes.flat:
        ax.legend()
    fig.suptitle(_title(ds, "flapping and inflow"))
    caption(fig, "What to see: the trimmed disc tilts forward with speed (beta1c) against its blow-back, and "
            "the induced velocity falls as the rotor meets more air." if x == "speed_m_s" else
            f"What to see: how coning, the disc's tilt (beta1c, beta1s) and the inflow change with {_axis_label(x)}.")
    return fig


@styled
def draw_contour(ds, key: str = S.TOTAL_POWER.key, x: str | None = None, y: str | None = None,
                 units: str = "si"):
    """A contour map of the variable ``key`` of the sweep Dataset ``ds`` (default the total power; shown in
    display units, kW for W, deg for rad, or those of the unit system ``units``) over two dimensions ``x``
    and ``y`` (default the first two; any others at their first value). Points that did not converge are
    blank and marked with a cross."""
    dims = list(ds.dims)
    if len(dims) < 2:
        raise ValueError("a contour map needs a sweep of two axes or more")
    x, y = x or dims[0], y or dims[1]
    sub = ds.isel({d: 0 for d in dims if d not in (x, y)})
    z = np.asarray(sub[key].transpose(y, x).values, dtype=float)
    conv = np.asarray(sub["converged"].transpose(y, x).values).astype(bool)
    unit = str(ds[key].attrs.get("units", ""))
    shown, factor = _power_unit(units) if unit == "W" else S.unit_in(units, unit, key.rsplit("_", 1)[0])
    z = np.where(conv, z * factor, np.nan)
    fig = new_figure(8.0, 6.0)
    ax = fig.subplots()
    X, Y = np.meshgrid(np.asarray(sub[x].values) * _axis_unit(x, units)[1],
                       np.asarray(sub[y].values) * _axis_unit(y, units)[1])
    cs = ax.contourf(X, Y, z, levels=14, cmap="viridis")
    ax.contour(X, Y, z, levels=cs.levels, colors="k", linewidths=0.4)
    if (~conv).any():
        ax.plot(X[~conv], Y[~conv], "rx", label="not converged")
        ax.legend()
    fig.colorbar(cs, ax=ax, label=f"{key.rsplit('_', 1)[0]} [{shown}]")
    ax.set(xlabel=_axis_label(x, units), ylabel=_axis_label(y, units))
    fig.suptitle(_title(ds, f"{key.rsplit('_', 1)[0]} map"))
    caption(fig, f"What to see: how {key.rsplit('_', 1)[0]} changes over both axes at once; crosses mark "
            "points that did not converge.")
    return fig


def _fan_keys(ds) -> list[str]:
    keys = [S.TOTAL_POWER.key] if S.TOTAL_POWER.key in ds else []
    keys += [k for k, _, _ in trim_set(ds, "trim variable")]
    if S.MAX_REAL_EIGENVALUE.key in ds:
        keys.append(S.MAX_REAL_EIGENVALUE.key)
    return keys


def _display(ds, key: str) -> tuple[float, str, str]:
    """(factor, unit, name) to draw the Dataset variable ``key`` in (kW for power, deg for angles)."""
    unit = str(ds[key].attrs.get("units", ""))
    name = str(ds[key].attrs.get("long_name", key)).replace("_", " ")
    if unit == "W":
        return 1e-3, "kW", name
    return (180.0 / np.pi, "deg", name) if unit == "rad" else (1.0, unit, name)


@styled
def draw_fan(ds, keys: list[str] | None = None, x: str | None = None,
             bands: tuple[tuple[float, float], ...] = ((0.05, 0.95), (0.25, 0.75))):
    """Fan charts of a population ``ds`` (a sweep Dataset with a ``sample`` dimension): for each variable of ``keys``
    (default the total power, the trim variables and, with stability, the largest real eigenvalue) its median
    over the converged samples against ``x`` (default the first other dimension) and the quantile ``bands``
    shaded, in the units people read (kW, deg, SI otherwise); with no other dimension, the histogram over
    the samples."""
    from rotortrim.sweeps.population import statistics

    if "sample" not in ds.dims:
        raise ValueError("draw_fan: the Dataset has no sample dimension")
    keys = keys or _fan_keys(ds)
    others = [d for d in ds.dims if d != "sample"]
    x = x or (others[0] if others else None)
    qs = sorted({q for b in bands for q in b} | {0.5})
    stats = statistics(ds, qs)
    ncols = 2 if len(keys) == 4 else min(len(keys), 3)
    nrows = -(-len(keys) // ncols)
    fig = new_figure(5.0 * ncols, 4.0 * nrows)
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    for ax, key in zip(axes, keys, strict=False):
        f, unit, name = _display(ds, key)
        if x is None:
            ok = np.asarray(ds["converged"].values).astype(bool)
            ax.hist(np.asarray(ds[key].values, dtype=float)[ok] * f, bins=20)
            ax.set(xlabel=f"{name} [{unit}]", ylabel="samples")
            continue
        q = stats[key]
        sel = {d: 0 for d in others if d != x}
        xs = np.asarray(ds[x].values, dtype=float)
        for k, (lo, hi) in enumerate(bands):
            ax.fill_between(xs, q.sel(quantile=lo).isel(sel).values * f, q.sel(quantile=hi).isel(sel).values * f,
                            alpha=0.25 + 0.2 * k, lw=0, color="C0", label=f"{lo:.0%}-{hi:.0%}")
        ax.plot(xs, q.sel(quantile=0.5).isel(sel).values * f, "k-", lw=2, label="median")
        ax.set(xlabel=_axis_label(x), ylabel=f"{name} [{unit}]")
        ax.legend()
    for ax in axes[len(keys):]:
        ax.set_visible(False)
    fig.suptitle(f"{ds.attrs.get('aircraft', '')}: {ds.sizes['sample']} samples, quantiles of the converged "
                 f"trims ({int(ds['converged'].sum())}/{int(np.prod([ds.sizes[d] for d in ds.dims]))} converged)")
    return fig


def _save(fig, path: Path) -> str:
    save_figure(fig, path)
    return str(path)


def plot_sweep(ds, folder: str | os.PathLike, units: str = "si") -> list[str]:
    """Write the figures of the sweep Dataset ``ds`` (SI units) into ``folder`` (created): ``fig1.png``
    (:func:`draw_figure1`), and where the Dataset has the rotors' outputs (the built-in model's sweeps; a
    JSBSim sweep reports its mapping's trims only) ``power.png``, ``flapping.png`` and, for two axes or
    more, ``contour.png``; a population (a ``sample`` dimension): ``fan.png`` (:func:`draw_fan`); axes in the
    unit system ``units`` (:data:`rotortrim.signals.UNIT_SYSTEMS`: ``aviation`` draws knots, feet, fpm and hp;
    the fan charts stay SI). Returns the paths."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    if "sample" in ds.dims:  # a population: its fan charts
        return [_save(draw_fan(ds), out / "fan.png")]
    files = [_save(draw_figure1(ds, units=units), out / "fig1.png")]
    if S.TOTAL_POWER.key in ds:
        files += [_save(draw_power(ds, units=units), out / "power.png"),
                  _save(draw_flapping(ds, units=units), out / "flapping.png")]
        if len(ds.dims) >= 2 and all(ds.sizes[d] >= 2 for d in list(ds.dims)[:2]):
            files.append(_save(draw_contour(ds, units=units), out / "contour.png"))
    return files
