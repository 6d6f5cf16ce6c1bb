"""Sweep benchmarks (issue 10): continuation, zero guesses, a 1,647-point envelope on the local cores, and
the whole ``rotortrim trim --speed 30`` process.

Run with ``make bench`` (or ``python benchmarks/bench_sweep.py [--quick]``). Wall times are best and median
of several runs (compiled code cached and warmed up first); the machine may be shared, so read the median
against the best. Targets:

* 61 speeds 0..60 m/s with continuation: <= 2,500 rhs evaluations per point on average, every point
  converged, <= 0.6 s wall (serial, in one process);
* the same from zero guesses: <= 8,000 rhs evaluations per point on average;
* 61 speeds with continuation: <= 3 main-rotor revolutions per point on average (issue 21);
* 61 speeds x 9 altitudes x 3 masses (1,647 points) on the local cores: <= 3 s (issue 21; issue 10's was 30 s;
  measured 2.9-3.1 s on 2 cores with the modules' bytecode installed, 4.0-4.8 s without, 8.0 s before the twin was
  compiled: docs/performance.md);
* ``rotortrim trim --speed 30`` as a whole process: <= 0.5 s (median; needs ``rotortrim compile``, which
  ``make setup`` runs: without the compiled-ahead kernels a process loads numba, about 1 s).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

import numpy as np

from rotortrim import _jit
from rotortrim.sweeps import sweep

SPEEDS = np.arange(0.0, 61.0)
ALTITUDES = np.arange(0.0, 2001.0, 250.0)  # 9
MASSES = (1200.0, 1350.0, 1451.0)  # kg, up to bell206's gross mass
TARGET_SWEEP_REVS = 3.0  # revolutions per point with continuation (issue 21)
TARGET_ENVELOPE_S = 3.0  # the 1,647-point envelope on 2 cores (issue 21; issue 10 asked for 30 s)


def _summary(ds) -> dict:
    return {"points": int(ds["converged"].size), "converged": int(ds["converged"].sum()),
            "rhs_per_point": float(ds["rhs_evaluations"].mean()), "iterations_per_point": float(ds["iterations"].mean()),
            "revolutions_per_point": float(ds["revolutions"].mean())}


def bench_speed_sweep(repeat: int = 5, **kw) -> dict:
    _jit.load()  # numba's parallel kernels, as a long-running process ends up with (rotortrim.sim.aot, rule 3)
    sweep("bell206", speed=SPEEDS[:3], **kw)  # warm-up: kernels from the cache
    times, ds = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        ds = sweep("bell206", speed=SPEEDS, executor="serial", **kw)
        times.append(time.perf_counter() - t0)
    return {**_summary(ds), "wall_s_best": min(times), "wall_s_median": statistics.median(times)}


def bench_envelope() -> dict:
    t0 = time.perf_counter()
    ds = sweep("bell206", speed=SPEEDS, altitude=ALTITUDES, mass=MASSES, executor="processes")
    return {**_summary(ds), "wall_s": time.perf_counter() - t0, "executor": ds.attrs["executor"]}


def bench_trim_process(repeat: int = 11) -> dict:
    env = dict(os.environ)
    src = os.path.join(os.path.dirname(__file__), "..", "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [sys.executable, "-m", "rotortrim", "trim", "--speed", "30"]
    subprocess.run(cmd, env=env, capture_output=True, check=False)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, env=env, capture_output=True, check=False)
        times.append(time.perf_counter() - t0)
    floor = []
    for _ in range(repeat):  # what every process pays before any of our code: Python and numpy
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import numpy"], check=False)
        floor.append(time.perf_counter() - t0)
    status = subprocess.run(cmd[:3] + ["compile", "--status"], env=env, capture_output=True, text=True, check=False)
    return {"wall_s_best": min(times), "wall_s_median": statistics.median(times),
            "numpy_import_floor_s_best": min(floor), "numpy_import_floor_s_median": statistics.median(floor),
            "extension": status.stdout.strip() or status.stderr.strip()}


def main(quick: bool = False) -> dict:
    out = {"load_average": os.getloadavg()}
    c = out["continuation"] = bench_speed_sweep()
    z = out["from_zero"] = bench_speed_sweep(repeat=1 if quick else 3, continuation=False)
    t = out["trim_process"] = bench_trim_process()
    print(f"load average at start {out['load_average'][0]:.2f} (2 cores; above ~1 the figures are distorted)")
    print(f"61 speeds, continuation: {c['converged']}/{c['points']} converged, "
          f"{c['revolutions_per_point']:.2f} revolutions/point "
          f"(<= {TARGET_SWEEP_REVS:g}: {'PASS' if c['revolutions_per_point'] <= TARGET_SWEEP_REVS else 'FAIL'}), "
          f"{c['rhs_per_point']:.0f} rhs/point "
          f"(<= 2,500: {'PASS' if c['rhs_per_point'] <= 2500 else 'FAIL'}), {c['iterations_per_point']:.2f} it/point, "
          f"wall best {c['wall_s_best']:.3f} s, median {c['wall_s_median']:.3f} s "
          f"(<= 0.6 s: {'PASS' if c['wall_s_best'] <= 0.6 else 'FAIL'})")
    print(f"61 speeds, zero guesses: {z['converged']}/{z['points']} converged, "
          f"{z['revolutions_per_point']:.1f} revolutions/point, {z['rhs_per_point']:.0f} rhs/point "
          f"(<= 8,000: {'PASS' if z['rhs_per_point'] <= 8000 else 'FAIL'}), {z['iterations_per_point']:.2f} it/point, "
          f"wall best {z['wall_s_best']:.3f} s")
    print(f"rotortrim trim --speed 30 (whole process): best {t['wall_s_best']:.3f} s, median {t['wall_s_median']:.3f} s "
          f"(<= 0.5 s: {'PASS' if t['wall_s_median'] <= 0.5 else 'FAIL'}, on the median); floor 'import numpy' "
          f"best {t['numpy_import_floor_s_best']:.3f} s, median {t['numpy_import_floor_s_median']:.3f} s; "
          f"{t['extension']}")
    if not quick:
        e = out["envelope"] = bench_envelope()
        print(f"envelope 61 x 9 x 3 = {e['points']} points, {e['executor']}: {e['converged']} converged, "
              f"{e['revolutions_per_point']:.2f} revolutions/point, {e['rhs_per_point']:.0f} rhs/point, "
              f"wall {e['wall_s']:.1f} s (<= {TARGET_ENVELOPE_S:g} s: "
              f"{'PASS' if e['wall_s'] <= TARGET_ENVELOPE_S else 'FAIL'})")
    return out


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
