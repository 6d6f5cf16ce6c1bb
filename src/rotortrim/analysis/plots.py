"""Figures: the convergence of a trim, like Friedman & Rand's figures 2 and 3.

Matplotlib's object API with the Agg canvas (no pyplot, no global backend switch, no display needed);
files are written to a temporary file in the target folder and renamed, never half-written.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim import signals as S
from rotortrim.analysis.style import COLORS, caption, new_figure, save_figure, styled
from rotortrim.problems.axes import DEFAULT_AXES

#: Signals whose keys a trim result carries, to find a unit where the result has no ``units`` map.
_KNOWN = (*(a.signal for a in DEFAULT_AXES), *S.ACCELERATIONS, *S.DRIVETRAIN_OUTPUTS, *S.CONTROLS)
#: Key suffix -> unit (``m_s2`` -> ``m/s^2``), longest first.
_SUFFIX_UNIT = dict(sorted(((sfx, u) for u, sfx in S.UNIT_SUFFIX.items() if sfx), key=lambda t: -len(t[0])))


def _as_dict(result: Any) -> dict:
    if isinstance(result, dict):
        return result
    if hasattr(result, "to_dict"):
        return result.to_dict()
    raise TypeError(f"expected a trim result dict or a RotorcraftTrimResult, got {type(result).__name__}")


def _finite(v) -> float:
    return float(v) if v is not None and math.isfinite(float(v)) else math.nan


def _unit(key: str, units: dict) -> str:
    """The unit of ``key``: from the result's ``units`` map, else the signal table, else the key's suffix."""
    if key in units:
        return units[key]
    for sig in _KNOWN:
        if key == sig.display_key:
            return sig.display_unit
        if key == sig.key:
            return sig.unit
    for sfx, unit in _SUFFIX_UNIT.items():
        if key.endswith("_" + sfx):
            return unit
    return ""


def _name(key: str, unit: str) -> str:
    """``key`` without its unit suffix (``collective_deg`` -> ``collective``)."""
    return key.removesuffix("_" + S.unit_suffix(unit)) if unit else key


def _axis_label(name: str, units: list[str]) -> str:
    u = ", ".join(dict.fromkeys(x for x in units if x))
    return f"{name} [{u}]" if u else name


def describe_condition(d: dict) -> str:
    """The flight condition of a trim result dict, with units: speed, climb, sideslip, altitude and mass
    always; lateral speed when not zero; density and temperature when given (ISA otherwise).

    ``d`` is the dict of :meth:`~rotortrim.problems.result.RotorcraftTrimResult.to_dict`: its
    ``condition`` keyed by SI key (``speed_m_s`` ...) and ``aircraft.mass_kg``; missing entries are left
    out (the always-shown ones as 0).
    Returns one line, e.g. ``"speed 50 m/s, climb 0 m/s, sideslip 0 deg, altitude 0 m, mass 1451 kg"``.
    """

    c = d.get("condition") or {}
    parts = []
    for sig in S.CONDITION:
        v = c.get(sig.key)
        always = sig.name in ("speed", "climb", "sideslip", "altitude")
        if v is None and always:
            v = 0.0
        if v is None or (not always and sig.name == "lateral_speed" and v == 0):
            continue
        parts.append(f"{sig.name.replace('_', ' ')} {float(v):g} {sig.unit}")
    ac = d.get("aircraft")
    mass = ac.get("mass_kg") if isinstance(ac, dict) else None
    if mass is not None:
        parts.append(f"mass {float(mass):g} {_unit('mass_kg', {})}")
    return ", ".join(parts)


@styled
def plot_convergence(result: Any, path: str | os.PathLike, title: str | None = None) -> Path:
    """Draw the convergence of a trim and write it to ``path`` (PNG; the suffix picks another format).

    Upper panel: the six trim variables [deg] at each iterate. Lower panel: ``|residual|`` of the six
    accelerations at each iterate on a log scale, the residual norm and the convergence threshold epsilon.

    Parameters
    ----------
    result : dict or RotorcraftTrimResult
        :meth:`RotorcraftTrimResult.to_dict` output (with ``history``) or the result itself.
    path : file to write
    title : optional title; default: the aircraft, the flight condition with units (speed, climb,
        sideslip, altitude, mass; lateral speed, density and temperature where given) and the outcome
    """
    d = _as_dict(result)
    history = d.get("history") or []
    if not history:
        raise ValueError("the trim result has no history to plot (to_dict(include_history=True))")
    path = Path(path)
    its = [int(h["iteration"]) for h in history]

    fig = new_figure(8.0, 7.5)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)

    units = d.get("units") or {}
    var_units = []
    for key in history[0]["variables"]:
        ys = [_finite(h["variables"].get(key)) for h in history]
        unit = _unit(key, units)
        var_units.append(unit)
        name = _name(key, unit).replace("_", " ")
        ax1.plot(its, ys, marker="o", ms=4, label=f"{name} [{unit}]" if unit else name)
    ax1.set_ylabel(_axis_label("trim variable", var_units))
    ax1.legend(loc="best", ncol=2)

    tiny = 1e-300
    res_units = []
    for key in history[0]["residuals"]:
        ys = [abs(_finite(h["residuals"].get(key))) for h in history]
        ys = [y if y > 0 else tiny if y == 0 else math.nan for y in ys]
        unit = _unit(key, units)
        res_units.append(unit)
        name = _name(key, unit)
        ax2.semilogy(its, ys, marker=".", lw=1, label=f"|{name}| [{unit}]" if unit else f"|{name}|")
    norms = [_finite(h.get("residual_norm")) for h in history]
    ax2.semilogy(its, [n if n > 0 else math.nan for n in norms], color="k", lw=2.2, marker="o", ms=5,
                 label="norm")
    eps = d.get("epsilon")
    if eps is not None and eps > 0:
        ax2.axhline(eps, color="k", ls="--", lw=1, label=f"epsilon = {eps:g}")
    finite = [y for line in ax2.get_lines() for y in line.get_ydata() if math.isfinite(y) and y > tiny]
    if finite:
        lo = min(min(finite), eps if eps else min(finite))
        ax2.set_ylim(lo / 10.0, max(finite) * 10.0)
    ax2.set_xlabel("iteration")
    ax2.set_ylabel(_axis_label("|residual acceleration|", res_units))
    ax2.legend(loc="best", ncol=2)
    ax2.set_xticks(its if len(its) <= 25 else its[:: max(1, len(its) // 20)])

    if title is None:
        ac = d.get("aircraft")
        name = ac.get("name", "trim") if isinstance(ac, dict) else (ac or "trim")
        outcome = (f"converged in {d.get('iterations')} iterations" if d.get("converged")
                   else f"not converged ({d.get('status')})")
        title = f"{name}: {describe_condition(d)}\n{outcome}"
    fig.suptitle(title)
    return save_figure(fig, path)


__all__ = ["describe_condition", "draw_body_rates", "plot_body_rates", "plot_convergence", "rate_series", "revolution_mean"]


def _rate_key(sig: S.Signal) -> str:
    """``p_deg_s``: a body rate's key in deg/s."""
    return f"{sig.name}_{S.unit_suffix('deg/s')}"


def _mean_key(sig: S.Signal) -> str:
    """``p_mean_deg_s``: the key of a body rate's one-revolution moving mean in deg/s."""
    return f"{sig.name}_mean_{S.unit_suffix('deg/s')}"


def revolution_mean(values: np.ndarray, n: int) -> np.ndarray:
    """The centred moving mean of ``values`` (one row per step, any columns) over ``n`` steps (one rotor
    revolution): the rigid-body motion without the rotor's n/rev (every harmonic of the revolution averages
    out exactly); NaN within half a revolution of either end."""
    values = np.asarray(values, dtype=float)
    out = np.full(values.shape, np.nan)
    if n < 1 or values.shape[0] < n:
        return out
    c = np.cumsum(np.concatenate([np.zeros((1, *values.shape[1:])), values]), axis=0)
    means = (c[n:] - c[:-n]) / n  # the mean of values[i : i + n], centred on i + (n - 1) / 2
    start = (n - 1) // 2
    out[start : start + means.shape[0]] = means
    return out


def rate_series(flight, label: str) -> dict:
    """The body rates of a flight from trim (:class:`rotortrim.flight.free.FlightResult`) as plain data for
    :func:`draw_body_rates`: ``{"label", "t_s", "p_deg_s", "q_deg_s", "r_deg_s"}`` and, where the flight
    says its steps per revolution, their one-revolution means ``p_mean_deg_s`` ... (:func:`revolution_mean`)
    (lists; the hold included, at negative times)."""
    rates = flight.rates_deg_s
    sigs = S.BODY_STATES[3:6]
    out = {"label": label, S.FLIGHT_TIME.key: flight.time_s.tolist(),
           **{_rate_key(sig): rates[:, j].tolist() for j, sig in enumerate(sigs)}}
    n = int(getattr(flight, "meta", {}).get("steps_per_rev", 0) or 0)
    if n > 0:
        means = revolution_mean(rates, n)
        out |= {_mean_key(sig): means[:, j].tolist() for j, sig in enumerate(sigs)}
    return out


@styled
def draw_body_rates(series: list[dict], title: str | None = None, threshold_deg_s: float | None = None):
    """A figure like Friedman & Rand's figure 5: roll, pitch and yaw rate [deg/s] against the time from the
    release [s], one panel per rate, one colour per series of :func:`rate_series`: the rates as sampled
    (thin, light: the rotor's n/rev shows as a band) and, where the series has them, their one-revolution
    means (thick: the body's motion); ``threshold_deg_s`` [deg/s] draws +-that rate as dotted lines; ``title``
    the figure's title (none by default). Returns the matplotlib ``Figure`` (Agg canvas)."""
    fig = new_figure(8.0, 7.4)
    axes = fig.subplots(3, 1, sharex=True)
    rate_sigs = S.BODY_STATES[3:6]
    means = any(_mean_key(rate_sigs[0]) in s for s in series)
    for ax, sig in zip(axes, rate_sigs, strict=True):
        for k, s in enumerate(series):
            color = COLORS[k % len(COLORS)]
            ax.plot(s[S.FLIGHT_TIME.key], s[_rate_key(sig)], lw=0.6, alpha=0.35 if means else 1.0, color=color,
                    label=None if means else s["label"])
            if _mean_key(sig) in s:
                ax.plot(s[S.FLIGHT_TIME.key], s[_mean_key(sig)], lw=2.0, color=color,
                        linestyle=("-", "--", "-.", ":")[k % 4], label=f"{s['label']} (revolution mean)")
        if threshold_deg_s is not None:
            for v in (threshold_deg_s, -threshold_deg_s):
                ax.axhline(v, color="0.5", ls=":", lw=0.8)
        ax.axvline(0.0, color="0.7", lw=0.8)
        ax.set_ylabel(f"{sig.name} [deg/s]")
    axes[0].legend(loc="best")
    axes[-1].set_xlabel(f"time from release [{S.FLIGHT_TIME.unit}]")
    if title:
        fig.suptitle(title)
    caption(fig, "What to see: the thick lines, each rate's mean over one rotor revolution, are the body's "
            "motion after the release (t = 0); the thin bands around them are the rotor's n/rev vibration."
            if means else "What to see: the body's rates after the release at t = 0.")
    return fig


def plot_body_rates(series: list[dict], path: str | os.PathLike, title: str | None = None,
                    threshold_deg_s: float | None = None) -> Path:
    """Write :func:`draw_body_rates` of ``series`` to ``path`` (PNG, PDF or SVG by its suffix), atomically;
    ``title`` and ``threshold_deg_s`` [deg/s] as there."""
    return save_figure(draw_body_rates(series, title, threshold_deg_s), path)
