"""Things a sensor sees, placed around the robot: what a level reads to evaluate what it sees.

A sensor whose readings say where things are (the beacons sensor: per look, how near
and in which direction) declares :class:`Locating`: ``locate(readings, heading)`` turns
its readings back into the things seen, each an offset from the robot in the compass
frame (the world's axes, with no position: the same readings give the same offsets in a
world moved anywhere).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol, runtime_checkable

__all__ = ["Locating", "Seen"]


class Seen(NamedTuple):
    """A thing seen: its look and its offset ``(dx, dy)`` from the robot, compass frame."""

    look: str
    dx: float
    dy: float


@runtime_checkable
class Locating(Protocol):
    """A sensor that can say, from its readings and the heading, where the things it sees are."""

    looks: tuple[str, ...]

    def locate(self, readings: Sequence[float], heading: float) -> list[Seen]:
        """The things ``readings`` show, placed around the robot (``heading`` in radians)."""
        ...
