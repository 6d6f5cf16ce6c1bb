"""What counts as a number, written once: every layer that checks an input (a flight-condition field, a value
of an aircraft definition or of a mapping file, a keyword of the front door) asks these.

A real number is any ``numbers.Real`` (``int``, ``float``, numpy scalars) but a bool (``True`` is not 1 m/s);
a string never is. An integer beyond the float range reads as an infinity, so that it fails as "not finite"
rather than as an ``OverflowError``. The solver (:mod:`rotortrim.solver`) keeps checks of its own: it imports
nothing of the package.

This module imports nothing from the package: every layer may use it.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

__all__ = ["as_float", "is_real", "real_number"]


def is_real(value: Any) -> bool:
    """Whether ``value`` is a real number (Python or numpy scalar), not a bool; finite or not."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def as_float(value: Any) -> float:
    """A real number (:func:`is_real`) as a float; an integer beyond the float range as +-inf."""
    try:
        return float(value)
    except OverflowError:  # an integer beyond the float range
        return math.inf if value > 0 else -math.inf


def real_number(value: Any, name: str) -> float:
    """``value`` as a finite float (in whatever unit ``name`` carries): any real number (Python or numpy
    scalar) but a bool or a string.

    Raises ``TypeError`` for a value that is not a real number and ``ValueError`` for a non-finite one,
    each naming ``name``, the value and what is allowed.
    """
    if not is_real(value):
        raise TypeError(f"{name} = {value!r}: must be a real number, not {type(value).__name__}")
    v = as_float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r}: must be a finite number")
    return v
