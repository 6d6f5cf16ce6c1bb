"""MkDocs hook: render the gallery's figures at build time, so the site shows what the code draws today.

Runs ``rotortrim.analysis.paper.reproduce`` (the figures of ``rotortrim paper``) into a temporary folder and
adds each PNG to the site as ``gallery/NAME.png`` (docs/gallery.md shows them with the command that makes
them). Nothing is written into docs/.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from mkdocs.structure.files import File

_TMP: tempfile.TemporaryDirectory | None = None


def on_files(files, config):
    global _TMP
    from rotortrim.analysis.paper import reproduce

    _TMP = tempfile.TemporaryDirectory(prefix="rotortrim-gallery-")
    out = Path(_TMP.name)
    reproduce(out)
    for png in sorted(out.glob("*.png")):
        files.append(File.generated(config, f"gallery/{png.name}", abs_src_path=str(png)))
    return files


def on_post_build(config):
    if _TMP is not None:
        _TMP.cleanup()
