"""What the scene shows at one moment, taken from the agent's snapshot and the body only.

A :class:`Frame` holds the pose (and a DART body's link placements), the active context
and its evaluation field's version, the firing node of each map that shows one, the
running map of each level, the content of the maps the snapshot carried (see
``cogarch.levels.snapshot.Detail``) and the readings of the sensors the scene draws.
Frames are plain data: the replay keeps them and writes them into checkpoints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import meshcat
import numpy as np

from cogarch.levels.snapshot import AgentView, MapView

__all__ = [
    "PINNED", "Frame", "MapFrame", "Placement", "frame_of", "placement_matrix",
    "placement_of_matrix",
]

PINNED = ("world", "body")
"""Spaces whose maps are drawn as pins in the arena; the others get an inset panel."""


class Placement(NamedTuple):
    """Where a scene node is: position, quaternion (x, y, z, w) and scale, rounded."""

    position: tuple[float, ...]  # x, y, z
    quaternion: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w
    scale: tuple[float, ...] = (1.0, 1.0, 1.0)


def rounded(values: Sequence[float] | np.ndarray, digits: int = 3) -> tuple[float, ...]:
    """``values`` rounded, so that unchanged states compare equal."""
    return tuple(round(float(v), digits) for v in values)


def placement_matrix(p: Placement) -> np.ndarray:
    """The 4x4 transform of a placement (translation @ rotation @ scale)."""
    x, y, z, w = p.quaternion
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    m = np.eye(4)
    m[:3, :3] = rot * np.asarray(p.scale)
    m[:3, 3] = p.position
    return m


def placement_of_matrix(m: np.ndarray) -> Placement:
    """The placement of a rigid 4x4 transform (a DART link's world pose)."""
    q = meshcat.transformations.quaternion_from_matrix(m)  # (w, x, y, z)
    return Placement(rounded(m[:3, 3]), rounded((q[1], q[2], q[3], q[0]), 4))


@dataclass(frozen=True)
class MapFrame:
    """One map's content at one moment: nodes at their first two components, edges."""

    level: str
    name: str
    space: str
    nodes: tuple[tuple[int, float, float], ...]
    edges: tuple[tuple[int, int, float], ...]

    @property
    def size(self) -> int:
        """Nodes and edges held."""
        return len(self.nodes) + len(self.edges)


@dataclass(frozen=True)
class Frame:
    """What the scene shows at one moment of a run.

    ``firing`` maps a map's name to its firing node (pinned maps and each level's
    running map), ``active`` a level's name to its running map, as (key, value) pairs.
    ``senses`` holds the readings of the drawn sensors (range rays, beacon bins), one
    sensor after the other, as the agent was given them.
    """

    cycle: int
    pose: tuple[float, float, float]
    links: dict[str, Placement] | None = None
    context: str | None = None
    field: tuple[str, int] | None = None
    firing: tuple[tuple[str, int], ...] = ()
    active: tuple[tuple[str, str], ...] = ()
    maps: tuple[MapFrame, ...] = ()
    senses: tuple[float, ...] = ()


def map_frame(level: str, view: MapView) -> MapFrame:
    """The content of a map view that carries it (its first two components; one-dimensional
    maps at y = 0)."""
    assert view.nodes is not None and view.edges is not None
    nodes = tuple((i, v[0], v[1] if len(v) > 1 else 0.0) for i, v in view.nodes)
    return MapFrame(level, view.name, view.space, nodes, view.edges)


def frame_of(cycle: int, pose: tuple[float, float, float], links: dict[str, Placement] | None,
             view: AgentView | None, field: tuple[str, int] | None = None) -> Frame:
    """The frame of a snapshot (None: a controller without one shows the arena and body)."""
    if view is None:
        return Frame(cycle, pose, links)
    firing: list[tuple[str, int]] = []
    active: list[tuple[str, str]] = []
    maps: list[MapFrame] = []
    for level in view.levels:
        if level.active is not None:
            active.append((level.name, level.active))
        for m in level.maps:
            if m.firing is not None and (m.name == level.active or m.space in PINNED):
                firing.append((m.name, m.firing))
            if m.nodes is not None:
                maps.append(map_frame(level.name, m))
    return Frame(cycle, pose, links, view.context, field, tuple(firing), tuple(active),
                 tuple(maps))
