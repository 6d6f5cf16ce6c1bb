"""The hover release of bell206 with three treatments of the body acceleration the blades see, by a
Python replica of the flight kernel's Runge-Kutta loop (docs/validation.md, "Flight from trim"):

* ``exact``: the loop solved (rotortrim.model.aircraft.aircraft_rhs, what free flight uses);
* ``lag``: the previous evaluation's acceleration (the one-stage lag used before);
* ``zero``: the blades see no body acceleration (as in hold mode).

No release offset here (the body released at the trim's mean rates), so the figures isolate the coupling.

    PYTHONPATH=src python scripts/flight_coupling_ablation.py [HOLD_STEPS]
"""

from __future__ import annotations

import math
import sys

import numpy as np

import rotortrim
from rotortrim.model.aircraft import aircraft_rhs, aircraft_rhs_given
from rotortrim.sim.methods import METHODS, RK_A, RK_B, RK_STAGES


def fly(sim, x0, u, en, n_hold, n_free, mode):
    """States and body accelerations at every step start of a hold of ``n_hold`` steps and ``n_free``
    free steps, the coupling treated as ``mode``."""
    x, y, work = x0.copy(), np.zeros(sim.n_outputs), np.zeros(sim.n_work)
    m = METHODS[sim.method]
    ns, dt = RK_STAGES[m], sim.dt_s
    hist, accs = [], []
    for step in range(n_hold + n_free):
        hold = step < n_hold
        k = []
        for i in range(ns):
            xt = x + dt * sum(RK_A[m, i, j] * k[j] for j in range(i)) if i else x
            xd = np.zeros_like(x)
            if hold or mode == "exact":
                aircraft_rhs(xt, u, en, hold, sim.model, xd, y, work)
            else:
                aircraft_rhs_given(xt, u, en, False, sim.model, xd, y, work,
                                   tuple(y[:6]) if mode == "lag" else (0.0,) * 6)
            if i == 0:
                hist.append(x.copy())
                accs.append(y[:6].copy())
            k.append(xd)
        x = x + dt * sum(RK_B[m, i] * k[i] for i in range(ns))
    return np.array(hist), np.array(accs)


def main() -> None:
    r = rotortrim.trim("bell206")
    sim, en = r.problem.simulator, r.problem.condition.environment()
    n = sim.steps_per_rev
    n_hold = int(sys.argv[1]) if len(sys.argv) > 1 else int(round(1.0 / sim.dt_s))
    lm = rotortrim.linearize(r)
    lam, vl = np.linalg.eig(lm.a.T)
    kk = int(np.argmax(lam.real))
    for mode in ("exact", "lag", "zero"):
        h, a = fly(sim, r.state, r.controls_rad, en, n_hold, int(20.0 / sim.dt_s), mode)
        blocks = (len(a) - n_hold) // n
        am = a[n_hold : n_hold + blocks * n].reshape(blocks, n, 6).mean(1)
        xm = (h[n_hold : n_hold + blocks * n, :9] - r.state[:9]).reshape(blocks, n, 9).mean(1)
        t = (np.arange(blocks) + 0.5) * n * sim.dt_s
        z = np.abs(xm @ vl[:, kk])
        msk = (t > 8) & (t < 20)
        s = np.polyfit(t[msk], np.log(z[msk]), 1)[0]
        print(f"{mode}: revolution 0 dp dq dr {np.degrees(am[0, 3:]).round(2)} deg/s^2, revolutions 1-3 "
              f"{np.degrees(am[1:4, 3:].mean(0)).round(2)}; doubling fitted on 8-20 s {math.log(2) / s:.2f} s "
              f"(linear {math.log(2) / lam[kk].real:.2f} s)")


if __name__ == "__main__":
    main()
