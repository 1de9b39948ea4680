"""The odometry: the wheel speeds the body executed during the last cycle."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

from cogarch.core.errors import ConfigError
from cogarch.sensors.base import SensorParams, Space

__all__ = ["OdometrySensor"]


class OdometrySensor:
    """The left and right wheel speeds executed last cycle, as fractions of full speed.

    It reads ``body.actuated``: the DART robot's lag its commands through the ramp.
    Built with the body's ``stride`` (its ``max_step``: how far full speed goes in a
    cycle), it also says how far the robot went (:meth:`moved`), as wheel encoders do:
    exactly on the kinematic body in free space; on DART, wrong by what the wheels slip.
    """

    Params = SensorParams
    positional: ClassVar[bool] = False
    body_needs: ClassVar[tuple[str, ...]] = ("actuated",)

    def __init__(self, params: SensorParams | None = None, *, world: Any = None,
                 path: str = "sensor", stride: float | None = None) -> None:
        self.params = params or SensorParams()
        self.path = path
        self.stride = stride
        self.space = Space.uniform(("left", "right"), -1.0, 1.0, "fraction of full speed")

    def read(self, body: Any) -> tuple[float, ...]:
        left, right = body.actuated
        return (min(1.0, max(-1.0, float(left))), min(1.0, max(-1.0, float(right))))

    def moved(self, readings: Sequence[float], before: float, after: float
              ) -> tuple[float, float]:
        """The distance the wheels went, ``stride * (left + right) / 2``, along the heading
        midway between ``before`` and ``after`` (the kinematic body's own integration)."""
        if self.stride is None:
            raise ConfigError(
                f"{self.path}: kind 'odometry' tells how far the robot went only on a body "
                "whose parameters give its max_step"
            )
        step = self.stride * 0.5 * (readings[0] + readings[1])
        mid = before + 0.5 * math.remainder(after - before, math.tau)
        return (step * math.cos(mid), step * math.sin(mid))
