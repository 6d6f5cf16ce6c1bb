"""The layers stay visible: no module imports from a layer above its own (README, 'What is inside')."""

from __future__ import annotations

import ast
from pathlib import Path

import rotortrim

ROOT = Path(rotortrim.__file__).parent

# Rank of each top-level module or package; a module may import only from ranks below its own (and from
# its own package). The vocabulary (signals), file writing (_io), the numba cache set-up and numba for the
# kernels with their threads (_jit, above the cache set-up it configures) are below all.
RANK = {
    "signals": 0, "_io": 0, "_numba_cache": 0, "_jit": 0.5, "limits": 0, "_longrun": 0,
    "airfoils": 1, "aircraft": 2, "model": 3, "sim": 4, "solver": 4,
    "problems": 5, "adapters": 5, "flight": 5, "sweeps": 5.5, "analysis": 6, "api": 7, "cli": 8, "__main__": 9,
}


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module and node.module.startswith("rotortrim"):
            parts = node.module.split(".")
            if len(parts) > 1:
                out.add(parts[1])
            else:  # from rotortrim import x
                out |= {a.name for a in node.names if a.name in RANK}
        elif isinstance(node, ast.Import):
            out |= {a.name.split(".")[1] for a in node.names if a.name.startswith("rotortrim.")}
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
            if target == "__version__":
                continue
            if RANK.get(target, -1) >= RANK[top]:
                bad.append(f"{'/'.join(rel)} imports rotortrim.{target}")
    assert not bad, bad


def test_solver_knows_nothing_of_rotorcraft():
    for path in (ROOT / "solver").glob("*.py"):
        assert _imports(path) <= {"solver"}, path.name
