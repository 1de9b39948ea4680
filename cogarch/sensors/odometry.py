"""The odometry: the wheel speeds the body executed during the last cycle."""

from __future__ import annotations

from typing import Any, ClassVar

from cogarch.sensors.base import SensorParams, Space

__all__ = ["OdometrySensor"]


class OdometrySensor:
    """The left and right wheel speeds executed last cycle, as fractions of full speed.

    It reads ``body.actuated``: the DART robot's lag its commands through the ramp.
    """

    Params = SensorParams
    positional: ClassVar[bool] = False
    body_needs: ClassVar[tuple[str, ...]] = ("actuated",)

    def __init__(self, params: SensorParams | None = None, *, world: Any = None,
                 path: str = "sensor") -> None:
        self.params = params or SensorParams()
        self.space = Space.uniform(("left", "right"), -1.0, 1.0, "fraction of full speed")

    def read(self, body: Any) -> tuple[float, ...]:
        left, right = body.actuated
        return (min(1.0, max(-1.0, float(left))), min(1.0, max(-1.0, float(right))))
