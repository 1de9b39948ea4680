"""The senses in the scene: each range ray a rod from the robot to where it reads, each beacon
bin a mark beside the robot as long as its reading, both under the robot's node (a compass
sensor's turned back by the heading, so that they keep their world directions)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import meshcat
import meshcat.geometry as g

from cogarch.sensors.angles import facing
from cogarch.viz.drawing import COLORS, lambert, place, safe
from cogarch.viz.frame import Placement
from cogarch.viz.senses import DrawnSensor

__all__ = ["BIN_LENGTH", "BIN_RING", "LOOK_COLORS", "RAY_Z", "build_senses", "senses_state"]

RAY_Z = 0.3
"""Height of the rays above the ground (over targets and home, under the pins)."""

BIN_RING = 0.6
"""Distance from the robot at which a beacon bin's mark starts (outside the robot's disc)."""

BIN_LENGTH = 1.2
"""Length of a beacon bin's mark at reading 1 (the thing is at the robot)."""

_BIN_Z, _BIN_STEP = 0.45, 0.12
"""Height of the first look's marks, and how much higher each next look's are."""

LOOK_COLORS = (0x1F77B4, 0xD62728, 0x2CA02C, 0x9467BD, 0xFF7F0E, 0x8C564B)
"""Colours of a beacons sensor's looks, in its order (a look sees names, not values)."""


def build_senses(robot: meshcat.Visualizer, sensors: Sequence[DrawnSensor]) -> None:
    """A unit rod for every ray and every bin under the robot's node (placed by the state)."""
    for s in sensors:
        group = robot[f"senses/{safe(s.name)}"]
        if s.kind == "range":
            for i in range(s.stop - s.start):
                group[str(i)].set_object(g.Box([1.0, 0.03, 0.03]),
                                         lambert(COLORS["ray"], opacity=0.8))
            continue
        bins = (s.stop - s.start) // len(s.looks)
        for k, look in enumerate(s.looks):
            material = lambert(LOOK_COLORS[k % len(LOOK_COLORS)])
            for b in range(bins):
                group[f"{safe(look)}/{b}"].set_object(g.Box([1.0, 0.09, 0.09]), material)


def senses_state(sensors: Sequence[DrawnSensor], readings: Sequence[float], heading: float
                 ) -> dict[str, Placement]:
    """Each rod's placement in the robot's frame for ``readings`` (the drawn sensors' readings
    one after the other; none, before the first cycle, draws every rod at length 0) with the
    robot at ``heading``."""
    places: dict[str, Placement] = {}
    at = 0
    for s in sensors:
        n = s.stop - s.start
        values = readings[at:at + n] if len(readings) >= at + n else (0.0,) * n
        at += n
        prefix = f"world/robot/senses/{safe(s.name)}"
        turn = facing(s.frame, heading) - heading  # direction 0 in the robot's frame
        if s.kind == "range":
            for i, (a, d) in enumerate(zip(s.angles, values, strict=True)):
                places[f"{prefix}/{i}"] = _rod(turn + a, 0.0, d, RAY_Z)
            continue
        bins = n // len(s.looks)
        for i, (a, r) in enumerate(zip(s.angles, values, strict=True)):
            k, b = divmod(i, bins)
            places[f"{prefix}/{safe(s.looks[k])}/{b}"] = _rod(
                turn + a, BIN_RING, BIN_RING + r * BIN_LENGTH, _BIN_Z + k * _BIN_STEP)
    return places


def _rod(angle: float, start: float, end: float, z: float) -> Placement:
    """A unit rod along x placed from ``start`` to ``end`` along direction ``angle``."""
    mid = (start + end) / 2.0
    return place(mid * math.cos(angle), mid * math.sin(angle), z, angle,
                 scale=(max(0.0, end - start), 1.0, 1.0))
