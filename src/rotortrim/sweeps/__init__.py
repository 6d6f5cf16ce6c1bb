"""Sweeps: trim the Cartesian product of flight-condition and aircraft axes, with continuation, on any
executor, for the built-in model and for models rotortrim did not write.

* :mod:`rotortrim.sweeps.plan` - the axes (values with units) and the points' chains.
* :mod:`rotortrim.sweeps.engine` - the one engine: :class:`~rotortrim.sweeps.engine.SweepDefinition` (the
  contract a model meets), chains and continuation, executors (serial, processes, Dask), interrupts,
  checkpoints, resume, the Dataset.
* :mod:`rotortrim.sweeps.rotorcraft` - the built-in model's sweeps (:func:`sweep`).
* :mod:`rotortrim.sweeps.model` - a JSBSim aircraft's sweeps through its mapping (:func:`sweep_model`).
* :mod:`rotortrim.sweeps.population` - populations: sampled definition keys (Monte-Carlo, Latin hypercube),
  their statistics (:func:`statistics`).
* :mod:`rotortrim.sweeps.files` - results files (NetCDF, Parquet, CSV), written atomically.

This package sits above :mod:`rotortrim.problems` and :mod:`rotortrim.adapters`, whose trim problems it runs.
"""

from rotortrim.sweeps.engine import (
    DONE_STATUSES,
    EXECUTORS,
    MISSING,
    PointResult,
    SweepDefinition,
    SweepInterrupted,
    SweepResults,
    check_resume,
    points_from_dataset,
    run_sweep,
    to_dataset,
    trim_set,
)
from rotortrim.sweeps.files import file_format, read_results, write_results
from rotortrim.sweeps.model import ModelSweep, define_model, sweep_model
from rotortrim.sweeps.plan import AXES, SweepAxis, SweepPlan, axis, parse_values, plan
from rotortrim.sweeps.population import Distribution, Samples, draw, statistics, with_samples
from rotortrim.sweeps.rotorcraft import RotorcraftSweep, define, output_signals, sweep

__all__ = [
    "AXES",
    "DONE_STATUSES",
    "Distribution",
    "EXECUTORS",
    "MISSING",
    "ModelSweep",
    "PointResult",
    "RotorcraftSweep",
    "Samples",
    "SweepAxis",
    "SweepDefinition",
    "SweepInterrupted",
    "SweepPlan",
    "SweepResults",
    "axis",
    "check_resume",
    "define",
    "define_model",
    "draw",
    "file_format",
    "output_signals",
    "parse_values",
    "plan",
    "points_from_dataset",
    "read_results",
    "run_sweep",
    "statistics",
    "sweep",
    "sweep_model",
    "to_dataset",
    "trim_set",
    "with_samples",
    "write_results",
]
