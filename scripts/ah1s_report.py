"""Measure the JSBSim AH-1S trims for docs/adapters.md.

Run:  PYTHONPATH=src python scripts/ah1s_report.py [--speeds 0,20,40,60,80,100,120] [--quick]

For each speed at 1000 ft: the trim from neutral controls and level attitude (iterations, residual norm,
time), the trim against the AH-1S's own steady-flight tables (aircraft/ah1s/Systems/steady_flight_data.xml,
1000 ft column), the residual of our trim after a long plain hold (600 s, no extrapolation), the residual
of the tables' trim in the same hold, and 5 s of free flight released from each. Then (unless --quick) the
finite-difference study behind the perturbation sizes, at 60 kt.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from rotortrim.adapters.jsbsim import (
    KT_TO_M_S,
    JSBSimTrimProblem,
    default_root,
    free_flight,
    jsbsim_mapping,
    read_table_functions,
    trim_jsbsim,
)
from rotortrim.adapters.mapping import Timing
from rotortrim.sim.condition import FlightCondition

ALT_FT = 1000.0
TABLE = {"collective": "fcs/automatic/collective-trim-cmd-norm", "longitudinal": "fcs/automatic/pitch-trim-cmd-norm",
         "lateral": "fcs/automatic/roll-trim-cmd-norm", "pedal": "fcs/automatic/yaw-trim-cmd-norm",
         "pitch": "ap/afcs/automatic/theta-trim-rad", "roll": "ap/afcs/automatic/phi-trim-rad"}
ROTOR = {"propulsion/engine/collective-ctrl-rad": "fcs/SFD/trim/collective-ctrl-rad",
         "propulsion/engine/longitudinal-ctrl-rad": "fcs/SFD/trim/longitudinal-ctrl-rad",
         "propulsion/engine/lateral-ctrl-rad": "fcs/SFD/trim/lateral-ctrl-rad",
         "propulsion/engine[1]/antitorque-ctrl-rad": "fcs/SFD/trim/antitorque-ctrl-rad"}


def plain(mapping, settle_s):
    """The mapping with a plain hold of ``settle_s`` (no extrapolation)."""
    t = dataclasses.replace(mapping.timing, settle_s=settle_s, extrapolate="none", timeout_s=600.0)
    return dataclasses.replace(mapping, timing=t)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--speeds", default="0,20,40,60,80,100,120")
    ap.add_argument("--quick", action="store_true", help="skip the perturbation study")
    args = ap.parse_args()
    speeds = [float(s) for s in args.speeds.split(",")]
    tables = read_table_functions(Path(default_root()) / "aircraft/ah1s/Systems/steady_flight_data.xml")
    mapping = jsbsim_mapping("ah1s")
    long_map = plain(mapping, 600.0)
    print(f"| kt | it | norm | s | {' | '.join(f'{n} (ours / table)' for n in TABLE)} |")
    print("|" + "---|" * (4 + len(TABLE)))
    rows = []
    for kt in speeds:
        cond = FlightCondition(speed_m_s=kt * KT_TO_M_S, altitude_m=ALT_FT * 0.3048)
        t0 = time.perf_counter()
        res = trim_jsbsim(mapping, cond)
        el = time.perf_counter() - t0
        ref = np.array([tables[TABLE[n]](kt, ALT_FT) for n in mapping.variable_names])
        rows.append((kt, res, ref, el))
        cells = [f"{v:+.4f} / {r:+.4f}" if n not in ("pitch", "roll") else
                 f"{math.degrees(v):+.3f} / {math.degrees(r):+.3f} deg"
                 for n, v, r in zip(mapping.variable_names, res.x, ref, strict=True)]
        print(f"| {kt:g} | {res.nit} | {res.residual_norm:.1e} | {el:.1f} | " + " | ".join(cells) + " |", flush=True)
    print("\nrotor controls [rad] ours / table, and the tables' trim in our hold mode")
    lp = None
    print("| kt | coll | lon | lat | tail | our norm, 600 s plain hold | table trim norm (600 s) | rpm |"
          " free flight 5 s ours: dV kt, dAtt deg | tables' trim: dV, dAtt |")
    print("|" + "---|" * 10)
    for kt, res, ref, _ in rows:
        cond = FlightCondition(speed_m_s=kt * KT_TO_M_S, altitude_m=ALT_FT * 0.3048)
        lp = JSBSimTrimProblem(long_map, cond, fdm=lp.fdm if lp else None)
        r_ours, o_ours = lp.run(res.x)
        r_tab, _ = lp.run(ref)
        rot = " | ".join(f"{res.outputs[k]:+.5f} / {tables[v](kt, ALT_FT):+.5f}" for k, v in ROTOR.items())
        ff = free_flight(lp, res.x, 5.0, settle_s=600.0)
        ft = free_flight(lp, ref, 5.0, settle_s=600.0)
        print(f"| {kt:g} | {rot} | {np.linalg.norm(r_ours):.1e} | {np.linalg.norm(r_tab):.2e} | "
              f"{o_ours['rotor_speed_rad_s'] * 30 / math.pi:.2f} | {ff['max_speed_change_kt']:.3f}, "
              f"{ff['max_attitude_change_deg']:.3f} | {ft['max_speed_change_kt']:.2f}, "
              f"{ft['max_attitude_change_deg']:.2f} |", flush=True)
    if args.quick:
        return
    print("\nfinite-difference study at 60 kt (forward differences at the trim; column change vs h=1e-4/1e-5)")
    cond = FlightCondition(speed_m_s=60 * KT_TO_M_S, altitude_m=ALT_FT * 0.3048)
    p = JSBSimTrimProblem(mapping, cond)
    x = next(r for r in rows if r[0] == 60)[1].x if any(r[0] == 60 for r in rows) else trim_jsbsim(mapping, cond).x
    r0, _ = p.run(x)
    for j, name in enumerate(mapping.variable_names):
        cols = {}
        for h in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
            xp = x.copy()
            xp[j] += h
            cols[h] = (p.run(xp)[0] - r0) / h
        refc = cols[1e-4] if name not in ("pitch", "roll") else cols[1e-5]
        print(name, " ".join(f"h={h:.0e}: {np.linalg.norm(c - refc) / np.linalg.norm(refc):.1e}" for h, c in cols.items()))
    print("Timing:", Timing.__name__, mapping.timing)


if __name__ == "__main__":
    main()
