"""The reproduction's files: run every experiment, check the claims, write the figures and summaries.

Every file goes through :func:`rotortrim._io.atomic_write` (never half-written, the user's umask), the
figures through :func:`rotortrim.analysis.style.save_figure`.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from rotortrim._io import atomic_write_text
from rotortrim.aircraft import Aircraft
from rotortrim.analysis.style import DPI, save_figure
from rotortrim.problems.rotorcraft import SOLVER_DEFAULTS, TrimSettings
from rotortrim.solver.result import to_jsonable

from . import claims as C
from . import experiments as E
from .claims import PAPER, PaperResult
from .experiments import SWEEP_SPEEDS, resolve_aircraft

__all__ = ["PARTIAL_MARKER", "reproduce", "robustness_table", "settings_line", "summary_text", "write_figure"]

#: The file that marks an output folder as incomplete: written first, removed when the whole set is written.
PARTIAL_MARKER = "PARTIAL"


def _write_text(path: str | os.PathLike, text: str) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, text)


def write_figure(result: PaperResult, path: str | os.PathLike, dpi: int = DPI) -> Path:
    """Draw the figure of ``result`` (:func:`.figures.figure`) into the PNG file ``path`` at ``dpi`` dots
    per inch (default 110), atomically, creating the folder; returns the path."""
    from .figures import figure  # matplotlib only when a figure is drawn

    fig = figure(result)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=dpi)
    return Path(path)


def robustness_table(r: PaperResult) -> str:
    """Plain-text table of ``r``, a :func:`.claims.robustness` result: one row per case (converged,
    iterations, simulations, right-hand-side evaluations, residual norm, status)."""
    head = ("case", "converged", "iterations", "simulations", "rhs evals", "norm", "status")
    body = [(row["case"], "yes" if row["converged"] else "NO", str(row["iterations"]), str(row["simulations"]),
             str(row["rhs_evaluations"]), f"{row['residual_norm']:.2e}", row["status"]) for row in r.data["rows"]]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]

    def line(cells):
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths, strict=True)))

    out = [line(head), line(["-" * w for w in widths])] + [line(b) for b in body]
    return "\n".join(out) + "\n"


def settings_line(settings: TrimSettings | None = None) -> str:
    """One line: the trim settings the experiments use (run lengths in revolutions from ``settings``,
    default the paper's method :data:`~.experiments.PAPER_SETTINGS`; solver options from :data:`SOLVER_DEFAULTS`
    with :data:`~.experiments.PAPER_SOLVER` over them)."""
    s = settings or E.PAPER_SETTINGS
    solver = ", ".join(f"{k}={v}" for k, v in {**SOLVER_DEFAULTS, **E.PAPER_SOLVER}.items())
    return (f"trim settings (the paper's method): {s.cold_revolutions} cold / {s.warm_revolutions} warm revolutions, averaged over "
            f"the last {s.average_revolutions}, {s.integrator} with {s.steps_per_rev} steps per revolution; "
            f"{solver}")


def summary_text(results: Sequence[PaperResult], header: str = "") -> str:
    """The text summary of ``results``: ``header`` (if not empty), each result's
    :meth:`~.claims.PaperResult.summary_lines`, then the overall verdict."""
    lines = [header] if header else []
    for r in results:
        lines += r.summary_lines()
        lines.append("")
    n_pass = sum(r.passed for r in results)
    known = [r for r in results if not r.passed and _known(r)]
    tail = ""
    if known and len(known) == len(results) - n_pass:
        tail = (f"; {'the one that fails differs' if len(known) == 1 else 'those that fail differ'} from the paper "
                "for a known reason, below")
    lines.append(f"overall: {'PASS' if n_pass == len(results) else 'FAIL'} ({n_pass}/{len(results)} results "
                 f"pass{tail})")
    for r in known:
        lines.append(f"known difference, {r.key}: {C.KNOWN_DIFFERENCES[r.key][1]}")
    return "\n".join(lines) + "\n"


def _known(result: PaperResult) -> bool:
    """Whether every check ``result`` fails is one of :data:`.claims.KNOWN_DIFFERENCES` (its start)."""
    if result.key not in C.KNOWN_DIFFERENCES:
        return False
    start = C.KNOWN_DIFFERENCES[result.key][0]
    failed = [name for name, ok in result.checks.items() if not ok]
    return bool(failed) and all(name.startswith(start) for name in failed)


def _figure1_sweep(ac: Aircraft, path: Path, say: Callable[[str], Any]) -> str | None:
    """Figure 1 as the sweep draws it (:func:`rotortrim.analysis.sweep_plots.draw_figure1`: the six trim
    variables and the six residual accelerations against speed), every speed of :data:`SWEEP_SPEEDS` [m/s]
    from a zero guess as in the paper; written to ``path``. None (and nothing written) without xarray."""
    try:
        from rotortrim.analysis.sweep_plots import draw_figure1
        from rotortrim.sweeps import sweep
    except ImportError:  # pragma: no cover - without the sweep extra
        return None
    say("fig1: trim variables and residuals versus speed (sweep) ...")
    ds = sweep(ac, speed=list(SWEEP_SPEEDS), continuation=False, executor="serial")
    fig = draw_figure1(ds)
    save_figure(fig, path)
    return str(path)


def reproduce(
    out_dir: str | os.PathLike = "out/paper",
    *,
    aircraft: Aircraft | str | None = None,
    progress: Callable[[str], Any] | None = None,
) -> dict:
    """Run every experiment and write ``fig1.png``, ``fig1_sweep.png`` (figure 1 as ``rotortrim sweep
    --plot`` draws it), ``fig2.png`` ... ``fig7.png``, ``robustness.txt``, ``summary.txt`` and
    ``summary.json`` into ``out_dir`` (each file atomically).

    ``aircraft`` is what :func:`.experiments.resolve_aircraft` takes (``None``: the paper's model, bell206 without its
    flap stops); ``progress``, if
    given, is called with one line of text before and after each experiment.

    Returns the summary: ``paper``, ``aircraft``, ``passed`` (all results pass), ``elapsed_s``,

    ``trim_settings``, ``solver_defaults``, ``results`` (key -> :meth:`PaperResult.to_dict` without data),
    ``files`` and ``text`` (the text summary). ``summary.json`` holds the same with the data, less ``text``.

    While it runs, and after an interruption (Ctrl-C, SIGTERM) or an error, the file ``out_dir/PARTIAL``
    says that the set is incomplete and lists the files of this run that are complete; it is removed once
    every file has been written.
    """
    t0 = time.perf_counter()
    started = time.ctime()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ac = resolve_aircraft(aircraft)
    files: list[str] = []
    marker = out / PARTIAL_MARKER

    def mark(status: str) -> None:
        """The PARTIAL marker: why the set is incomplete and which files of this run are complete."""
        done = "".join(f"  {os.path.basename(f)}\n" for f in files) or "  (none)\n"
        atomic_write_text(marker, f"rotortrim paper: INCOMPLETE: {status}.\nStarted {started}; files of "
                          f"this run written so far:\n{done}Any other file here is from an earlier run.\n")

    mark("running (a run that stopped without finishing leaves this file)")
    try:
        summary = _reproduce(out, ac, progress, files, t0)
    except BaseException as exc:  # KeyboardInterrupt, SIGTERM (rotortrim._longrun.Terminated), errors
        reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"stopped by {type(exc).__name__}: {exc}"
        try:
            mark(reason)
        except OSError:
            pass
        raise
    marker.unlink(missing_ok=True)
    return summary


def _reproduce(out: Path, ac: Aircraft, progress, files: list[str], t0: float) -> dict:
    """The body of :func:`reproduce`: each file's path is appended to ``files`` once it is complete."""
    from .figures import has_figure

    say = progress or (lambda msg: None)
    steps: list[tuple[str, Callable[[], PaperResult]]] = [
        ("fig1: speed sweep", lambda: C.speed_sweep(aircraft=ac)),
        ("fig2: hover from zero", lambda: C.convergence(0.0, aircraft=ac)),
        ("fig3: 50 m/s from zero", lambda: C.convergence(50.0, aircraft=ac)),
        ("fig4: 50 m/s from swapped guesses", lambda: C.swapped_guesses(50.0, aircraft=ac)),
        ("fig5: hover released into free flight", lambda: C.free_flight(aircraft=ac)),
        ("fig6: autorotation in hover", lambda: C.autorotation(aircraft=ac)),
        ("fig7: iterations versus epsilon", lambda: C.epsilon_sweep(aircraft=ac)),
        ("robustness", lambda: C.robustness(aircraft=ac)),
        ("physics: trimmed hover", lambda: C.hover_physics(aircraft=ac)),
    ]
    results: list[PaperResult] = []
    for label, fn in steps:
        say(f"{label} ...")
        r = fn()
        results.append(r)
        if has_figure(r):
            files.append(str(write_figure(r, out / f"{r.key}.png")))
        say(f"{label}: {'PASS' if r.passed else 'FAIL'} ({r.elapsed_s:.1f} s)")
    fig1 = _figure1_sweep(ac, out / "fig1_sweep.png", say)
    if fig1 is not None:
        files.append(fig1)
    rob = next(r for r in results if r.key == "robustness")
    _write_text(out / "robustness.txt", f"{rob.title} ({ac.name})\n\n" + robustness_table(rob))
    files.append(str(out / "robustness.txt"))
    header = f"{PAPER}\nreproduced on {ac.name} ({ac.source})\n{settings_line()}\n"
    text = summary_text(results, header)
    _write_text(out / "summary.txt", text)
    files.append(str(out / "summary.txt"))
    passed = all(r.passed for r in results)
    elapsed = time.perf_counter() - t0
    head = {
        "paper": PAPER,
        "aircraft": ac.name,
        "passed": passed,
        "elapsed_s": elapsed,
        "trim_settings": E.PAPER_SETTINGS.to_dict(),
        "solver_defaults": {**SOLVER_DEFAULTS, **E.PAPER_SOLVER},
    }
    json_path = out / "summary.json"
    full = {**head, "results": {r.key: r.to_dict(include_data=True) for r in results}, "files": [*files, str(json_path)]}
    _write_text(json_path, json.dumps(to_jsonable(full), indent=1, allow_nan=False) + "\n")
    files.append(str(json_path))
    return {**head, "results": {r.key: r.to_dict(include_data=False) for r in results}, "files": files,
            "text": text}
