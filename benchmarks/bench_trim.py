"""Trim benchmarks: one whole trim of bell206 and of bo105 from a zero guess at hover and at 50 m/s (library
defaults).

Run with ``make bench`` (or ``python benchmarks/bench_trim.py``). Reported per trim: wall time (best and
median of several, compiled code cached and warmed up first; the time includes building the problem, as a
user's call to ``trim`` does), iterations, simulations (hold-mode runs) and right-hand-side evaluations.
Targets: <= 0.1 s and <= 15,000 right-hand-side evaluations per trim.
"""

from __future__ import annotations

import statistics
import time

from rotortrim import _jit
from rotortrim.aircraft import load_aircraft
from rotortrim.problems.front import trim
from rotortrim.sim.condition import FlightCondition

TARGET_WALL_S = 0.1
TARGET_RHS = 15_000
CASES = (("hover", FlightCondition()), ("50 m/s", FlightCondition(speed_m_s=50.0)))


def bench_case(aircraft, condition: FlightCondition, repeat: int = 9) -> dict:
    trim(aircraft, condition)  # warm-up: numba cache load / compile, first-touch allocations
    times = []
    res = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = trim(aircraft, condition)
        times.append(time.perf_counter() - t0)
    d = res.to_dict(include_history=False)
    best = min(times)
    return {
        "converged": d["converged"],
        "iterations": d["iterations"],
        "residual_norm": d["residual_norm"],
        "simulations": d["simulations"],
        "rhs_evaluations": d["rhs_evaluations"],
        "revolutions": d["revolutions"],
        "rhs_per_simulation": d["rhs_evaluations"] / max(d["simulations"], 1),
        "wall_s_best": best,
        "wall_s_median": statistics.median(times),
        "solver_s_last": d["elapsed_s"],
        "repeat": repeat,
        "wall_pass": best <= TARGET_WALL_S,
        "rhs_pass": d["rhs_evaluations"] <= TARGET_RHS,
    }


def main(repeat: int = 9, aircraft: str = "bell206") -> dict:
    """Benchmark the trims of ``aircraft`` (a built-in name), ``repeat`` times each; prints and returns them."""
    ac = load_aircraft(aircraft)
    numba = _jit.load()  # numba's parallel kernels (a process with several threads buys them; rotortrim.sim.aot)
    threads = numba.get_num_threads()
    out: dict = {"targets": {"wall_s": TARGET_WALL_S, "rhs_evaluations": TARGET_RHS}, "threads": threads,
                 "cases": {}, "single_thread_s": {}}
    for name, fc in CASES:
        out["cases"][name] = bench_case(ac, fc, repeat=repeat)
    # for reference: the same trims with the batch kernel on one thread, i.e. on the kernels compiled ahead of
    # time when they are built (a one-thread process uses them; on a busy machine a parallel batch waits for
    # its slowest thread, so one thread can be faster)
    if threads > 1:
        numba.set_num_threads(1)
        try:
            for name, fc in CASES:
                out["single_thread_s"][name] = bench_case(ac, fc, repeat=repeat)["wall_s_best"]
        finally:
            numba.set_num_threads(threads)
    print(f"{aircraft}:")
    print(f"{'case':<8} {'conv':>4} {'iter':>4} {'runs':>5} {'revs':>5} {'rhs evals':>9} {'best s':>8} {'median s':>8}  "
          f"targets: <= {TARGET_WALL_S:g} s, <= {TARGET_RHS:,} rhs")
    for name, r in out["cases"].items():
        print(f"{name:<8} {'yes' if r['converged'] else 'NO':>4} {r['iterations']:>4} {r['simulations']:>5} "
              f"{r['revolutions']:>5} "
              f"{r['rhs_evaluations']:>9} {r['wall_s_best']:>8.4f} {r['wall_s_median']:>8.4f}  "
              f"time {'PASS' if r['wall_pass'] else 'FAIL'}, rhs {'PASS' if r['rhs_pass'] else 'FAIL'}")
    if out["single_thread_s"]:
        print("one thread (the compiled-ahead kernels when built; for reference): " + ", ".join(
            f"{name} {t:.4f} s" for name, t in out["single_thread_s"].items()))
    out["passed"] = all(r["converged"] and r["wall_pass"] and r["rhs_pass"] for r in out["cases"].values())
    print(f"trim targets: {'PASS' if out['passed'] else 'FAIL'} (best of {repeat}, {threads} numba threads, "
          "compiled code cached)")
    return out


if __name__ == "__main__":
    main()
