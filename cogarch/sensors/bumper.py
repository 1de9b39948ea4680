"""The bumper: which sides of the robot touch a wall or an obstacle.

``bins`` sectors around the robot, the first centred straight ahead; a sector reads 1
when the nearest point of a box or wall lies in it within ``world.robot_radius +
margin`` of the body's reference point, else 0. It is worked out from the pose and
the world's geometry, so it reads the same on every body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from cogarch.core.params import LENGTH_LIMIT, param
from cogarch.sensors.angles import around, label
from cogarch.sensors.base import SensorParams, Space
from cogarch.worlds.obstacles import robot_radius_of, scene_of

__all__ = ["BumperParams", "BumperSensor"]


@dataclass(frozen=True)
class BumperParams(SensorParams):
    """How many sides, and how near counts as a touch."""

    bins: int = param(4, lo=1, hi=360, doc="sectors around the robot, the first centred "
                      "straight ahead (sanity limit: one a degree)")
    margin: float = param(
        0.05, lo=0.0, hi=LENGTH_LIMIT,
        doc="a box or wall nearer than world.robot_radius + margin touches (world units; "
        "sanity limit: the largest coordinate)",
    )


class BumperSensor:
    """1 for each sector a box or wall touches, else 0."""

    Params = BumperParams
    positional: ClassVar[bool] = False
    body_needs: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: BumperParams | None = None, *, world: Any,
                 path: str = "sensor") -> None:
        self.params = p = params or BumperParams()
        self.scene = scene_of(world)
        self.reach = robot_radius_of(world) + p.margin
        self._width = 2.0 * math.pi / p.bins
        names = tuple(f"bump{label(a)}" for a in around(p.bins))
        self.space = Space.uniform(names, 0.0, 1.0, "touch (0 or 1)")

    def read(self, body: Any) -> list[float]:
        bins, width = self.params.bins, self._width
        x, y, h = body.pose
        out = [0.0] * bins
        for dist, px, py in self.scene.nearest(x, y):
            if dist > self.reach:
                continue
            if dist == 0.0:  # inside a box: it touches all round
                return [1.0] * bins
            bearing = math.atan2(py - y, px - x) - h + width / 2.0
            out[math.floor((bearing % math.tau) / width) % bins] = 1.0
        return out
