"""What a world is, read once when the run is built: every default of a world in one place.

Beyond the :class:`~cogarch.worlds.base.World` protocol a world may declare small
capabilities, each a property but the last: :class:`Sized` (``size``, the side of the
square centred on the origin that it is drawn in), :class:`Walled` (``bounded``: walls at
that square's edges), :class:`Veiled` (``task_visible``: whether the agent is told the
task's name), :class:`Obstructed` (``obstacles``, boxes), :class:`RobotSized`
(``robot_radius``, the disc the robot is among them), :class:`HomeLooked` (``home_look``),
:class:`PositionShown` (``position_visible``: whether a sensor may give the agent its
position) and :class:`Fitting` (``body_params()``, parameters it sets of the body in it).
:func:`facts_of` reads them, with the defaults for a world that declares none, and
refuses a declared value that cannot be meant.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from cogarch.core.errors import ConfigError, shown
from cogarch.worlds.base import World
from cogarch.worlds.geometry import Box

__all__ = ["DEFAULT_ROBOT_RADIUS", "Fitting", "HomeLooked", "Obstructed", "PositionShown",
           "RobotSized", "Sized", "Veiled", "Walled", "WorldFacts", "facts_of"]

DEFAULT_ROBOT_RADIUS = 0.3
"""The disc the robot is among obstacles: a little more than the DART robot's half width
(0.275 with the default track of 0.5 m)."""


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


@runtime_checkable
class Obstructed(Protocol):
    """A world with obstacles: boxes that bodies may not pass and range sensors meet."""

    @property
    def obstacles(self) -> Sequence[Box]: ...


@runtime_checkable
class RobotSized(Protocol):
    """A world that says the radius of the disc the robot is among its obstacles."""

    @property
    def robot_radius(self) -> float: ...


@runtime_checkable
class HomeLooked(Protocol):
    """A world whose home has a look a beacon sensor sees (``None``: home is not seen)."""

    @property
    def home_look(self) -> str | None: ...


@runtime_checkable
class PositionShown(Protocol):
    """A world that says whether a sensor may give the agent its position."""

    @property
    def position_visible(self) -> bool: ...


@runtime_checkable
class Fitting(Protocol):
    """A world that sets some parameters of the body in it (a gym world: its bounds)."""

    def body_params(self) -> Mapping[str, Any]: ...


@dataclass(frozen=True)
class WorldFacts:
    """What a world is, defaults applied.

    Without ``bounded``: the open plane; without ``task_visible``: the task is told;
    without ``size``: the square holding home and targets with a margin of four radii;
    without ``obstacles``: none; without ``robot_radius``: :data:`DEFAULT_ROBOT_RADIUS`;
    without ``home_look``: home is not seen; without ``position_visible``: it may be sensed.
    """

    world: World = field(repr=False, compare=False)
    bounded: bool = False
    task_visible: bool = True
    declared_size: float | None = None
    obstacles: tuple[Box, ...] = ()
    robot_radius: float = DEFAULT_ROBOT_RADIUS
    home_look: str | None = None
    position_visible: bool = True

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
    boxes = tuple(world.obstacles or ()) if isinstance(world, Obstructed) else ()
    if not all(isinstance(b, Box) for b in boxes):
        raise ConfigError(f"world.obstacles: must be boxes (got {shown(boxes)})")
    radius = world.robot_radius if isinstance(world, RobotSized) else DEFAULT_ROBOT_RADIUS
    if (isinstance(radius, bool) or not isinstance(radius, (int, float))
            or not math.isfinite(radius) or radius < 0):
        raise ConfigError(f"world.robot_radius: must be a number >= 0 (got {shown(radius)})")
    home_look = world.home_look if isinstance(world, HomeLooked) else None
    if home_look is not None and not isinstance(home_look, str):
        raise ConfigError(f"world.home_look: must be a look's name (got {shown(home_look)})")
    shown_at = world.position_visible if isinstance(world, PositionShown) else True
    return WorldFacts(world, _flag(bounded, "bounded"), _flag(visible, "task_visible"),
                      None if size is None else float(size), boxes, float(radius), home_look,
                      _flag(shown_at, "position_visible"))


def _flag(value: object, name: str) -> bool:
    """A declared boolean capability, refused in one line when it is not one."""
    if not isinstance(value, bool):
        raise ConfigError(f"world.{name}: must be true or false (got {shown(value)})")
    return value
