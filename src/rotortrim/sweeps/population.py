"""Populations of an aircraft: Monte-Carlo and designed samples of its definition keys, trimmed by the one
sweep engine, and their statistics.

A population is a table of samples: one row per sample, one column per definition key
(:mod:`rotortrim.aircraft.keys`: ``mass.mass_kg``, ``mass.cg_m[0]``, ``fuselage.drag_area_x_m2`` ...), each
drawn from its :class:`Distribution` (uniform, normal, truncated normal, or a list of values). The draws are
made once, before any work, by :func:`draw` from a seeded ``numpy.random.Generator`` (PCG64) in the process
that defines the sweep: the table travels with the sweep definition to every worker, so that a seed gives the
same samples, and the same trims, bit for bit on any executor. ``design = "random"`` draws independent
uniforms per key; ``"lhs"`` a Latin hypercube (each key's N draws one per stratum of probability 1/N, the
strata shuffled independently per key); each uniform ``u`` becomes a value through the distribution's
inverse CDF (:meth:`Distribution.value`).

In a sweep the samples are the axis ``sample`` (indices 0 .. N-1); with condition axes before it each sample
is trimmed along the first axis with continuation, as every sweep; as the first (only) axis each sample
starts from a zero guess. The result is the sweep's Dataset; :func:`with_samples` puts each key's drawn
values on it as a coordinate along ``sample``, :func:`statistics` gives the quantiles of every variable and
output over the samples (the converged trims), the fraction converged and, for a sweep with
``stability=True``, the probability of an unstable trim (the linear model's largest real eigenvalue above
zero: :data:`rotortrim.signals.MAX_REAL_EIGENVALUE`).
"""

from __future__ import annotations

import json
import math
import statistics as _stats
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from rotortrim._checks import is_real

__all__ = ["DESIGNS", "DISTRIBUTIONS", "Distribution", "Samples", "draw", "parse_distribution", "statistics",
           "unstable_probability", "with_samples"]

#: Distribution kinds and their parameters.
DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "sd"),
                 "truncnormal": ("mean", "sd", "low", "high"), "list": ("values",)}
#: Sample designs.
DESIGNS = ("random", "lhs")
_NORMAL = _stats.NormalDist()


@dataclass(frozen=True)
class Distribution:
    """One key's distribution: ``kind`` (:data:`DISTRIBUTIONS`) and its ``params`` (uniform: low, high; normal:
    mean, sd; truncnormal: mean, sd, low, high; list: the values, each equally likely), in the key's unit."""

    kind: str
    params: tuple[float, ...]

    def __post_init__(self):
        if self.kind not in DISTRIBUTIONS:
            raise ValueError(f"distribution {self.kind!r}: unknown; allowed: {', '.join(DISTRIBUTIONS)}")
        p = tuple(float(v) for v in self.params)
        if not all(math.isfinite(v) for v in p):
            raise ValueError(f"{self.kind}: its parameters must be finite numbers, got {self.params}")
        want = len(DISTRIBUTIONS[self.kind])
        if self.kind == "list":
            if not p:
                raise ValueError("list: give at least one value")
        elif len(p) != want:
            raise ValueError(f"{self.kind}: expected {want} parameters ({', '.join(DISTRIBUTIONS[self.kind])}), "
                             f"got {len(p)}")
        if self.kind == "uniform" and not p[0] < p[1]:
            raise ValueError(f"uniform:{p[0]:g}:{p[1]:g}: low must be below high")
        if self.kind in ("normal", "truncnormal") and not p[1] > 0:
            raise ValueError(f"{self.kind}: sd = {p[1]:g} must be > 0")
        if self.kind == "truncnormal" and not p[2] < p[3]:
            raise ValueError(f"truncnormal: low {p[2]:g} must be below high {p[3]:g}")
        object.__setattr__(self, "params", p)

    @property
    def bounds(self) -> tuple[float, float]:
        """The lowest and highest value it can give (infinite for a normal)."""
        p = self.params
        if self.kind == "uniform":
            return p[0], p[1]
        if self.kind == "truncnormal":
            return p[2], p[3]
        if self.kind == "list":
            return min(p), max(p)
        return -math.inf, math.inf

    def value(self, u: float) -> float:
        """The value (in the key's units) at cumulative probability ``u`` in [0, 1) (the inverse CDF)."""
        p = self.params
        if self.kind == "uniform":
            return p[0] + (p[1] - p[0]) * u
        if self.kind == "list":
            return p[min(int(u * len(p)), len(p) - 1)]
        if self.kind == "normal":
            return p[0] + p[1] * _NORMAL.inv_cdf(min(max(u, 1e-300), 1.0 - 1e-16))
        lo, hi = _NORMAL.cdf((p[2] - p[0]) / p[1]), _NORMAL.cdf((p[3] - p[0]) / p[1])
        q = min(max(lo + (hi - lo) * u, 1e-300), 1.0 - 1e-16)
        return min(max(p[0] + p[1] * _NORMAL.inv_cdf(q), p[2]), p[3])

    def text(self) -> str:
        """As :func:`parse_distribution` reads it (``uniform:1300:1600``)."""
        if self.kind == "list":
            return "list:" + ",".join(repr(v) for v in self.params)
        return ":".join([self.kind, *(repr(v) for v in self.params)])


def parse_distribution(text: str) -> Distribution:
    """A :class:`Distribution` from ``text``: ``uniform:LOW:HIGH``, ``normal:MEAN:SD``, ``truncnormal:MEAN:SD:LOW:HIGH``
    or ``list:V1,V2,...`` (numbers in the key's unit); ``ValueError`` naming what is allowed."""
    kind, sep, rest = str(text).strip().partition(":")
    if kind not in DISTRIBUTIONS or not sep:
        raise ValueError(f"{text!r}: expected uniform:LOW:HIGH, normal:MEAN:SD, truncnormal:MEAN:SD:LOW:HIGH or "
                         "list:V1,V2,...")
    parts = rest.split(",") if kind == "list" else rest.split(":")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{text!r}: its parameters must be numbers") from None
    return Distribution(kind, values)


@dataclass(frozen=True)
class Samples:
    """A population's sample table: ``keys`` (full definition-key names), ``values`` (one row per sample, a
    value per key, in the keys' units) and ``spec`` (JSON text: the distributions, the design, the seed)."""

    keys: tuple[str, ...]
    values: tuple[tuple[float, ...], ...]
    spec: str = "{}"

    def __len__(self) -> int:
        return len(self.values)

    def row(self, index: int) -> dict[str, float]:
        """``{key: value}`` of sample ``index`` (each value in its key's units, as in the file)."""
        return dict(zip(self.keys, self.values[index], strict=True))

    def to_json(self) -> str:
        """The table as JSON text (the Dataset's ``samples`` attribute: exact, Python's float repr)."""
        return json.dumps({"keys": list(self.keys), "values": [list(r) for r in self.values],
                           "spec": json.loads(self.spec)})


def draw(distributions: Mapping[str, Distribution | str], n: int, *, seed: int = 0,
         design: str = "random") -> Samples:
    """``n`` samples of the keys of ``distributions`` (``{key: Distribution or its text}``, the keys' full
    names, in the order given) from ``numpy.random.default_rng(seed)``, by ``design`` (:data:`DESIGNS`).
    The same arguments give the same table bit for bit."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= int(n) <= 1_000_000:
        raise ValueError(f"samples = {n!r}: a whole number from 1 to 1,000,000")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or int(seed) < 0:
        raise ValueError(f"seed = {seed!r}: a whole number >= 0")
    if design not in DESIGNS:
        raise ValueError(f"design = {design!r}: allowed: {', '.join(DESIGNS)}")
    if not distributions:
        raise ValueError("a population needs at least one sampled key")
    dists = {k: d if isinstance(d, Distribution) else parse_distribution(d) for k, d in distributions.items()}
    n = int(n)
    rng = np.random.default_rng(int(seed))
    k = len(dists)
    if design == "random":
        u = rng.random((n, k))
    else:  # Latin hypercube: one draw per stratum of 1/n per key, strata shuffled independently
        u = (np.column_stack([rng.permutation(n) for _ in range(k)]) + rng.random((n, k))) / n
    cols = [[d.value(float(u[i, j])) for i in range(n)] for j, d in enumerate(dists.values())]
    values = tuple(tuple(float(cols[j][i]) for j in range(k)) for i in range(n))
    spec = json.dumps({"distributions": {key: d.text() for key, d in dists.items()}, "samples": n,
                       "design": design, "seed": int(seed)})
    return Samples(keys=tuple(dists), values=values, spec=spec)


def with_samples(ds):
    """``ds`` (a sweep Dataset with a ``sample`` dimension and its ``samples`` attribute) with each sampled
    key's values as a coordinate along ``sample`` (named by the key); ``ds`` itself without samples."""
    text = ds.attrs.get("samples")
    if not text or "sample" not in ds.dims:
        return ds
    table = json.loads(text)
    values = np.array(table["values"], dtype=float).reshape(len(table["values"]), len(table["keys"]))
    from rotortrim.sweeps.plan import definition_signal

    coords = {}
    for j, key in enumerate(table["keys"]):
        sig = definition_signal(key)
        coords[key] = ("sample", values[:, j], {"units": sig.unit, "description": f"the sample's {key}",
                                                "long_name": key})
    return ds.assign_coords(coords)


#: Quantiles :func:`statistics` gives by default.
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


def _numeric(ds) -> list[str]:
    roles = ("trim variable", "residual", "output")
    return [k for k, v in ds.data_vars.items() if v.attrs.get("role") in roles and v.dtype.kind == "f"]


def statistics(ds, quantiles: Sequence[float] = QUANTILES, *, unstable_above: float = 0.0):
    """Statistics over the samples of the sweep Dataset ``ds`` (a ``sample`` dimension): an
    :class:`xarray.Dataset` with the ``quantiles`` (dimension ``quantile``) of every trim variable, residual
    and output over the samples whose trim converged (within or beyond the limits; NaN where none did), on
    the other axes; ``converged_fraction`` and ``within_limits_fraction`` over all the samples; with the
    stability output (``sweep(stability=True)``), ``unstable_probability``: the fraction of converged samples
    whose largest real eigenvalue is above ``unstable_above`` [1/s]. The sampled keys' quantiles are there
    too (their coordinates)."""
    import xarray as xr

    if "sample" not in ds.dims:
        raise ValueError("statistics: the Dataset has no sample dimension (a sweep with samples=...)")
    q = [float(v) for v in quantiles]
    if not q or any(not (is_real(v) and 0.0 <= v <= 1.0) for v in q):
        raise ValueError(f"quantiles = {quantiles!r}: numbers from 0 to 1")
    ds = with_samples(ds)
    conv = ds["converged"] == 1
    data = {}
    for k in _numeric(ds):
        data[k] = ds[k].where(conv).quantile(q, dim="sample", skipna=True).assign_attrs(ds[k].attrs)
    for k in (c for c in ds.coords if c != "sample" and ds[c].dims == ("sample",)):
        data[k] = ds[k].reset_coords(drop=True).quantile(q, dim="sample").assign_attrs(ds[k].attrs)
    n = ds.sizes["sample"]
    data["converged_fraction"] = (conv.sum("sample") / n).assign_attrs(
        units="", description="fraction of the samples whose trim converged (within or beyond the limits)")
    data["within_limits_fraction"] = ((ds["within_limits"] == 1).sum("sample") / n).assign_attrs(
        units="", description="fraction of the samples whose trim converged within every limit")
    if "max_real_eigenvalue_1_s" in ds:
        data["unstable_probability"] = unstable_probability(ds, unstable_above)
    out = xr.Dataset(data)
    out.attrs = {"samples": ds.attrs.get("samples", ""), "aircraft": ds.attrs.get("aircraft", ""),
                 "quantiles_of": "the converged samples"}
    return out


def unstable_probability(ds, above: float = 0.0):
    """The fraction of the converged samples of ``ds`` (on its other axes) whose linear model has an
    eigenvalue with real part above ``above`` [1/s] (:data:`rotortrim.signals.MAX_REAL_EIGENVALUE`); NaN
    where no sample converged."""
    if "max_real_eigenvalue_1_s" not in ds:
        raise ValueError("unstable_probability: no max_real_eigenvalue_1_s: sweep with stability=True "
                         "(rotortrim sweep --stability)")
    lam = ds["max_real_eigenvalue_1_s"]
    ok = (ds["converged"] == 1) & lam.notnull()
    n = ok.sum("sample")
    p = ((lam > above) & ok).sum("sample") / n.where(n > 0)
    return p.assign_attrs(units="", description=f"fraction of the converged samples whose largest real "
                          f"eigenvalue is above {above:g} 1/s (an unstable trim)")
