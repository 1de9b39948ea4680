"""Whether a body fits a world: its sensor vector against the world's evaluated points.

The context levels evaluate the sensor vector against each context's points, so the two
must have one length; the levels check it every cycle and the gymnasium env once, with
the same words (``body and world do not fit``).
"""

from __future__ import annotations

from cogarch.worlds.base import World

__all__ = ["misfit", "point_dims"]


def point_dims(world: World) -> dict[str, int]:
    """The length of each context's evaluated points, by context (2 for one without points)."""
    return {name: len(points[0]) if points else 2
            for name, (points, _) in world.contexts().items()}


def misfit(sensed: int, dim: int, context: str | None = None) -> str | None:
    """Why a body sensing ``sensed`` values does not fit points of ``dim``; None when it does.

    ``context`` names the context whose points these are (None: the world's points at large).
    """
    if sensed == dim:
        return None
    points = (f"the points of the world's context {context!r}" if context is not None
              else "the world's evaluated points")
    return f"the body senses {sensed} values and {points} have {dim}: body and world do not fit"
