"""What the rays have shown of the world, on a grid in the frame the robot's odometry keeps.

The robot knows where it is only by adding up how far its wheels went (path integration,
from where the run started); each ray marks the cell where it met something as blocked,
and two neighbouring rays that met something at most ``join`` apart are taken to have
met one surface, blocked between them. A blocked cell is forgotten ``memory`` looks after
a ray last met it (the odometry drifts, and so does the map); a ray that crosses it does
not clear it, for a ray grazing a wall crosses the cells its face lies in. A cell within
``clearance`` of a blocked one is closed to the robot's centre. The ways round are
measured on that grid: the length of the shortest 8-connected way from the robot's cell
(``distances``), and where the way to a cell first turns (``first_turn``), the farthest
cell along it seen straight from the robot. Cells never seen are taken to be free: the
robot tries the straight way until it has seen what is in it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from cogarch.core.errors import CheckpointError
from cogarch.sensors.seen import Ray

__all__ = ["FreeSpace"]

_NEVER = -(2 ** 62)
"""The look at which a ray met something in a cell where none ever did."""

_STEPS = [(di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1)
          if di or dj]
"""The eight neighbours of a cell and the length of a step to each, in cells."""


class FreeSpace:
    """A grid of ``cell``-wide cells covering ``extent`` world units either side of the start."""

    def __init__(self, cell: float, clearance: float, extent: float, join: float = 0.0,
                 memory: int = 0) -> None:
        self.cell = cell
        self.clearance = clearance
        self.join = join
        self.memory = memory
        self.extent = extent
        self.size = math.ceil(2.0 * extent / cell)
        self.met = np.full((self.size, self.size), _NEVER, dtype=np.int64)
        """The look (counted from 0) at which a ray last met something in each cell."""
        self.looks = 0
        self.at = np.zeros(2)
        """Where the robot is, by its odometry (world units from where it started)."""
        r = math.ceil(clearance / cell - 1e-9)
        self.disc: list[tuple[int, int]] = [
            (di, dj) for di in range(-r, r + 1) for dj in range(-r, r + 1)
            if math.hypot(di, dj) * cell <= clearance + 1e-9]
        """The cells within ``clearance`` of a cell, as offsets."""

    def cell_of(self, point: Sequence[float] | np.ndarray) -> tuple[int, int]:
        """The grid cell of a point (odometry frame); may lie off the grid."""
        return (math.floor((point[0] + self.extent) / self.cell),
                math.floor((point[1] + self.extent) / self.cell))

    def centre(self, cell: tuple[int, int]) -> np.ndarray:
        """The middle of a cell, in the odometry frame."""
        return (np.asarray(cell, dtype=float) + 0.5) * self.cell - self.extent

    def on_grid(self, cell: tuple[int, int]) -> bool:
        return 0 <= cell[0] < self.size and 0 <= cell[1] < self.size

    def move(self, dx: float, dy: float) -> None:
        """The robot went ``(dx, dy)``."""
        self.at = self.at + np.array((dx, dy))

    @property
    def blocked(self) -> np.ndarray:
        """The cells where a ray met something within the last ``memory`` looks (0: ever)."""
        if not self.memory:
            return self.met > _NEVER
        return self.met >= self.looks - self.memory

    def look(self, rays: Sequence[Ray]) -> None:
        """Mark where the rays met something as blocked, and between neighbouring rays that
        met one surface."""
        self.looks += 1
        if not rays:
            return
        step = self.cell / 2.0
        ends = np.array([(r.dx, r.dy) for r in rays])
        hit = np.array([r.hit for r in rays])
        self._set(self.at[0] + ends[hit, 0], self.at[1] + ends[hit, 1])
        nxt = np.roll(ends, -1, axis=0)
        gaps = np.hypot(*(nxt - ends).T)
        joined = np.flatnonzero(hit & np.roll(hit, -1) & (gaps > 0.0) & (gaps <= self.join))
        if len(joined):  # neighbours that met one surface: points every half cell between
            ts = np.arange(0.0, 1.0, step / self.join) if self.join > step else np.zeros(1)
            seg = ends[joined, None, :] + ts[None, :, None] * (nxt - ends)[joined, None, :]
            self._set(self.at[0] + seg[..., 0].ravel(), self.at[1] + seg[..., 1].ravel())

    def _set(self, xs: np.ndarray, ys: np.ndarray) -> None:
        i = np.floor((xs + self.extent) / self.cell).astype(int)
        j = np.floor((ys + self.extent) / self.cell).astype(int)
        keep = (i >= 0) & (i < self.size) & (j >= 0) & (j < self.size)
        self.met[i[keep], j[keep]] = self.looks

    def closed(self, lo: tuple[int, int], hi: tuple[int, int], me: tuple[int, int]
               ) -> np.ndarray:
        """The cells from ``lo`` to ``hi`` (inclusive) closed to the robot's centre: within
        ``clearance`` of a blocked cell; within it of the robot's cell ``me``, only the
        blocked cells but its own (it can always leave where it is, but not through a
        wall)."""
        pad = max(max(abs(a), abs(b)) for a, b in self.disc)
        window = self.blocked[max(0, lo[0] - pad):hi[0] + 1 + pad,
                              max(0, lo[1] - pad):hi[1] + 1 + pad]  # the cells round it too
        ox, oy = lo[0] - max(0, lo[0] - pad), lo[1] - max(0, lo[1] - pad)
        shape = (hi[0] - lo[0] + 1, hi[1] - lo[1] + 1)
        out = np.zeros(shape, dtype=bool)
        for di, dj in self.disc:
            part = window[ox + di:ox + di + shape[0], oy + dj:oy + dj + shape[1]]
            out[:part.shape[0], :part.shape[1]] |= part
        for di, dj in self.disc:
            i, j = me[0] + di - lo[0], me[1] + dj - lo[1]
            if 0 <= i < shape[0] and 0 <= j < shape[1]:
                out[i, j] = window[ox + i, oy + j] and (di or dj)  # what it touches stays
        return out

    def distances(self, closed: np.ndarray, start: tuple[int, int]) -> np.ndarray:
        """Length (world units) of the shortest 8-connected way through open cells from
        ``start`` (window coordinates) to each cell of the window (``inf``: none)."""
        d: np.ndarray = np.full(closed.shape, np.inf)
        d[start] = 0.0
        for _ in range(closed.size):
            new = d.copy()
            for di, dj, length in _STEPS:
                src = d[max(0, -di):d.shape[0] - max(0, di), max(0, -dj):d.shape[1] - max(0, dj)]
                dst = new[max(0, di):, max(0, dj):][:src.shape[0], :src.shape[1]]
                np.minimum(dst, src + length * self.cell, out=dst)
            new[closed] = np.inf
            new[start] = 0.0
            if np.array_equal(new, d):
                break
            d = new
        return d

    def first_turn(self, d: np.ndarray, closed: np.ndarray, start: tuple[int, int],
                   goal: tuple[int, int]) -> tuple[int, int]:
        """The farthest cell along the shortest way from ``start`` to ``goal`` (window
        coordinates; ``d`` from :meth:`distances`) up to which the robot sees straight."""
        way = [goal]
        n, m = d.shape
        while way[-1] != start and len(way) <= d.size:
            i, j = way[-1]
            best, nxt = d[i, j], None
            for di, dj, _ in _STEPS:
                a, b = i + di, j + dj
                if 0 <= a < n and 0 <= b < m and d[a, b] < best:
                    best, nxt = d[a, b], (a, b)
            if nxt is None:
                break
            way.append(nxt)
        way.reverse()  # from the robot on: the last cell before the first one hidden
        seen = way[0]
        for c in way[1:]:
            if not self.clear(closed, start, c):
                break
            seen = c
        return seen

    def clear(self, closed: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
        """Whether the straight line between the middles of cells ``a`` and ``b`` (window
        coordinates) crosses only open cells."""
        n = 2 * max(abs(b[0] - a[0]), abs(b[1] - a[1])) + 1
        t = np.arange(n + 1) / n
        i = (a[0] + 0.5 + t * (b[0] - a[0])).astype(int)
        j = (a[1] + 0.5 + t * (b[1] - a[1])).astype(int)
        return not bool(closed[i, j].any())

    def state(self) -> dict[str, object]:
        """Where the robot is by its odometry, the looks so far, and where rays met
        something: the cells' flat indices (row-major) and the look of each."""
        cells = np.flatnonzero(self.met > _NEVER)
        return {"at": self.at.tolist(), "looks": self.looks, "cells": cells.tolist(),
                "met": self.met.flat[cells].tolist()}

    def restore(self, at: Sequence[float], looks: int, cells: Sequence[int],
                met: Sequence[int], where: str) -> None:
        """Take :meth:`state`'s fields."""
        flat = np.asarray(cells, dtype=np.int64)
        if len(flat) != len(met):
            raise CheckpointError(f"checkpoint {where}.met: {len(met)} looks for "
                                  f"{len(flat)} cells")
        if len(flat) and (flat.min() < 0 or flat.max() >= self.size ** 2):
            raise CheckpointError(f"checkpoint {where}.cells: a cell lies off the "
                                  f"{self.size} x {self.size} grid")
        if any(not 0 <= t <= looks for t in met):
            raise CheckpointError(f"checkpoint {where}.met: a look after the last ({looks})")
        self.at = np.asarray(at, dtype=float)
        self.looks = int(looks)
        self.met = np.full((self.size, self.size), _NEVER, dtype=np.int64)
        self.met.flat[flat] = np.asarray(met, dtype=np.int64)
