"""Plain-data views of an agent for viewers: its levels, their maps, what fires, the context.

A viewer draws any level from these, a plugin's included, without reading its internals.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from cogarch.model.maps import PrototypeMap

__all__ = [
    "SPACES", "AgentView", "Detail", "FieldView", "LevelView", "MapView", "map_view", "wanted"
]

SPACES = ("world", "body", "motor", "abstract")
"""What a map's vectors mean, so a viewer knows where to draw them:

- ``world``: the first two components are a planar position in the world;
- ``body``: the first two components are a planar direction in the body's frame;
- ``motor``: motor commands (the first two: the wheels);
- ``abstract``: anything else (drawn as a graph, by its first two components).
"""

Detail = Literal["all", "active", "none"]
"""How much map content a snapshot holds: every map's, the running maps' only, or none."""


@dataclass(frozen=True)
class MapView:
    """One prototype map: its nodes' vectors, its edges (``(u, v, reliability)``), what fires.

    ``nodes`` is None when the snapshot left this map's content out (see ``Detail``).
    """

    name: str
    space: str
    dim: int
    firing: int | None
    nodes: tuple[tuple[int, tuple[float, ...]], ...] | None = None
    edges: tuple[tuple[int, int, float], ...] | None = None


@dataclass(frozen=True)
class FieldView:
    """An evaluation over the sensor space: evaluated points, their values, and the
    registered ``evaluation`` component that extrapolates them. ``version`` changes
    whenever the points do."""

    name: str
    points: tuple[tuple[float, ...], ...]
    values: tuple[float, ...]
    evaluation: str
    version: int
    supplied: bool = False
    """Whether the points were given beforehand (by the world) rather than learned."""


@dataclass(frozen=True)
class LevelView:
    """One level of the stack: its maps, the one that ran last cycle, its evaluation fields."""

    name: str
    kind: str
    maps: tuple[MapView, ...] = ()
    active: str | None = None
    context: str | None = None
    fields: tuple[FieldView, ...] = ()
    parts: tuple[tuple[str, str, tuple[int, ...]], ...] = ()
    """Contexts that are parts of a map of a level below: ``(map name, context, its nodes)``."""
    learned: tuple[tuple[str, str, float], ...] = ()
    """What a level learned outside maps and fields: ``(context, name, value)`` (a context's
    value of a look)."""


@dataclass(frozen=True)
class AgentView:
    """The whole stack, top level first, and the active context (None before the first cycle)."""

    levels: tuple[LevelView, ...]
    context: str | None = None

    def level(self, name: str) -> LevelView | None:
        """The level called ``name``, if the stack has one."""
        return next((lv for lv in self.levels if lv.name == name), None)

    def active_maps(self) -> list[tuple[LevelView, MapView]]:
        """Each level's map that ran last cycle, with its level."""
        return [(lv, m) for lv in self.levels for m in lv.maps if m.name == lv.active]


def map_view(pmap: PrototypeMap, space: str, firing: int | None, with_content: bool) -> MapView:
    """The view of a prototype map (its nodes and edges only ``with_content``)."""
    if not with_content:
        return MapView(pmap.name, space, pmap.dim, firing)
    ids, vectors = pmap.vectors()
    nodes = tuple((int(i), tuple(float(x) for x in v)) for i, v in zip(ids, vectors, strict=True))
    edges = tuple((int(u), int(v), float(r)) for u, v, r in pmap.edges())
    return MapView(pmap.name, space, pmap.dim, firing, nodes, edges)


def wanted(detail: Detail, active: bool) -> bool:
    """Whether a map's content goes into a snapshot of ``detail``."""
    return detail == "all" or (detail == "active" and active)
