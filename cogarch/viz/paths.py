"""The robot's path in the first iteration and in the last one finished, for ``paths.png``.

:class:`IterationPaths` keeps the chassis position at the start of the iteration under
way and after each of its cycles; once the iteration ends, that path becomes the first
iteration's (once) and the last one's. A path of more than ``max_points`` points is
thinned to the cycles that are multiples of twice its stride (the ends of its tasks are
always kept), so memory stays bounded however long an iteration. Its state goes into
checkpoints, so a resumed run draws the paths that a straight run draws.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.run.observers import Observer

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, Moment, Start
    from cogarch.run.runner import IterationRecord
    from cogarch.worlds.tasks import PhaseEnd

__all__ = ["MAX_POINTS", "IterationPath", "IterationPaths"]

MAX_POINTS = 20_000
"""Points a path keeps before it is thinned."""


@dataclass
class IterationPath:
    """One iteration's path: ``points[k]`` is the chassis (x, y) after cycle ``at[k]`` of the
    iteration (0: its start); ``reached`` the cycles at which one of its tasks ended.

    Kept are the start, every ``stride``-th cycle and the cycles in ``reached``.
    """

    iteration: int
    points: list[tuple[float, float]] = field(default_factory=list)
    at: list[int] = field(default_factory=list)
    reached: list[int] = field(default_factory=list)
    stride: int = 1
    cycles: int = 0

    def state(self) -> dict[str, Any]:
        """This path as plain data (:meth:`of` reads it back)."""
        return {"iteration": self.iteration, "x": [p[0] for p in self.points],
                "y": [p[1] for p in self.points], "at": list(self.at),
                "reached": list(self.reached), "stride": self.stride, "cycles": self.cycles}

    @classmethod
    def of(cls, f: Fields) -> IterationPath:
        """The path of a :meth:`state`, checked: points at increasing cycles up to ``cycles``."""
        at, reached = f.integers("at", lo=0), f.integers("reached", lo=0)
        xs, ys = f.numbers("x", len(at)), f.numbers("y", len(at))
        cycles = f.integer("cycles", 0)
        if at != sorted(set(at)) or (at and at[-1] > cycles):
            raise CheckpointError(f"checkpoint {f.where}.at: not increasing cycles up to {cycles}")
        if not set(reached) <= set(at):
            raise CheckpointError(f"checkpoint {f.where}.reached: cycles with no point")
        return cls(f.integer("iteration", 1), list(zip(xs, ys, strict=True)), at, reached,
                   f.integer("stride", 1), cycles)


class IterationPaths(Observer):
    """Records the chassis path of the first iteration and of the last one finished."""

    def __init__(self, max_points: int = MAX_POINTS) -> None:
        self.max_points = max_points
        self.first: IterationPath | None = None
        self.last: IterationPath | None = None
        self.current = IterationPath(1)
        self._reached = self._ended = False

    def on_start(self, start: Start) -> None:
        if not self.current.points:  # a fresh run (a resumed one has its path so far)
            self.current.points.append(_xy(start))
            self.current.at.append(0)

    def on_phase(self, end: PhaseEnd) -> None:
        self._reached = True

    def on_iteration(self, record: IterationRecord) -> None:
        self._ended = True

    def on_cycle(self, cycle: Cycle) -> None:
        """Keep this cycle's position if it is due or ends a task; close an ended iteration."""
        path = self.current
        path.cycles += 1
        if self._reached:
            path.reached.append(path.cycles)
        if self._reached or path.cycles % path.stride == 0:
            path.points.append(_xy(cycle))
            path.at.append(path.cycles)
            if len(path.points) > self.max_points:
                _thin(path)
        self._reached = False
        if self._ended:  # the next iteration starts where this one ended
            self._ended = False
            self.first = self.first or path
            self.last = path
            self.current = IterationPath(path.iteration + 1, [path.points[-1]], [0])

    def state(self) -> dict[str, Any]:
        """The paths so far, for a checkpoint."""
        return {
            "first": self.first.state() if self.first is not None else None,
            "last": self.last.state() if self.last is not None else None,
            "current": self.current.state(),
        }

    def restore(self, f: Fields) -> None:
        """Go on recording from a checkpoint's :meth:`state` (checked)."""
        self.first = IterationPath.of(f.sub("first")) if f.given("first") else None
        self.last = IterationPath.of(f.sub("last")) if f.given("last") else None
        self.current = IterationPath.of(f.sub("current"))
        self._reached = self._ended = False


def _thin(path: IterationPath) -> None:
    """Double ``path``'s stride: keep the points of its multiples and of ``reached``."""
    path.stride *= 2
    ends = set(path.reached)
    kept = [k for k, c in enumerate(path.at) if c % path.stride == 0 or c in ends]
    path.points = [path.points[k] for k in kept]
    path.at = [path.at[k] for k in kept]


def _xy(now: Moment) -> tuple[float, float]:
    """Where the chassis is."""
    pose = now.pose
    return (float(pose[0]), float(pose[1]))
