"""Same-process A/B of the station loop (`make bench` cannot resolve a few per cent on a machine whose speed flips).

Loads two versions of `src/rotortrim/model/rotor.py` as modules of their own and times their `blade_element_sums`
alternately on a bell206 main-rotor blade (its packed stations and tables), 12 rounds:

    git show REV:src/rotortrim/model/rotor.py > /tmp/old_rotor.py
    PYTHONPATH=src python benchmarks/ab_station_loop.py /tmp/old_rotor.py src/rotortrim/model/rotor.py

Prints the best and median time per blade of each and the pairwise ratios (new / old) of the rounds. Both must
import from the installed `rotortrim` package what they import (layout, angles, the lookup): only the file differs.
"""

from __future__ import annotations

import importlib.util
import sys
import time

import numpy as np
from numba import njit

from rotortrim.aircraft import load_aircraft
from rotortrim.model import layout as L
from rotortrim.sim.simulator import Simulator


def _load(name: str, path: str):
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _loop(f):
    @njit
    def loop(m, n, st_ib, af_data, af_grid, tl, scr):
        t = 0.0
        for i in range(m):
            r = f(0, n, st_ib, 0.0, 0.15 + 1e-9 * i, 2.0, 0.5, -5.0, 0.3, 41.0, 0.99, 0.01, 1.2, 340.0, af_data,
                  af_grid, tl, scr)
            t += r[0] + r[1]
        return t

    return loop


def main(old_path: str, new_path: str, calls: int = 200_000, rounds: int = 12) -> dict:
    loops = {"old": _loop(_load("rotor_old", old_path).blade_element_sums),
             "new": _loop(_load("rotor_new", new_path).blade_element_sums)}
    rp, bp, st, sp, fp, mp, dp, af_data, af_grid = Simulator(load_aircraft("bell206")).model
    n = int(rp[0, L.R_NST])
    st_ib = st[0, 0]
    tl = np.ones(st_ib.shape[0])
    scr = np.zeros(7 * st_ib.shape[0])
    args = (n, st_ib, af_data, af_grid, tl, scr)
    sums = {k: f(10, *args) for k, f in loops.items()}
    times: dict[str, list[float]] = {"old": [], "new": []}
    for r in range(rounds):
        for k in (("old", "new") if r % 2 else ("new", "old")):
            t0 = time.perf_counter()
            loops[k](calls, *args)
            times[k].append((time.perf_counter() - t0) / calls * 1e9)
    for k, ts in times.items():
        print(f"{k}: best {min(ts):.1f} ns, median {float(np.median(ts)):.1f} ns per {n}-station blade (sum {sums[k]!r})")
    ratios = sorted(a / b for a, b in zip(times["new"], times["old"], strict=True))
    print("new / old per round:", " ".join(f"{x:.3f}" for x in ratios))
    return {"times_ns": times, "ratios": ratios}


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1], sys.argv[2])
