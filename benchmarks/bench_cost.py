"""The cost of a trim counted in rotor revolutions, its accuracy, and its robustness (issue 21).

    PYTHONPATH=src python benchmarks/bench_cost.py [--json out.json] [--population] [--quick]

Counts, not times: every trim from a zero guess with the library's defaults is reported with its status,
iterations, hold-mode runs, main-rotor revolutions simulated (all runs together) and right-hand sides.

* level flight 0..70 m/s by 5 of bell206, bo105, coaxial, tandem and autogyro (those that converge from
  zero today are the robustness set: each must still converge);
* climbs and descents of 5 m/s (hover and 30 m/s), a 20 deg banked turn, sideslip +-10 deg, sideways flight
  and autorotation (hover and 30 m/s) of bell206 and bo105;
* accuracy: the default trim (epsilon 1e-3) and a trim at epsilon 1e-8 of bell206 and bo105 at 0, 30, 50 and
  70 m/s against a long-settled trim of the same model (20 cold, 20 warm, 4 averaged revolutions, epsilon
  1e-8): the largest difference of any angle variable [deg];
* a 61-point continuation sweep of bell206 (0..60 m/s): revolutions per point;
* with ``--population``: ``scripts/population.py 200 --seed 19``'s outcome counts.

Targets (issue 21, item 3) are printed PASS/FAIL: at most 30 revolutions and 3,000 right-hand sides per
bell206/bo105 level trim 0..70 m/s; at most 3 revolutions per point with continuation; within 0.01 deg of the
long-settled trim at the default epsilon and 1e-4 deg at 1e-8.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np

import rotortrim
from rotortrim.problems.rotorcraft import TrimSettings

SPEEDS = tuple(float(v) for v in range(0, 71, 5))
LEVEL_AIRCRAFT = ("bell206", "bo105", "coaxial", "tandem", "autogyro")
TARGETED = ("bell206", "bo105")
MANOEUVRES: tuple[tuple[str, dict], ...] = (
    ("climb 5 m/s", {"climb_m_s": 5.0}),
    ("descent 5 m/s", {"climb_m_s": -5.0}),
    ("30 m/s climb 5 m/s", {"speed_m_s": 30.0, "climb_m_s": 5.0}),
    ("30 m/s descent 5 m/s", {"speed_m_s": 30.0, "climb_m_s": -5.0}),
    ("30 m/s bank 20 deg", {"speed_m_s": 30.0, "bank_deg": 20.0}),
    ("30 m/s sideslip +10", {"speed_m_s": 30.0, "sideslip_deg": 10.0}),
    ("30 m/s sideslip -10", {"speed_m_s": 30.0, "sideslip_deg": -10.0}),
    ("sideways 10 m/s", {"lateral_speed_m_s": 10.0}),
    ("autorotation hover", {"autorotation": True}),
    ("autorotation 30 m/s", {"speed_m_s": 30.0, "autorotation": True}),
)
ACCURACY_SPEEDS = (0.0, 30.0, 50.0, 70.0)
LONG_SETTLED = TrimSettings(cold_revolutions=20, warm_revolutions=20, average_revolutions=4, stencil_revolutions=20,
                            small_step_revolutions=20)
TARGET_REVS, TARGET_RHS, TARGET_SWEEP_REVS = 30.0, 3000, 3.0
TARGET_DEG_DEFAULT, TARGET_DEG_TIGHT = 0.01, 1e-4


def _revolutions(d: dict) -> float:
    # the result's own count where it has one; else right-hand sides / (3 RK3 stages x 36 steps per revolution)
    return float(d["revolutions"]) if "revolutions" in d else d["rhs_evaluations"] / 108.0


def _row(aircraft: str, case: str, res) -> dict:
    d = res.to_dict(include_history=False)
    return {"aircraft": aircraft, "case": case, "status": d["status"], "converged": bool(d["converged"]),
            "iterations": d["iterations"], "simulations": d["simulations"], "revolutions": _revolutions(d),
            "rhs_evaluations": d["rhs_evaluations"], "residual_norm": d["residual_norm"]}


def _trim_row(aircraft: str, case: str, **kw) -> dict:
    try:
        return _row(aircraft, case, rotortrim.trim(aircraft, **kw))
    except Exception as exc:  # a trim that cannot start (e.g. autogyro in hover: its pedal moves nothing)
        return {"aircraft": aircraft, "case": case, "status": type(exc).__name__, "converged": False, "iterations": 0,
                "simulations": 0, "revolutions": 0.0, "rhs_evaluations": 0, "residual_norm": math.nan}


def trims() -> list[dict]:
    rows = [_trim_row(ac, f"level {v:g} m/s", speed_m_s=v) for ac in LEVEL_AIRCRAFT for v in SPEEDS]
    rows += [_trim_row(ac, label, **kw) for ac in TARGETED for label, kw in MANOEUVRES]
    return rows


def _angles_deg(res) -> np.ndarray:
    return np.degrees(np.asarray(res.x, dtype=float))


def accuracy() -> list[dict]:
    rows = []
    for ac in TARGETED:
        for v in ACCURACY_SPEEDS:
            ref = rotortrim.trim(ac, speed_m_s=v, epsilon=1e-8, settings=LONG_SETTLED, max_iterations=40,
                                 jacobian_update="none")
            row = {"aircraft": ac, "speed_m_s": v, "reference_converged": bool(ref.success)}
            for key, eps in (("default", 1e-3), ("tight", 1e-8)):
                res = rotortrim.trim(ac, speed_m_s=v, epsilon=eps, max_iterations=40)
                row[f"{key}_converged"] = bool(res.success)
                row[f"{key}_error_deg"] = float(np.max(np.abs(_angles_deg(res) - _angles_deg(ref))))
            rows.append(row)
    return rows


def sweep_cost() -> dict:
    ds = rotortrim.sweep("bell206", speed=np.arange(0.0, 61.0), executor="serial")
    rhs = np.asarray(ds["rhs_evaluations"].values, dtype=float)
    revs = np.asarray(ds["revolutions"].values, dtype=float) if "revolutions" in ds else rhs / 108.0
    return {"points": int(rhs.size), "converged": int(ds["converged"].sum()), "revolutions_per_point":
            float(revs.mean()), "rhs_per_point": float(rhs.mean()), "max_revolutions": float(revs.max())}


def population() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    out = subprocess.run([sys.executable, os.path.join(here, "..", "scripts", "population.py"), "200", "--seed", "19"],
                         capture_output=True, text=True, check=False)
    return out.stdout


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def report(data: dict) -> None:
    print(f"{'aircraft':<9} {'case':<22} {'status':<15} {'it':>3} {'runs':>5} {'revs':>7} {'rhs':>7}")
    for r in data["trims"]:
        print(f"{r['aircraft']:<9} {r['case']:<22} {r['status']:<15} {r['iterations']:>3} {r['simulations']:>5} "
              f"{r['revolutions']:>7.1f} {r['rhs_evaluations']:>7}")
    conv = [r for r in data["trims"] if r["converged"]]
    print(f"converged {len(conv)} of {len(data['trims'])}; revolutions in all {sum(r['revolutions'] for r in conv):.0f}, "
          f"right-hand sides {sum(r['rhs_evaluations'] for r in conv):,}")
    report_targets(data, data.get("accuracy", []) or [{"default_converged": True, "default_error_deg": 0.0,
                                                        "tight_converged": True, "tight_error_deg": 0.0}])
    for a in data.get("accuracy", []):
        print(f"accuracy {a['aircraft']:<8} {a['speed_m_s']:>4g} m/s: eps 1e-3 {a['default_error_deg']:.2e} deg "
              f"({_verdict(a['default_converged'] and a['default_error_deg'] <= TARGET_DEG_DEFAULT)}), eps 1e-8 "
              f"{a['tight_error_deg']:.2e} deg ({_verdict(a['tight_converged'] and a['tight_error_deg'] <= TARGET_DEG_TIGHT)})")
    s = data.get("sweep")
    if s:
        print(f"sweep 61 points with continuation: {s['converged']}/{s['points']} converged, "
              f"{s['revolutions_per_point']:.2f} revolutions per point (most {s['max_revolutions']:.1f}), "
              f"{s['rhs_per_point']:.0f} rhs per point (target <= {TARGET_SWEEP_REVS:g} revolutions): "
              f"{_verdict(s['revolutions_per_point'] <= TARGET_SWEEP_REVS and s['converged'] == s['points'])}")


def targets() -> dict:
    """``make bench``'s part: the level trims of bell206 and bo105 0..70 m/s and the accuracy, with the targets
    PASS/FAIL (the whole robustness table: ``python benchmarks/bench_cost.py``)."""
    rows = [_trim_row(ac, f"level {v:g} m/s", speed_m_s=v) for ac in TARGETED for v in SPEEDS]
    data = {"trims": rows, "accuracy": accuracy()}
    conv = [r for r in rows if r["converged"]]
    print(f"bell206/bo105 level 0..70 m/s by 5 from zero: {len(conv)}/{len(rows)} converged (not: "
          f"{', '.join(r['aircraft'] + ' ' + r['case'] for r in rows if not r['converged']) or 'none'}); "
          f"revolutions per converged trim {min(r['revolutions'] for r in conv):.0f}.."
          f"{max(r['revolutions'] for r in conv):.0f}, right-hand sides {min(r['rhs_evaluations'] for r in conv):,}.."
          f"{max(r['rhs_evaluations'] for r in conv):,}")
    level = {"trims": rows}
    report_targets(level, data["accuracy"])
    return data


def report_targets(data: dict, accuracy_rows: list[dict]) -> None:
    level = [r for r in data["trims"] if r["aircraft"] in TARGETED and r["case"].startswith("level")]
    conv = [r for r in level if r["converged"]] or level
    worst_rev = max(r["revolutions"] for r in conv)
    worst_rhs = max(r["rhs_evaluations"] for r in conv)
    ok = all(r["converged"] for r in level) and worst_rev <= TARGET_REVS and worst_rhs <= TARGET_RHS
    beyond = [f"{r['aircraft']} {r['case']} ({r['revolutions']:.0f} revolutions)" for r in level
              if r["status"] == "beyond_limits"]
    print(f"target: every bell206/bo105 level trim 0..70 m/s converged in <= {TARGET_REVS:g} revolutions and "
          f"<= {TARGET_RHS:,} rhs ({len(level) - len(conv)} not converged; the converged: most {worst_rev:.0f} "
          f"revolutions, {worst_rhs:,} rhs; beyond the aircraft's limits: {', '.join(beyond) or 'none'}): "
          f"{_verdict(ok)}")
    # only where the long-settled trim exists
    accuracy_rows = [a for a in accuracy_rows if a.get("reference_converged", True)]
    d_ok = all(a["default_converged"] and a["default_error_deg"] <= TARGET_DEG_DEFAULT for a in accuracy_rows)
    t_ok = all(a["tight_converged"] and a["tight_error_deg"] <= TARGET_DEG_TIGHT for a in accuracy_rows)
    worst_d = max(a["default_error_deg"] for a in accuracy_rows)
    worst_t = max(a["tight_error_deg"] for a in accuracy_rows)
    print(f"target: within {TARGET_DEG_DEFAULT:g} deg of the long-settled trim at epsilon 1e-3 (most {worst_d:.2e}): "
          f"{_verdict(d_ok)}; within {TARGET_DEG_TIGHT:g} deg at 1e-8 (most {worst_t:.2e}): {_verdict(t_ok)} "
          f"(bell206/bo105 at {', '.join(f'{v:g}' for v in ACCURACY_SPEEDS)} m/s)")


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", help="write the data here")
    ap.add_argument("--population", action="store_true", help="also scripts/population.py 200 --seed 19")
    ap.add_argument("--quick", action="store_true", help="the trims only (no accuracy, no sweep)")
    a = ap.parse_args(argv)
    data: dict = {"trims": trims()}
    if not a.quick:
        data["accuracy"] = accuracy()
        data["sweep"] = sweep_cost()
    report(data)
    if a.population:
        data["population"] = population()
        print(data["population"])
    if a.json:
        with open(a.json, "w") as f:
            json.dump(data, f, indent=1, default=lambda o: None if isinstance(o, float) and math.isnan(o) else str(o))
    return data


if __name__ == "__main__":
    main()
