"""SHA-256 of sweeps (every variable, residual and output, and each point's status, iterations and start):
built-in continuation and from-zero speed sweeps, a speed x mass sweep on processes, an autorotation
sweep, and a JSBSim model sweep. Run before and after a change to the sweep engine to check bit-for-bit
results (`PYTHONPATH=src python scripts/hash_sweeps.py`)."""

import hashlib
import sys

import numpy as np


def digest(ds, h) -> None:
    for k in sorted(ds.data_vars):
        v = ds[k].values
        if k in ("elapsed_s",):
            continue
        if v.dtype == object or k == "message":
            h.update("|".join(str(x) for x in v.reshape(-1)).encode())
        else:
            h.update(np.ascontiguousarray(v).tobytes())
    print(f"  {ds.attrs.get('title')}: {int(ds['converged'].sum())}/{ds['converged'].size} converged")


def main() -> int:
    h = hashlib.sha256()
    import importlib.util

    from_new = importlib.util.find_spec("rotortrim.sweeps") is not None
    if from_new:
        from rotortrim.sweeps import sweep as builtin_sweep
        from rotortrim.sweeps import sweep_model
    else:
        from rotortrim.analysis.model_sweep import sweep_model
        from rotortrim.problems.sweep import sweep as builtin_sweep
    digest(builtin_sweep("bell206", speed=[0, 10, 20, 30, 40, 50, 60]), h)
    digest(builtin_sweep("bell206", speed=[0, 20, 40], continuation=False), h)
    digest(builtin_sweep("bo105", speed=[10, 30, 50], mass=[2000, 2300], executor="processes", workers=2), h)
    digest(builtin_sweep("bell206", speed=[20, 30, 40], autorotation=True), h)
    try:
        digest(sweep_model("ah1s", {"speed": [0, 20.0]}), h)
    except Exception as exc:  # pragma: no cover - without jsbsim
        print("  model sweep skipped:", exc)
    print("hash", h.hexdigest())
    return 0


if __name__ == "__main__":
    sys.exit(main())
