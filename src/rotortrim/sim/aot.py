"""The run kernels compiled ahead of time, so that a process that trims starts without numba.

A trim from the command line spends about 0.05 s in its kernels and, with numba's just-in-time kernels,
about 0.6 s more importing numba and loading them from its cache. :func:`build` (``rotortrim compile``,
run by ``make setup``) compiles the kernels that Python calls, :data:`ENTRIES` (every hold-mode run goes
through :func:`rotortrim.sim.kernels.run_chunk` or :func:`rotortrim.sim.kernels.batch_chunk`, every free
flight through :func:`rotortrim.sim.kernels.flight_kernel` and, for its release,
:func:`rotortrim.model.aircraft.aircraft_rhs`), into an ordinary CPython extension module (``numba.pycc``)
that needs only numpy at run time: the same Python source, the same LLVM, code for this CPU, and the same
bits as the just-in-time kernels (``tests/test_aot.py``). Their signatures are recorded from real calls
(the exemplars :func:`build` runs), never written by hand. Every call of an entry goes through
:func:`call`, which follows these rules:

1. The extension lives in the kernel-keyed cache folder (:func:`folder`), with a manifest of the numpy
   version, the CPU and the argument types it was compiled for. An extension of other kernel sources (the
   folder is keyed by their hash), of another numpy or for another CPU is never loaded.
2. An entry of the extension is called only with arguments of exactly the types it was compiled for
   (:func:`type_key`, numba's ``typeof``: dtype, dimensions, layout, writeability); any other arguments, or
   an entry the extension was built without (its exemplars did not call it), go to numba's kernel.
3. The extension runs a batch's runs one after the other (a parallel loop needs numba's threading layer).
   A process with more than one kernel thread rents the serial kernel and buys numba's parallel one: its
   batches go to numba once numba's kernels are loaded (:func:`rotortrim._jit.loaded`: something else paid
   for them) or once its serial batches have taken :data:`SWITCH_S` seconds, about what loading numba's
   kernels costs (rent or buy: never more than twice the time of choosing right in advance). Every other
   entry runs one run, which costs the same either way, and always takes the extension.
4. Without the extension (not built yet, built for other sources, no C compiler), or with the
   environment variable ``ROTORTRIM_AOT=0``, every call goes to numba's kernels, with the same results.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import platform
import shutil
import sys
import sysconfig
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from rotortrim import _jit, _numba_cache
from rotortrim._io import atomic_write_text
from rotortrim.sim import kernels

#: The kernels that may be compiled ahead of time, and the module that defines each.
ENTRIES = {
    "run_chunk": "rotortrim.sim.kernels",  # one hold-mode or free run (Simulator.run, one-run batches)
    "batch_chunk": "rotortrim.sim.kernels",  # a batch of runs (Simulator.run_batch): the trims' Jacobians
    "flight_kernel": "rotortrim.sim.kernels",  # a free flight with SCAS and pilot inputs (rotortrim.flight)
    "aircraft_rhs": "rotortrim.model.aircraft",  # one right-hand side (the free flight's release offset)
}
#: Serial batch time [s] after which a process with several kernel threads loads numba's parallel kernels.
SWITCH_S = 1.0
MODULE_NAME = "_rotortrim_aot"
MANIFEST = "manifest.json"

_state: dict[str, Any] = {"loaded": False, "module": None, "manifest": None, "why_not": "", "serial_s": 0.0,
                          "calls": {"aot": 0, "jit": 0}}
_tuple_keys: dict[int, tuple[object, str]] = {}
_announced: set[str] = set()
_recorder: dict[str, tuple] | None = None  # while :func:`build` records the simulator's arguments


class BuildError(RuntimeError):
    """The extension could not be compiled (the reason in the message); numba's kernels still serve."""


# ------------------------------------------------------------------------------------------- identity
def folder() -> Path:
    """``<numba cache root>/<kernel hash>/aot`` (``aot-<target>`` for a :func:`target_cpu` other than the
    host: ``NUMBA_CPU_NAME=generic`` has an extension of its own): pruned with the just-in-time cache of the
    same sources."""
    target = target_cpu()
    return _numba_cache.cache_root() / _numba_cache.kernel_hash() / ("aot" if target == "host" else f"aot-{target}")


def kernel_hash() -> str:
    """The hash of the kernel sources that names the cache folder (:func:`rotortrim._numba_cache.kernel_hash`)."""
    return _numba_cache.kernel_hash()


def extension_path() -> Path:
    """The extension module's file (its name carries the Python ABI, e.g. ``.cpython-311-x86_64-linux-gnu.so``)."""
    return folder() / (MODULE_NAME + (sysconfig.get_config_var("EXT_SUFFIX") or ".so"))


def target_cpu() -> str:
    """The CPU numba's just-in-time kernels compile for: ``NUMBA_CPU_NAME`` (e.g. ``generic``) or ``host``.
    The extension is compiled for the same target, so that both give the same bits (read from the
    environment, as numba reads it, without importing numba)."""
    return os.environ.get("NUMBA_CPU_NAME", "").strip() or "host"


def cpu_id() -> str:
    """A short hash naming this CPU and its instruction-set extensions (code for the host CPU is only
    loaded on the same kind of CPU: a cache folder shared between machines stays safe)."""
    text = platform.machine() + platform.processor()
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            seen = set()
            for line in f:
                key = line.split(":", 1)[0].strip()
                if key in ("model name", "flags", "Features", "CPU implementer", "CPU part") and key not in seen:
                    seen.add(key)
                    text += line
    except OSError:
        pass
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def type_key(value) -> str:
    """numba's type of ``value``, a kernel argument, as a short string (``<f82C``: float64, 2-D,
    C-contiguous; ``r`` read-only, ``u`` unaligned; ``?`` bool, ``i8`` int, ``f8`` float; tuples in
    parentheses)."""
    if isinstance(value, np.ndarray):
        f = value.flags
        layout = "C" if f.c_contiguous else ("F" if f.f_contiguous else "A")
        return f"{value.dtype.str}{value.ndim}{layout}{'' if f.writeable else 'r'}{'' if f.aligned else 'u'}"
    if isinstance(value, bool | np.bool_):
        return "?"
    if isinstance(value, int | np.int64):
        return "i8"
    if isinstance(value, float | np.float64):  # numba types a Python float and a numpy float64 alike
        return "f8"
    if isinstance(value, np.generic):
        return value.dtype.str
    if isinstance(value, tuple):
        return "(" + ",".join(type_key(v) for v in value) + ")"
    return type(value).__name__


def _key(value) -> str:
    if isinstance(value, tuple):  # the packed model: the same tuple on every call of a simulator
        hit = _tuple_keys.get(id(value))
        if hit is not None and hit[0] is value:
            return hit[1]
        k = type_key(value)
        if len(_tuple_keys) > 64:
            _tuple_keys.clear()
        _tuple_keys[id(value)] = (value, k)
        return k
    return type_key(value)


# ------------------------------------------------------------------------------------------ loading
def load():
    """The extension module, or ``None`` (rule 1; :func:`why_not` says why); looked for once per process."""
    if _state["loaded"]:
        return _state["module"]
    _state["loaded"] = True
    module, why = _find()
    _state["module"], _state["why_not"] = module, why
    return module


def compiled_entries() -> tuple[str, ...]:
    """The entries of :data:`ENTRIES` the usable extension holds (none without one)."""
    load()
    held = (_state["manifest"] or {}).get("entries", {}) if _state["module"] is not None else {}
    return tuple(name for name in ENTRIES if name in held)


def why_not() -> str:
    """Why :func:`load` found no usable extension (empty when it did)."""
    load()
    return _state["why_not"]


def _find():
    if os.environ.get("ROTORTRIM_AOT", "").strip() == "0":
        return None, "turned off (ROTORTRIM_AOT=0)"
    path, mpath = extension_path(), folder() / MANIFEST
    try:
        manifest = json.loads(mpath.read_text(encoding="utf-8"))
    except OSError:
        return None, "not compiled for these kernel sources (run 'rotortrim compile')"
    except ValueError:
        return None, f"{mpath}: not a manifest (run 'rotortrim compile')"
    for field, here in (("kernel_hash", kernel_hash()), ("numpy", np.__version__), ("cpu", cpu_id()),
                        ("target_cpu", target_cpu())):
        if manifest.get(field, "host" if field == "target_cpu" else None) != here:
            return None, (f"compiled for {field} {manifest.get(field)!r}, this process has {here!r} (run "
                          "'rotortrim compile')")
    if not path.is_file():
        return None, f"{path}: missing (run 'rotortrim compile')"
    try:
        spec = importlib.util.spec_from_file_location(MODULE_NAME, path)
        assert spec is not None and spec.loader is not None  # the file has an extension module's suffix
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except (ImportError, OSError) as exc:
        return None, f"{path}: cannot be loaded ({exc})"
    try:  # "most recently used" for the pruning of other kernel versions' folders
        now = time.time()
        os.utime(folder().parent, (now, now))
    except OSError:
        pass
    _state["manifest"] = manifest
    return module, ""


def announce_compile(kernel) -> None:
    """Say once per kernel, on stderr, that numba is compiling it when its cache does not hold it yet."""
    name = getattr(kernel, "__name__", str(kernel))
    if name in _announced:
        return
    _announced.add(name)
    kernel = getattr(kernel, "dispatcher", kernel)  # a stand-in (rotortrim._jit.Kernel) before numba is loaded
    try:  # numba internals; absence of the index file = not cached yet
        cached = os.path.exists(kernel._cache._cache_file._index_path)
    except AttributeError:
        cached = True
    if not cached and not kernel.signatures:
        print("rotortrim: compiling the model kernels (first run only, cached afterwards; ~1 min)...", file=sys.stderr)


def call(name: str, args: tuple):
    """Run kernel ``name`` of :data:`ENTRIES` on ``args`` (a tuple, in the kernel's order): the extension's
    when the module's rules allow, numba's otherwise. Returns what the kernel returns."""
    if _recorder is not None:
        _recorder.setdefault(name, args)
    module = load()
    batch = name == "batch_chunk"
    if module is not None and _key_matches(name, args) and (
        not batch or _jit.threads() == 1 or not (_jit.loaded() or _state["serial_s"] >= SWITCH_S)
    ):
        _state["calls"]["aot"] += 1
        if not batch:
            return getattr(module, name)(*args)
        t0 = time.perf_counter()
        out = getattr(module, name)(*args)
        _state["serial_s"] += time.perf_counter() - t0
        return out
    _state["calls"]["jit"] += 1
    kernel = _kernel(name)
    announce_compile(kernel)
    return kernel(*args)


def _kernel(name: str):
    """numba's kernel ``name`` (its stand-in before numba is loaded)."""
    return getattr(kernels, name) if ENTRIES[name] == kernels.__name__ else getattr(
        importlib.import_module(ENTRIES[name]), name)


def _key_matches(name: str, args: tuple) -> bool:
    want = _state["manifest"]["entries"].get(name)
    return want is not None and len(want) == len(args) and all(_key(a) == w for a, w in zip(args, want, strict=True))


def counts() -> dict[str, int]:
    """How many kernel calls of this process went to the extension (``aot``) and to numba (``jit``)."""
    return dict(_state["calls"])


def reset() -> None:
    """Forget the extension looked for and the serial time counted (tests; after :func:`build`)."""
    _state.update(loaded=False, module=None, manifest=None, why_not="", serial_s=0.0)
    _tuple_keys.clear()


# ---------------------------------------------------------------------------------------- building
def simulator_exemplar() -> None:
    """The runs whose calls give the signatures of ``run_chunk`` and ``batch_chunk``: a one-revolution run and
    a two-run batch of the default aircraft through :class:`~rotortrim.sim.simulator.Simulator`, as every
    trim makes them."""
    from rotortrim.aircraft import load_aircraft
    from rotortrim.sim.condition import FlightCondition
    from rotortrim.sim.simulator import Simulator

    sim = Simulator(load_aircraft("bell206"))
    cond = FlightCondition(speed_m_s=10.0)
    x0 = sim.initial_state(cond)
    sim.run(x0, None, cond, revolutions=1, average_revolutions=1)
    sim.run_batch(np.stack([x0, x0]), np.zeros(4), cond.environment(), revolutions=1, average_revolutions=1)


def record(exemplars) -> dict[str, tuple]:
    """The first arguments each entry was called with while the callables ``exemplars`` ran (through numba's
    kernels)."""
    global _recorder
    recorded: dict[str, tuple] = {}
    _recorder = recorded
    saved = _state["loaded"], _state["module"]
    _state["loaded"], _state["module"] = True, None  # numba's kernels: they compile for the recorded types
    try:
        for exemplar in exemplars:
            exemplar()
    finally:
        _recorder = None
        _state["loaded"], _state["module"] = saved
    return recorded


def build(verbose: bool = False, exemplars=None) -> Path:
    """Compile the entries that the callables ``exemplars`` call (default :func:`simulator_exemplar`: the
    hold-mode runs; ``rotortrim compile`` adds a free flight) into the extension (:func:`extension_path`) and
    write its manifest; returns the extension's path. Takes about 10-20 s (and loads numba's kernels,
    compiling them if their cache is cold); ``verbose`` shows the C compiler's commands. Raises
    :class:`BuildError` with the reason (no C compiler, no Python headers ...); whatever was there before
    stays."""
    numba = _jit.load()

    args = record((simulator_exemplar,) if exemplars is None else exemplars)
    missing = {"run_chunk", "batch_chunk"} - set(args)
    if missing:
        raise BuildError(f"the exemplars did not call {sorted(missing)}: the entries and the simulator disagree")
    unknown = set(args) - set(ENTRIES)
    if unknown:  # pragma: no cover - call() refuses other names first
        raise BuildError(f"unknown entries {sorted(unknown)}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numba.pycc's pending-deprecation notice
        try:
            from numba.pycc import CC
        except ImportError as exc:  # a numba without pycc
            raise BuildError(f"numba {numba.__version__} has no numba.pycc ({exc})") from None
        out = folder()
        out.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".build-", dir=out))
        try:
            cc = CC(MODULE_NAME)
            cc.output_dir = str(tmp)
            cc.target_cpu = target_cpu()  # the just-in-time kernels' target: the same code, the same bits
            cc.verbose = verbose
            for name in ENTRIES:
                if name not in args:
                    continue
                dispatcher = _kernel(name)
                sig = tuple(numba.typeof(v) for v in args[name])
                ret = dispatcher.overloads[sig].signature.return_type  # compiled by the exemplar's call
                cc.export(name, ret(*sig))(dispatcher.py_func)
            try:
                cc.compile()
            except Exception as exc:  # distutils/compiler errors have no common base class
                raise BuildError(f"compiling the extension failed: {type(exc).__name__}: {exc}") from None
            built = [p for p in tmp.iterdir() if p.name.startswith(MODULE_NAME) and p.suffix in (".so", ".pyd")]
            if not built:
                raise BuildError(f"the compiler wrote no extension module into {tmp}")
            target = extension_path()
            os.replace(built[0], target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    manifest = {
        "kernel_hash": _numba_cache.kernel_hash(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "cpu": cpu_id(),
        "target_cpu": target_cpu(),
        "python": sys.version.split()[0],
        "entries": {name: [type_key(v) for v in args[name]] for name in ENTRIES if name in args},
    }
    atomic_write_text(folder() / MANIFEST, json.dumps(manifest, indent=1) + "\n")
    reset()
    return target
