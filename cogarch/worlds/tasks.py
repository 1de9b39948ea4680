"""The thesis's task alternation: explore until a target is reached, then retreat home."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.checkpoint.fields import Fields
from cogarch.errors import CheckpointError
from cogarch.worlds.arena import Arena

__all__ = ["PhaseEnd", "ExploreRetreat"]


@dataclass(frozen=True)
class PhaseEnd:
    """A task was completed: which, where, and what it earned."""

    task: str
    target: int  # index of the target reached (-1 for home)
    value: float


class ExploreRetreat:
    """Thesis task state: ``explore`` ends within ``radius`` of any target, ``retreat`` at home."""

    def __init__(self, arena: Arena) -> None:
        self.arena = arena
        self.task = "explore"
        self._targets = [(t.x, t.y, t.value) for t in arena.targets]

    def reset(self) -> None:
        """Start again with the explore task."""
        self.task = "explore"

    def state(self) -> dict[str, Any]:
        """The current task."""
        return {"task": self.task}

    def restore(self, f: Fields) -> None:
        """Take the task of :meth:`state`, read through checked ``f``."""
        task = f.text("task")
        if task not in ("explore", "retreat"):
            raise CheckpointError(f"checkpoint {f.where}.task: {task!r} is not explore or retreat")
        self.task = task

    def check(self, position: Sequence[float]) -> PhaseEnd | None:
        """Advance the task if ``position`` completes it; return what ended, if anything."""
        x, y = position[0], position[1]
        r = self.arena.radius
        if self.task == "explore":
            for i, (tx, ty, value) in enumerate(self._targets):
                if math.hypot(x - tx, y - ty) <= r:
                    self.task = "retreat"
                    return PhaseEnd("explore", i, value)
            return None
        hx, hy = self.arena.home
        if math.hypot(x - hx, y - hy) <= r:
            self.task = "explore"
            return PhaseEnd("retreat", -1, 1.0)
        return None
