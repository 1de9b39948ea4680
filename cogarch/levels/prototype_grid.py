"""The learned sensor level's index: a grid over a map's prototypes for exact 1-NN, per context."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

from cogarch.model.maps import PrototypeMap
from cogarch.rules.base import Generalisation

__all__ = ["ContextCells", "PrototypeGrid"]


_BRUTE = 32
"""Up to this many prototypes the index compares them all; beyond, it searches its grid."""

_MARGIN = 0.5
"""Cells beyond the nearest distance within which a search keeps every prototype."""


class PrototypeGrid:
    """A uniform grid over the position part of the prototypes: exact 1-NN in near-flat time.

    Its cells are the level's ``reach`` wide: about the spacing of the prototypes.
    Prototypes never move in this level, so the grid changes only when one is added or
    removed. A prototype beyond the ring of cells ``r`` around the input's cell is at least
    ``r * cell`` away, so a search stops at the first ring that bounds what it must see.
    """

    def __init__(self, cell: float) -> None:
        self.cell = cell
        self.cells: dict[tuple[int, int], dict[int, tuple[float, ...]]] = {}
        self.points: dict[int, tuple[float, ...]] = {}  # every node's vector
        self.keys: dict[int, tuple[int, int]] = {}  # each node's cell
        self.extent = 0  # the largest |cell index| in use: no ring beyond it holds anything
        self._ref: tuple[tuple[float, ...], float, list[tuple[int, tuple[float, ...]]]] | None = (
            None)  # the last search: its input, its radius and the prototypes within it

    def _key(self, x: Sequence[float]) -> tuple[int, int]:
        return math.floor(x[0] / self.cell), math.floor(x[1] / self.cell)

    def add(self, node: int, x: Sequence[float]) -> None:
        key = self._key(x)
        self.cells.setdefault(key, {})[node] = self.points[node] = tuple(x)
        self.keys[node] = key
        self._ref = None
        self.extent = max(self.extent, abs(key[0]), abs(key[1]))

    def remove(self, node: int) -> None:
        key = self.keys.pop(node)
        del self.points[node]
        self._ref = None
        cell = self.cells[key]
        del cell[node]
        if not cell:
            del self.cells[key]

    def nearest(self, x: Sequence[float]) -> int:
        """The node nearest to ``x`` over every dimension (the grid must hold one).

        The last search kept every prototype within ``rho`` of its input ``q``. While the
        nearest of those to ``x`` is within ``rho - |x - q|``, no other prototype can be
        nearer (triangle inequality); the input moves a little each cycle, so most cycles
        compare a handful of prototypes.
        """
        ref = self._ref
        if ref is not None:
            q, rho, near = ref
            slack = rho - math.dist(q, x)
            if slack > 0.0:
                best, best_d = -1, math.inf
                for node, v in near:
                    d = math.dist(v, x)
                    if d < best_d:
                        best, best_d = node, d
                if best_d <= slack:
                    return best
        best, near, rho = self._search(x)
        self._ref = (tuple(x), rho, near)
        return best

    def _search(self, x: Sequence[float]) -> tuple[int, list[tuple[int, tuple[float, ...]]], float]:
        """The nearest node, every node within ``rho`` of ``x``, and ``rho``: the nearest
        distance plus ``_MARGIN`` cells."""
        brute = len(self.points) <= _BRUTE
        ix, iy = self._key(x)
        last = self.extent + max(abs(ix), abs(iy))
        cells, cell = self.cells, self.cell
        seen: list[tuple[int, tuple[float, ...], float]] = []
        best, best_d = -1, math.inf
        for r in range(last + 1):
            rows = [self.points.items()] if brute else [
                cells[ix + dx, iy + dy].items() for dx, dy in _ring(r)
                if (ix + dx, iy + dy) in cells]
            for row in rows:
                for node, v in row:
                    d = math.dist(v, x)
                    seen.append((node, v, d))
                    if d < best_d:
                        best, best_d = node, d
            # every node beyond this ring is at least r * cell away
            if brute or best_d + _MARGIN * cell <= r * cell:
                break
        rho = best_d + _MARGIN * cell
        return best, [(node, v) for node, v, d in seen if d <= rho], rho


@functools.cache
def _ring(r: int) -> tuple[tuple[int, int], ...]:
    """The offsets of the cells at Chebyshev distance ``r`` from a cell."""
    if r == 0:
        return ((0, 0),)
    out = [(dx, dy) for dx in range(-r, r + 1) for dy in (-r, r)]
    out += [(dx, dy) for dx in (-r, r) for dy in range(-r + 1, r)]
    return tuple(out)


class ContextCells:
    """One context's sensor map and its grid, generalisation rule, firing prototype, clock."""

    def __init__(self, pmap: PrototypeMap, rule: Generalisation, cell: float) -> None:
        self.map = pmap
        self.rule = rule
        self.grid = PrototypeGrid(cell)
        self.firing = -1
        self.clock = 0

    def add(self, x: list[float], **attrs: Any) -> int:
        node = self.map.add_node(x, **attrs)
        self.grid.add(node, x)
        return node

    def reindex(self) -> None:
        """Rebuild the grid from the map (after a restore)."""
        self.grid = PrototypeGrid(self.grid.cell)
        ids, vectors = self.map.vectors()
        for node, v in zip(ids, vectors.tolist(), strict=True):
            self.grid.add(node, v)
