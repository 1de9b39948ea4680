"""Signals while something is served: SIGTERM/SIGHUP end the process cleanly, Ctrl-C serving."""

from __future__ import annotations

import contextlib
import signal
import time
from collections.abc import Iterator
from types import FrameType
from typing import Any

__all__ = ["exit_on_signals", "serve_until_interrupted"]


def _exit_on_signal(signum: int, frame: FrameType | None) -> None:
    """Turn SIGTERM/SIGHUP into SystemExit so that ``finally`` blocks stop the server."""
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def exit_on_signals() -> Iterator[None]:
    """Within the block SIGTERM and SIGHUP raise SystemExit; the old handlers come back after.

    Outside the main thread signals are left alone (Python allows handlers only there).
    """
    handlers: dict[int, Any] = {}
    for sig in (signal.SIGTERM, signal.SIGHUP):
        with contextlib.suppress(ValueError):  # not the main thread
            handlers[sig] = signal.signal(sig, _exit_on_signal)
    try:
        yield
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)


def serve_until_interrupted(message: str = "", poll: float = 0.5) -> None:
    """Print ``message``, then block until Ctrl-C (or SIGTERM under ``exit_on_signals``)."""
    with contextlib.suppress(KeyboardInterrupt):
        if message:
            print(message, flush=True)
        while True:
            time.sleep(poll)
