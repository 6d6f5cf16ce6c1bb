"""`make bench`: model and trim benchmarks (not part of the tests). Figures are machine-dependent."""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))

import bench_model  # noqa: E402


def main() -> None:
    print("== model (right-hand side: bell206 uniform and Pitt-Peters, bo105; runs: bell206)")
    bench_model.main()
    try:
        import bench_trim
    except ImportError:  # pragma: no cover
        return
    print("\n== trim (zero initial guess)")
    bench_trim.main(aircraft="bell206")
    bench_trim.main(aircraft="bo105")
    import bench_cost

    print("\n== cost in revolutions and accuracy (issue 21; the robustness table: benchmarks/bench_cost.py)")
    bench_cost.targets()
    try:
        import bench_sweep
    except ImportError:  # pragma: no cover - without the sweep extra
        return
    print("\n== sweeps (bell206)")
    bench_sweep.main()


if __name__ == "__main__":
    main()
