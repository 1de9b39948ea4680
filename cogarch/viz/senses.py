"""The senses the viewer draws: each range sensor's rays and each beacons sensor's bins.

Read from a body's declared sensors (:class:`~cogarch.sensors.suite.SensedBody`): where a
sensor's readings lie in the sensor vector, the direction of each reading in the robot's
frame and how far the sensor reaches. The scene draws the readings the agent was given
(an event's ``sensor``, noise included); nothing here reads the world again.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.sensors.angles import around, facing
from cogarch.sensors.beacons import BeaconsSensor
from cogarch.sensors.range import RangeSensor

__all__ = ["DrawnSensor", "drawn_sensors", "position_first", "ray_ends"]


@dataclass(frozen=True)
class DrawnSensor:
    """One sensor the scene draws: its readings ``[start, stop)`` of the sensor vector, the
    direction of each (radians from its ``frame``'s direction 0, straight ahead or the world's
    +x axis; a beacons sensor's bins repeat for each look)."""

    name: str
    kind: str  # "range" or "beacons"
    start: int
    stop: int
    angles: tuple[float, ...]
    max_range: float
    looks: tuple[str, ...] = ()
    frame: str = "robot"


def drawn_sensors(body: Any) -> tuple[DrawnSensor, ...]:
    """The range and beacons sensors of ``body``, in the order it declares them (none for a
    body without declared sensors)."""
    layout = getattr(body, "layout", None)
    sensors = getattr(body, "sensors", None)
    if layout is None or sensors is None:
        return ()
    out = []
    for (name, start, stop), (_, sensor) in zip(layout, sensors, strict=True):
        if isinstance(sensor, RangeSensor):
            angles = tuple(math.radians(a) for a in sensor.angles)
            out.append(DrawnSensor(name, "range", start, stop, angles, sensor.params.max_range,
                                   frame=getattr(sensor.params, "frame", "robot")))
        elif isinstance(sensor, BeaconsSensor):
            bins = tuple(math.radians(a) for a in around(sensor.params.bins))
            out.append(DrawnSensor(name, "beacons", start, stop, bins * len(sensor.looks),
                                   sensor.params.max_range, tuple(sensor.looks),
                                   getattr(sensor.params, "frame", "robot")))
    return tuple(out)


def position_first(body: Any) -> bool:
    """Whether the body's sensor vector starts with its position, so that a map of sensed
    vectors (space ``world``) is a map of places: a body without declared sensors senses its
    position; one with sensors, if its first is the position sensor."""
    if getattr(body, "layout", None) is None:
        return True
    cut = getattr(body, "position_slice", None)
    return cut is not None and cut[0] == 0


def ray_ends(pose: Sequence[float], angles: Sequence[float], readings: Sequence[float],
             frame: str = "robot") -> list[tuple[float, float]]:
    """Where each ray ends in the world: ``reading`` along its direction from the robot."""
    x, y, h = pose
    zero = facing(frame, h)
    return [(x + d * math.cos(zero + a), y + d * math.sin(zero + a))
            for a, d in zip(angles, readings, strict=True)]
