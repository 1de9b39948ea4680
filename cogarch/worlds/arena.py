"""The thesis arena: a home point and evaluated targets on a plane (thesis 4, model-spec 7)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.core.errors import ConfigError, shown
from cogarch.core.params import LENGTH_LIMIT
from cogarch.worlds.facts import DEFAULT_ROBOT_RADIUS
from cogarch.worlds.features import features_to_dict, read_features, shortest_cycles
from cogarch.worlds.geometry import Box
from cogarch.worlds.looks import read_look
from cogarch.worlds.tasks import ExploreRetreat

__all__ = ["MAX_TARGETS", "MAX_VALUE", "Target", "Arena"]

MAX_TARGETS = 1000
"""Sanity limit of targets in a world: each is evaluated every cycle (and owns a motor map in
``points`` mode)."""

MAX_VALUE = 1e6
"""Sanity limit of a target's |value|: evaluations sum values, and gradients are compared
with a fixed ``need``."""


@dataclass(frozen=True)
class Target:
    """An evaluated point: reaching it ends the explore task with ``value``; ``look`` is what
    a beacon sensor sees of it (None: nothing)."""

    x: float
    y: float
    value: float
    look: str | None = None


@dataclass(frozen=True)
class Arena:
    """Home, targets, the reach radius and the arena's size; pure data, read from TOML."""

    home: tuple[float, float]
    targets: tuple[Target, ...]
    radius: float = 1.0
    size: float = 20.0
    bounded: bool = False
    task_visible: bool = True
    """False: the agent is never told the task's name, only the feedback when a phase ends."""
    obstacles: tuple[Box, ...] = ()
    home_look: str | None = None
    robot_radius: float = DEFAULT_ROBOT_RADIUS
    position_visible: bool = True
    """False: refuse agents that sense the position or whose levels need it (docs/sensors.md)."""

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], path: str = "world") -> Arena:
        """Build from a ``[world]`` table; every bad value names its key path and bound.

        Coordinates and lengths stay within :data:`~cogarch.core.params.LENGTH_LIMIT`; in a
        bounded world home and every target must lie inside the walls.
        """
        data = dict(data)
        known = {"home", "targets", "radius", "size", "bounded", "task_visible",
                 "obstacles", "home_look", "robot_radius", "position_visible"}
        for key in data:
            if key not in known:
                raise ConfigError(f"{path}.{key}: unknown key (known: {', '.join(sorted(known))})")
        home = _point(data.get("home", [0.0, 0.0]), f"{path}.home")
        if "targets" not in data:
            raise ConfigError(
                f"{path}.targets: missing (a list of tables like {{ at = [x, y], value = 1.0 }})"
            )
        raw = data["targets"]
        if not isinstance(raw, list) or not raw or len(raw) > MAX_TARGETS:
            raise ConfigError(
                f"{path}.targets: must be a non-empty list of at most {MAX_TARGETS} tables "
                f"(got {_listed(raw)})"
            )
        targets = []
        for i, t in enumerate(raw):
            where = f"{path}.targets[{i}]"
            if not isinstance(t, Mapping) or set(t) - {"at", "value", "look"} or "at" not in t:
                raise ConfigError(
                    f"{where}: must be a table with 'at' and 'value' (got {shown(t)})"
                )
            x, y = _point(t["at"], f"{where}.at")
            value = _number(t.get("value", 1.0), f"{where}.value", -MAX_VALUE, MAX_VALUE)
            targets.append(Target(x, y, value, read_look(t["look"], f"{where}.look")
                                  if "look" in t else None))
        radius = _number(data.get("radius", 1.0), f"{path}.radius", 0.0, LENGTH_LIMIT, open_lo=True)
        size = _number(data.get("size", 20.0), f"{path}.size", 0.0, 2 * LENGTH_LIMIT, open_lo=True)
        bounded = data.get("bounded", False)
        if not isinstance(bounded, bool):
            raise ConfigError(f"{path}.bounded: must be true or false (got {shown(bounded)})")
        visible = data.get("task_visible", True)
        if not isinstance(visible, bool):
            raise ConfigError(f"{path}.task_visible: must be true or false (got {shown(visible)})")
        if not any(t.value > 0 for t in targets):
            raise ConfigError(f"{path}.targets: at least one target needs a positive value")
        if bounded:
            points = [(f"{path}.home", home)]
            points += [(f"{path}.targets[{i}].at", (t.x, t.y)) for i, t in enumerate(targets)]
            for where, point in points:
                _inside(point, size, where)
        _apart_from_home(home, targets, radius, path)
        _good_apart_from_others(targets, path)
        features = read_features(data, path, home, targets, radius, size, bounded)
        return cls(home, tuple(targets), radius, size, bounded, visible, **features)

    def to_dict(self) -> dict[str, Any]:
        """The ``[world]`` table this arena was read from (the keys of obstacles, looks and
        the hidden position only where they are set)."""
        return {
            "home": list(self.home),
            "targets": [{"at": [t.x, t.y], "value": t.value,
                         **({"look": t.look} if t.look is not None else {})}
                        for t in self.targets],
            "radius": self.radius,
            "size": self.size,
            "bounded": self.bounded,
            "task_visible": self.task_visible,
            **features_to_dict(self),
        }

    def contexts(self) -> dict[str, tuple[list[tuple[float, float]], list[float]]]:
        """The hand-made contexts: explore (all targets) and retreat (home, +1)."""
        return {
            "explore": ([(t.x, t.y) for t in self.targets], [t.value for t in self.targets]),
            "retreat": ([self.home], [1.0]),
        }

    def tasks(self) -> ExploreRetreat:
        """The thesis's tasks: explore until a target is reached, then retreat home."""
        return ExploreRetreat(self)

    def optimal_cycles(self, start: Sequence[float], max_step: float) -> float:
        """Cycles of the shortest straight iteration: start -> a good target's edge -> home's edge.

        At ``max_step`` units per cycle, ignoring turning: the physical limit. Among
        obstacles, the shortest path that keeps ``robot_radius`` from them.
        """
        cycles = shortest_cycles(self, start, max_step) if self.obstacles else None
        if cycles is not None:
            return cycles
        hx, hy = self.home
        best = math.inf
        for t in self.targets:
            if t.value <= 0:
                continue
            out = max(0.0, math.hypot(t.x - start[0], t.y - start[1]) - self.radius)
            # the explore phase ends on the target's edge, nearest point to start
            ex, ey = _edge_point(start, (t.x, t.y), self.radius)
            back = max(0.0, math.hypot(hx - ex, hy - ey) - self.radius)
            best = min(best, out + back)
        return best / max_step


def _edge_point(
    start: Sequence[float], centre: tuple[float, float], r: float
) -> tuple[float, float]:
    dx, dy = start[0] - centre[0], start[1] - centre[1]
    d = math.hypot(dx, dy)
    if d <= r:
        return float(start[0]), float(start[1])
    return centre[0] + dx * r / d, centre[1] + dy * r / d


def _number(
    value: Any, where: str, lo: float, hi: float, *, open_lo: bool = False
) -> float:
    """``value`` as a float in ``[lo, hi]`` (``(lo, hi]`` with ``open_lo``), or a ConfigError."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where}: must be a finite number (got {shown(value)})")
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{where}: must be a finite number (got {shown(value)})")
    if value < lo or (open_lo and value == lo):
        bound = f"> {lo}" if open_lo else f">= {lo}"
        raise ConfigError(f"{where}: must be {bound} (got {shown(value)})")
    if value > hi:
        raise ConfigError(f"{where}: must be <= {hi} (got {shown(value)})")
    return float(value)


def _point(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError(f"{where}: must be a pair [x, y] (got {shown(value)})")
    return (
        _number(value[0], f"{where}[0]", -LENGTH_LIMIT, LENGTH_LIMIT),
        _number(value[1], f"{where}[1]", -LENGTH_LIMIT, LENGTH_LIMIT),
    )


def _inside(point: tuple[float, float], size: float, where: str) -> None:
    """Refuse a point outside the walls of a bounded ``size`` x ``size`` arena on the origin."""
    half = size / 2.0
    if abs(point[0]) > half or abs(point[1]) > half:
        raise ConfigError(
            f"{where}: ({point[0]:g}, {point[1]:g}) lies outside the bounded {size:g} x {size:g} "
            f"arena (walls at +-{half:g}; move it or set a larger size)"
        )


def _apart_from_home(
    home: tuple[float, float], targets: Sequence[Target], radius: float, path: str
) -> None:
    """Refuse a target within ``radius`` of home (so home within the target's radius too).

    Each run starts at home, and explore ends within ``radius`` of any target, so such a
    target ends explore before the body has moved: a good one makes every iteration trivial
    (optimal 0 cycles), a harmful one is touched at once, quicker than the optimal iteration.
    """
    hx, hy = home
    for i, t in enumerate(targets):
        if math.hypot(t.x - hx, t.y - hy) <= radius:
            raise ConfigError(
                f"{path}.targets[{i}].at: ({t.x:g}, {t.y:g}) lies within radius {radius:g} of "
                f"home ({hx:g}, {hy:g}): explore would end where the run starts; move it further "
                "than the radius or set a smaller one"
            )


def _good_apart_from_others(targets: Sequence[Target], path: str) -> None:
    """Refuse a good target at the place of one that is not good (harmful or neutral).

    One radius serves every target, so one target's disc holds another's only where the two
    centres coincide: then whatever reaches one reaches both, and the first listed always
    ends explore (:meth:`ExploreRetreat.check`). The good one is then never reached, or the
    other one never is while the explore context still gives the place both values (a harmful
    one's cancels the good one's pull). Discs that only overlap leave part of the good one's
    rim outside the other's disc, where it can be reached.
    """
    first: dict[tuple[float, float], tuple[int, Target]] = {}
    for i, t in enumerate(targets):
        place = (t.x, t.y)
        if place not in first:
            first[place] = (i, t)
            continue
        j, other = first[place]
        if (t.value > 0) != (other.value > 0):
            raise ConfigError(
                f"{path}.targets[{i}].at: ({t.x:g}, {t.y:g}) is also where targets[{j}] "
                f"lies: a {_kind(t.value)} (value {t.value:g}) and a {_kind(other.value)} "
                f"(value {other.value:g}) target at one place contradict each other (whatever "
                "reaches one reaches both); move one of them"
            )


def _kind(value: float) -> str:
    """What a target's value makes it: good, harmful or neutral."""
    return "good" if value > 0 else "harmful" if value < 0 else "neutral"


def _listed(value: Any) -> str:
    """A list by its length (it may be long), anything else as it is."""
    return f"a list of {len(value)} items" if isinstance(value, list) else shown(value)
