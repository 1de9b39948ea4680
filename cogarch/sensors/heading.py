"""The heading sensor, a compass: the body's heading as ``(cos, sin)`` in the world's frame."""

from __future__ import annotations

import math
from typing import Any, ClassVar

from cogarch.sensors.base import SensorParams, Space

__all__ = ["HeadingSensor"]


class HeadingSensor:
    """The chassis's heading ``h`` as ``(cos h, sin h)``, continuous all the way round."""

    Params = SensorParams
    positional: ClassVar[bool] = False
    body_needs: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: SensorParams | None = None, *, world: Any = None,
                 path: str = "sensor") -> None:
        self.params = params or SensorParams()
        self.space = Space.uniform(("cos", "sin"), -1.0, 1.0, "1")

    def read(self, body: Any) -> tuple[float, float]:
        h = body.pose[2]
        return (math.cos(h), math.sin(h))
