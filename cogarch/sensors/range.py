"""The range sensor: rays in the robot's frame, each the distance to the nearest wall or obstacle.

Rays start at the body's reference point (the middle of the wheel axle) and read up to
``max_range``; one that meets nothing closer reads ``max_range``. They meet the
world's obstacles and, in a bounded world, its walls (:func:`cogarch.worlds.obstacles.scene_of`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from cogarch.core.params import LENGTH_LIMIT, param
from cogarch.sensors.angles import around, facing, frame_param, label
from cogarch.sensors.base import SensorParams, Space
from cogarch.sensors.seen import Ray
from cogarch.worlds.obstacles import scene_of

__all__ = ["RangeParams", "RangeSensor"]


@dataclass(frozen=True)
class RangeParams(SensorParams):
    """How many rays, how far they reach, and how wide they spread."""

    rays: int = param(
        16, lo=1, hi=360, doc="rays, evenly spread over the field of view (sanity limit: one a "
        "degree)",
    )
    max_range: float = param(
        5.0, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="farthest distance a ray reads (world units; sanity limit: the largest coordinate)",
    )
    fov: float = param(
        360.0, lo=0.0, lo_open=True, hi=360.0,
        doc="field of view (degrees): 360, rays evenly round from straight ahead; less, rays "
        "from -fov/2 to +fov/2",
    )
    frame: str = frame_param()


class RangeSensor:
    """Distance along each ray to the nearest wall or obstacle, capped at ``max_range``."""

    Params = RangeParams
    positional: ClassVar[bool] = False
    body_needs: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: RangeParams | None = None, *, world: Any,
                 path: str = "sensor") -> None:
        self.params = p = params or RangeParams()
        self.angles = around(p.rays, p.fov)
        self._radians = np.radians(self.angles)
        self.scene = scene_of(world)
        names = tuple(f"ray{label(a)}" for a in self.angles)
        self.space = Space.uniform(names, 0.0, p.max_range, "world units")

    def read(self, body: Any) -> list[float]:
        x, y, h = body.pose
        dist = self.scene.ray((x, y), facing(self.params.frame, h) + self._radians)
        return np.minimum(dist, self.params.max_range).tolist()

    def rays(self, readings: Sequence[float], heading: float) -> list[Ray]:
        """Each ray ended where it read, in the compass frame; one that read less than its
        full range met something there."""
        p = self.params
        angles = facing(p.frame, heading) + self._radians
        reach = np.asarray(readings, dtype=float)
        return [Ray(float(r * np.cos(a)), float(r * np.sin(a)), bool(r < p.max_range))
                for a, r in zip(angles, reach, strict=True)]
