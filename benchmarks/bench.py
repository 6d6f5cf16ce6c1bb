"""`make bench`: model and trim benchmarks (not part of the tests). Figures are machine-dependent."""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))


def main() -> None:
    # every import inside main(): the envelope's workers (multiprocessing's spawn) run this module's top level
    # again, and the benchmark measures the library's workers, not this harness's imports (bench_model's numba
    # import cost each worker 0.2 s, the envelope 0.3-0.4 s of its 3)
    import bench_model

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
