"""Checks the command line makes before any work starts, and the safe writing of its outputs.

* Every output path (``--json``, ``--csv``, ``--plot``, ``--out DIR``) is checked when the flags are parsed:
  its folder exists and a file can be created there (tried, then removed), an existing file is writable,
  a plot's suffix is a format matplotlib writes; then, before the work, the outputs are checked to be
  distinct from one another and from the input definition (:func:`check_distinct`).
* A special file is written into, never replaced: a character device (``/dev/null``, a terminal) or a FIFO
  (which, as with the shell's ``>``, waits for a reader). A folder, a block device or a socket is refused.
  A symbolic link is followed: its target is written.
* An output that fails while written names the flag and the user's path, not the temporary file
  (:func:`writing`).
* ``NAME=VALUE`` flags may not repeat a name (:func:`unique_assignments`).

Every message names the flag and the path or value as the user gave it; :class:`CliError` means exit 2.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

__all__ = [
    "GuardError",
    "PLOT_FORMATS_FALLBACK",
    "check_distinct",
    "check_output_dir",
    "check_output_file",
    "output_file_problem",
    "plot_formats",
    "unique_assignments",
    "writing",
]

#: The formats matplotlib's Agg, PDF, PS and SVG backends write (used when matplotlib is not importable).
PLOT_FORMATS_FALLBACK = ("eps", "jpeg", "jpg", "pdf", "pgf", "png", "ps", "raw", "rgba", "svg", "svgz", "tif",
                         "tiff", "webp")


class GuardError(ValueError):
    """A bad output or input found before the work (the message names the flag): exit 2."""


def plot_formats() -> tuple[str, ...]:
    """The file suffixes (without the dot) matplotlib can write a figure as."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        return PLOT_FORMATS_FALLBACK
    return tuple(sorted(FigureCanvasBase.get_supported_filetypes()))


def _probe(folder: Path) -> str | None:
    """Why no file can be created in ``folder`` (tried: a temporary file, removed at once), else None."""
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".rotortrim-probe.", suffix=".tmp")
    except OSError as exc:
        return exc.strerror or str(exc)
    os.close(fd)
    try:
        os.unlink(tmp)
    except OSError:
        pass
    return None


def output_file_problem(text: str, *, plot: bool = False) -> str | None:
    """Why the file ``text`` cannot be written as an output (``plot``: also a figure format matplotlib
    writes), else None; see :func:`check_output_file`."""
    if not text:
        return "expected a file path"
    p = Path(text).expanduser()
    if plot:
        fmt = p.suffix.lstrip(".").lower()
        formats = plot_formats()
        if fmt not in formats:
            return (f"unknown figure format {p.suffix or '(no suffix)'!r}; allowed suffixes: "
                    f"{', '.join('.' + f for f in formats)}")
    real = Path(os.path.realpath(p))  # a symlink's target is what gets written
    try:
        st = os.stat(real)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        return f"cannot be examined ({exc.strerror or exc})"
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            return "is a folder; expected a file path"
        if stat.S_ISBLK(st.st_mode) or stat.S_ISSOCK(st.st_mode):
            kind = "a block device" if stat.S_ISBLK(st.st_mode) else "a socket"
            return f"is {kind}; refused (only regular files, character devices and FIFOs are written)"
        if not os.access(real, os.W_OK):
            return "not writable (permission denied)"
        if not stat.S_ISREG(st.st_mode):
            return None  # a character device or a FIFO: written into in place
    folder = real.parent
    if not folder.is_dir():
        shown = str(p.parent) if Path(os.path.realpath(p.parent)) == folder else f"{p.parent} ({folder})"
        return f"folder {shown} does not exist"
    problem = _probe(folder)
    if problem is not None:
        return f"no file can be written in the folder {folder} ({problem})"
    return None


def check_output_file(flag: str, text: str, *, plot: bool = False) -> str:
    """Check that the file ``text`` given to ``flag`` can be written; returns it (user's home expanded).

    Parameters
    ----------
    flag : str
        The flag, for messages (``"--json"``).
    text : str
        The path as the user gave it.
    plot : bool, optional
        A figure: its suffix must be a format matplotlib writes (:func:`plot_formats`).

    Raises
    ------
    GuardError
        Naming the flag and the path: a folder, a block device or socket, a missing or unwritable folder,
        an unwritable file, an unknown plot format.
    """
    problem = output_file_problem(text, plot=plot)
    if problem is not None:
        raise GuardError(f"{flag} {text}: {problem}")
    return str(Path(text).expanduser())


def check_output_dir(flag: str, text: str) -> Path:
    """Check that the folder ``text`` given to ``flag`` is (or can be created as) a writable folder; returns
    it. Nothing is created: the nearest existing folder above it is tried instead.

    Parameters
    ----------
    flag : str
        The flag, for messages (``"--out"``).
    text : str
        The folder as the user gave it.
    """
    if not text:
        raise GuardError(f"{flag} '': expected a folder")
    p = Path(text).expanduser()
    real = Path(os.path.realpath(p))
    if real.exists() and not real.is_dir():
        raise GuardError(f"{flag} {text}: exists and is not a folder")
    folder = real
    while not folder.exists():
        folder = folder.parent
    if not folder.is_dir():
        raise GuardError(f"{flag} {text}: {folder} is not a folder, so {text} cannot be created")
    problem = _probe(folder)
    if problem is not None:
        what = "folder" if folder == real else f"folder {folder}, where {text} would be created"
        raise GuardError(f"{flag} {text}: no file can be written in the {what} ({problem})")
    return p


def _identity(text: str) -> tuple | None:
    """What makes two paths the same file: (device, inode) of an existing regular file, else its real path;
    None for a special file (writing into it twice is harmless)."""
    real = os.path.realpath(Path(text).expanduser())
    try:
        st = os.stat(real)
    except OSError:
        return ("path", real)
    if not stat.S_ISREG(st.st_mode):
        return None
    return ("inode", st.st_dev, st.st_ino)


def check_distinct(outputs: Mapping[str, str | None], inputs: Mapping[str, str | None] | None = None) -> None:
    """Refuse two outputs that are the same file, or an output that is an input file.

    Parameters
    ----------
    outputs : mapping
        ``{flag: path or None}`` of the files to write (``"-"``: standard output, at most once).
    inputs : mapping, optional
        ``{flag: path or None}`` of files read (a built-in name that is no file is ignored).
    """
    seen: dict[tuple, tuple[str, str]] = {}
    stdout: str | None = None
    for flag, text in (inputs or {}).items():
        if text is not None and os.path.isfile(Path(text).expanduser()):
            key = _identity(text)
            if key is not None:
                seen[key] = (flag, text)
    n_inputs = len(seen)
    for flag, text in outputs.items():
        if text is None:
            continue
        if text == "-":
            if stdout is not None:
                raise GuardError(f"{flag} -: standard output is already taken by {stdout} -; give a file")
            stdout = flag
            continue
        key = _identity(text)
        if key is None:
            continue
        if key in seen:
            other_flag, other = seen[key]
            role = "the input" if list(seen).index(key) < n_inputs else "the output"
            raise GuardError(f"{flag} {text}: the same file as {role} {other_flag} {other}; give each output a "
                             "path of its own")
        seen[key] = (flag, text)


@contextlib.contextmanager
def writing(flag: str, text: str) -> Iterator[None]:
    """Re-word an ``OSError`` raised while the output of ``flag`` is written as a :class:`GuardError`
    naming the flag and the user's path ``text`` (not the temporary file beside it)."""
    try:
        yield
    except OSError as exc:
        raise GuardError(f"{flag} {text}: cannot write the file ({exc.strerror or exc}); nothing was written "
                         "there") from None


def unique_assignments(flag: str, pairs: Sequence[tuple[str, float]]) -> dict[str, float]:
    """``dict(pairs)`` of ``NAME=VALUE`` flags, refusing a name given twice (the last would silently win)."""
    out: dict[str, float] = {}
    for name, value in pairs:
        if name in out:
            raise GuardError(f"{flag} {name}={value:g}: {name} is already given ({name}={out[name]:g}); give "
                             "each name once")
        out[name] = value
    return out
