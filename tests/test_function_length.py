"""Functions a reader can hold: no function in src/ is longer than MAX_LINES lines of code, its docstring not
counted (a numpydoc parameter list is reading help, not code to hold in the head), unless it is allowed below.

The allow-list is explicit and commented: the documented kernels (for good; the test fails on an entry that no
longer needs to be there, so the list only shrinks).
"""

from __future__ import annotations

import ast
from pathlib import Path

import rotortrim

ROOT = Path(rotortrim.__file__).parent
MAX_LINES = 80

#: Documented kernels, kept whole on purpose.
KERNELS = {
    "model/rotor.py::rotor_loads",  # the blade-element loop over blades and stations (module docstring)
    "solver/bvls.py::bvls",  # a line-for-line port of SciPy's BVLS, kept whole to be read against it
}

def _allowed(name: str) -> bool:
    return name in KERNELS


def _code_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines from ``def`` to the function's last line, less its docstring's."""
    n = node.end_lineno - node.lineno + 1
    first = node.body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        n -= first.end_lineno - first.lineno + 1
    return n


def _lengths() -> dict[str, int]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                out[f"{rel}::{node.name}"] = max(out.get(f"{rel}::{node.name}", 0), _code_lines(node))
    return out


def test_no_function_over_the_limit():
    long = {name: n for name, n in _lengths().items() if n > MAX_LINES and not _allowed(name)}
    assert not long, f"functions over {MAX_LINES} lines of code (split them, or allow a documented kernel): {long}"


def test_the_kernel_list_only_shrinks():
    lengths = _lengths()
    stale = sorted(name for name in KERNELS if lengths.get(name, 0) <= MAX_LINES)
    assert not stale, f"no longer over {MAX_LINES} lines (or gone): remove from KERNELS: {stale}"
