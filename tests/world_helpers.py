"""A world with tasks of its own, for the tests of tasks and of ``check_world``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from cogarch.core.fields import Fields
from cogarch.worlds import Arena, PhaseEnd

__all__ = ["Tour", "Visit"]


class Visit:
    """One task per target, visited in order; the last one completes the iteration."""

    def __init__(self, world: Arena) -> None:
        self.world = world
        self.names = tuple(f"target{i}" for i in range(len(world.targets)))
        self.task = self.names[0]

    def reset(self) -> None:
        self.task = self.names[0]

    def check(self, pose: Sequence[float]) -> PhaseEnd | None:
        i = self.names.index(self.task)
        t = self.world.targets[i]
        if math.hypot(pose[0] - t.x, pose[1] - t.y) > self.world.radius:
            return None
        self.task = self.names[(i + 1) % len(self.names)]
        return PhaseEnd(self.names[i], i, t.value, ends_iteration=i == len(self.names) - 1)

    def state(self) -> dict[str, Any]:
        return {"task": self.task}

    def restore(self, fields: Fields) -> None:
        self.task = fields.text("task")


class Tour(Arena):
    """An arena whose tasks are its targets in order, each its own context."""

    def tasks(self) -> Visit:
        return Visit(self)

    def contexts(self) -> dict[str, tuple[list[tuple[float, float]], list[float]]]:
        return {f"target{i}": ([(t.x, t.y)], [1.0]) for i, t in enumerate(self.targets)}
