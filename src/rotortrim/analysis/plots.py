"""Figures: the convergence of a trim, like Friedman & Rand's figures 2 and 3.

Matplotlib's object API with the Agg canvas (no pyplot, no global backend switch, no display needed);
files are written to a temporary file in the target folder and renamed, never half-written.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from rotortrim import signals as S
from rotortrim._io import atomic_write


def _as_dict(result: Any) -> dict:
    if isinstance(result, dict):
        return result
    if hasattr(result, "to_dict"):
        return result.to_dict()
    raise TypeError(f"expected a trim result dict or a RotorcraftTrimResult, got {type(result).__name__}")


def _finite(v) -> float:
    return float(v) if v is not None and math.isfinite(float(v)) else math.nan


def _atomic_savefig(fig, path: Path) -> None:
    fmt = path.suffix.lstrip(".").lower() or "png"
    atomic_write(path, lambda fh: fig.savefig(fh, format=fmt, dpi=120), binary=True)


def plot_convergence(result: Any, path: str | os.PathLike, title: str | None = None) -> Path:
    """Draw the convergence of a trim and write it to ``path`` (PNG; the suffix picks another format).

    Upper panel: the six trim variables [deg] at each iterate. Lower panel: ``|residual|`` of the six
    accelerations at each iterate on a log scale, the residual norm and the convergence threshold epsilon.

    Parameters
    ----------
    result : dict or RotorcraftTrimResult
        :meth:`RotorcraftTrimResult.to_dict` output (with ``history``) or the result itself.
    path : file to write
    title : optional title; default: aircraft, speed, and the outcome
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    d = _as_dict(result)
    history = d.get("history") or []
    if not history:
        raise ValueError("the trim result has no history to plot (to_dict(include_history=True))")
    path = Path(path)
    its = [int(h["iteration"]) for h in history]

    fig = Figure(figsize=(8.0, 7.5))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)

    units = d.get("units", {})
    for key in history[0]["variables"]:
        ys = [_finite(h["variables"].get(key)) for h in history]
        unit = units.get(key, "")
        name = key.removesuffix("_" + S.unit_suffix(unit)) if unit else key
        ax1.plot(its, ys, marker="o", ms=4, label=f"{name.replace('_', ' ')} [{unit}]" if unit else name)
    ax1.set_ylabel("trim variable")
    ax1.grid(True, alpha=0.3)
    ax1.legend(loc="best", fontsize=8, ncol=2)

    tiny = 1e-300
    for key in history[0]["residuals"]:
        ys = [abs(_finite(h["residuals"].get(key))) for h in history]
        ys = [y if y > 0 else tiny if y == 0 else math.nan for y in ys]
        unit = units.get(key, "")
        name = key.removesuffix("_" + S.unit_suffix(unit)) if unit else key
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
    ax2.set_ylabel("|residual acceleration|")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(loc="best", fontsize=8, ncol=2)
    ax2.set_xticks(its if len(its) <= 25 else its[:: max(1, len(its) // 20)])

    if title is None:
        c = d.get("condition") or {}
        outcome = (f"converged in {d.get('iterations')} iterations" if d.get("converged")
                   else f"not converged ({d.get('status')})")
        title = f"{d.get('aircraft', 'trim')}: {c.get('speed_m_s', 0):g} m/s - {outcome}"
    fig.suptitle(title)
    fig.tight_layout()
    _atomic_savefig(fig, path)
    return path


__all__ = ["plot_convergence"]
