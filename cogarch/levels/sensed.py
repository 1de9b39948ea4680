"""How long the sensor vector is that a learned level senses, and who says so.

A body with declared sensors says it before the run: the space of its readings
(``senses``, handed to a level class that takes it). A body without any senses what its
own ``sense()`` returns, which only the run shows; a learned level then takes the length
of the world's evaluated points, as the context levels compare the two.
"""

from __future__ import annotations

from dataclasses import dataclass

from cogarch.sensors.base import Space
from cogarch.worlds.base import World

__all__ = ["SensedWidth"]


@dataclass(frozen=True)
class SensedWidth:
    """The length of the percept's sensor vector a level expects, and where it is from."""

    width: int
    source: str

    @classmethod
    def of(cls, world: World, senses: Space | None) -> SensedWidth:
        """From the declared sensors' space, else from the world's evaluated points (2 for a
        world without any)."""
        if senses is not None:
            return cls(len(senses), "the body's declared sensors give")
        points = next((p for p, _ in world.contexts().values() if p), [])
        return cls(len(points[0]) if points else 2, "the world's evaluated points have")

    def misfit(self, sensed: int) -> str | None:
        """Why a sensor vector of ``sensed`` values does not fit; None when it does."""
        if sensed == self.width:
            return None
        return f"the body senses {sensed} values and {self.source} {self.width}"
