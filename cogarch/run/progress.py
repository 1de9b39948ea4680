"""A progress bar observer: iterations done, cycles per second and motor map size, on stderr."""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING, TextIO

from cogarch.run.observers import Observer, RunSetup

if TYPE_CHECKING:
    from cogarch.run.observer_events import End, Start
    from cogarch.run.runner import IterationRecord

__all__ = ["ProgressBar"]


class ProgressBar(Observer):
    """Redraws one status line on each iteration; silent when stderr is not a terminal.

    Chosen by name (``--observer progress``) it learns the run's iterations in ``setup``
    (until then, the iterations done so far stand for them).
    """

    watched = True

    def __init__(self, iterations: int | None = None, stream: TextIO | None = None) -> None:
        self.iterations = iterations
        self.stream = stream or sys.stderr
        self._t0 = 0.0
        self._c0 = 0
        self._cycle = 0  # cycles done at the end of the last iteration

    def setup(self, run: RunSetup) -> None:
        self.iterations = run.iterations

    def on_start(self, start: Start) -> None:
        self._t0 = time.perf_counter()
        self._c0 = start.cycle  # a resumed run starts past 0
        self._cycle = sum(r.cycles for r in start.iterations)

    def on_iteration(self, record: IterationRecord) -> None:
        self._cycle += record.cycles  # the cycle this iteration ended at
        if not self.stream.isatty():
            return
        done = record.iteration
        total = self.iterations or done
        width = 30
        filled = int(width * done / total)
        rate = (self._cycle - self._c0) / max(time.perf_counter() - self._t0, 1e-9)
        self.stream.write(
            f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} iterations, "
            f"{self._cycle} cycles, {rate:,.0f} cycles/s, {record.motor_nodes} motor nodes"
        )
        self.stream.flush()

    def on_end(self, end: End) -> None:
        if self.stream.isatty():
            self.stream.write("\n")
            self.stream.flush()
