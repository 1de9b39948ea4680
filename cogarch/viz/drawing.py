"""The scene's drawing kit: colours, placements, transforms, materials and path names."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import meshcat.geometry as g
import numpy as np

from cogarch.viz.frame import Placement
from cogarch.viz.frame import rounded as _r

__all__ = ["COLORS", "ROOT", "Z_UP", "edge", "lambert", "place", "rgb255", "rgb_hex", "safe",
           "tf"]

COLORS = {
    "good": 0x1FB040,
    "bad": 0xD42A2A,
    "neutral": 0x9A9A9A,
    "home": 0x2060FF,
    "robot": 0x8A2BE2,
    "nose": 0xFFFFFF,
    "trail": 0xB8A8D8,
    "rim": 0x55595F,
    "floor": 0xE2E4E8,
    "plate": 0x2B2F38,
    "node": 0xF0F0F0,
    "firing": 0xFFD400,
    "edge": 0xA8BCD8,
    "text": 0x202020,
    "obstacle": 0x8C7359,
    "ray": 0xE8A33D,
}
"""Colours of the scene (0xRRGGBB); the browser test looks for good, bad and robot."""

ROOT = "cogarch"
"""The scene's root node: every path is relative to it."""


def place(x: float, y: float, z: float, yaw: float = 0.0,
          scale: Sequence[float] = (1.0, 1.0, 1.0)) -> Placement:
    """A placement rotated by ``yaw`` about z; rounding makes unchanged states compare equal."""
    return Placement(
        _r((x, y, z)), _r((0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)), 4), _r(scale)
    )


def rgb_hex(rgb: Sequence[float]) -> int:
    """An RGB colour in [0, 1] as 0xRRGGBB."""
    r, gg, b = (max(0, min(255, round(c * 255))) for c in rgb)
    return (r << 16) | (gg << 8) | b


def lambert(color: int, **kw: Any) -> g.MeshLambertMaterial:
    """A matte material of ``color`` (0xRRGGBB)."""
    return g.MeshLambertMaterial(color=color, **kw)


Z_UP = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
"""Turns meshcat's cylinder axis (local +y) onto +z."""


def tf(x: float = 0.0, y: float = 0.0, z: float = 0.0,
       base: np.ndarray | None = None) -> np.ndarray:
    """``base`` (default: the identity) moved to (x, y, z)."""
    m = np.eye(4) if base is None else base.copy()
    m[:3, 3] = (x, y, z)
    return m


def edge(a: tuple[float, float], b: tuple[float, float], z: float, radius: float) -> Placement:
    """A unit cylinder placed from ``a`` to ``b`` at height ``z``, kept to the right of the
    edge the other way (so ``u -> v`` and ``v -> u`` both show), ``radius`` thick."""
    (x0, y0), (x1, y1) = a, b
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    if length < 1e-6:
        return place(x0, y0, z, scale=(0.0, 0.0, 0.0))
    nx, ny = dy / length * 0.07, -dx / length * 0.07
    r = round(radius, 3)
    return place((x0 + x1) / 2 + nx, (y0 + y1) / 2 + ny, z, math.atan2(dy, dx) - math.pi / 2,
                 scale=(r, length, r))


def rgb255(color: int) -> tuple[int, int, int]:
    """0xRRGGBB as three bytes."""
    return (color >> 16, (color >> 8) & 255, color & 255)


def safe(name: str) -> str:
    """A scene path element for a name (no slashes)."""
    return name.replace("/", "_")
