"""A long run cut in chunks (Ctrl-C between them): one 2000-revolution hold run of bell206 (72,000 steps,
about 0.6 s), best and median of 5. Compare with the same script on a checkout before the chunks; the final
state and average printed must be identical bit for bit.

Run: ``PYTHONPATH=src python benchmarks/bench_long_run.py``.
"""

from __future__ import annotations

import time

from rotortrim.aircraft import load_aircraft
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator, controls_array


def main() -> None:
    sim = Simulator(load_aircraft("bell206"))
    fc = FlightCondition(speed_m_s=30.0)
    x0 = sim.initial_state(fc, pitch_rad=-0.03)
    u = controls_array({"collective": 8.0, "longitudinal_cyclic": 2.0, "pedal": 6.0})
    sim.run(x0, u, fc, revolutions=12)  # compiled code loaded
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        r = sim.run(x0, u, fc, revolutions=2000)
        times.append(time.perf_counter() - t0)
    print(f"2000-revolution hold run: best {min(times):.4f} s, median {sorted(times)[2]:.4f} s; "
          f"final u {r.state[0]!r} m/s, averaged udot {r.averages[0]!r} m/s^2")


if __name__ == "__main__":
    main()
