"""The arena's keys beyond the thesis: obstacles, looks, the robot's radius, the hidden position.

Read from the ``[world]`` table beside the thesis's keys (:func:`read_features`), written
back only where set (:func:`features_to_dict`), and the shortest iteration among
obstacles (:func:`shortest_cycles`) that ``optimal_cycles`` uses once a world has any.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from cogarch.core.errors import ConfigError, shown
from cogarch.core.params import LENGTH_LIMIT
from cogarch.worlds.facts import DEFAULT_ROBOT_RADIUS
from cogarch.worlds.looks import read_look
from cogarch.worlds.obstacles import check_layout, obstacles_to_list, read_obstacles
from cogarch.worlds.paths import planner_for

__all__ = ["features_to_dict", "read_features", "shortest_cycles"]


def read_features(
    data: Mapping[str, Any],
    path: str,
    home: tuple[float, float],
    targets: Sequence[Any],
    radius: float,
    size: float,
    bounded: bool,
) -> dict[str, Any]:
    """``obstacles``, ``home_look``, ``robot_radius`` and ``position_visible`` of a
    ``[world]`` table, checked against home and the targets (see :func:`check_layout`)."""
    obstacles = read_obstacles(data["obstacles"], f"{path}.obstacles") \
        if "obstacles" in data else ()
    home_look = read_look(data["home_look"], f"{path}.home_look") \
        if "home_look" in data else None
    r = data.get("robot_radius", DEFAULT_ROBOT_RADIUS)
    if isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r) \
            or not 0 < r <= LENGTH_LIMIT:
        raise ConfigError(
            f"{path}.robot_radius: must be a finite number > 0 and <= {LENGTH_LIMIT} "
            f"(got {shown(r)})"
        )
    visible = data.get("position_visible", True)
    if not isinstance(visible, bool):
        raise ConfigError(f"{path}.position_visible: must be true or false (got {shown(visible)})")
    check_layout(home, [(t.x, t.y) for t in targets], obstacles, radius=radius,
                 robot_radius=float(r), half=size / 2.0 if bounded else None, path=path)
    return {"obstacles": obstacles, "home_look": home_look, "robot_radius": float(r),
            "position_visible": visible}


def features_to_dict(world: Any) -> dict[str, Any]:
    """The keys of :func:`read_features` that differ from their defaults."""
    out: dict[str, Any] = {}
    if world.obstacles:
        out["obstacles"] = obstacles_to_list(world.obstacles)
    if world.home_look is not None:
        out["home_look"] = world.home_look
    if world.robot_radius != DEFAULT_ROBOT_RADIUS:
        out["robot_radius"] = world.robot_radius
    if not world.position_visible:
        out["position_visible"] = False
    return out


def shortest_cycles(world: Any, start: Sequence[float], max_step: float) -> float | None:
    """Cycles of the shortest obstacle-free iteration: start -> a good target -> home.

    From ``start`` along the shortest path into a good target's disc, then from where it
    entered along the shortest path into home's disc, at ``max_step`` per cycle; the best
    good target. None when none can be reached from ``start`` (a start the robot could not
    have reached).
    """
    half = world.size / 2.0 if world.bounded else None
    planner = planner_for(tuple(world.obstacles), world.robot_radius, half)
    best = math.inf
    for t in world.targets:
        if t.value <= 0:
            continue
        out = planner.path(start, (t.x, t.y), world.radius)
        if out is None:
            continue
        back = planner.path(out.end, world.home, world.radius)
        if back is not None:
            best = min(best, out.length + back.length)
    return best / max_step if math.isfinite(best) else None
