"""docs/adapters.md and the mapping parser agree: every key the parser reads is on the page, and the error
messages the page quotes are the parser's own (one table walker, rotortrim._tables, for definitions and
mappings alike)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from rotortrim.adapters import mapping as M
from rotortrim.adapters.mapping import MappingError, builtin_mapping_path, parse_mapping

PAGE = (Path(__file__).resolve().parents[1] / "docs" / "adapters.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("keys", [M._TOP_KEYS, *M._MODEL_KEYS.values(), M._VAR_KEYS, M._RES_KEYS, M._TIMING_KEYS,
                                  M._HOLD_KEYS, M._CONDITION_FIELDS])
def test_every_mapping_key_is_on_the_page(keys):
    missing = [k for k in keys if not re.search(rf"(`{k}\b|^{k} =|\b{k} = |[\[.]{k}\])", PAGE, flags=re.M)]
    assert not missing, f"keys of the mapping parser not in docs/adapters.md: {missing}"


def _ah1s() -> dict:
    import tomllib

    return tomllib.loads(builtin_mapping_path("ah1s").read_text(encoding="utf-8"))


def test_the_quoted_errors_are_the_parsers():
    data = _ah1s()
    no_upper = {**data, "variables": [{k: v for k, v in data["variables"][0].items() if k != "upper"},
                                      *data["variables"][1:]]}
    with pytest.raises(MappingError) as info:
        parse_mapping(no_upper, "ah1s.toml")
    name = data["variables"][0]["name"]
    assert str(info.value) == (f"ah1s.toml: variables[0] ({name}).upper: missing required key: every trim variable "
                               "needs a range (lower and upper, in its unit)")
    typo = {**data, "timing": {**{k: v for k, v in data["timing"].items() if k != "settle_s"},
                               "setle_s": data["timing"]["settle_s"]}}
    with pytest.raises(MappingError, match=r"^ah1s.toml: timing.setle_s = 60.0: unknown key \(did you mean "
                                           r"'settle_s'\?\); allowed keys in \[timing\]: dt_s, settle_s"):
        parse_mapping(typo, "ah1s.toml")
    assert "timing.setle_s = 60.0: unknown key (did you mean 'settle_s'?)" in PAGE


@pytest.mark.parametrize("where, value, text", [
    (("variables", 0, "lower"), "a", 'variables[0] (collective).lower = "a": wrong type: expected a number'),
    (("variables", 0, "scale"), -1.0, "variables[0] (collective).scale = -1.0: must be > 0"),
    (("variables", 0, "max_step"), float("nan"), "variables[0] (collective).max_step = nan: must be a finite"),
    (("timing", "average_revolutions"), 2.5, "timing.average_revolutions = 2.5: wrong type: expected an integer"),
    (("timing", "rotor_speed_unit"), "rps", 'timing.rotor_speed_unit = "rps": unknown value; allowed: rpm, rad/s, '
                                            "Hz"),
    (("residuals",), [{"name": "udot", "property": "x", "unit": "ft/s^2"}],
     'residuals[0] (udot).unit = "ft/s^2": unknown value; allowed: '),
    (("name",), "\x1b[31m", "name = "),
])
def test_each_kind_of_bad_value_names_entry_value_and_what_is_allowed(where, value, text):
    data = _ah1s()
    target = data
    for k in where[:-1]:
        target = target[k]
    target[where[-1]] = value
    if where[0] == "residuals":
        data["variables"] = data["variables"][:1]
    with pytest.raises(MappingError) as info:
        parse_mapping(data, "m.toml")
    assert str(info.value).startswith("m.toml: ") and text in str(info.value), str(info.value)
    assert "\x1b" not in str(info.value)  # a control character is shown escaped, never sent to the terminal


def test_max_step_may_be_infinite_and_the_builtin_parses():
    data = _ah1s()
    data["variables"][0]["max_step"] = float("inf")
    m = parse_mapping(data, "m.toml")
    assert m.variables[0].max_step == float("inf")
    builtin = M.load_mapping(builtin_mapping_path("ah1s"))
    assert parse_mapping(_ah1s(), builtin.source, builtin_mapping_path("ah1s").parent) == builtin
