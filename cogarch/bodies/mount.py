"""A sensor mounted ahead of the wheel axle: the body senses the planar position of its nose."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from cogarch.bodies.base import Body, Pose
from cogarch.core.errors import ValidationError

__all__ = ["SensorMount"]


class SensorMount:
    """Wraps a body so that ``sense()`` reports the point ``offset`` units ahead of its axle.

    Turning on the spot then moves the sensed point, so the evaluation of the sensed
    position changes with heading as well as with position. Everything else (pose,
    commands, viewer hooks) is the wrapped body's.
    """

    def __init__(self, body: Body, offset: float) -> None:
        if not (math.isfinite(offset) and offset >= 0.0):
            raise ValidationError(
                f"body.sensor_offset: must be a finite number >= 0 (got {offset!r})"
            )
        self.body = body
        self.offset = offset
        self.max_step = body.max_step

    def reset(self, seed: int, pose: Pose) -> None:
        self.body.reset(seed, pose)

    def apply(self, motor: Sequence[float]) -> None:
        self.body.apply(motor)

    def sense(self) -> tuple[float, float]:
        x, y, heading = self.body.pose
        return (x + self.offset * math.cos(heading), y + self.offset * math.sin(heading))

    @property
    def pose(self) -> Pose:
        return self.body.pose

    def __getattr__(self, name: str) -> Any:
        return getattr(self.body, name)
