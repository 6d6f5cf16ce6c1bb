"""``--scheduler ADDRESS``: a Dask distributed scheduler, checked before any work.

The address is read when the flag is parsed (:func:`address`: ``[SCHEME://]HOST:PORT``, exit 2 naming the flag
on anything else), then :func:`connect` opens a TCP connection to it within :data:`CONNECT_TIMEOUT_S` seconds
before handing it to Dask's ``Client`` (which gets twice that time to answer): an unreachable or silent scheduler
is exit 2 within about three times that time (15 s), never a hang, and a ``Client`` that failed to start is not closed again
by the garbage collector (Dask's own ``__del__`` then waits 10 s and prints a traceback). Dask's and
tornado's own log lines still reach standard error, as one line each (:class:`OneLine`): a worker lost in the
middle of a sweep is reported, never as a Python traceback the user could take for a crash of rotortrim.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import re
import socket
import threading
from typing import Any

from rotortrim.cli.common import CliError

__all__ = ["CONNECT_TIMEOUT_S", "SCHEMES", "address", "connect"]

#: Seconds to reach the scheduler (the TCP connection, then Dask's handshake each get this long).
CONNECT_TIMEOUT_S = 5.0
#: Address schemes of a scheduler in another process (Dask's ``inproc://`` is this process only).
SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")

_ADDRESS = re.compile(r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+)"
                      r":(?P<port>[0-9]+)$")
_ALLOWED = f"[SCHEME://]HOST:PORT, SCHEME one of {', '.join(SCHEMES)} (default tcp), PORT 1..65535 " \
           "(e.g. tcp://10.0.0.5:8786)"


def _parts(text: str) -> tuple[str, str, int]:
    m = _ADDRESS.match(text.strip())
    if m is None:
        raise ValueError(f"expected {_ALLOWED}")
    scheme = (m.group("scheme") or "tcp").lower()
    if scheme not in SCHEMES:
        raise ValueError(f"unknown scheme {scheme!r}; expected {_ALLOWED}")
    port = int(m.group("port"))
    if not 1 <= port <= 65535:
        raise ValueError(f"port {port} outside 1..65535; expected {_ALLOWED}")
    return scheme, m.group("host").strip("[]"), port


def address(text: str) -> str:
    """argparse ``type`` of ``--scheduler``: the address as given, when it is ``[SCHEME://]HOST:PORT``."""
    try:
        _parts(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"invalid value {text!r}: {exc}") from None
    return text.strip()


class OneLine(logging.Filter):
    """Log records without their traceback: the exception's type and text appended to the message instead."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.exc_info:
            exc = record.exc_info[1]
            record.msg = f"{record.getMessage()} ({type(exc).__name__}: {exc})"
            record.args = None
            record.exc_info = None
            record.exc_text = None
        record.stack_info = None
        return True


#: The loggers whose handlers print Dask's and tornado's messages (distributed's own logging configuration).
DASK_LOGGERS = ("distributed", "tornado", "tornado.application")


def _one_line_logs() -> None:
    for name in DASK_LOGGERS:
        for handler in logging.getLogger(name).handlers:
            if not any(isinstance(f, OneLine) for f in handler.filters):
                handler.addFilter(OneLine())


def _client_class() -> Any:
    from distributed import Client

    class _Client(Client):
        """Dask's Client, not closed again by the garbage collector when it failed to start."""

        _rotortrim_failed = False

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            try:
                super().__init__(*args, **kwargs)
            except BaseException:
                self._rotortrim_failed = True
                with contextlib.suppress(Exception):
                    self._loop_runner.stop()
                raise

        def __del__(self) -> None:
            if not self._rotortrim_failed:
                super().__del__()

    return _Client


def _start(client_class: Any, text: str, where: str) -> Any:
    """A started Client, or CliError: Dask's own ``timeout`` does not bound its handshake with a peer that
    accepts the connection and stays silent, so the start runs in a daemon thread given a deadline."""
    box: dict[str, Any] = {}

    def start() -> None:
        try:
            box["client"] = client_class(text, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except Exception as exc:  # OSError, TimeoutError, CommClosedError ...
            box["error"] = exc

    thread = threading.Thread(target=start, name="rotortrim-dask-connect", daemon=True)
    thread.start()
    thread.join(2.0 * CONNECT_TIMEOUT_S)
    if "client" in box:
        return box["client"]
    exc = box.get("error")
    reason = f"{type(exc).__name__}: {exc}" if exc is not None else "no answer"
    raise CliError(f"{where} within {2.0 * CONNECT_TIMEOUT_S:g} s ({reason})")


def connect(text: str) -> tuple[Any, Any]:
    """``(executor, client)`` of the Dask scheduler at ``text`` (``--scheduler``).

    Raises
    ------
    CliError
        Dask distributed is not installed, or the scheduler cannot be reached within
        :data:`CONNECT_TIMEOUT_S` (the message names ``--scheduler``, the address and the reason).
    """
    try:
        client_class = _client_class()
    except ImportError:
        raise CliError("--scheduler needs Dask distributed: pip install 'rotortrim[dask]'") from None
    _one_line_logs()
    scheme, host, port = _parts(text)
    where = f"--scheduler {text}: cannot reach the scheduler"
    if scheme != "ucx":
        try:
            socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S).close()
        except OSError as exc:  # refused, unknown host, no route, timed out
            raise CliError(f"{where} at {host} port {port} within {CONNECT_TIMEOUT_S:g} s "
                           f"({type(exc).__name__}: {exc})") from None
    client = _start(client_class, text, f"{where}: {host} port {port} answered but no Dask scheduler replied")
    return client.get_executor(), client
