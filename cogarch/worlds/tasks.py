"""A world's tasks: which task is on, when a phase ends, and the thesis's explore/retreat.

A world says what its tasks are through an optional ``tasks()`` method returning a
:class:`Tasks`; :func:`tasks_of` falls back on :class:`ExploreRetreat` for worlds without
one, so that worlds written before tasks existed keep running unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from cogarch.core.errors import CheckpointError, PluginError
from cogarch.core.fields import Fields

if TYPE_CHECKING:
    from cogarch.worlds.base import World

__all__ = ["PhaseEnd", "Tasks", "ExploreRetreat", "tasks_of"]


@dataclass(frozen=True)
class PhaseEnd:
    """A task was completed: which, where, what it earned, and whether an iteration is done.

    ``target`` is the index of the target reached (-1 for none, e.g. home);
    ``ends_iteration`` is true for the last phase of an iteration (the thesis: retreat).
    """

    task: str
    target: int
    value: float
    ends_iteration: bool = False


@runtime_checkable
class Tasks(Protocol):
    """The task state of a run: the task that is on, and the check that ends it.

    ``names`` lists the tasks in the order they take turns; after :meth:`reset` the
    first one is on. The runner calls :meth:`check` once a cycle with the body's pose
    and only counts what it returns.
    """

    @property
    def names(self) -> tuple[str, ...]:
        """The task names, in the order they take turns."""
        ...

    @property
    def task(self) -> str:
        """The task on now, one of :attr:`names`."""
        ...

    def reset(self) -> None:
        """Start again with the first task."""
        ...

    def check(self, pose: Sequence[float]) -> PhaseEnd | None:
        """Advance if ``pose`` (x, y, heading) completes the task on; return what ended, if any."""
        ...

    def state(self) -> dict[str, Any]:
        """Plain data (JSON types) that :meth:`restore` takes back: at least the task on."""
        ...

    def restore(self, fields: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``fields``."""
        ...


_MEMBERS = ("names", "task", "reset", "check", "state", "restore")


class ExploreRetreat:
    """Thesis task state: ``explore`` ends within ``radius`` of any target, ``retreat`` at home.

    Retreat ends the iteration. Works on any :class:`~cogarch.worlds.base.World`.
    """

    names: tuple[str, ...] = ("explore", "retreat")

    def __init__(self, world: World) -> None:
        self.world = world
        self.task = "explore"
        self._targets = [(t.x, t.y, t.value) for t in world.targets]

    def reset(self) -> None:
        """Start again with the explore task."""
        self.task = "explore"

    def state(self) -> dict[str, Any]:
        """The current task."""
        return {"task": self.task}

    def restore(self, fields: Fields) -> None:
        """Take the task of :meth:`state`, read through checked ``fields``."""
        task = fields.text("task")
        if task not in self.names:
            raise CheckpointError(
                f"checkpoint {fields.where}.task: {task!r} is not explore or retreat"
            )
        self.task = task

    def check(self, pose: Sequence[float]) -> PhaseEnd | None:
        """Advance the task if ``pose`` completes it; return what ended, if anything."""
        x, y = pose[0], pose[1]
        r = self.world.radius
        if self.task == "explore":
            for i, (tx, ty, value) in enumerate(self._targets):
                if math.hypot(x - tx, y - ty) <= r:
                    self.task = "retreat"
                    return PhaseEnd("explore", i, value)
            return None
        hx, hy = self.world.home
        if math.hypot(x - hx, y - hy) <= r:
            self.task = "explore"
            return PhaseEnd("retreat", -1, 1.0, ends_iteration=True)
        return None


def tasks_of(world: World) -> Tasks:
    """The world's own ``tasks()`` if it has one, else the thesis's :class:`ExploreRetreat`.

    What ``tasks()`` returns must offer the :class:`Tasks` members, with its task among
    its names; otherwise a :class:`~cogarch.core.errors.PluginError` names the world.
    """
    make = getattr(world, "tasks", None)
    if make is None:
        return ExploreRetreat(world)
    if not callable(make):
        raise PluginError(
            f"world {type(world).__name__}: 'tasks' must be a method returning the world's "
            f"tasks (got {type(make).__name__})"
        )
    tasks = make()
    missing = [m for m in _MEMBERS if not hasattr(tasks, m)]
    if missing:
        raise PluginError(
            f"world {type(world).__name__}: tasks() gave a {type(tasks).__name__}, which lacks "
            f"{', '.join(missing)} of the Tasks protocol (cogarch.worlds.tasks.Tasks)"
        )
    names = tuple(tasks.names)
    if not names or not all(isinstance(n, str) for n in names) or tasks.task not in names:
        raise PluginError(
            f"world {type(world).__name__}: tasks() must name its tasks (strings) and have one "
            f"of them on (got names {names!r}, task {tasks.task!r})"
        )
    return tasks
