"""What a sensor's readings say of the world around the robot, in the compass frame.

A sensor whose readings say where things are (the beacons sensor: per look, how near
and in which direction) declares :class:`Locating`: ``locate(readings, heading)`` turns
its readings back into the things seen, each an offset from the robot in the compass
frame (the world's axes, with no position: the same readings give the same offsets in a
world moved anywhere). A sensor whose rays meet obstacles declares :class:`Ranging`
(where each ray ended, and whether it met something), and one that feels the robot's own
motion declares :class:`Moving` (how far the robot went last cycle).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol, runtime_checkable

__all__ = ["Locating", "Moving", "Ranging", "Ray", "Seen"]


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


class Ray(NamedTuple):
    """Where a ray ended, as an offset ``(dx, dy)`` from the robot (compass frame), and
    whether it met something there (else it read its full range)."""

    dx: float
    dy: float
    hit: bool


@runtime_checkable
class Ranging(Protocol):
    """A sensor whose rays say how far the robot sees free space, and where obstacles are."""

    def rays(self, readings: Sequence[float], heading: float) -> list[Ray]:
        """Each ray of ``readings``, ended where it read (``heading`` in radians)."""
        ...


@runtime_checkable
class Moving(Protocol):
    """A sensor that feels the robot's own motion (the odometry: its wheels)."""

    def moved(self, readings: Sequence[float], before: float, after: float
              ) -> tuple[float, float]:
        """How far the robot went during the cycle ``readings`` tell of, ``(dx, dy)`` in
        the compass frame, heading ``before`` and ``after`` it (radians)."""
        ...
