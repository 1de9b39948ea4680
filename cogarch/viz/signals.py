"""SIGTERM and SIGHUP as a clean exit while something is served from library code."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from types import FrameType
from typing import Any

__all__ = ["exit_on_signals"]


def _exit_on_signal(signum: int, frame: FrameType | None) -> None:
    """Turn SIGTERM/SIGHUP into SystemExit so that ``finally`` blocks stop the server."""
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def exit_on_signals() -> Iterator[None]:
    """Within the block SIGTERM and SIGHUP raise SystemExit where they would kill the process.

    Only default handlers are replaced: a handler the caller installed (the CLI's
    :class:`~cogarch.compose.stopping.StopSignals`) or an ignored signal (``nohup``) stays as it
    is. Outside the main thread signals are left alone (Python allows handlers only there).
    """
    handlers: dict[int, Any] = {}
    for sig in (signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(sig) is not signal.SIG_DFL:
            continue
        with contextlib.suppress(ValueError):  # not the main thread
            handlers[sig] = signal.signal(sig, _exit_on_signal)
    try:
        yield
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
