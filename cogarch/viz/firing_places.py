"""Where each prototype fired: the mean robot position over the looks at which it fired.

The viewer's alone, never the agent's: a map of an egocentric level (space ``world``
while the body's sensor vector does not start with the position) holds readings, not
places, so the scene draws each of its prototypes at the mean position where it fired.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.levels.snapshot import MapView
from cogarch.viz.frame import MapFrame

__all__ = ["FiringPlaces"]


class FiringPlaces:
    """The sum of the robot's positions and their count, by map and node, at each look."""

    def __init__(self) -> None:
        self.sums: dict[str, dict[int, list[float]]] = {}

    def add(self, name: str, node: int, x: float, y: float) -> None:
        """Node ``node`` of map ``name`` fires with the robot at ``(x, y)``."""
        s = self.sums.setdefault(name, {}).setdefault(node, [0.0, 0.0, 0.0])
        s[0] += x
        s[1] += y
        s[2] += 1.0

    def mean(self, name: str, node: int) -> tuple[float, float] | None:
        """The mean position where the node fired (None if it was never seen firing)."""
        s = self.sums.get(name, {}).get(node)
        if s is None:
            return None
        return (round(s[0] / s[2], 3), round(s[1] / s[2], 3))

    def placed(self, content: MapFrame) -> MapFrame:
        """``content`` with each node at its mean firing position; nodes never seen firing,
        and their edges, left out."""
        at = {n: self.mean(content.name, n) for n, _, _ in content.nodes}
        nodes = tuple((n, *xy) for n, xy in at.items() if xy is not None)
        kept = {n for n, _, _ in nodes}
        edges = tuple(e for e in content.edges if e[0] in kept and e[1] in kept)
        return dataclasses.replace(content, nodes=nodes, edges=edges)

    def placed_view(self, view: MapView) -> MapView:
        """A map view with each node's vector its mean firing position (the same left out)."""
        nodes = tuple((n, xy) for n, _ in view.nodes or ()
                      if (xy := self.mean(view.name, n)) is not None)
        kept = {n for n, _ in nodes}
        edges = tuple(e for e in view.edges or () if e[0] in kept and e[1] in kept)
        firing = view.firing if view.firing in kept else None
        return dataclasses.replace(view, nodes=nodes, edges=edges, firing=firing)

    def state(self) -> dict[str, Any]:
        """For a checkpoint: by map, rows of (node, sum of x, sum of y, count)."""
        return {name: np.array([[n, *s] for n, s in nodes.items()], dtype=float).reshape(-1, 4)
                for name, nodes in self.sums.items()}

    def restore(self, f: Fields) -> None:
        """Take :meth:`state` back, checked."""
        sums: dict[str, dict[int, list[float]]] = {}
        for name in f.data:
            rows = f.array(name, (-1, 4))
            if not np.array_equal(rows[:, 0], rows[:, 0].round()) or (rows[:, 3] < 1).any():
                raise CheckpointError(f"checkpoint {f.where}.{name}: node ids must be integers "
                                      "and counts at least 1")
            sums[name] = {int(r[0]): [float(r[1]), float(r[2]), float(r[3])] for r in rows}
        self.sums = sums
