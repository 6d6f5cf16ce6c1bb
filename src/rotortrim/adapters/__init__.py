"""Adapters: trim models rotortrim did not write, through the generic :class:`~rotortrim.solver.TrimProblem`.

* :mod:`rotortrim.adapters.mapping` - the TOML mapping that names a model's trim variables (property or
  variable, unit, range, perturbation, limiter), its residuals and its run timing (settling, averaging
  over whole rotor revolutions). Needs nothing but the standard library.
* :mod:`rotortrim.adapters.jsbsim` - a JSBSim ``FGFDMExec`` in hold mode (extra ``rotortrim[jsbsim]``).
* :mod:`rotortrim.adapters.fmi` - any FMI 2.0 co-simulation FMU (extra ``rotortrim[fmi]``).
* :mod:`rotortrim.adapters.export_jsbsim` - trim tables and initial conditions as JSBSim files.

The optional packages are imported only when the adapter that needs them is used; a missing one raises
:class:`~rotortrim.adapters.mapping.AdapterUnavailable` (an ``ImportError``) that names the extra to install.
"""

from rotortrim.adapters.mapping import (
    AdapterUnavailable,
    Mapping,
    MappingError,
    ModelError,
    ResidualMap,
    Timing,
    VariableMap,
    builtin_mapping_path,
    load_mapping,
)

__all__ = [
    "AdapterUnavailable",
    "Mapping",
    "MappingError",
    "ModelError",
    "ResidualMap",
    "Timing",
    "VariableMap",
    "builtin_mapping_path",
    "load_mapping",
]
