"""The one way rotortrim writes a file: atomically, readable under the user's umask, never half-written.

Every writer of the package (JSON, CSV, PNG, text reports) goes through :func:`atomic_write`. A temporary
file's name carries its writer's pid and host (``.NAME.p<pid>@<host>.<random>.tmp``): one left by a writer
that was killed (SIGKILL leaves no time to remove it) is removed by the next write of the same file on that
host, once its pid is gone. This module imports nothing from the package: every layer may use it.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import socket
import stat
import tempfile
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO, Any

__all__ = ["atomic_write", "atomic_write_files", "atomic_write_path", "atomic_write_text"]

_umask_lock = threading.Lock()


def _umask() -> int:
    """The process's file-creation mask (read without changing it for longer than two calls)."""
    with _umask_lock:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, write: Callable[[IO[Any]], Any], binary: bool = False) -> Path:
    """Call ``write(file)`` on a temporary file beside ``path`` and rename it onto ``path``.

    ``path`` then holds either its old content or the complete new one, never a part: on any exception
    (KeyboardInterrupt included) the temporary file is removed and the exception propagates.

    * A new file gets the permissions ``0o666 & ~umask`` (as ``open`` would give it); a file that is
      replaced keeps its permissions.
    * A symbolic link is followed: its target is written, the link stays.
    * An existing character device (``/dev/null``, a terminal) or FIFO is written to in place, never
      replaced; a folder, a block device or a socket is refused (``IsADirectoryError``).

    Parameters
    ----------
    path : str or path-like
        The file to write.
    write : callable
        ``write(file)`` writes the content into the open file object.
    binary : bool, optional
        Open the temporary file in binary mode (default text, UTF-8).

    Returns
    -------
    Path
        The path written (the symlink's target where ``path`` is a link).
    """
    path, st = _target(path)
    mode = "wb" if binary else "w"
    kwargs: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
    if st is not None and not stat.S_ISREG(st.st_mode):
        with open(path, mode, **kwargs) as fh:  # a character device or a FIFO: write into it, never replace it
            write(fh)
        return path
    with _replacing(path, st) as (fd, _):
        with os.fdopen(fd, mode, **kwargs) as fh:
            write(fh)
    return path


def atomic_write_path(path: str | os.PathLike, write: Callable[[str], Any]) -> Path:
    """Call ``write(tmp_path)`` (a writer that wants a path: NetCDF, Parquet) on a temporary file beside
    ``path`` and rename it onto ``path``, with the rules of :func:`atomic_write`, except that an existing
    file that is not a regular file is refused (``IsADirectoryError``): such writers cannot stream into it.

    Parameters
    ----------
    path : str or path-like
        The file to write.
    write : callable
        ``write(tmp_path)`` writes the whole file at ``tmp_path`` (a str).

    Returns
    -------
    Path
        The path written (the symlink's target where ``path`` is a link).
    """
    path, st = _target(path)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, "is not a regular file: this format is written whole (refused)",
                                str(path))
    with _replacing(path, st) as (fd, tmp):
        os.close(fd)
        write(tmp)
    return path


def atomic_write_files(files: Sequence[tuple[str | os.PathLike, Callable[[IO[Any]], Any]]]) -> list[Path]:
    """Write several files that belong together (a CSV and its metadata sidecar) as :func:`atomic_write` does
    one: every ``write(file)`` runs on a temporary file beside its path first; only when all are complete are
    they renamed onto their paths, one after the other (the last one given last). On any exception before the
    renames every temporary file is removed and no path is touched: both or neither. (Two renames are not one
    atomic step: a reader that needs the pair to match checks it, as a checksum of one kept in the other.)

    Only regular files (new or existing) are written; anything else at a path is refused
    (``IsADirectoryError``).

    Returns
    -------
    list of Path
        The paths written, in the order given.
    """
    targets = []
    for path, _ in files:
        real, st = _target(path)
        if st is not None and not stat.S_ISREG(st.st_mode):
            raise IsADirectoryError(errno.EISDIR, "is not a regular file: these files are written together (refused)",
                                    str(real))
        targets.append((real, st))
    with contextlib.ExitStack() as stack:
        temps = []
        for (real, st), (_, write) in zip(targets, files, strict=True):
            fd, tmp = stack.enter_context(_temporary(real, st))
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
                write(fh)
            temps.append(tmp)
        for (real, _), tmp in zip(targets, temps, strict=True):
            os.replace(tmp, real)
    return [real for real, _ in targets]


@contextlib.contextmanager
def _temporary(path: Path, st: os.stat_result | None) -> Iterator[tuple[int, str]]:
    """A temporary file beside ``path`` with the permissions the result must have; removed when the block
    ends unless it was renamed away."""
    _remove_stale(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f"{_tmp_prefix(path)}{_owner()}.", suffix=".tmp")
    try:
        os.fchmod(fd, stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask())
        yield fd, tmp
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def _target(path: str | os.PathLike) -> tuple[Path, os.stat_result | None]:
    """The file to write (a symlink followed) and its status (``None`` if it does not exist); a folder, a
    block device or a socket is refused."""
    path = Path(os.path.realpath(Path(path).expanduser()))
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    if st is not None and (stat.S_ISDIR(st.st_mode) or stat.S_ISBLK(st.st_mode) or stat.S_ISSOCK(st.st_mode)):
        kind = "a folder" if stat.S_ISDIR(st.st_mode) else ("a block device" if stat.S_ISBLK(st.st_mode) else "a socket")
        raise IsADirectoryError(errno.EISDIR, f"is {kind}, not a file to write (refused)", str(path))
    return path, st


@contextlib.contextmanager
def _replacing(path: Path, st: os.stat_result | None) -> Iterator[tuple[int, str]]:
    """A temporary file beside ``path`` (its descriptor and path) with the permissions the result must have,
    renamed onto ``path`` when the block ends, removed on any exception."""
    _remove_stale(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f"{_tmp_prefix(path)}{_owner()}.", suffix=".tmp")
    try:
        os.fchmod(fd, stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask())
        yield fd, tmp
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _tmp_prefix(path: Path) -> str:
    return f".{path.name}."


def _owner() -> str:
    """The writer's mark in its temporary file names: ``p<pid>@<host>`` (the host's name cut to letters,
    digits and dashes, at most 32)."""
    host = re.sub(r"[^A-Za-z0-9-]", "", socket.gethostname())[:32] or "host"
    return f"p{os.getpid()}@{host}"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: alive, someone else's
        return True
    return True


def _remove_stale(path: Path) -> None:
    """Remove the temporary files of ``path`` left by writers that were killed (SIGKILL, a power cut): those
    whose mark names this host and a process that no longer exists. A live writer's file, another host's
    (a shared folder) and any other file are left alone; a failure to look or remove is ignored."""
    prefix = _tmp_prefix(path)
    host = _owner().split("@", 1)[1]
    mark = re.compile(r"p(\d+)@([A-Za-z0-9-]*)\.[^/]*\.tmp$")
    try:
        names = [e.name for e in os.scandir(path.parent) if e.name.startswith(prefix) and e.name.endswith(".tmp")]
    except OSError:
        return
    for name in names:
        m = mark.match(name[len(prefix):])
        if m is None or m.group(2) != host or _pid_alive(int(m.group(1))):
            continue
        with contextlib.suppress(OSError):
            os.unlink(path.parent / name)


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` with :func:`atomic_write`."""
    return atomic_write(path, lambda fh: fh.write(text))
