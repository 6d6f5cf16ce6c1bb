"""The flight condition, as the simulator's layer has always offered it: :class:`FlightCondition` lives in
:mod:`rotortrim.condition` (a bottom module every layer may use) and :func:`real_number` in
:mod:`rotortrim._checks`; both are re-exported here, so ``from rotortrim.sim.condition import FlightCondition``
keeps working."""

from __future__ import annotations

from rotortrim._checks import real_number
from rotortrim.condition import FlightCondition

__all__ = ["FlightCondition", "real_number"]
