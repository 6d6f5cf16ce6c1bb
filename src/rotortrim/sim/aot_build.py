"""The build of the extension compiled ahead of time (``rotortrim compile``): numba.pycc over the kernels
that Python calls, with argument types recorded from real calls.

:func:`build` compiles :data:`KERNELS`, the kernels behind the entry points of :mod:`rotortrim.sim.entries`
(every hold-mode run goes through :func:`rotortrim.sim.kernels.run_chunk` or
:func:`rotortrim.sim.kernels.batch_chunk`, every free flight through
:func:`rotortrim.sim.kernels.flight_kernel` and, for its release,
:func:`rotortrim.model.aircraft.aircraft_rhs`), into the extension module that :mod:`rotortrim.sim.aot`
loads at run time. The rules:

1. The signatures are recorded from real calls (the exemplars :func:`build` runs, through the simulator
   and the entry points, on numba's kernels: :func:`rotortrim.sim.aot.recording`), never written by hand;
   an entry the exemplars do not call is left out of the extension (its calls go to numba's kernel).
2. The extension is compiled for numba's target CPU (:func:`rotortrim.sim.aot.target_cpu`) from the
   kernels' own Python source, so that it gives numba's bits; its manifest records the kernel hash, numpy,
   the CPU and each entry's argument types (:mod:`rotortrim.sim.aot`, rules 1-2).
3. A failed build raises :class:`BuildError` and leaves whatever extension was there.
4. This module imports numba, the kernels and the simulator (for its exemplars); the run-time side,
   :mod:`rotortrim.sim.aot`, imports none of them.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from rotortrim import _jit, _numba_cache
from rotortrim._io import atomic_write_text
from rotortrim.aircraft import load_aircraft
from rotortrim.model.aircraft import aircraft_rhs
from rotortrim.sim import aot, kernels, twin_kernels
from rotortrim.sim.condition import FlightCondition
from rotortrim.sim.simulator import Simulator

#: numba's kernel behind each entry of :data:`rotortrim.sim.aot.ENTRIES`, in its order.
KERNELS = {
    "run_chunk": kernels.run_chunk,
    "batch_chunk": kernels.batch_chunk,
    "flight_kernel": kernels.flight_kernel,
    "aircraft_rhs": aircraft_rhs,
    "twin_differenced": twin_kernels.twin_differenced,
    "twin_settle": twin_kernels.twin_settle,
}
#: The function numba.pycc compiles for an entry where it is not the kernel itself: pycc compiles an exported
#: function with its own flags (reference counting on), not its dispatcher's, so a kernel whose ``_nrt=False``
#: matters is exported through a forwarder that calls it (and the kernel compiles with its own options, as every
#: kernel it calls does). run_chunk's stage rows cost 2-3 % of a run in NRT_incref / NRT_decref otherwise (perf).
EXPORTED = {"run_chunk": kernels.run_chunk_forwarder}


class BuildError(RuntimeError):
    """The extension could not be compiled (the reason in the message); numba's kernels still serve."""


def simulator_exemplar() -> None:
    """The runs whose calls give the signatures of ``run_chunk`` and ``batch_chunk``: a one-revolution run and
    a two-run batch of the default aircraft through :class:`~rotortrim.sim.simulator.Simulator`, as every
    trim makes them."""
    sim = Simulator(load_aircraft("bell206"))
    cond = FlightCondition(speed_m_s=10.0)
    x0 = sim.initial_state(cond)
    sim.run(x0, None, cond, revolutions=1, average_revolutions=1)
    sim.run_batch(np.stack([x0, x0]), np.zeros(4), cond.environment(), revolutions=1, average_revolutions=1)


def record(exemplars) -> dict[str, tuple]:
    """The first arguments each entry was called with while the callables ``exemplars`` ran (through numba's
    kernels, which compile for them; rule 1)."""
    with aot.recording() as recorded:
        for exemplar in exemplars:
            exemplar()
    return recorded


def build(verbose: bool = False, exemplars=None) -> Path:
    """Compile the entries that the callables ``exemplars`` call (default :func:`simulator_exemplar`: the
    hold-mode runs; ``rotortrim compile`` adds the quasi-steady prediction's,
    :func:`rotortrim.problems.predictor.predictor_exemplar`, and a free flight's, from the layers above) into the
    extension
    (:func:`rotortrim.sim.aot.extension_path`) and
    write its manifest; returns the extension's path. Takes about 10-20 s (and loads numba's kernels,
    compiling them if their cache is cold); ``verbose`` shows the C compiler's commands. Raises
    :class:`BuildError` with the reason (no C compiler, no Python headers ...); whatever was there before
    stays."""
    numba = _jit.load()  # imported with the kernels above; the module, for its version and pycc

    args = record((simulator_exemplar,) if exemplars is None else exemplars)
    missing = {"run_chunk", "batch_chunk"} - set(args)
    if missing:
        raise BuildError(f"the exemplars did not call {sorted(missing)}: the entries and the simulator disagree")
    unknown = set(args) - set(KERNELS)
    if unknown:  # pragma: no cover - the entry points are the kernels' (tests/test_aot.py)
        raise BuildError(f"unknown entries {sorted(unknown)}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numba.pycc's pending-deprecation notice
        try:
            from numba.pycc import CC
        except ImportError as exc:  # a numba without pycc
            raise BuildError(f"numba {numba.__version__} has no numba.pycc ({exc})") from None
        out = aot.folder()
        out.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".build-", dir=out))
        try:
            cc = CC(aot.MODULE_NAME)
            cc.output_dir = str(tmp)
            cc.target_cpu = aot.target_cpu()  # the just-in-time kernels' target: the same code, the same bits
            cc.verbose = verbose
            for name, dispatcher in KERNELS.items():
                if name not in args:
                    continue
                sig = tuple(numba.typeof(v) for v in args[name])
                ret = dispatcher.overloads[sig].signature.return_type  # compiled by the exemplar's call
                cc.export(name, ret(*sig))(EXPORTED.get(name, dispatcher).py_func)
            try:
                cc.compile()
            except Exception as exc:  # distutils/compiler errors have no common base class
                raise BuildError(f"compiling the extension failed: {type(exc).__name__}: {exc}") from None
            built = [p for p in tmp.iterdir() if p.name.startswith(aot.MODULE_NAME) and p.suffix in (".so", ".pyd")]
            if not built:
                raise BuildError(f"the compiler wrote no extension module into {tmp}")
            target = aot.extension_path()
            os.replace(built[0], target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    manifest = {
        "kernel_hash": _numba_cache.kernel_hash(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "cpu": aot.cpu_id(),
        "target_cpu": aot.target_cpu(),
        "python": sys.version.split()[0],
        "entries": {name: [aot.type_key(v) for v in args[name]] for name in aot.ENTRIES if name in args},
    }
    atomic_write_text(aot.folder() / aot.MANIFEST, json.dumps(manifest, indent=1) + "\n")
    aot.reset()
    return target
