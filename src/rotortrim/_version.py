"""The package's version, in a module of its own at the bottom of the layers: every module may read it
without importing the package root (whose front door reaches every layer). ``pyproject.toml`` carries the same
string (``tests/test_layers.py`` checks the two agree)."""

from __future__ import annotations

__version__ = "0.1.0"
