"""Sensors: what a body senses, declared in the agent file as ``[[body.sensors]]`` tables.

One module a kind: ``position`` (the default), ``heading``, ``range``, ``beacons``,
``bumper``, ``odometry``; each registered under ``cogarch.sensor`` (docs/sensors.md).
"""

from cogarch.sensors.base import NOISES, Sensor, SensorParams, Space
from cogarch.sensors.suite import SensedBody

__all__ = ["NOISES", "SensedBody", "Sensor", "SensorParams", "Space"]
