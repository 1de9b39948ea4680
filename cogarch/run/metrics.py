"""The headline figures of a learning curve, one definition for ``cogarch run`` and the benchmark.

The windows are the thesis's Table 3 (docs/results.md): iterations 1-10 and 41-50,
and 26-50 for spikes. A curve of ``n < 50`` iterations uses its first ten and last
ten (last 25); iterations after the 50th are outside every window. Each window says
which iterations it covers, so a label never claims ten iterations that do not exist.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, TypeVar

__all__ = [
    "RATIO_MIN_ITERATIONS",
    "THESIS_TABLE3",
    "Window",
    "first10",
    "last10",
    "late",
    "median",
    "learning_ratio",
    "path_efficiency",
    "total_efficiency",
]

THESIS_TABLE3 = {"first_iteration_mean": 6117, "first10_median": 1411, "last10_median": 374}
"""The thesis's Table 3 (5 runs x 50 iterations in Simbad): what the windows are compared to."""

WINDOW_END = 50
"""The last iteration any window reaches: Table 3's runs are 50 iterations long."""

RATIO_MIN_ITERATIONS = 20
"""Below this, iterations 1-10 and the last ten overlap and their ratio says nothing."""


T = TypeVar("T")

class _Iteration(Protocol):
    @property
    def cycles(self) -> int: ...

    @property
    def optimal_cycles(self) -> float: ...


@dataclass(frozen=True)
class Window:
    """Iterations ``start``..``stop`` (1-based, inclusive) of a curve."""

    start: int
    stop: int

    @property
    def size(self) -> int:
        """How many iterations the window covers."""
        return self.stop - self.start + 1

    @property
    def span(self) -> str:
        """``"41-50"``, or ``"1"`` for a window of one iteration."""
        return str(self.start) if self.start == self.stop else f"{self.start}-{self.stop}"

    @property
    def label(self) -> str:
        """``"iterations 41-50"`` or ``"iteration 1"``."""
        return f"iteration {self.span}" if self.size == 1 else f"iterations {self.span}"

    def of(self, values: Sequence[T]) -> list[T]:
        """The part of a per-iteration sequence (index 0 is iteration 1) inside the window."""
        return list(values[self.start - 1 : self.stop])


def first10(n: int) -> Window | None:
    """Iterations 1-10 of a curve of ``n`` (fewer if it is shorter); None for no iteration."""
    return Window(1, min(10, n)) if n >= 1 else None


def last10(n: int) -> Window | None:
    """Iterations 41-50 of a curve of ``n >= 50``, else its last ten (or all, if fewer)."""
    end = min(n, WINDOW_END)
    return Window(max(1, end - 9), end) if n >= 1 else None


def late(n: int) -> Window | None:
    """Iterations 26-50 (the spike window), else the last 25 of a shorter curve."""
    end = min(n, WINDOW_END)
    return Window(max(1, end - 24), end) if n >= 1 else None


def median(values: Sequence[float]) -> float | None:
    """The median as a float, None for no values."""
    return float(statistics.median(values)) if values else None


def learning_ratio(
    first: float | None, last: float | None, n: int
) -> tuple[float | None, str | None]:
    """(median 1-10 / median 41-50, None), or (None, why) when the ratio would mislead."""
    if n < RATIO_MIN_ITERATIONS:
        return None, (
            f"{n} iterations, fewer than {RATIO_MIN_ITERATIONS}: the first and last ten overlap"
        )
    if not first or not last:
        return None, "no iteration completed in one of its windows"
    return round(first / last, 3), None


def path_efficiency(curve: Sequence[_Iteration], window: Window | None) -> float | None:
    """sum(optimal) / sum(cycles) over ``window``; None unless every iteration of it exists."""
    if window is None or len(curve) < window.stop:
        return None
    part = curve[window.start - 1 : window.stop]
    return sum(it.optimal_cycles for it in part) / sum(it.cycles for it in part)


def total_efficiency(curve: Sequence[_Iteration], cycles: int) -> float | None:
    """sum(optimal) of the completed iterations / every cycle spent; None for no cycle."""
    return sum(it.optimal_cycles for it in curve) / cycles if cycles else None
