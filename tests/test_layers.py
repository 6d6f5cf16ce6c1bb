"""The layers stay visible: no module imports from a layer above its own (README, 'What is inside')."""

from __future__ import annotations

import ast
from pathlib import Path

import rotortrim

ROOT = Path(rotortrim.__file__).parent

# Rank of each top-level module or package; a module may import only from ranks below its own (and from
# its own package). The vocabulary (signals), file writing (_io), the version, what counts as a number
# (_checks), the numba cache set-up and numba for the kernels with their threads (_jit, above the cache
# set-up it configures) are below all, and the flight condition (condition, with the atmosphere it reads)
# just above them, with the one TOML table walker (_tables, on limits and _checks). The sweep engine (sweeps) runs the trim problems of the built-in model and of the
# adapters. The package root (``rotortrim/__init__.py``, ROOT_PACKAGE below) is above all: its front door
# reaches every layer, so no module imports a name from it (``from rotortrim import __version__`` was one).
RANK = {
    "signals": 0, "_io": 0, "_numba_cache": 0, "_jit": 0.5, "limits": 0, "_longrun": 0, "_version": 0,
    "_checks": 0, "atmosphere": 0, "condition": 0.5, "_tables": 0.5,
    "airfoils": 1, "aircraft": 2, "model": 3, "sim": 4, "solver": 4,
    "problems": 5, "adapters": 5, "flight": 5, "sweeps": 5.5, "analysis": 6, "api": 7, "cli": 8, "__main__": 9,
}


#: What :func:`_imports` reports for an import of the package root itself: ``import rotortrim`` or
#: ``from rotortrim import NAME`` where NAME is not a module of the package (``__version__``, ``trim``, ...).
ROOT_PACKAGE = "rotortrim (the package root)"


def _is_module(name: str) -> bool:
    return (ROOT / f"{name}.py").is_file() or (ROOT / name / "__init__.py").is_file()


def _imports(path: Path) -> set[str]:
    """The top-level modules of rotortrim that ``path`` imports (ROOT_PACKAGE for the package root)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module and (
                node.module == "rotortrim" or node.module.startswith("rotortrim.")):
            parts = node.module.split(".")
            if len(parts) > 1:
                out.add(parts[1])
            else:  # from rotortrim import x: a module of the package, or a name of the root's
                out |= {a.name if _is_module(a.name) else ROOT_PACKAGE for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level > 1:
            out.add(f"a relative import above its package ({'.' * node.level}{node.module or ''})")
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "rotortrim":
                    out.add(ROOT_PACKAGE)
                elif a.name.startswith("rotortrim."):
                    out.add(a.name.split(".")[1])
    return out


def test_every_module_has_a_layer():
    tops = {p.name.removesuffix(".py") for p in ROOT.iterdir() if (p.suffix == ".py" or p.is_dir())
            and not p.name.startswith(("__pycache__", "__init__", "py.typed"))}
    assert tops <= set(RANK), sorted(tops - set(RANK))


def test_no_import_runs_upward():
    bad = []
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).parts
        top = rel[0].removesuffix(".py")
        if top == "__init__":
            continue  # the package root's lazy front door
        for target in _imports(path) - {top}:
            if target not in RANK or RANK[target] >= RANK[top]:  # the root, or an unranked or upper layer
                bad.append(f"{'/'.join(rel)} imports {target if target not in RANK else 'rotortrim.' + target}")
    assert not bad, bad


def test_the_root_counts_as_upward():
    """The check sees each form of an upward import (the package root, a name read from it, a module)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "m.py"
        f.write_text("import rotortrim\nfrom rotortrim import __version__, limits\nimport rotortrim.cli.main\n"
                     "from rotortrim.api import trim\n", encoding="utf-8")
        assert _imports(f) == {ROOT_PACKAGE, "limits", "cli", "api"}


def test_version_agrees_with_pyproject():
    import tomllib

    from rotortrim._version import __version__

    pyproject = ROOT.parents[1] / "pyproject.toml"
    if not pyproject.is_file():  # an installed copy, away from its source tree
        return
    assert tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]["version"] == __version__
    assert rotortrim.__version__ == __version__


def test_solver_knows_nothing_of_rotorcraft():
    for path in (ROOT / "solver").glob("*.py"):
        assert _imports(path) <= {"solver"}, path.name


def test_adapters_do_not_import_the_simulator():
    """The adapters to foreign models take a FlightCondition from its bottom module, not through ``sim``."""
    for path in (ROOT / "adapters").glob("*.py"):
        assert "sim" not in _imports(path), path.name


def test_the_flight_condition_is_reexported():
    from rotortrim.condition import FlightCondition
    from rotortrim.sim import condition

    assert condition.FlightCondition is FlightCondition is rotortrim.FlightCondition
    assert condition.real_number(3, "x") == 3.0

