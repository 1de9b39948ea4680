"""Shortest obstacle-free paths of a round robot among boxes: a visibility graph.

The robot is a disc of radius ``r``: its centre keeps out of every box grown by
``r`` (an octagon holding the box swept by the disc, :func:`~cogarch.worlds.geometry.grown`).
The shortest path between two points then runs along straight segments between
corners of those octagons that see each other; networkx searches the graph. A goal is
a disc (a target or home, reached within the world's ``radius``): the path ends where
it enters it, on the segment towards the disc's centre. In a bounded world the
corners beyond the walls (less than ``r`` from them) are left out.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import NamedTuple

import networkx as nx
import numpy as np

from cogarch.worlds.geometry import Box, grown, points_in_polygons, segments_hit_polygons

__all__ = ["Path", "Planner", "planner_for"]

_CHUNK = 400_000
"""Segment-side pairs tested at once (bounds the arrays' memory to a few megabytes)."""

_GOAL = "goal"


class Path(NamedTuple):
    """A path: its length and its points, from the start to where it enters the goal."""

    length: float
    points: tuple[tuple[float, float], ...]

    @property
    def end(self) -> tuple[float, float]:
        """Where the path enters the goal."""
        return self.points[-1]


class Planner:
    """Shortest paths for a disc of radius ``r`` among ``boxes`` (``half``: walls at +-half).

    The graph of the octagons' corners is built once; each goal's distances are
    searched once and kept, so that many starts towards the same goal stay cheap.
    """

    def __init__(self, boxes: Sequence[Box], r: float, half: float | None = None) -> None:
        self.r = float(r)
        self.polygons = grown(boxes, self.r)
        scale = max([1.0, *(abs(v) for b in boxes for v in (b.x, b.y, b.w, b.h))])
        self.eps = 1e-9 * scale
        corners = self.polygons.vertices.reshape(-1, 2)
        keep = ~points_in_polygons(corners, self.polygons, self.eps).any(axis=1)
        if half is not None:
            keep &= np.abs(corners).max(axis=1) <= half - self.r + self.eps
        self.nodes = corners[keep]
        self.graph = nx.Graph()
        self.graph.add_nodes_from(range(len(self.nodes)))
        i, j = np.triu_indices(len(self.nodes), k=1)
        free = self.free(self.nodes[i], self.nodes[j])
        lengths = np.hypot(*(self.nodes[i] - self.nodes[j]).T)
        self.graph.add_weighted_edges_from(
            (int(a), int(b), float(w)) for a, b, w in zip(i[free], j[free], lengths[free],
                                                            strict=True)
        )
        self._goals: dict[tuple[float, float, float], tuple[dict[int, float],
                                                           dict[int, list[int | str]]]] = {}

    def free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether each segment ``a[k] -> b[k]`` keeps the disc off every box."""
        a, b = np.atleast_2d(a), np.atleast_2d(b)
        out = np.zeros(len(a), dtype=bool)
        step = max(1, _CHUNK // max(1, self.polygons.normals[:, :, 0].size))
        for k in range(0, len(a), step):
            out[k:k + step] = ~segments_hit_polygons(a[k:k + step], b[k:k + step],
                                                     self.polygons, self.eps)
        return out

    def escape(self, point: Sequence[float]) -> tuple[np.ndarray, float]:
        """``point`` moved out of the grown boxes it lies in (a robot touching an obstacle),
        and how far it moved."""
        p = np.asarray(point, dtype=float)[:2].copy()
        start = p.copy()
        for _ in range(4):
            inside = points_in_polygons(p, self.polygons, self.eps)[0]
            if not inside.any():
                break
            i = int(np.flatnonzero(inside)[0])
            normals, offsets = self.polygons.normals[i], self.polygons.offsets[i]
            side = int(np.argmax(normals @ p - offsets))
            p = p + (offsets[side] - normals[side] @ p + self.eps) * normals[side]
        return p, float(np.hypot(*(p - start)))

    def _entry(self, points: np.ndarray, centre: np.ndarray, reach: float
               ) -> tuple[np.ndarray, np.ndarray]:
        """For each point, where the segment to ``centre`` enters the disc, and how far."""
        d = points - centre
        dist = np.hypot(d[:, 0], d[:, 1])
        scale = np.where(dist > reach, reach / np.maximum(dist, 1e-300), 1.0)
        return centre + d * scale[:, None], np.maximum(dist - reach, 0.0)

    def _search(self, centre: tuple[float, float], reach: float
                ) -> tuple[dict[int, float], dict[int, list[int | str]]]:
        """Distances from every corner to the goal disc, and the paths (goal first)."""
        key = (centre[0], centre[1], reach)
        if key not in self._goals:
            c = np.asarray(centre, dtype=float)
            graph = self.graph.copy()
            if len(self.nodes):
                ends, lengths = self._entry(self.nodes, c, reach)
                seen = self.free(self.nodes, ends)
                graph.add_weighted_edges_from(
                    (_GOAL, int(n), float(lengths[n])) for n in np.flatnonzero(seen)
                )
            graph.add_node(_GOAL)
            dist, paths = nx.single_source_dijkstra(graph, _GOAL)
            dist.pop(_GOAL)
            paths.pop(_GOAL)
            self._goals[key] = (dist, paths)
        return self._goals[key]

    def path(self, start: Sequence[float], centre: Sequence[float], reach: float
             ) -> Path | None:
        """The shortest path from ``start`` into the disc of ``reach`` around ``centre``
        (None: the disc cannot be reached)."""
        c = (float(centre[0]), float(centre[1]))
        s, moved = self.escape(start)
        first = (float(start[0]), float(start[1]))
        head = (first, (float(s[0]), float(s[1]))) if moved else (first,)
        end, direct = self._entry(s[None], np.asarray(c), reach)
        if direct[0] == 0.0:
            return Path(moved, head)
        best, via = math.inf, -1
        if self.free(s, end)[0]:
            best = float(direct[0])
        dist, paths = self._search(c, reach)
        if dist:
            ids = np.fromiter(dist, dtype=int, count=len(dist))
            seen = self.free(np.broadcast_to(s, (len(ids), 2)), self.nodes[ids])
            if seen.any():
                total = np.hypot(*(self.nodes[ids] - s).T) + np.fromiter(dist.values(), float)
                total[~seen] = np.inf
                k = int(np.argmin(total))
                if total[k] < best:
                    best, via = float(total[k]), int(ids[k])
        if not math.isfinite(best):
            return None
        if via < 0:
            return Path(moved + best, (*head, (float(end[0, 0]), float(end[0, 1]))))
        corners = [int(n) for n in reversed(paths[via]) if n != _GOAL]
        last = self.nodes[corners[-1]]
        into, _ = self._entry(last[None], np.asarray(c), reach)
        points = [*head, *((float(x), float(y)) for x, y in self.nodes[corners]),
                  (float(into[0, 0]), float(into[0, 1]))]
        return Path(moved + best, tuple(points))

    def waypoint(self, start: Sequence[float], centre: Sequence[float], reach: float
                 ) -> tuple[float, float] | None:
        """The next point to head for on the shortest path into the disc (None: unreachable):
        the first of its points at least ``r / 2`` from ``start``, else its end."""
        found = self.path(start, centre, reach)
        if found is None:
            return None
        for x, y in found.points[1:]:
            if math.hypot(x - start[0], y - start[1]) >= self.r / 2:
                return (x, y)
        return found.end


@functools.lru_cache(maxsize=32)
def planner_for(boxes: tuple[Box, ...], r: float, half: float | None) -> Planner:
    """The planner of a layout, built once (its graph and its goals' searches are kept)."""
    return Planner(boxes, r, half)
