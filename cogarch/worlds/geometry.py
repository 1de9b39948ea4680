"""Plane geometry of boxes, rays and segments, vectorised with numpy.

A :class:`Box` is a rectangle of size ``(w, h)`` centred on ``(x, y)`` and turned
``angle`` degrees counter-clockwise. Every test works on arrays: many rays against
many boxes at once, many segments against many convex polygons at once. Distances
along a ray are in world units from its origin; a ray that hits nothing reads
``inf``. Rays meet boxes and walls as segments: their sides.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

__all__ = [
    "Box",
    "BoxArrays",
    "box_edges",
    "Polygons",
    "Scene",
    "box_arrays",
    "distance_to_boxes",
    "grown",
    "points_in_boxes",
    "points_in_polygons",
    "ray_boxes",
    "ray_segments",
    "ray_walls",
    "segments_hit_boxes",
    "segments_hit_polygons",
    "square_edges",
]

_OCTAGON_TAN = math.tan(math.pi / 8)
"""Where an octagon's side meets the next, tangent to a corner's quarter circle: tan 22.5 deg."""


class Box(NamedTuple):
    """A rectangle: centre ``(x, y)``, full size ``(w, h)``, turned ``angle`` degrees (ccw)."""

    x: float
    y: float
    w: float
    h: float
    angle: float = 0.0

    def corners(self) -> np.ndarray:
        """The four corners, counter-clockwise, as a (4, 2) array."""
        c, s = math.cos(math.radians(self.angle)), math.sin(math.radians(self.angle))
        hw, hh = self.w / 2.0, self.h / 2.0
        local = np.array([[hw, hh], [-hw, hh], [-hw, -hh], [hw, -hh]])
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + np.array([self.x, self.y])


class BoxArrays(NamedTuple):
    """Boxes as arrays, for the vectorised tests: :func:`box_arrays`."""

    centre: np.ndarray  # (n, 2)
    half: np.ndarray  # (n, 2)
    cos: np.ndarray  # (n,)
    sin: np.ndarray  # (n,)


def box_arrays(boxes: Sequence[Box]) -> BoxArrays:
    """Centres, half sizes and the cosine and sine of each box's angle, as arrays."""
    if not boxes:
        return BoxArrays(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0))
    a = np.array([[b.x, b.y, b.w / 2.0, b.h / 2.0, math.radians(b.angle)] for b in boxes])
    return BoxArrays(a[:, :2], a[:, 2:4], np.cos(a[:, 4]), np.sin(a[:, 4]))


def _local(points: np.ndarray, arrays: BoxArrays) -> np.ndarray:
    """Points (m, 2) in each box's frame: shape (m, n, 2)."""
    d = points[:, None, :] - arrays.centre[None, :, :]
    c, s = arrays.cos[None, :], arrays.sin[None, :]
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def box_edges(boxes: Sequence[Box]) -> tuple[np.ndarray, np.ndarray]:
    """The sides of the boxes as segments: their starts and their vectors, (4n, 2) each."""
    if not boxes:
        return np.zeros((0, 2)), np.zeros((0, 2))
    corners = np.concatenate([b.corners() for b in boxes]).reshape(-1, 4, 2)
    return corners.reshape(-1, 2), (np.roll(corners, -1, axis=1) - corners).reshape(-1, 2)


def square_edges(half: float) -> tuple[np.ndarray, np.ndarray]:
    """The walls of the square ``[-half, half]^2`` as four segments (starts, vectors)."""
    corners = np.array([[half, half], [-half, half], [-half, -half], [half, -half]])
    return corners, np.roll(corners, -1, axis=0) - corners


def ray_segments(origin: Sequence[float], angles: np.ndarray, starts: np.ndarray,
                 edges: np.ndarray) -> np.ndarray:
    """Distance along each ray from ``origin`` to the nearest segment ``starts + u edges``
    (``0 <= u <= 1``) it meets (``inf``: none). ``angles``: radians counter-clockwise.

    A ray along a segment meets it nowhere; one through an end meets it there.
    """
    a = np.asarray(angles, dtype=float)[:, None]
    dx, dy = np.cos(a), np.sin(a)
    wx, wy = starts[:, 0] - origin[0], starts[:, 1] - origin[1]
    ex, ey = edges[:, 0], edges[:, 1]
    den = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / den
        u = (wx * dy - wy * dx) / den
    met = (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    return np.where(met, t, np.inf).min(axis=1, initial=np.inf)


def ray_boxes(origin: Sequence[float], angles: np.ndarray, boxes: Sequence[Box]) -> np.ndarray:
    """Distance along each ray from ``origin`` to the nearest side of a box it meets (``inf``:
    none; from inside a box, the side it leaves by)."""
    return ray_segments(origin, angles, *box_edges(boxes))


def ray_walls(origin: Sequence[float], angles: np.ndarray, half: float) -> np.ndarray:
    """Distance along each ray from ``origin`` to the walls of the square ``[-half, half]^2``."""
    return ray_segments(origin, angles, *square_edges(half))


def points_in_boxes(points: np.ndarray, boxes: Sequence[Box] | BoxArrays) -> np.ndarray:
    """Whether each point lies inside or on each box: (m, n) booleans."""
    arrays = boxes if isinstance(boxes, BoxArrays) else box_arrays(boxes)
    points = np.atleast_2d(np.asarray(points, dtype=float))
    if not len(arrays.centre):
        return np.zeros((len(points), 0), dtype=bool)
    return np.asarray((np.abs(_local(points, arrays)) <= arrays.half[None]).all(axis=-1))


def distance_to_boxes(points: np.ndarray, boxes: Sequence[Box] | BoxArrays
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each point to each box (0 inside) and the nearest point of each box.

    Returns ``(m, n)`` distances and ``(m, n, 2)`` nearest points in world coordinates.
    """
    arrays = boxes if isinstance(boxes, BoxArrays) else box_arrays(boxes)
    points = np.atleast_2d(np.asarray(points, dtype=float))
    local = _local(points, arrays)
    near = np.clip(local, -arrays.half[None], arrays.half[None])
    dist = np.hypot(*(local - near).transpose(2, 0, 1))
    c, s = arrays.cos[None, :], arrays.sin[None, :]
    world = np.stack([c * near[..., 0] - s * near[..., 1], s * near[..., 0] + c * near[..., 1]],
                     axis=-1) + arrays.centre[None]
    return dist, world


class Polygons(NamedTuple):
    """Convex polygons as half-planes: ``p`` is inside polygon ``i`` when
    ``normals[i] @ p < offsets[i]`` for every side; ``vertices`` in counter-clockwise order."""

    normals: np.ndarray  # (n, k, 2), unit outward normals
    offsets: np.ndarray  # (n, k)
    vertices: np.ndarray  # (n, k, 2)


def grown(boxes: Sequence[Box], r: float) -> Polygons:
    """Octagons holding each box grown by ``r`` (the box swept by a disc of radius ``r``).

    Each octagon's sides touch the grown box: four parallel to the box's sides at ``r``,
    four tangent to its rounded corners. With ``r = 0`` they are the boxes themselves.
    """
    n = len(boxes)
    normals = np.zeros((n, 8, 2))
    offsets = np.zeros((n, 8))
    vertices = np.zeros((n, 8, 2))
    k = math.sqrt(0.5)
    local_normals = np.array(
        [[1, 0], [k, k], [0, 1], [-k, k], [-1, 0], [-k, -k], [0, -1], [k, -k]], dtype=float
    )
    t = _OCTAGON_TAN * r
    for i, b in enumerate(boxes):
        hw, hh = b.w / 2.0, b.h / 2.0
        local_off = np.array([hw, k * (hw + hh), hh, k * (hw + hh)] * 2) + r
        local_vertices = np.array([
            [hw + r, hh + t], [hw + t, hh + r], [-hw - t, hh + r], [-hw - r, hh + t],
            [-hw - r, -hh - t], [-hw - t, -hh - r], [hw + t, -hh - r], [hw + r, -hh - t],
        ])
        c, s = math.cos(math.radians(b.angle)), math.sin(math.radians(b.angle))
        rot = np.array([[c, -s], [s, c]])
        centre = np.array([b.x, b.y])
        normals[i] = local_normals @ rot.T
        offsets[i] = local_off + normals[i] @ centre
        vertices[i] = local_vertices @ rot.T + centre
    return Polygons(normals, offsets, vertices)


def points_in_polygons(points: np.ndarray, polygons: Polygons, eps: float = 0.0) -> np.ndarray:
    """Whether each point lies strictly inside each polygon shrunk by ``eps``: (m, n)."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    side = np.einsum("nkd,md->mnk", polygons.normals, points)
    return np.asarray((side < polygons.offsets[None] - eps).all(axis=-1))


def segments_hit_polygons(a: np.ndarray, b: np.ndarray, polygons: Polygons, eps: float = 0.0
                          ) -> np.ndarray:
    """Whether each segment ``a[j] -> b[j]`` passes through the inside of any polygon.

    The polygons are shrunk by ``eps`` first, so a segment along a side or through a
    vertex does not count (Cyrus-Beck clipping). Returns (m,) booleans.
    """
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    if not len(polygons.normals) or not len(a):
        return np.zeros(len(a), dtype=bool)
    num = polygons.offsets[None] - eps - np.einsum("nkd,md->mnk", polygons.normals, a)
    den = np.einsum("nkd,md->mnk", polygons.normals, b - a)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = num / den
    lo = np.where(den < 0, t, -np.inf).max(axis=2)
    hi = np.where(den > 0, t, np.inf).min(axis=2)
    blocked = ((den == 0) & (num <= 0)).any(axis=2)  # parallel to a side, outside it
    lo, hi = np.maximum(lo, 0.0), np.minimum(hi, 1.0)
    return np.asarray(((lo < hi) & ~blocked).any(axis=1))


def segments_hit_boxes(a: np.ndarray, b: np.ndarray, boxes: Sequence[Box], eps: float = 0.0
                       ) -> np.ndarray:
    """Whether each segment ``a[j] -> b[j]`` passes through the inside of any box."""
    return segments_hit_polygons(a, b, grown(boxes, 0.0), eps)


@dataclass(frozen=True)
class Scene:
    """What rays and bumpers meet in a world: its boxes and, if bounded, walls at +-``half``."""

    boxes: tuple[Box, ...]
    half: float | None
    _segments: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)
    _rows: tuple[tuple[float, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        starts, edges = box_edges(self.boxes)
        if self.half is not None:
            walls = square_edges(self.half)
            starts, edges = np.concatenate([starts, walls[0]]), np.concatenate([edges, walls[1]])
        object.__setattr__(self, "_segments", (starts, edges))
        rows = tuple((b.x, b.y, b.w / 2, b.h / 2, math.cos(math.radians(b.angle)),
                      math.sin(math.radians(b.angle))) for b in self.boxes)
        object.__setattr__(self, "_rows", rows)

    def ray(self, origin: Sequence[float], angles: np.ndarray) -> np.ndarray:
        """Distance along each ray (``angles``, radians) from ``origin`` to the nearest box or
        wall (``inf``: none)."""
        return ray_segments(origin, angles, *self._segments)

    def nearest(self, x: float, y: float) -> list[tuple[float, float, float]]:
        """``(distance, px, py)`` from ``(x, y)`` to each box (0 inside) and wall: the nearest
        point of each, boxes first, then the walls east, north, west, south."""
        out = []
        for cx, cy, hw, hh, c, s in self._rows:  # one point: plain floats beat arrays
            dx, dy = x - cx, y - cy
            lx, ly = c * dx + s * dy, c * dy - s * dx
            nx, ny = min(max(lx, -hw), hw), min(max(ly, -hh), hh)
            out.append((math.hypot(lx - nx, ly - ny), cx + c * nx - s * ny, cy + s * nx + c * ny))
        if self.half is not None:
            h = self.half
            out += [(max(h - x, 0.0), h, y), (max(h - y, 0.0), x, h),
                    (max(h + x, 0.0), -h, y), (max(h + y, 0.0), x, -h)]
        return out
