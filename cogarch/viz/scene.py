"""What the viewer and the replay draw: the arena, its obstacles, the robot and its senses,
the evaluation field, the maps.

Any level is drawn from the agent's snapshot (see :mod:`cogarch.viz.frame`): a map in
space ``world`` as pins at its vectors, one in space ``body`` as pins on a ring around
the robot turned by its heading (the firing node's pin large), and each level whose
maps are in space ``motor`` or ``abstract`` in an inset panel of its own, stacked at
the right, showing the level's running map with its firing node highlighted.

A :class:`Scene` sends the static geometry once (``build``), creates what a frame
needs and is not built yet (``require``: pins and panels as maps appear or grow,
context labels, evaluation surfaces) and turns a :class:`Frame` into a *state*: a
placement (position, quaternion, scale) or a visibility per scene path. The live
viewer sends the paths whose state changed; the replay turns the same states into
animation tracks. Paths are relative to the scene's root node: the arena's contents
(ground, targets, home, robot, fields, pins, trail) under ``world``, which on the
unbounded plane moves to keep the robot in view; the labels and the insets stay put.

The robot's range rays and beacon bins (:mod:`cogarch.viz.senses`) are drawn in its
frame from the readings the agent was given. While the body's sensor vector does not
start with its position, a map in space ``world`` or ``abstract`` holds readings, not
places: it is drawn as a map of places, each prototype at the mean position where it fired
(:meth:`Scene.track` samples it; the agent never gets it).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.levels.snapshot import AgentView, Detail, FieldView
from cogarch.plugins import registry
from cogarch.viz.drawing import COLORS, ROOT
from cogarch.viz.firing_places import FiringPlaces
from cogarch.viz.frame import Frame, MapFrame, Placement, frame_of, placement_of_matrix
from cogarch.viz.scene_geometry import OBSTACLE_LINK, SceneGeometry
from cogarch.viz.scene_state import SceneState
from cogarch.viz.senses import DrawnSensor, drawn_sensors, position_first
from cogarch.viz.slots import Inset, Slots
from cogarch.worlds.facts import facts_of

if TYPE_CHECKING:
    from cogarch.run.observer_events import Moment, Start

__all__ = ["COLORS", "READINGS", "ROOT", "Scene", "scene_of"]

READINGS = ("world", "abstract")
"""Spaces of the maps drawn where their prototypes fired while the sensor vector does not
start with the position (a learned sensor level's, a learned context level's)."""


class Scene(SceneGeometry, SceneState):
    """The world, the robot, the active context's field and every level's maps, drawn by meshcat.

    ``world`` is read through ``cogarch.worlds.facts`` (its size and walls may be
    absent); ``shapes`` are a DART body's ``visual_shapes()`` (its obstacle links left
    out: the scene draws the world's obstacles itself) and ``transforms`` its
    ``transforms()``, where its links are now; ``sensors`` the body's drawn sensors;
    ``position_first`` whether its sensor vector starts with its position.
    """

    def __init__(self, world: Any, shapes: Mapping[str, Any] | None = None,
                 field_cells: int = 48, *, sensors: Sequence[DrawnSensor] = (),
                 position_first: bool = True,
                 transforms: Callable[[], Mapping[str, Any]] | None = None) -> None:
        self.world = world
        self.transforms = transforms
        facts = facts_of(world)
        self.size = facts.size
        self.bounded = facts.bounded
        self.shapes = {n: s for n, s in (shapes or {}).items() if not n.startswith(OBSTACLE_LINK)}
        self.sensors = tuple(sensors)
        self.position_first = position_first
        self.places = FiringPlaces()
        self.field_cells = field_cells
        self.fields: dict[tuple[str, int], np.ndarray] = {}
        self.half = self.size / 2
        self.panel_side = 0.4 * self.size
        self.panel_reach = self.panel_side / 2 - 0.6
        self.centre = ((1.0 + self.panel_side) / 2, -0.05 * self.size)
        self._evaluations: dict[str, Callable[..., float]] = {}
        self._reset()

    def _reset(self) -> None:
        """Forget what was built (a new ``build`` starts from nothing)."""
        self.content: dict[str, MapFrame] = {}  # each pinned map's latest content
        self.pins: dict[str, Slots] = {}
        self.colors: dict[str, int] = {}
        self.insets: dict[str, Inset] = {}
        self.labels: set[str] = set()
        self.built_fields: set[tuple[str, int]] = set()
        self.view = (0.0, 0.0)
        self._inset_cache: dict[str, tuple[MapFrame, dict[str, Placement], dict[str, bool]]] = {}

    # -- frames -------------------------------------------------------------------
    def frame(self, now: Moment, detail: Detail) -> Frame:
        """What the run shows ``now``, its maps' content as ``detail`` asks of the snapshot.

        A controller without ``snapshot`` (a benchmark's baseline) shows the world and body.
        The frame carries the drawn sensors' readings as the agent was given them, and a
        map of readings with its nodes where they fired (see :meth:`track`).
        """
        x, y, h = now.pose
        links = None
        if self.shapes and self.transforms is not None:
            links = {name: placement_of_matrix(m) for name, m in self.transforms().items()
                     if not name.startswith(OBSTACLE_LINK)}
        snapshot = now.snapshot
        view: AgentView | None = snapshot(detail) if snapshot is not None else None
        frame = frame_of(int(now.cycle), (float(x), float(y), float(h)), links, view,
                         self._field(view))
        senses = tuple(round(float(v), 3) for s in self.sensors
                       for v in now.sensor[s.start:s.stop])
        maps = frame.maps
        if not self.position_first:
            maps = tuple(self.places.placed(dataclasses.replace(m, space="world"))
                         if m.space in READINGS else m for m in maps)
        return dataclasses.replace(frame, maps=maps, senses=senses)

    def track(self, now: Moment) -> None:
        """Note where the firing prototype of each map of readings fires ``now`` (only while the
        sensor vector does not start with the position: otherwise the maps hold places)."""
        snapshot = now.snapshot
        if self.position_first or snapshot is None:
            return
        x, y, _ = now.pose
        view: AgentView = snapshot("none")
        for level in view.levels:
            for m in level.maps:
                if m.space in READINGS and m.firing is not None:
                    self.places.add(m.name, m.firing, float(x), float(y))

    def _field(self, view: AgentView | None) -> tuple[str, int] | None:
        """The key of the active context's field, its grid computed once per version.

        Only a field over planar points is drawn: it lies on the world's ground.
        """
        if view is None or view.context is None:
            return None
        level, shown = next(((lv.name, f) for lv in view.levels for f in lv.fields
                             if f.name == view.context), ("", None))
        if shown is None or any(len(p) != 2 for p in shown.points):
            return None
        key = (shown.name, shown.version)
        if key not in self.fields:
            self.fields[key] = self._field_grid(level, shown)
        return key

    def _field_grid(self, level: str, shown: FieldView) -> np.ndarray:
        """The field's registered evaluation at the grid's vertices."""
        evaluate = self._evaluations.get(shown.evaluation)
        if evaluate is None:
            where = f"level {level!r}, field {shown.name!r}"
            evaluate = registry().load("evaluation", shown.evaluation, where=where)
            self._evaluations[shown.evaluation] = evaluate
        xs = np.linspace(-self.half, self.half, self.field_cells + 1)
        return np.array([[evaluate((float(x), float(y)), shown.points, shown.values) for x in xs]
                         for y in xs])


def scene_of(start: Start, field_cells: int) -> Scene:
    """The scene of the world and body a run starts with: its DART links, its drawn sensors."""
    body = start.body
    shapes_of = getattr(body, "visual_shapes", None)
    return Scene(start.world, shapes_of() if shapes_of is not None else None, field_cells,
                 sensors=drawn_sensors(body), position_first=position_first(body),
                 transforms=getattr(body, "transforms", None))
