"""Long runs stay in the user's hands: compiled loops run in chunks, SIGTERM becomes an exception, and a
run longer than a few seconds shows its progress on a terminal.

* :func:`run_in_chunks` cuts a compiled loop of many steps into chunks of about a tenth of a second each, so
  that Python regains control between them: Ctrl-C (``KeyboardInterrupt``) and SIGTERM (:class:`Terminated`,
  once :func:`terminate_raises` is active) stop any run within a second, and every ``finally`` and
  ``except BaseException`` on the way out runs (the atomic writer removes its temporary file). The chunks
  do not change the result: the compiled loop carries all its state in the arrays it is given.
* :func:`terminate_raises` turns SIGTERM into :class:`Terminated` (a ``KeyboardInterrupt``) while active.
* :func:`show_progress` makes :func:`report` draw a tqdm progress bar on a terminal (stderr, only if it is
  one) once a run has taken longer than a couple of seconds.

This module imports nothing from the package: every layer may use it.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from typing import TextIO

__all__ = ["Terminated", "report", "run_in_chunks", "show_progress", "terminate_raises"]

#: A run of at most this many steps is one chunk (a trim's runs: a few hundred steps).
SINGLE_CHUNK_STEPS = 4096
#: The first chunk of a longer run [steps]; later chunks are sized to :data:`CHUNK_SECONDS`.
FIRST_CHUNK_STEPS = 256
#: Wall time [s] aimed at per chunk: Python regains control this often.
CHUNK_SECONDS = 0.1
#: A run shows progress on a terminal once it has run this long [s].
PROGRESS_AFTER_S = 2.0


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised as an exception (by :func:`terminate_raises`) so that clean-up code runs."""


@contextlib.contextmanager
def terminate_raises() -> Iterator[None]:
    """While active (in the main thread), SIGTERM raises :class:`Terminated` instead of killing the process
    outright; the previous handler is restored on exit. Elsewhere than the main thread: no effect."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Terminated(f"terminated by signal {signum}")

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


#: Steps of a :func:`show_progress` bar (its fraction is drawn in thousandths).
_STEPS = 1000


class _Progress:
    """One line of progress on a terminal (a tqdm bar, erased at the end), after :data:`PROGRESS_AFTER_S`
    seconds."""

    def __init__(self, label: str, stream: TextIO, after_s: float) -> None:
        from tqdm import tqdm

        self.after_s = after_s
        self.t0 = time.perf_counter()
        self.shown = False
        self.bar = tqdm(total=_STEPS, desc=label, file=stream, delay=after_s, leave=False, mininterval=0.25,
                        bar_format="{desc}: {postfix} |{bar:20}| {elapsed} elapsed, {remaining} left (Ctrl-C stops)",
                        dynamic_ncols=True)

    def update(self, fraction: float, text: str) -> None:
        n = min(_STEPS, max(0, round(fraction * _STEPS)))
        self.bar.set_postfix_str(text, refresh=False)
        self.bar.update(n - self.bar.n)
        if not self.shown and time.perf_counter() - self.t0 >= self.after_s:  # the first report: drawn at once
            self.bar.refresh()
            self.shown = True

    def close(self) -> None:
        self.bar.close()


_active: list[_Progress] = []


@contextlib.contextmanager
def show_progress(label: str, stream: TextIO | None = None, after_s: float = PROGRESS_AFTER_S) -> Iterator[None]:
    """While active, :func:`report` draws progress as one line on ``stream`` (default stderr) once the
    block has run ``after_s`` seconds, and only if ``stream`` is a terminal; the line is erased on exit.

    Parameters
    ----------
    label : str
        The line's prefix, e.g. ``"rotortrim simulate"``.
    stream : file, optional
        Where to draw (default ``sys.stderr``).
    after_s : float, optional
        Seconds [s] before anything is shown (default :data:`PROGRESS_AFTER_S`).
    """
    stream = sys.stderr if stream is None else stream
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    if not tty:
        yield
        return
    p = _Progress(label, stream, after_s)
    _active.append(p)
    try:
        yield
    finally:
        _active.remove(p)
        p.close()


def report(fraction: float, text: str) -> None:
    """Tell the innermost :func:`show_progress` block how far the work is: ``fraction`` done (0..1,
    dimensionless) and ``text`` to show (e.g. ``"run 40% (400/1000 revolutions)"``). No effect outside one."""
    if _active:
        _active[-1].update(fraction, text)


def run_in_chunks(step: Callable[[int, int], int], n_steps: int, unit_steps: int = 1, unit: str = "steps") -> int:
    """Call ``step(begin, end)`` over consecutive chunks covering ``0..n_steps`` (steps) and return the sum of
    what it returns, negated (and stopped early) when a chunk returns a negative count.

    A run of at most :data:`SINGLE_CHUNK_STEPS` steps is one call. A longer one starts with
    :data:`FIRST_CHUNK_STEPS` steps and sizes the next chunks to about :data:`CHUNK_SECONDS` each, so that
    ``KeyboardInterrupt`` (and :class:`Terminated`) reach the caller within a fraction of a second, and
    reports its progress (:func:`report`) in ``unit`` (``unit_steps`` steps each, e.g. one revolution).

    Parameters
    ----------
    step : callable
        ``step(begin, end) -> count`` runs steps ``begin`` to ``end - 1`` (compiled code).
    n_steps : int
        Steps in the whole run.
    unit_steps : int, optional
        Steps per progress unit (default 1).
    unit : str, optional
        Name of the progress unit (default ``"steps"``).
    """
    if n_steps <= SINGLE_CHUNK_STEPS:
        return step(0, n_steps)
    total = 0
    begin = 0
    size = FIRST_CHUNK_STEPS
    while begin < n_steps:
        end = min(n_steps, begin + size)
        t0 = time.perf_counter()
        n = step(begin, end)
        dt = time.perf_counter() - t0
        if n < 0:
            return -(total - n)
        total += n
        done = end - begin
        begin = end
        # the next chunk: about CHUNK_SECONDS, growing at most 4x at a time
        size = max(FIRST_CHUNK_STEPS, min(4 * done, int(done * CHUNK_SECONDS / max(dt, 1e-6))))
        if _active:
            report(begin / n_steps, f"{100.0 * begin / n_steps:.0f}% ({begin // unit_steps:,}/"
                   f"{n_steps // unit_steps:,} {unit})")
    return total
