"""The thesis arena: a home point and evaluated targets on a plane (thesis 4, model-spec 7)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.errors import ConfigError

__all__ = ["Target", "Arena"]


@dataclass(frozen=True)
class Target:
    """An evaluated point: reaching it ends the explore task with ``value``."""

    x: float
    y: float
    value: float


@dataclass(frozen=True)
class Arena:
    """Home, targets, the reach radius and the arena's size; pure data, read from TOML."""

    home: tuple[float, float]
    targets: tuple[Target, ...]
    radius: float = 1.0
    size: float = 20.0
    bounded: bool = False

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], path: str = "world") -> Arena:
        """Build from a ``[world]`` table; every bad value names its key path."""
        data = dict(data)
        known = {"home", "targets", "radius", "size", "bounded"}
        for key in data:
            if key not in known:
                raise ConfigError(f"{path}.{key}: unknown key (known: {', '.join(sorted(known))})")
        home = _point(data.get("home", [0.0, 0.0]), f"{path}.home")
        raw = data.get("targets")
        if not isinstance(raw, list) or not raw:
            raise ConfigError(f"{path}.targets: must be a non-empty list of tables (got {raw!r})")
        targets = []
        for i, t in enumerate(raw):
            where = f"{path}.targets[{i}]"
            if not isinstance(t, Mapping) or set(t) - {"at", "value"} or "at" not in t:
                raise ConfigError(f"{where}: must be a table with 'at' and 'value' (got {t!r})")
            x, y = _point(t["at"], f"{where}.at")
            targets.append(Target(x, y, _number(t.get("value", 1.0), f"{where}.value")))
        radius = _number(data.get("radius", 1.0), f"{path}.radius", positive=True)
        size = _number(data.get("size", 20.0), f"{path}.size", positive=True)
        bounded = data.get("bounded", False)
        if not isinstance(bounded, bool):
            raise ConfigError(f"{path}.bounded: must be true or false (got {bounded!r})")
        if not any(t.value > 0 for t in targets):
            raise ConfigError(f"{path}.targets: at least one target needs a positive value")
        return cls(home, tuple(targets), radius, size, bounded)

    def to_dict(self) -> dict[str, Any]:
        """The ``[world]`` table this arena was read from."""
        return {
            "home": list(self.home),
            "targets": [{"at": [t.x, t.y], "value": t.value} for t in self.targets],
            "radius": self.radius,
            "size": self.size,
            "bounded": self.bounded,
        }

    def contexts(self) -> dict[str, tuple[list[tuple[float, float]], list[float]]]:
        """The hand-made contexts: explore (all targets) and retreat (home, +1)."""
        return {
            "explore": ([(t.x, t.y) for t in self.targets], [t.value for t in self.targets]),
            "retreat": ([self.home], [1.0]),
        }

    def optimal_cycles(self, start: Sequence[float], max_step: float) -> float:
        """Cycles of the shortest straight iteration: start -> a good target's edge -> home's edge.

        At ``max_step`` units per cycle, ignoring turning: the physical limit.
        """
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


def _number(value: Any, where: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where}: must be a finite number (got {value!r})")
    if positive and value <= 0:
        raise ConfigError(f"{where}: must be > 0 (got {value!r})")
    return float(value)


def _point(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError(f"{where}: must be a pair [x, y] (got {value!r})")
    return (_number(value[0], f"{where}[0]"), _number(value[1], f"{where}[1]"))
