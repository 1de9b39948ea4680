"""What viewers and the agent-file checks read of any world, with defaults for optional parts.

``size`` (the side of the square that is drawn) and ``bounded`` (walls at the square's
edges) are optional world attributes; a world without ``size`` is drawn over the square
that holds its home and targets with a margin of four radii.
"""

from __future__ import annotations

from typing import Any

from cogarch.worlds.base import World

__all__ = ["bounded", "size_of"]


def size_of(world: World) -> float:
    """The side of the square, centred on the origin, that the world is drawn in."""
    size = getattr(world, "size", None)
    if isinstance(size, (int, float)) and not isinstance(size, bool) and size > 0:
        return float(size)
    reach = max([abs(c) for c in world.home] + [max(abs(t.x), abs(t.y)) for t in world.targets])
    return 2.0 * (reach + 4.0 * float(world.radius))


def bounded(world: World | Any) -> bool:
    """Whether the world is walled in at the edges of its square (default: the open plane)."""
    return bool(getattr(world, "bounded", False))
