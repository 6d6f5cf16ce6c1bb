"""The numeric keys of an aircraft definition by name, and copies of a definition with some of them changed
(a sweep's definition axes and a population's samples).

A key is named by its path in the TOML the writer writes (:func:`rotortrim.aircraft.aircraft_to_dict`):
``TABLE.KEY`` for the tables an aircraft has once (``mass.mass_kg``, ``mass.ixx_kgm2``, ``drivetrain.rpm``,
``fuselage.drag_area_x_m2``), ``rotor.NAME.KEY`` and ``surface.NAME.KEY`` for a rotor or a surface by its
name (``rotor.main.radius_m``, ``surface.horizontal_stabilizer.area_m2``), ``rotor.NAME.blade.KEY`` for the
blades of a rotor (every blade that does not override the key), ``rotor.NAME.blade[I].KEY`` for blade ``I``
alone (an override of that blade), ``[I]`` after a vector's key for one element (``mass.cg_m[0]``,
``control_travel_deg.collective[1]``). A bare key (``mass_kg``, ``rpm``, ``cg_m[0]``) names the key of that
name in ``[mass]``, ``[drivetrain]`` or ``[fuselage]`` (the tables an aircraft has once), else the one key of
that name anywhere; an ambiguous or unknown name is refused with the names it could mean.

Only real-valued keys may change: a whole-number key (``blade_count``, ``stations``, ``azimuth_points``) sets
the model's layout (its states, its stations), not a quantity that varies. A changed definition is
validated by the loader exactly as the file would be: a value out of its range (:data:`rotortrim.limits.
DEFINITION`) or against another key (a root cutout beyond the tip) is a
:class:`~rotortrim.aircraft.errors.DefinitionError` that names the key, the value and the range.
"""

from __future__ import annotations

import copy
import difflib
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rotortrim._checks import is_real

from .definition import Aircraft

__all__ = ["definition_keys", "key_limit", "key_value", "resolve_key", "with_keys"]

#: Tables an aircraft has once: a bare key names its key in the first of these that has it.
SINGLE_TABLES = ("mass", "drivetrain", "fuselage")
_INDEX = re.compile(r"\[(\d+)\]")


def _dict(ac: Aircraft) -> dict[str, Any]:
    from .toml_writer import aircraft_to_dict

    return aircraft_to_dict(ac)


def _walk(prefix: str, value: Any, out: dict[str, float], whole: set[str]) -> None:
    if isinstance(value, bool) or isinstance(value, str):
        return
    if isinstance(value, dict):
        for k, v in value.items():
            _walk(f"{prefix}.{k}" if prefix else str(k), v, out, whole)
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            _walk(f"{prefix}[{i}]", v, out, whole)
    elif is_real(value):
        out[prefix] = float(value)
        if isinstance(value, int):
            whole.add(prefix)


def _named(d: dict[str, Any]) -> dict[str, Any]:
    """The writer's dict with rotors and surfaces keyed by name, blade overrides by blade index."""
    d = dict(d)
    rotors = {}
    for r in d.get("rotor", []):
        r = dict(r)
        for ov in r.pop("blade_override", []):
            r[f"blade[{int(ov['index'])}]"] = {k: v for k, v in ov.items() if k != "index"}
        rotors[r.pop("name")] = r
    d["rotor"] = rotors
    d["surface"] = {s["name"]: {k: v for k, v in s.items() if k != "name"} for s in d.get("surface", [])}
    d.pop("trim", None)  # names only
    return d


def definition_keys(ac: Aircraft, *, whole_numbers: bool = False) -> dict[str, float]:
    """``{key: value}`` of every real-valued key of ``ac`` (module docstring for the names), in the file's
    units; ``whole_numbers``: the whole-number keys (``rotor.main.blade_count`` ...) too."""
    out: dict[str, float] = {}
    whole: set[str] = set()
    _walk("", _named(_dict(ac)), out, whole)
    for r in ac.rotors:  # a single blade of a rotor: rotor.NAME.blade[I].KEY (its own value, override or not)
        base = f"rotor.{r.name}.blade"
        for k in [k for k in out if k.startswith(base + ".")]:
            for i in range(len(r.blades)):
                out.setdefault(f"{base}[{i}].{k[len(base) + 1:]}", _blade_value(ac, r.name, i, k[len(base) + 1:]))
    if not whole_numbers:
        out = {k: v for k, v in out.items() if k not in whole}
    return out


def _blade_value(ac: Aircraft, rotor: str, index: int, key: str) -> float:
    r = next(r for r in ac.rotors if r.name == rotor)
    v = getattr(r.blades[index], key.split("[")[0])
    for m in _INDEX.finditer(key):
        v = v[int(m.group(1))]
    return float(v)


def resolve_key(ac: Aircraft, name: str) -> str:
    """The full name of the definition key ``name`` of ``ac`` (module docstring); ``ValueError`` for a name
    that is unknown (with the names it may mean: "did you mean"), ambiguous, or not real-valued."""
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"definition key {name!r}: expected a key's name such as mass.mass_kg")
    name = name.strip()
    keys = definition_keys(ac)
    if name in keys:
        return name
    allk = definition_keys(ac, whole_numbers=True)
    bare = [k for k in allk if k == name or k.endswith("." + name)]
    if bare and not any(k in keys for k in bare):
        raise ValueError(f"definition key {name!r}: a whole number (it sets the model's layout: blades, "
                         "stations, azimuth points), not a quantity a sweep may vary")
    for table in SINGLE_TABLES:
        if f"{table}.{name}" in keys:
            return f"{table}.{name}"
    found = [k for k in keys if k.endswith("." + name)]
    if len(found) == 1:
        return found[0]
    if found:
        raise ValueError(f"definition key {name!r}: ambiguous in {ac.name}: give one of {', '.join(found)}")
    close = difflib.get_close_matches(name, list(keys) + sorted({k.rsplit('.', 1)[-1] for k in keys}), n=4,
                                      cutoff=0.6)
    hint = f"; did you mean {' or '.join(close)}?" if close else ""
    text_keys = _text_keys(ac)
    if name in text_keys or any(t.endswith("." + name) for t in text_keys):
        raise ValueError(f"definition key {name!r}: not a number (a name or a choice); only real-valued keys "
                         f"may vary{hint}")
    raise ValueError(f"definition key {name!r}: no such real-valued key in {ac.name}{hint} (the keys: "
                     "'rotortrim aircraft show NAME --json' or rotortrim.aircraft.keys.definition_keys)")


def _text_keys(ac: Aircraft) -> set[str]:
    out: set[str] = set()

    def walk(prefix: str, v: Any) -> None:
        if isinstance(v, dict):
            for k, x in v.items():
                walk(f"{prefix}.{k}" if prefix else str(k), x)
        elif isinstance(v, str | bool) or (isinstance(v, list) and v and all(isinstance(x, str) for x in v)):
            out.add(prefix)

    walk("", _named(_dict(ac)))
    return out


def key_value(ac: Aircraft, key: str) -> float:
    """The value of the (full-named) definition ``key`` of ``ac`` in the file's unit."""
    return definition_keys(ac)[key]


def _set(d: Any, parts: list[str], value: float) -> None:
    for p in parts[:-1]:
        d = d[int(p[1:-1])] if _INDEX.fullmatch(p) else d[p]
    last = parts[-1]
    if _INDEX.fullmatch(last):
        d[int(last[1:-1])] = value
    else:
        d[last] = value


def _split(key: str) -> list[str]:
    """``mass.cg_m[0]`` -> ``["mass", "cg_m", "[0]"]``; a blade override ``blade[1]`` stays whole."""
    parts: list[str] = []
    for p in key.split("."):
        if re.fullmatch(r"blade\[\d+\]", p):
            parts.append(p)
            continue
        head = p.split("[", 1)[0]
        parts += [head, *(f"[{i}]" for i in _INDEX.findall(p[len(head):]))]
    return parts


def with_keys(ac: Aircraft, values: Mapping[str, float]) -> Aircraft:
    """A copy of ``ac`` with the definition keys ``values`` (full names, :func:`resolve_key`; the file's units)
    set, validated by the loader as the file would be (``DefinitionError`` naming the key, value and range);
    ``ac`` itself when ``values`` is empty. The copy keeps ``ac``'s name and source."""
    if not values:
        return ac
    from .loader import _build, _Ctx, _file_label

    named = _named(_dict(ac))
    data = copy.deepcopy(named)
    for key, v in values.items():
        parts = _split(key)
        if parts[0] == "rotor" and len(parts) > 2 and parts[2].startswith("blade["):
            data["rotor"][parts[1]].setdefault(parts[2], {})
            blade = data["rotor"][parts[1]][parts[2]]
            base = data["rotor"][parts[1]]["blade"]
            if len(parts) > 4:  # a vector element of one blade: start from the blade's own vector
                blade.setdefault(parts[3], list(blade.get(parts[3], base[parts[3]])))
            _set(blade, parts[3:], float(v))
        else:
            _set(data, parts, float(v))
    raw = dict(data)
    rotors = []
    for rname, r in data["rotor"].items():
        r = dict(r)
        overrides = [{"index": int(k[6:-1]), **r.pop(k)} for k in sorted(k for k in list(r) if k.startswith("blade["))]
        rotors.append({"name": rname, **r, **({"blade_override": overrides} if overrides else {})})
    raw["rotor"] = rotors
    raw["surface"] = [{"name": n, **s} for n, s in data["surface"].items()]
    raw["trim"] = _dict(ac)["trim"]
    src = str(ac.source)
    label = _file_label(src)
    return _build(raw, _Ctx(f"{label} with {', '.join(f'{k} = {v:g}' for k, v in values.items())}",
                            Path.cwd()), src)


def key_limit(key: str):
    """The row of :data:`rotortrim.limits.DEFINITION` that bounds the definition ``key`` (full name:
    ``rotor.main.blade[1].mass_kg`` -> ``rotor.blade.mass_kg``), or None where the key has none of its own
    (the loader's generic magnitude bound and sign checks apply)."""
    from rotortrim import limits

    parts = [p.split("[", 1)[0] for p in key.split(".")]
    if parts[0] in ("rotor", "surface") and len(parts) > 2:
        parts = [parts[0], *parts[2:]]
    return limits.DEFINITION.get(".".join(parts))
