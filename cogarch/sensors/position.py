"""The position sensor: the body's own reading of where it is, ``(x, y)`` (today's sensor).

It is what a body senses when its agent file declares no sensor. Its readings give
the body's place in the world's frame away: it is the one ``positional`` sensor.
"""

from __future__ import annotations

from typing import Any, ClassVar

from cogarch.core.errors import ValidationError
from cogarch.core.params import LENGTH_LIMIT
from cogarch.sensors.base import SensorParams, Space

__all__ = ["PositionSensor"]


class PositionSensor:
    """The body's own sensed position ``(x, y)``, ``body.sense()``.

    With a ``body.sensor_offset`` it is the point that far ahead of the axle.
    """

    Params = SensorParams
    positional: ClassVar[bool] = True
    body_needs: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: SensorParams | None = None, *, world: Any = None,
                 path: str = "sensor") -> None:
        self.params = params or SensorParams()
        self.path = path
        self.space = Space.uniform(("x", "y"), -LENGTH_LIMIT, LENGTH_LIMIT, "world units")

    def read(self, body: Any) -> tuple[float, ...]:
        values = tuple(body.sense())
        if len(values) != 2:
            raise ValidationError(
                f"{self.path}: the position sensor reads (x, y), and the body senses "
                f"{len(values)} values"
            )
        return values
