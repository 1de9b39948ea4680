"""The Body protocol every body implements (kinematic, DART, plugins)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple, Protocol, runtime_checkable

from cogarch.core.errors import PluginError, shown
from cogarch.worlds.geometry import Box

__all__ = ["CYCLE_SECONDS", "DIFFERENTIAL", "Actuated", "Body", "Driven", "Obstructable", "Paced",
           "Pose", "drive_of"]

CYCLE_SECONDS = 0.05
"""Simulated time of one control cycle (Simbad's control step in the thesis)."""

DIFFERENTIAL = "differential"
"""The drive of a body whose motor vector is ``(left, right)`` wheel speeds, each in [-1, 1]
of full speed forward; what a body that declares no ``drive`` is taken to be."""


class Pose(NamedTuple):
    """Planar pose: position and heading (radians, counter-clockwise from +x)."""

    x: float
    y: float
    heading: float


@runtime_checkable
class Body(Protocol):
    """A body: ``apply`` one cycle of motor commands, then ``sense`` (see ``drive``, below)."""

    max_step: float
    """Largest distance (world units) the body can travel in one cycle."""

    def reset(self, seed: int, pose: Pose) -> None:
        """Put the body at ``pose``, at rest; ``seed`` fixes any randomness of the body."""
        ...

    def apply(self, motor: Sequence[float]) -> None:
        """Run one control cycle with the motor vector ``motor`` in [-1, 1]^2.

        For a differential drive, ``(left, right)`` wheel speeds as fractions of full speed.
        """
        ...

    def sense(self) -> tuple[float, ...]:
        """The sensor vector, finite floats: the sensed planar position ``(x, y)``.

        The default agent compares it with the world's 2-D points, so it must be exactly
        ``(x, y)`` there; it may be ahead of the pose (a sensor on the nose).
        """
        ...

    @property
    def pose(self) -> Pose:
        """The current planar pose of the chassis; tasks are judged at it."""
        ...


@runtime_checkable
class Actuated(Protocol):
    """A body that reports what its actuators did: the motor vector they executed during the
    last cycle, in command units (it lags the command on a body with inertia)."""

    @property
    def actuated(self) -> Sequence[float]: ...


@runtime_checkable
class Driven(Protocol):
    """A body that names what its motor vector drives (a body that does not: a differential
    drive, :data:`DIFFERENTIAL`)."""

    @property
    def drive(self) -> str: ...


@runtime_checkable
class Paced(Protocol):
    """A body's parameters that say how far it goes in a cycle at full speed (the odometry
    of its sensors adds up steps of that ``max_step``)."""

    max_step: float


@runtime_checkable
class Obstructable(Protocol):
    """A body that obstacles stop: it is given the world's boxes and the robot's radius once,
    before the first cycle."""

    def set_obstacles(self, boxes: Sequence[Box], radius: float) -> None: ...


def drive_of(body: Any) -> str:
    """What the motor vector of ``body`` drives: its declared ``drive``, else a differential drive.

    Controllers that steer with wheel commands (the oracle of ``bench learning``) fit only
    bodies whose drive is :data:`DIFFERENTIAL`.
    """
    drive = body.drive if isinstance(body, Driven) else DIFFERENTIAL
    if not isinstance(drive, str) or not drive:
        raise PluginError(
            f"body {type(body).__name__}: drive must be a name such as {DIFFERENTIAL!r} "
            f"(got {shown(drive)})"
        )
    return drive

