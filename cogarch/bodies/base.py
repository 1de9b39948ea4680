"""The Body protocol every body implements (kinematic, DART, plugins)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol, runtime_checkable

__all__ = ["Pose", "Body", "CYCLE_SECONDS"]

CYCLE_SECONDS = 0.05
"""Simulated time of one control cycle (Simbad's control step in the thesis)."""


class Pose(NamedTuple):
    """Planar pose: position and heading (radians, counter-clockwise from +x)."""

    x: float
    y: float
    heading: float


@runtime_checkable
class Body(Protocol):
    """A differential-drive body: ``apply`` one cycle of wheel commands, then ``sense``."""

    max_step: float
    """Largest distance (world units) the body can travel in one cycle."""

    def reset(self, seed: int, pose: Pose) -> None:
        """Put the body at ``pose``, at rest; ``seed`` fixes any randomness of the body."""
        ...

    def apply(self, motor: Sequence[float]) -> None:
        """Run one control cycle with wheel commands ``motor`` in [-1, 1]^2."""
        ...

    def sense(self) -> tuple[float, ...]:
        """The sensor vector: the planar position ``(x, y)``."""
        ...

    @property
    def pose(self) -> Pose:
        """The current planar pose."""
        ...


# Optional: ``actuated`` (a property), the motor vector the actuators executed during the
# last cycle, in command units; motor levels with ``toward = "actuated"`` optimise towards it.
