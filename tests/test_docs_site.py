"""The documentation site builds in strict mode: a broken link, a missing reference or a warning fails."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _make_docs_command() -> list[str]:
    """The recipe of ``make docs``, read from the Makefile (so this test runs exactly what users run), with
    the Makefile's ``$(BIN)`` replaced by this interpreter's folder (the same venv under ``make test``)."""
    lines = (ROOT / "Makefile").read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("docs:"))
    recipe = [line.strip() for line in lines[start + 1:] if line.startswith("\t")][:1]
    assert recipe, "make docs has no recipe"
    return shlex.split(recipe[0].replace("$(BIN)", str(Path(sys.executable).parent)))


def test_make_docs_fails_on_a_warning():
    """The command is strict for real: no --quiet (which keeps warnings out of the strict count)."""
    cmd = _make_docs_command()
    assert "--strict" in cmd and "--quiet" not in cmd and "-q" not in cmd, cmd


def test_site_builds_strict(tmp_path):
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    cmd = _make_docs_command()
    env = dict(os.environ)
    while cmd and "=" in cmd[0] and not cmd[0].startswith("-"):  # the recipe's environment assignments
        key, _, value = cmd.pop(0).partition("=")
        env[key] = value
    cmd[0] = shutil.which(cmd[0]) or cmd[0]
    out = subprocess.run(
        [*cmd, "--site-dir", str(tmp_path / "site")],
        capture_output=True, text=True, env=env, cwd=ROOT, timeout=600,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert "WARNING" not in out.stderr.replace("[IPKernelApp] WARNING", ""), out.stderr[-3000:]
    # the API pages show the real parameters (a paragraph after a numpydoc Parameters list is parsed as
    # parameters unless it opens a section of its own)
    sim = (tmp_path / "site" / "api" / "sim" / "index.html").read_text(encoding="utf-8")
    assert "turn_rate_deg_s" in sim and "<code>Every</code>" not in sim and "<code>climb</code>" not in sim
    page = (tmp_path / "site" / "api" / "problems" / "index.html").read_text(encoding="utf-8")
    assert "TrimFailure" in page and "RotorcraftTrimResult" in page  # the reference is generated
    # the gallery's figures are drawn by this version's code at build time (docs_hooks/gallery.py)
    for name in ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7"):
        assert (tmp_path / "site" / "gallery" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    # and so are the notebooks' figures, each under the code that draws it
    gallery = (tmp_path / "site" / "gallery" / "index.html").read_text(encoding="utf-8")
    for stem in ("01_first_trim", "04_free_flight_scas", "06_autorotation"):
        assert (tmp_path / "site" / "gallery" / f"{stem}_0.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", stem
        assert f"{stem}_0.png" in gallery, stem
    assert "notebook-figures" not in gallery


def test_every_docs_page_is_in_the_nav():
    yaml = pytest.importorskip("yaml")

    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]

    def pages(node):
        if isinstance(node, str):
            yield node
        elif isinstance(node, list):
            for n in node:
                yield from pages(n)
        elif isinstance(node, dict):
            for v in node.values():
                yield from pages(v)

    listed = set(pages(nav))
    on_disk = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md")}
    assert on_disk - listed == set(), "pages missing from mkdocs.yml nav"
