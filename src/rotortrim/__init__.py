"""rotortrim: robust hold-mode trim of time-domain rotorcraft simulations, with a real blade-element model.

The front door (each name is imported on first use, so ``import rotortrim`` is cheap)::

    import rotortrim
    res = rotortrim.trim("bell206", speed_m_s=30)      # name, path or Aircraft; condition or its fields
    res.success, res.variables, res.operating_point
    run = rotortrim.simulate(from_trim=res, hold=False, revolutions=60)
    flight = rotortrim.fly(res, duration_s=12, scas=(0.1, 1, 1))     # hold 1 s, release, SCAS
    lin = rotortrim.linearize(res); lin.modes, lin.derivative("Xu")
    vib = rotortrim.harmonics(res, n=4); vib.of("main.fz", 1)        # n/rev hub loads at the trim
    ac = rotortrim.load_aircraft("bell206")

Layers (each imports only the ones below it): cli, api, analysis -> problems -> solver | sim -> model ->
aircraft, airfoils -> condition; ``signals`` (the vocabulary), ``limits`` (every range), ``_version`` and
``_io`` (file writing) are read by all, and nothing imports this root (the picture: docs/conventions.md).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# public name -> module that defines it
_EXPORTS = {
    "__version__": "rotortrim._version",  # (a bottom module: every module may read the version from it)
    "trim": "rotortrim.api",
    "sweep": "rotortrim.sweeps",
    "simulate": "rotortrim.api",
    "fly": "rotortrim.api",
    "linearize": "rotortrim.api",
    "harmonics": "rotortrim.api",
    "Harmonics": "rotortrim.analysis.harmonics",
    "Scas": "rotortrim.flight.free",
    "Step": "rotortrim.flight.free",
    "Doublet": "rotortrim.flight.free",
    "InputHistory": "rotortrim.flight.free",
    "FlightResult": "rotortrim.flight.free",
    "LinearModel": "rotortrim.flight.linear",
    "load_aircraft": "rotortrim.aircraft",
    "Aircraft": "rotortrim.aircraft",
    "DefinitionError": "rotortrim.aircraft",
    "FlightCondition": "rotortrim.condition",
    "SimulationResult": "rotortrim.sim.simulator",
    "TrimSettings": "rotortrim.problems.rotorcraft",
    "TrimAxis": "rotortrim.problems.axes",
    "TrimFailure": "rotortrim.problems.result",
    "RotorcraftTrimResult": "rotortrim.problems.result",
    "OperatingPoint": "rotortrim.problems.result",
    "Signal": "rotortrim.signals",
}

__all__ = ["__version__", *sorted(set(_EXPORTS) - {"__version__"})]

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from rotortrim._version import __version__  # noqa: F401
    from rotortrim.aircraft import Aircraft, DefinitionError, load_aircraft  # noqa: F401
    from rotortrim.analysis.harmonics import Harmonics  # noqa: F401
    from rotortrim.api import fly, harmonics, linearize, simulate, trim  # noqa: F401
    from rotortrim.condition import FlightCondition  # noqa: F401
    from rotortrim.flight.free import Doublet, FlightResult, InputHistory, Scas, Step  # noqa: F401
    from rotortrim.flight.linear import LinearModel  # noqa: F401
    from rotortrim.problems.axes import TrimAxis  # noqa: F401
    from rotortrim.problems.result import OperatingPoint, RotorcraftTrimResult, TrimFailure  # noqa: F401
    from rotortrim.problems.rotorcraft import TrimSettings  # noqa: F401
    from rotortrim.signals import Signal  # noqa: F401
    from rotortrim.sim.simulator import SimulationResult  # noqa: F401


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'rotortrim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
