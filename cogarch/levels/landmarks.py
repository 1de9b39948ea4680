"""Where the things seen are, kept in the odometry's frame and refined each time they are seen.

A beacon reads a thing's bearing only to its bin (22.5 degrees with 16 bins), and the bins
turn with the robot: a thing 12 units away is placed up to 2.4 units to either side of
where it is, and jumps so from cycle to cycle as the robot's heading wavers. The things
stay where they are, so each sighting within ``associate`` of a kept thing of its look is
averaged into it (the mean of all its sightings); one farther from every kept thing of its
look starts a new one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields

__all__ = ["MAX_LANDMARKS", "Kept", "Landmarks"]

MAX_LANDMARKS = 1000
"""Sanity limit of things kept; a sighting beyond it is used as it is, and kept nowhere."""


@dataclass
class Kept:
    """One thing kept: its look, its mean place (odometry frame) and how often it was seen."""

    look: str
    x: float
    y: float
    sightings: int = 1


class Landmarks:
    """The things seen so far, each at the mean of its sightings."""

    def __init__(self, associate: float) -> None:
        self.associate = associate
        self.kept: list[Kept] = []

    def see(self, look: str, x: float, y: float) -> tuple[float, float]:
        """A sighting of a thing of ``look`` at ``(x, y)``; where that thing is, by every
        sighting of it so far."""
        best, nearest = None, self.associate
        for thing in self.kept:
            if thing.look == look and (d := math.hypot(thing.x - x, thing.y - y)) <= nearest:
                best, nearest = thing, d
        if best is None:
            if len(self.kept) < MAX_LANDMARKS:
                self.kept.append(Kept(look, x, y))
            return (x, y)
        best.sightings += 1
        best.x += (x - best.x) / best.sightings
        best.y += (y - best.y) / best.sightings
        return (best.x, best.y)

    def state(self) -> list[list[object]]:
        """``[look, x, y, sightings]`` of each thing kept."""
        return [[t.look, t.x, t.y, t.sightings] for t in self.kept]

    def restore(self, rows: object, where: str) -> None:
        """Take :meth:`state`'s rows, each checked."""
        if not isinstance(rows, list) or len(rows) > MAX_LANDMARKS:
            raise CheckpointError(f"checkpoint {where}: expected a list of at most "
                                  f"{MAX_LANDMARKS} [look, x, y, sightings] rows")
        kept = []
        for k, row in enumerate(rows):
            at = f"{where}[{k}]"
            if not isinstance(row, list) or len(row) != 4 or not isinstance(row[0], str):
                raise CheckpointError(f"checkpoint {at}: expected [look, x, y, sightings] "
                                      f"(got {row!r:.80})")
            f = Fields({"x": row[1], "y": row[2], "sightings": row[3]}, at)
            kept.append(Kept(row[0], f.number("x"), f.number("y"), f.integer("sightings", lo=1)))
        self.kept = kept
