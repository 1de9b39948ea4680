"""Obstacles of a world: boxes read from ``world.obstacles``, and what bodies and sensors see.

``world.obstacles = [{ at = [x, y], size = [w, h], angle = 0.0 }, ...]`` places boxes
(``angle`` in degrees, counter-clockwise). The robot is a disc of ``world.robot_radius``
among them. Any world may declare ``obstacles`` (a sequence of
:class:`~cogarch.worlds.geometry.Box`) and ``robot_radius``
(:mod:`cogarch.worlds.facts`); :func:`obstacles_of` and :func:`robot_radius_of` give
them with their defaults, :func:`scene_of` what sensors cast rays at: the boxes and, in a
bounded world, the walls.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cogarch.core.errors import ConfigError, shown
from cogarch.core.params import LENGTH_LIMIT
from cogarch.worlds.base import World
from cogarch.worlds.facts import DEFAULT_ROBOT_RADIUS, facts_of
from cogarch.worlds.geometry import Box, Scene, distance_to_boxes, points_in_boxes
from cogarch.worlds.paths import planner_for

__all__ = [
    "DEFAULT_ROBOT_RADIUS",
    "MAX_OBSTACLES",
    "check_layout",
    "obstacles_of",
    "obstacles_to_list",
    "read_obstacles",
    "robot_radius_of",
    "scene_of",
]

MAX_OBSTACLES = 50
"""Sanity limit of obstacles in a world: the shortest path's graph joins every pair of their
corners (eight each), tested against every obstacle."""

def _number(value: Any, where: str, lo: float, hi: float, *, open_lo: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where}: must be a finite number (got {shown(value)})")
    if value < lo or (open_lo and value == lo):
        raise ConfigError(f"{where}: must be {'>' if open_lo else '>='} {lo} (got {shown(value)})")
    if value > hi:
        raise ConfigError(f"{where}: must be <= {hi} (got {shown(value)})")
    return float(value)


def _pair(value: Any, where: str, lo: float, hi: float, *, open_lo: bool = False
          ) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError(f"{where}: must be a pair [a, b] (got {shown(value)})")
    return (_number(value[0], f"{where}[0]", lo, hi, open_lo=open_lo),
            _number(value[1], f"{where}[1]", lo, hi, open_lo=open_lo))


def read_obstacles(raw: Any, path: str = "world.obstacles") -> tuple[Box, ...]:
    """The boxes of a ``world.obstacles`` list; a bad entry names its key and value."""
    if not isinstance(raw, list) or len(raw) > MAX_OBSTACLES:
        raise ConfigError(
            f"{path}: must be a list of at most {MAX_OBSTACLES} tables like "
            f"{{ at = [x, y], size = [w, h], angle = 0.0 }} (got {shown(raw)})"
        )
    boxes = []
    for i, table in enumerate(raw):
        where = f"{path}[{i}]"
        if not isinstance(table, Mapping) or "at" not in table or "size" not in table:
            raise ConfigError(f"{where}: must be a table with 'at' and 'size' (got {shown(table)})")
        unknown = sorted(set(table) - {"at", "size", "angle"})
        if unknown:
            raise ConfigError(f"{where}.{unknown[0]}: unknown key (known: angle, at, size)")
        x, y = _pair(table["at"], f"{where}.at", -LENGTH_LIMIT, LENGTH_LIMIT)
        w, h = _pair(table["size"], f"{where}.size", 0.0, 2 * LENGTH_LIMIT, open_lo=True)
        angle = _number(table.get("angle", 0.0), f"{where}.angle", -360.0, 360.0)
        boxes.append(Box(x, y, w, h, angle))
    return tuple(boxes)


def obstacles_to_list(boxes: Sequence[Box]) -> list[dict[str, Any]]:
    """The ``world.obstacles`` list the boxes are read from."""
    return [{"at": [b.x, b.y], "size": [b.w, b.h], "angle": b.angle} for b in boxes]


def obstacles_of(world: World) -> tuple[Box, ...]:
    """The world's obstacles (none for a world that declares none)."""
    return facts_of(world).obstacles


def robot_radius_of(world: World) -> float:
    """The radius of the disc the robot is among the world's obstacles."""
    return facts_of(world).robot_radius


def scene_of(world: Any) -> Scene:
    """The scene of any world: its obstacles, and its walls if it is bounded."""
    facts = facts_of(world)
    return Scene(obstacles_of(world), facts.size / 2.0 if facts.bounded else None)


def check_layout(
    home: tuple[float, float],
    targets: Sequence[tuple[float, float]],
    boxes: Sequence[Box],
    *,
    radius: float,
    robot_radius: float,
    half: float | None,
    path: str = "world",
) -> None:
    """Refuse home or a target inside an obstacle, home where the robot would start in one,
    and a target the robot cannot reach from home (a ConfigError naming the key)."""
    if not boxes:
        return
    points = np.array([home, *targets], dtype=float)
    names = [f"{path}.home", *(f"{path}.targets[{i}].at" for i in range(len(targets)))]
    inside = points_in_boxes(points, boxes)
    for where, point, row in zip(names, points, inside, strict=True):
        if row.any():
            i = int(np.flatnonzero(row)[0])
            raise ConfigError(
                f"{where}: ({point[0]:g}, {point[1]:g}) lies inside {path}.obstacles[{i}]"
            )
    dist, _ = distance_to_boxes(points[:1], boxes)
    if dist[0].min() < robot_radius:
        i = int(np.argmin(dist[0]))
        raise ConfigError(
            f"{names[0]}: ({home[0]:g}, {home[1]:g}) is {dist[0, i]:.3g} from "
            f"{path}.obstacles[{i}], nearer than {path}.robot_radius = {robot_radius:g}: the "
            "robot would start inside it"
        )
    planner = planner_for(tuple(boxes), robot_radius, half)
    for where, point in zip(names[1:], points[1:], strict=True):
        if planner.path(home, point, radius) is None:
            raise ConfigError(
                f"{where}: ({point[0]:g}, {point[1]:g}) cannot be reached from home: the "
                f"obstacles leave no way {2 * robot_radius:g} wide (twice {path}.robot_radius) "
                "to within its radius"
            )
