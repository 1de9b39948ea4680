"""The state of every moving or toggled scene path at a frame: placements and visibilities."""

from __future__ import annotations

import math

from cogarch.viz.drawing import edge, place, safe
from cogarch.viz.frame import Frame, MapFrame, Placement
from cogarch.viz.senses import DrawnSensor
from cogarch.viz.senses_drawing import senses_state
from cogarch.viz.slots import Inset, Slots

__all__ = ["SceneState"]

_RING = 1.2
"""Radius (world units) of the ring on which a body-space map's pins stand around the robot."""

_FOLLOW = 0.35
"""On the unbounded plane the view follows the robot once it is this many arena sizes off centre."""


class SceneState:
    """The per-frame state of a :class:`~cogarch.viz.scene.Scene`'s paths."""

    size: float
    bounded: bool
    panel_reach: float
    sensors: tuple[DrawnSensor, ...]
    view: tuple[float, float]
    labels: set[str]
    content: dict[str, MapFrame]
    pins: dict[str, Slots]
    insets: dict[str, Inset]
    built_fields: set[tuple[str, int]]
    _inset_cache: dict[str, tuple[MapFrame, dict[str, Placement], dict[str, bool]]]

    def state(self, frame: Frame) -> tuple[dict[str, Placement], dict[str, bool]]:
        """Placements and visibilities of every moving or toggled path at ``frame``."""
        places: dict[str, Placement] = {}
        visible: dict[str, bool] = {}
        x, y, h = frame.pose
        if not self.bounded:
            cx, cy = self._follow(x, y)
            places["world"] = place(-cx, -cy, 0.0)
        places["world/robot"] = place(x, y, 0.0, h)
        if self.sensors:
            places.update(senses_state(self.sensors, frame.senses, h))
        if frame.links is not None:
            for name, p in frame.links.items():
                places[f"world/links/{safe(name)}"] = p
        for name in self.labels:
            visible[f"labels/context/{safe(name)}"] = name == frame.context
        firing, active = dict(frame.firing), dict(frame.active)
        for name, slots in self.pins.items():
            self._pin_state(self.content[name], slots, firing.get(name), frame.pose, places,
                            visible)
        for key in sorted(self.built_fields):
            visible[f"world/fields/{safe(key[0])}/{key[1]}"] = key == frame.field
        for level, inset in self.insets.items():
            prefix = f"insets/{safe(level)}"
            running = active.get(level)
            for name in inset.maps:
                visible[f"{prefix}/maps/{safe(name)}"] = name == running
            at = None
            if running is not None and running in inset.built:
                map_places, map_visible = self._inset_state(level, inset, inset.built[running])
                places.update(map_places)
                visible.update(map_visible)
                slot = inset.maps[running].nodes.get(firing.get(running, -1), -1)
                at = map_places.get(f"{prefix}/maps/{safe(running)}/nodes/{slot}")
            if at is not None:
                places[f"{prefix}/firing"] = at
            visible[f"{prefix}/firing"] = at is not None
        return places, visible

    @staticmethod
    def _pin_state(content: MapFrame, slots: Slots, firing: int | None,
                   pose: tuple[float, float, float], places: dict[str, Placement],
                   visible: dict[str, bool]) -> None:
        """A map's pins: at its vectors (world), or on the ring turned by the heading (body)."""
        x, y, h = pose
        cos, sin = math.cos(h), math.sin(h)
        prefix = f"world/pins/{safe(content.name)}"
        for node, vx, vy in content.nodes:
            if content.space == "body":
                vx, vy = x + _RING * (vx * cos - vy * sin), y + _RING * (vx * sin + vy * cos)
            size = 1.0 if node == firing else 0.6
            places[f"{prefix}/{slots.nodes[node]}"] = place(vx, vy, 0.0, scale=(size,) * 3)
        used = set(slots.nodes.values())
        for slot in range(slots.built_nodes):
            visible[f"{prefix}/{slot}"] = slot in used
        if content.space != "world":
            return
        at = {node: (vx, vy) for node, vx, vy in content.nodes}
        for u, v, rel in content.edges:
            path = f"{prefix}/edges/{slots.edges[(u, v)]}"
            places[path] = edge(at[u], at[v], 0.08, 0.03 + 0.12 * rel)
        used = set(slots.edges.values())
        for slot in range(slots.built_edges):
            visible[f"{prefix}/edges/{slot}"] = slot in used

    def _follow(self, x: float, y: float) -> tuple[float, float]:
        """The view's centre after the robot moved to (x, y): moved only as far as keeps it near.

        The centre stays where it is while the robot is within ``_FOLLOW`` arena sizes
        of it on each axis, so the view is still while the robot is near home.
        """
        reach = _FOLLOW * self.size
        cx, cy = self.view
        cx = min(max(cx, x - reach), x + reach)
        cy = min(max(cy, y - reach), y + reach)
        self.view = (round(cx, 2), round(cy, 2))
        return self.view

    def _inset_state(self, level: str, inset: Inset, content: MapFrame
                     ) -> tuple[dict[str, Placement], dict[str, bool]]:
        """A panel's map: nodes at their vectors, edges as thick as reliable (cached per copy)."""
        cached = self._inset_cache.get(content.name)
        if cached is not None and cached[0] is content:
            return cached[1], cached[2]
        places: dict[str, Placement] = {}
        visible: dict[str, bool] = {}
        slots = inset.maps[content.name]
        cx, cy = inset.centre
        reach, span = self.panel_reach, 1.0
        if content.space != "motor":  # abstract vectors may leave [-1, 1]: fit them in
            span = max([1.0] + [max(abs(vx), abs(vy)) for _, vx, vy in content.nodes])
        prefix = f"insets/{safe(level)}/maps/{safe(content.name)}"
        at = {}
        for node, vx, vy in content.nodes:
            px = round(cx + reach * max(-1.1, min(1.1, vx / span)), 2)
            py = round(cy + reach * max(-1.1, min(1.1, vy / span)), 2)
            at[node] = (px, py)
            places[f"{prefix}/nodes/{slots.nodes[node]}"] = place(px, py, 0.2)
        used = set(slots.nodes.values())
        for slot in range(slots.built_nodes):
            visible[f"{prefix}/nodes/{slot}"] = slot in used
        for u, v, rel in content.edges:
            path = f"{prefix}/edges/{slots.edges[(u, v)]}"
            places[path] = edge(at[u], at[v], 0.2, 0.015 + 0.085 * rel)
        used = set(slots.edges.values())
        for slot in range(slots.built_edges):
            visible[f"{prefix}/edges/{slot}"] = slot in used
        self._inset_cache[content.name] = (content, places, visible)
        return places, visible
