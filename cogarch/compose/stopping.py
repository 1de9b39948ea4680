"""SIGINT, SIGTERM and SIGHUP: an end before the run's first cycle, then a stop at a cycle boundary.

Until a runner is attached (or :meth:`StopSignals.wait` is called) a signal raises
:class:`Interrupted`, a ``SystemExit``: a blocking read of an input (a pipe, a stalled
mount) is cut, the ``with`` blocks clean up (the partial ``--out`` folder goes) and the
process ends with 128 + N. Once the run cycles, raising would abandon it mid-cycle, so
the handler only records the signal: the runner ends its loop, observers' ``on_end`` run
and the outputs are written as usual. A raise Python drops (the handler ran inside a
finaliser) is made good by :meth:`StopSignals.attach`, which raises it again.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import time
from types import FrameType, TracebackType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cogarch.run.runner import Runner

__all__ = ["Interrupted", "StopSignals"]

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Interrupted(SystemExit):
    """A stop signal before the first cycle: exit status 128 + N once the cleanups ran."""

    def __init__(self, signum: int) -> None:
        super().__init__(128 + signum)
        self.signum = signum


class StopSignals:
    """While entered, a signal of ``SIGNALS`` sets ``signum``; before the run cycles it raises
    :class:`Interrupted`, after it sets the attached runner's ``stop_reason``. The previous
    handlers come back on exit. ``early`` is what the message says when nothing ran yet."""

    def __init__(self, early: str = "stopped before the first cycle, nothing written") -> None:
        self.signum: int | None = None
        self.early = early
        self.then = "stopping after this cycle, writing what exists"
        """What the first signal's message says happens next, once the run cycles."""
        self.cycling = False
        """Whether a signal only asks to stop (a runner is attached, or :meth:`wait` waits)."""
        self._runner: Runner | None = None
        self._old: dict[int, Any] = {}

    @property
    def reason(self) -> str | None:
        """``"interrupted (SIGINT)"`` once a signal came, else None."""
        return None if self.signum is None else f"interrupted ({signal.Signals(self.signum).name})"

    def attach(self, runner: Runner) -> None:
        """Stop ``runner`` on a signal from now on; one that came already ends the process."""
        if self.signum is not None and not self.cycling:
            raise Interrupted(self.signum)
        self._runner = runner
        self.cycling = True

    def wait(self, message: str = "", poll: float = 0.2) -> None:
        """Print ``message``, then block until a signal comes (at once if one came already)."""
        self.then = "closing"
        self.cycling = True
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
        name = signal.Signals(signum).name
        if self.signum is None:
            self.signum = signum
            if self.cycling:
                print(f"\n{self.reason}: {self.then}", file=sys.stderr, flush=True)
            else:
                print(f"{self.reason}: {self.early}", file=sys.stderr, flush=True)
        elif self.cycling:
            print(f"already stopping: writing the run's files ({name})", file=sys.stderr,
                  flush=True)
        else:
            print(f"already stopping ({name})", file=sys.stderr, flush=True)
        if self._runner is not None:
            self._runner.stop_reason = self.reason
        if not self.cycling:
            raise Interrupted(self.signum)
