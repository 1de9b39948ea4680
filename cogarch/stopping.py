"""SIGINT, SIGTERM and SIGHUP as a request to stop a run at the next cycle boundary.

Raising from a signal handler (KeyboardInterrupt, or the live viewer's SystemExit)
would abandon the run mid-cycle, and an exception raised while a finaliser runs is
dropped by Python; this handler only records the signal, the runner ends its loop,
observers' ``on_end`` run and the outputs are written as usual.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import time
from types import FrameType, TracebackType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cogarch.runner import Runner

__all__ = ["StopSignals"]

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class StopSignals:
    """While entered, a signal of ``SIGNALS`` sets ``signum`` and the attached runner's
    ``stop_reason``; the previous handlers come back on exit."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.then = "stopping after this cycle, writing what exists"
        """What the first signal's message says happens next."""
        self._runner: Runner | None = None
        self._old: dict[int, Any] = {}

    @property
    def reason(self) -> str | None:
        """``"interrupted (SIGINT)"`` once a signal came, else None."""
        return None if self.signum is None else f"interrupted ({signal.Signals(self.signum).name})"

    def attach(self, runner: Runner) -> None:
        """Stop ``runner`` on a signal (at once if one already came)."""
        self._runner = runner
        runner.stop_reason = self.reason

    def wait(self, message: str = "", poll: float = 0.2) -> None:
        """Print ``message``, then block until a signal comes (at once if one came already)."""
        self.then = "closing"
        if message:
            print(message, flush=True)
        while self.signum is None:
            time.sleep(poll)

    def __enter__(self) -> StopSignals:
        for sig in SIGNALS:
            with contextlib.suppress(ValueError):  # not the main thread: leave signals alone
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        for sig, handler in self._old.items():
            signal.signal(sig, handler)
        self._old = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum
            print(f"\n{self.reason}: {self.then}",
                  file=sys.stderr, flush=True)
        else:
            print(f"already stopping: writing the run's files ({signal.Signals(signum).name})",
                  file=sys.stderr, flush=True)
        if self._runner is not None:
            self._runner.stop_reason = self.reason
