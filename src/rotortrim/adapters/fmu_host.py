"""The process an FMU runs in: :class:`rotortrim.adapters.fmi.FMUTrimProblem` never loads an FMU's
binary into its own process.

Why: an FMU is foreign native code. The pythonfmu-built FMUs drive the interpreter that loads them from
inside the binary, and loaded into rotortrim's process they corrupted its heap (glibc's "corrupted
double-linked list" at interpreter exit, in about 1 of 4 full test runs, after every test had passed;
NTNU-IHB/PythonFMU#228 reports the same). An FMU that crashes (SIGSEGV, abort) would take the trim with it.
In a process of its own, the FMU's crash is the failure of one run (the trim ends with status ``error``
and its best iterate), its state is discarded with the process, and rotortrim's process exits cleanly.

Protocol (one :class:`multiprocessing.connection.Connection` over a socket pair; the parent sends, the
host answers each message once):

1. ``("open", {"unzipped": DIR, "guid": ..., "model_identifier": ...})`` -> ``("ok", None)``; the FMU was
   extracted into ``DIR`` by the parent, which also removes it.
2. ``("run", plan)`` -> ``("ok", {"windows": [ndarray], "outputs": ndarray, "period_s": float,
   "window_steps": int, "steps": int})``: one hold-mode run from the FMU's reset state (the plan's keys:
   :meth:`Host.run`), or ``("error", type_name, message)``: the FMU failed; the host answers nothing more
   and the parent ends it (a failed FMU's instance is never reused or freed).
3. ``("close", None)`` -> ``("ok", None)``: the instance is terminated and freed; the host then exits.

End of the connection (the parent is gone): the host exits. The host ignores SIGINT (the terminal sends it
to the whole process group): the parent decides what an interrupt stops. Its standard output is the
parent's standard error, so what an FMU prints never mixes with a result written to standard output.

This module imports numpy and fmpy only (run as ``python -m rotortrim.adapters.fmu_host FD``).
"""

from __future__ import annotations

import math
import signal
import sys
import time
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

__all__ = ["Host", "main"]


class Host:
    """One FMU instance, created at the first run and reset before every later one."""

    def __init__(self, unzipped: str, guid: str, model_identifier: str):
        from fmpy.fmi2 import FMU2Slave

        self.fmu = FMU2Slave(guid=guid, unzipDirectory=unzipped, modelIdentifier=model_identifier,
                             instanceName="rotortrim")
        self.fmu.instantiate()
        self.fresh = True

    def _set(self, ref: int, kind: str, value: Any) -> None:
        if kind == "Boolean":
            self.fmu.setBoolean([ref], [bool(value)])
        elif kind in ("Integer", "Enumeration"):
            self.fmu.setInteger([ref], [int(round(float(value)))])
        else:
            self.fmu.setReal([ref], [float(value)])

    def run(self, plan: dict) -> dict:
        """One run. ``plan``: ``values`` [(value reference, type, value, is_input)] written in
        initialisation mode (inputs again after it), ``dt_s``, ``settle_steps`` (before the first
        window), ``spacing_steps`` (between window starts, 0: one window), ``windows``, ``period_s`` (or
        None: from ``rotor_speed_ref`` times ``rotor_speed_factor`` [rad/s] after settling),
        ``average_revolutions``, ``residual_refs``, ``output_refs``, ``timeout_s`` (wall time)."""
        fmu, dt = self.fmu, float(plan["dt_s"])
        if not self.fresh:
            fmu.reset()
        self.fresh = False
        deadline = time.monotonic() + float(plan["timeout_s"])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for ref, kind, value, _ in plan["values"]:
            self._set(ref, kind, value)
        fmu.exitInitializationMode()
        for ref, kind, value, is_input in plan["values"]:
            if is_input:
                self._set(ref, kind, value)
        res_refs, out_refs = list(plan["residual_refs"]), list(plan["output_refs"])
        clock = [0.0]

        def step(n: int, record: bool):
            acc, outs = np.zeros(len(res_refs)), np.zeros(len(out_refs))
            for k in range(n):
                fmu.doStep(currentCommunicationPoint=clock[0], communicationStepSize=dt)
                clock[0] += dt
                if record:
                    acc += fmu.getReal(res_refs)
                    if out_refs:
                        outs += fmu.getReal(out_refs)
                if k % 256 == 0 and time.monotonic() > deadline:
                    raise TimeoutError(f"an FMU run took longer than timeout_s = {plan['timeout_s']:g} s of "
                                       "wall time")
            return acc / max(n, 1), outs / max(n, 1)

        step(int(plan["settle_steps"]), False)
        period = plan["period_s"]
        if period is None:
            speed = fmu.getReal([plan["rotor_speed_ref"]])[0] * float(plan["rotor_speed_factor"])
            if not (math.isfinite(speed) and speed > 1e-9):
                raise RuntimeError(f"rotor speed {plan['rotor_speed_name']!r} = {speed!r} rad/s: no revolution "
                                   "period")
            period = 2.0 * math.pi / speed
        n_avg = max(1, round(float(plan["average_revolutions"]) * period / dt))
        spacing = int(plan["spacing_steps"])
        windows, outs = [], np.zeros(len(out_refs))
        for k in range(int(plan["windows"])):
            if k and spacing > n_avg:
                step(spacing - n_avg, False)
            a, outs = step(n_avg, True)
            windows.append(a)
        return {"windows": windows, "outputs": outs, "period_s": float(period), "window_steps": int(n_avg),
                "steps": int(round(clock[0] / dt))}

    def close(self) -> None:
        """Terminate and free the instance (the library stays loaded until the process ends)."""
        try:
            self.fmu.terminate()
        finally:
            self.fmu.fmi2FreeInstance(self.fmu.component)


def serve(conn: Connection) -> int:
    """Answer the parent's messages until ``close``, a failed FMU call or the end of the connection."""
    host: Host | None = None
    while True:
        try:
            kind, payload = conn.recv()
        except (EOFError, OSError):  # the parent is gone
            return 0
        try:
            if kind == "open":
                host = Host(payload["unzipped"], payload["guid"], payload["model_identifier"])
                conn.send(("ok", None))
            elif kind == "run":
                if host is None:
                    raise RuntimeError("run before open")
                conn.send(("ok", host.run(payload)))
            elif kind == "close":
                if host is not None:
                    host.close()
                conn.send(("ok", None))
                return 0
            else:
                raise ValueError(f"unknown message {kind!r}")
        except Exception as exc:  # the FMU failed: report it and wait for the parent to end this process
            conn.send(("error", type(exc).__name__, str(exc)))
            # no interpreter finalisation with a failed foreign instance in it (it may point into freed
            # memory): the parent kills this process; if the parent is gone, the end of the connection
            try:
                conn.recv()
            except (EOFError, OSError):
                pass
            return 1


def main(argv: list[str] | None = None) -> int:
    """Serve the parent over the connection whose file descriptor is ``argv[0]`` (default
    ``sys.argv[1:]``); returns the exit status (0 after ``close`` or the parent's end, 1 after a failure)."""
    args = sys.argv[1:] if argv is None else argv
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    conn = Connection(int(args[0]))
    try:
        return serve(conn)
    finally:
        conn.close()


if __name__ == "__main__":
    sys.exit(main())
