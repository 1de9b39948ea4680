"""What a world is, read once when the run is built: every default of a world in one place.

Beyond the :class:`~cogarch.worlds.base.World` protocol a world may declare three small
capabilities, each a property: :class:`Sized` (``size``, the side of the square centred on
the origin that it is drawn in), :class:`Walled` (``bounded``: walls at that square's
edges) and :class:`Veiled` (``task_visible``: whether the agent is told the task's name).
:func:`facts_of` reads them, with the defaults for a world that declares none, and
refuses a declared value that cannot be meant.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from cogarch.core.errors import ConfigError, shown
from cogarch.worlds.base import World

__all__ = ["Sized", "Veiled", "Walled", "WorldFacts", "facts_of"]


@runtime_checkable
class Sized(Protocol):
    """A world that says the side of the square it is drawn in."""

    @property
    def size(self) -> float: ...


@runtime_checkable
class Walled(Protocol):
    """A world that says whether walls stand at the edges of its square."""

    @property
    def bounded(self) -> bool: ...


@runtime_checkable
class Veiled(Protocol):
    """A world that says whether the agent is told the task's name."""

    @property
    def task_visible(self) -> bool: ...


@dataclass(frozen=True)
class WorldFacts:
    """A world's walls, task visibility and size, defaults applied.

    Without ``bounded``: the open plane; without ``task_visible``: the task is told;
    without ``size``: the square holding home and targets with a margin of four radii.
    """

    world: World = field(repr=False, compare=False)
    bounded: bool = False
    task_visible: bool = True
    declared_size: float | None = None

    @functools.cached_property
    def size(self) -> float:
        """The side of the square, centred on the origin, that the world is drawn in."""
        if self.declared_size is not None:
            return self.declared_size
        world = self.world
        reach = max([abs(c) for c in world.home]
                    + [max(abs(t.x), abs(t.y)) for t in world.targets])
        return 2.0 * (reach + 4.0 * float(world.radius))


def facts_of(world: World) -> WorldFacts:
    """The facts ``world`` declares, defaults for those it does not; one line for a bad one."""
    size = world.size if isinstance(world, Sized) else None
    if size is not None and (isinstance(size, bool) or not isinstance(size, (int, float))
                             or not math.isfinite(size) or size <= 0):
        raise ConfigError(f"world.size: must be a positive number (got {shown(size)})")
    bounded = world.bounded if isinstance(world, Walled) else False
    visible = world.task_visible if isinstance(world, Veiled) else True
    return WorldFacts(world, _flag(bounded, "bounded"), _flag(visible, "task_visible"),
                      None if size is None else float(size))


def _flag(value: object, name: str) -> bool:
    """A declared boolean capability, refused in one line when it is not one."""
    if not isinstance(value, bool):
        raise ConfigError(f"world.{name}: must be true or false (got {shown(value)})")
    return value
