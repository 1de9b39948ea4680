"""The thesis arena with looks, walled by boxes, every coordinate moved by (dx, dy)."""

from __future__ import annotations

__all__ = ["TARGETS", "WALLS", "moved_world"]

WALLS = [(0.0, 10.25, 21.0, 0.5), (0.0, -10.25, 21.0, 0.5), (10.25, 0.0, 0.5, 21.0),
         (-10.25, 0.0, 0.5, 21.0)]
"""Four boxes around the thesis arena: walls that move with the world, as bounded ones do not."""

TARGETS = [(6.0, 6.0, -1.0, "red"), (-6.0, 6.0, 1.0, "blue"), (-6.0, -6.0, 1.0, "blue"),
           (6.0, -6.0, -1.0, "red"), (0.0, 8.0, 1.0, "blue")]


def moved_world(dx: float, dy: float) -> list[str]:
    """``--set`` overrides for the walled arena moved by ``(dx, dy)``."""
    targets = ", ".join(f'{{at = [{x + dx}, {y + dy}], value = {v}, look = "{look}"}}'
                        for x, y, v, look in TARGETS)
    walls = ", ".join(f"{{at = [{x + dx}, {y + dy}], size = [{w}, {h}]}}" for x, y, w, h in WALLS)
    return [f"world.home=[{dx}, {dy}]", "world.bounded=false", f"world.targets=[{targets}]",
            f"world.obstacles=[{walls}]"]
