"""Docstrings stay honest: every public function and class is documented, every parameter of a public
function is named in its docstring, and every docstring of something that takes or gives a number says
in which unit (python-control keeps its keyword arguments honest the same way)."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import pytest

import rotortrim

# modules whose public names are the package's API (private modules, the CLI's argparse plumbing and the
# compiled kernels' internals are left out: the kernels are documented in their module docstrings)
SKIP_MODULES = ("rotortrim._", "rotortrim.cli.", "rotortrim.__main__")

# a unit as docstrings write it: "[m/s]", "(rad)", "in deg", a key with a unit suffix, or the words
# "dimensionless" / "units" ("in the variables' units")
UNIT = re.compile(
    r"\[[^\]]*(m|s|kg|N|W|K|rad|deg|rev|revolutions|Pa|us|%|in)[^\]]*\]"
    r"|\b(rad|deg|m/s\^?2?|rad/s\^?2?|N m|kg/m\^3|revolutions?)\b"
    r"|_(m|s|kg|N|Nm|W|K|rad|deg|m_s|m_s2|rad_s|rad_s2|kg_m3|kgm2)\b"
    r"|dimensionless|units?\b|SI\b"
)


def _public_modules():
    for info in pkgutil.walk_packages(rotortrim.__path__, "rotortrim."):
        if info.name.startswith(SKIP_MODULES):
            continue
        yield importlib.import_module(info.name)


def _public_objects():
    seen = set()
    for mod in _public_modules():
        names = getattr(mod, "__all__", None)
        if names is None:
            names = [n for n, v in vars(mod).items() if not n.startswith("_")
                     and getattr(v, "__module__", None) == mod.__name__ and (inspect.isclass(v) or inspect.isfunction(v))]
        for n in names:
            obj = getattr(mod, n)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)) or id(obj) in seen:
                continue
            if not getattr(obj, "__module__", "").startswith("rotortrim"):
                continue
            seen.add(id(obj))
            yield f"{obj.__module__}.{obj.__qualname__}", obj


def _callables():
    for name, obj in _public_objects():
        if inspect.isfunction(obj):
            yield name, obj
        else:
            for mname, m in vars(obj).items():
                if mname.startswith("_") or not inspect.isfunction(m):
                    continue
                yield f"{name}.{mname}", m


def _numeric(obj) -> bool:
    """Whether a callable or class takes or gives a float/array."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return False
    text = str(sig)
    return bool(re.search(r"float|ndarray|np\.", text)) or any(
        isinstance(p.default, float) for p in sig.parameters.values()
    )


PUBLIC = list(_public_objects())
CALLABLES = list(_callables())
_names = {n for n, _ in PUBLIC}
EVERYTHING = PUBLIC + [(n, o) for n, o in CALLABLES if n not in _names]


def test_the_api_is_found():
    names = {n for n, _ in PUBLIC}
    assert "rotortrim.api.trim" in names or "rotortrim.problems.front.trim" in names
    assert "rotortrim.solver.newton.solve" in names and "rotortrim.signals.Signal" in names


@pytest.mark.parametrize("name, obj", PUBLIC, ids=[n for n, _ in PUBLIC])
def test_public_object_has_a_docstring(name, obj):
    assert inspect.getdoc(obj), f"{name} has no docstring"


@pytest.mark.parametrize("name, obj", CALLABLES, ids=[n for n, _ in CALLABLES])
def test_every_parameter_is_documented(name, obj):
    doc = inspect.getdoc(obj) or ""
    owner_doc = ""
    if "." in obj.__qualname__:  # a method: its class docstring may document the parameters (dataclasses)
        owner = getattr(importlib.import_module(obj.__module__), obj.__qualname__.split(".")[0], None)
        owner_doc = inspect.getdoc(owner) or ""
    if not doc:
        pytest.fail(f"{name} has no docstring")
    if doc.startswith(("See ", "Evaluate ``fun``")) or "see :meth:" in doc.lower():
        return  # delegates its documentation
    sig = inspect.signature(obj)
    missing = [p for p in sig.parameters if p not in ("self", "cls")
               and sig.parameters[p].kind not in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
               and not re.search(rf"\b{re.escape(p)}\b", doc + owner_doc)]
    assert not missing, f"{name}: parameters not named in the docstring: {missing}"


@pytest.mark.parametrize("name, obj", EVERYTHING, ids=[n for n, _ in EVERYTHING])
def test_numeric_docstrings_state_units(name, obj):
    if not _numeric(obj):
        return
    doc = inspect.getdoc(obj) or ""
    if doc.startswith("See :"):
        return  # delegates to the documented method it overrides
    assert UNIT.search(doc), f"{name}: takes or gives numbers but its docstring names no unit"
