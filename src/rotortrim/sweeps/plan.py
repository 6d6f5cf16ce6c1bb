"""The points of a sweep: its axes (:class:`SweepAxis`, values parsed with units by :func:`parse_values`) and
their Cartesian product, trimmed along chains (:class:`SweepPlan`, :func:`plan`).

One chain per combination of the other axes runs along the *first* axis (the continuation axis, usually
speed); a chain may be split into pieces (``chain_length``), each starting from a zero guess. The axes are
flight-condition fields and the aircraft's mass and centre of gravity (:data:`AXES`); what a definition
may sweep is its own choice (a JSBSim aircraft: condition axes only).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim.sim.condition import real_number

__all__ = ["AXES", "SAMPLE", "SweepAxis", "definition_signal", "SweepPlan", "axis", "parse_values", "plan"]

#: The axes a sweep may vary: name -> (what it sets, the signal). Condition axes set a field of
#: :class:`FlightCondition`; aircraft axes override the definition's mass or centre of gravity.
AXES: dict[str, tuple[str, S.Signal]] = {
    **{s.name: ("condition", s) for s in S.CONDITION if s.name not in ("density", "temperature")},
    **{s.name: ("aircraft", s) for s in S.AIRCRAFT_PARAMETERS},
}

#: The axis of a population's samples (:mod:`rotortrim.sweeps.population`): values 0 .. N-1, each the index of
#: a row of the sweep's sample table (a value of each sampled definition key).
SAMPLE = "sample"
SAMPLE_SIGNAL = S.Signal(SAMPLE, "", "the index of the sample: a row of the sweep's sample table (attribute "
                         "samples; coordinates named by the sampled definition keys)")
#: A definition key's name (``mass.mass_kg``, ``rotor.main.blade[1].mass_kg``; :mod:`rotortrim.aircraft.keys`).
_DEFINITION_KEY = re.compile(r"^[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)+$")
#: Units a definition key's suffix names (the key's values are in it, as in the file).
_KEY_UNITS = {"kg": "kg", "m": "m", "deg": "deg", "N": "N", "Nm": "N m", "s": "s"}


def definition_signal(key: str) -> S.Signal:
    """The :class:`~rotortrim.signals.Signal` of the definition key ``key`` (full name): its unit from the key's
    suffix where it names one of :data:`rotortrim.signals.UNIT_SUFFIX` (``mass.mass_kg``: kg), else none (the
    unit is then the suffix the key carries, as in the file: ``mass.ixx_kgm2``, ``drivetrain.rpm``); its
    :attr:`~rotortrim.signals.Signal.key` is ``key`` itself."""
    for suffix, unit in _KEY_UNITS.items():
        if key.endswith("_" + suffix):
            return S.Signal(key[: -len(suffix) - 1], unit, f"aircraft definition key {key} [{unit}]")
    return S.Signal(key, "", f"aircraft definition key {key} (its unit as its suffix says)")


# ----------------------------------------------------------------------------------------------- axes


@dataclass(frozen=True)
class SweepAxis:
    """One axis of a sweep.

    Attributes
    ----------
    name : str
        The quantity: a key of :data:`AXES` (``speed``, ``climb``, ``sideslip``, ``lateral_speed``,
        ``altitude``, ``mass``, ``cg_x``), a definition key by its full name (``mass.ixx_kgm2``,
        ``rotor.main.blade.twist_deg``: :mod:`rotortrim.aircraft.keys`; the sweep checks it against its
        aircraft) or ``sample`` (a population's sample index, :data:`SAMPLE`).
    values : tuple of float
        Its values, in the SI unit of :attr:`signal` (m/s, deg, m, kg; a definition key's in the file's unit),
        distinct and finite; a sample axis's are 0, 1, ..., N-1.
    """

    name: str
    values: tuple[float, ...]

    def __post_init__(self):
        if not isinstance(self.name, str) or not (self.name in AXES or self.name == SAMPLE
                                                  or _DEFINITION_KEY.match(self.name)):
            raise ValueError(f"sweep axis {self.name!r}: unknown; allowed: {', '.join(AXES)}, a definition key "
                             "(mass.ixx_kgm2, rotor.main.radius_m ...) or sample")
        vals = tuple(real_number(v, f"sweep axis {self.name} value") for v in self.values)
        if not vals:
            raise ValueError(f"sweep axis {self.name}: no values")
        if len(set(vals)) != len(vals):
            dup = sorted({v for v in vals if vals.count(v) > 1})
            raise ValueError(f"sweep axis {self.name}: repeated value(s) {', '.join(f'{v:g}' for v in dup)}")
        if self.name == SAMPLE and vals != tuple(float(k) for k in range(len(vals))):
            raise ValueError(f"sweep axis {SAMPLE}: its values are the sample indices 0, 1, ..., N-1")
        object.__setattr__(self, "values", vals)

    @property
    def signal(self) -> S.Signal:
        """The axis quantity's :class:`~rotortrim.signals.Signal` (name, SI unit, description)."""
        if self.name == SAMPLE:
            return SAMPLE_SIGNAL
        if self.name not in AXES:
            return definition_signal(self.name)
        return AXES[self.name][1]

    @property
    def kind(self) -> str:
        """``"condition"``, ``"aircraft"`` (mass, cg_x), ``"definition"`` (a definition key) or ``"sample"``."""
        if self.name == SAMPLE:
            return SAMPLE
        return AXES[self.name][0] if self.name in AXES else "definition"

    @property
    def key(self) -> str:
        """The dimension's name: the SI key (``speed_m_s``, ``mass_kg``)."""
        return self.signal.key


def axis(name: str, values: Iterable[float] | float | str) -> SweepAxis:
    """A :class:`SweepAxis` from a name (``speed``, or its key ``speed_m_s``) and values: numbers in the
    axis's SI unit, or a text of :func:`parse_values` (``"0:60:1"``, ``"0:120:10kt"``, ``"0,500,1000ft"``)."""
    key = name if isinstance(name, str) and _DEFINITION_KEY.match(name) and name not in AXES else _axis_name(name)
    if isinstance(values, str):
        values = parse_values(values, AXES[key][1].unit if key in AXES else definition_signal(key).unit)
    elif isinstance(values, int | float | np.integer | np.floating):
        values = (values,)
    return SweepAxis(key, tuple(values))


def _axis_name(name: str) -> str:
    for k, (_, sig) in AXES.items():
        if name in (k, sig.key):
            return k
    import difflib

    names = [*AXES, *(s.key for _, s in AXES.values())]
    close = difflib.get_close_matches(str(name), names, n=3, cutoff=0.6)
    hint = f"; did you mean {' or '.join(close)}?" if close else ""
    raise ValueError(f"sweep axis {name!r}: unknown{hint}; allowed: {', '.join(AXES)} (or their keys "
                     f"{', '.join(s.key for _, s in AXES.values())}), or a definition key")


def parse_values(text: str, unit: str) -> tuple[float, ...]:
    """The values of an axis written in ``text`` as a range ``A:B:S`` (A to B inclusive in steps of S), a list
    ``V1,V2,...`` or a single value, each number optionally with a unit of
    :data:`rotortrim.signals.INPUT_UNITS` (``60kt``, ``1000ft``, ``500fpm``, ``3deg``); a unit on the last
    number alone applies to all (``0:120:10kt``). Returns the values in the SI ``unit``.

    Raises ``ValueError`` for an empty or reversed range, a step of zero, an unknown unit, a repeated value.
    """
    text = text.strip()
    if not text:
        raise ValueError("empty value: expected V, V1,V2,... or A:B:S")
    if ":" in text:
        parts = [p.strip() for p in text.split(":")]
        if len(parts) != 3 or not all(parts):
            raise ValueError(f"{text!r}: a range is A:B:S (start, end inclusive, step), e.g. 0:60:5")
        (a, b, step), factors = zip(*_numbers(parts, unit), strict=True)
        factor = factors[0] if len(set(factors)) == 1 else 1.0
        if factor != 1.0:  # one unit: the range in the unit written, converted at the end
            a, b, step = a / factor, b / factor, step / factor
        if step == 0:
            raise ValueError(f"{text!r}: the step is zero")
        if (b - a) * step < 0:
            raise ValueError(f"{text!r}: reversed range (from {a:g} to {b:g} {unit} the step must be "
                             f"{'negative' if b < a else 'positive'})")
        n = int(math.floor((b - a) / step + 1e-9)) + 1
        if n > 1_000_000:
            raise ValueError(f"{text!r}: {n} values; at most 1,000,000")
        # rounded to 12 significant digits so that 0.1-steps land on 0.3, not 0.30000000000000004
        values = tuple(float(f"{a + k * step:.12g}") * factor for k in range(n))
    else:
        parts = [p.strip() for p in text.split(",")]
        if not all(parts):
            raise ValueError(f"{text!r}: an empty entry in the list")
        values = tuple(v for v, _ in _numbers(parts, unit))
    if len(set(values)) != len(values):
        raise ValueError(f"{text!r}: repeated value(s)")
    return values


def _numbers(parts: list[str], unit: str) -> list[tuple[float, float]]:
    """(number in ``unit``, factor of the unit it was written in) of each of ``parts``; a unit on the last
    part alone applies to every bare number."""
    table = S.INPUT_UNITS.get(unit, {unit: 1.0})
    last = parts[-1]
    shared = None
    by_length = sorted(table, key=len, reverse=True)
    for suffix in by_length:  # a unit's case is ignored (KTS is kts), as parse_quantity ignores it
        if last.lower().endswith(suffix.lower()) and last[: -len(suffix)].strip():
            shared = last[-len(suffix):]
            break
    out = []
    for p in parts:
        text = p + shared if (_is_number(p) and shared) else p
        written = next((sfx for sfx in by_length if text.lower().endswith(sfx.lower())), None)
        out.append((S.parse_quantity(text, unit), table[written] if written else 1.0))
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# ----------------------------------------------------------------------------------------------- plan


@dataclass(frozen=True)
class SweepPlan:
    """The points of a sweep and its chains.

    Attributes
    ----------
    axes : tuple of SweepAxis
        The axes, the continuation axis first.
    shape : tuple of int
        Values per axis.
    chains : tuple of tuple of int
        The chains: flat indices (C order over :attr:`shape`) of the points, in the order they are trimmed.
    """

    axes: tuple[SweepAxis, ...]
    shape: tuple[int, ...]
    chains: tuple[tuple[int, ...], ...]

    @property
    def size(self) -> int:
        """Number of points."""
        return int(np.prod(self.shape))

    def values(self, flat: int) -> dict[str, float]:
        """``{axis name: value}`` (SI) of the point with flat index ``flat``."""
        idx = np.unravel_index(flat, self.shape)
        return {a.name: a.values[i] for a, i in zip(self.axes, idx, strict=True)}


def plan(axes: Sequence[SweepAxis], chain_length: int | None = None) -> SweepPlan:
    """The :class:`SweepPlan` of ``axes``: one chain along the first axis per combination of the others,
    split into pieces of at most ``chain_length`` points (each piece starts from a zero guess) if given."""
    axes = tuple(axes)
    if not axes:
        raise ValueError("a sweep needs at least one axis")
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise ValueError(f"sweep axes: each axis once; got {', '.join(names)}")
    if chain_length is not None and (isinstance(chain_length, bool) or not isinstance(chain_length, int)
                                     or chain_length < 1):
        raise ValueError(f"chain_length = {chain_length!r}: must be a whole number >= 1 or None")
    shape = tuple(len(a.values) for a in axes)
    size = math.prod(shape)  # exact (Python integers): no overflow before the check
    lim = limits.INPUTS["sweep_points"]
    if size > lim.hi:
        raise ValueError(f"sweep axes {' x '.join(a.name for a in axes)}: {' x '.join(map(str, shape))} = {size:,} "
                         f"points, more than the {lim.hi:,.0f} a sweep may have ({lim.why}); split it")
    flat = np.arange(size).reshape(shape)
    lines = flat.reshape(shape[0], -1).T  # each row: one chain along axis 0
    chains: list[tuple[int, ...]] = []
    for row in lines:
        line = tuple(int(i) for i in row)
        step = chain_length or len(line)
        chains += [line[k: k + step] for k in range(0, len(line), step)]
    return SweepPlan(axes=axes, shape=shape, chains=tuple(chains))
