"""What the viewer and the replay draw: the arena, the robot, the evaluation field, the maps.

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
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import meshcat
import meshcat.geometry as g
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from cogarch.levels.snapshot import AgentView, Detail, FieldView
from cogarch.plugins import registry
from cogarch.viz.frame import PINNED, Frame, MapFrame, Placement, frame_of, placement_of_matrix
from cogarch.viz.frame import rounded as _r
from cogarch.worlds.facts import facts_of

if TYPE_CHECKING:
    from cogarch.runner import Runner

__all__ = ["COLORS", "ROOT", "Scene"]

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
}
"""Colours of the scene (0xRRGGBB); the browser test looks for good, bad and robot."""

_RING = 1.2
"""Radius (world units) of the ring on which a body-space map's pins stand around the robot."""

_FOLLOW = 0.35
"""On the unbounded plane the view follows the robot once it is this many arena sizes off centre."""

_MAP_COLORS = (0xFF9F1C, 0x17BECF, 0xE377C2, 0x8C564B)
"""Colours of pinned maps and context labels, in the order they first appear."""
_FIELD_LOW = np.array([0.36, 0.45, 0.60])
_FIELD_MID = np.array([0.86, 0.86, 0.84])
_FIELD_HIGH = np.array([0.72, 0.66, 0.38])
ROOT = "cogarch"


def _place(x: float, y: float, z: float, yaw: float = 0.0,
           scale: Sequence[float] = (1.0, 1.0, 1.0)) -> Placement:
    """A placement rotated by ``yaw`` about z; rounding makes unchanged states compare equal."""
    return Placement(
        _r((x, y, z)), _r((0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)), 4), _r(scale)
    )


class Slots:
    """Stable pool slots of one map: a node or edge keeps its slot while it exists."""

    def __init__(self) -> None:
        self.nodes: dict[int, int] = {}
        self.edges: dict[tuple[int, int], int] = {}
        self.built_nodes = 0
        self.built_edges = 0

    @staticmethod
    def assign(table: dict[Any, int], keys: Sequence[Any]) -> int:
        """Keep surviving keys' slots, give new keys the lowest free ones; return the pool size."""
        alive = set(keys)
        for key in [k for k in table if k not in alive]:
            del table[key]
        used = set(table.values())
        free = (i for i in range(len(keys) + len(used) + 1) if i not in used)
        for key in keys:
            if key not in table:
                table[key] = next(free)
        return max(table.values(), default=-1) + 1


def _rgb_hex(rgb: Sequence[float]) -> int:
    r, gg, b = (max(0, min(255, round(c * 255))) for c in rgb)
    return (r << 16) | (gg << 8) | b


def _lambert(color: int, **kw: Any) -> g.MeshLambertMaterial:
    return g.MeshLambertMaterial(color=color, **kw)


_Z_UP = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
"""Turns meshcat's cylinder axis (local +y) onto +z."""


def _tf(x: float = 0.0, y: float = 0.0, z: float = 0.0,
        base: np.ndarray | None = None) -> np.ndarray:
    m = np.eye(4) if base is None else base.copy()
    m[:3, 3] = (x, y, z)
    return m


@dataclass
class _Inset:
    """One level's panel: its centre, the space of its maps, each map's slots and the copy
    of each map its slots were last given."""

    centre: tuple[float, float]
    space: str
    maps: dict[str, Slots] = field(default_factory=dict)
    built: dict[str, MapFrame] = field(default_factory=dict)


_INSET_GAP = 3.0
"""World units between two stacked inset panels (room for the lower one's map label)."""

_AXES = {"motor": "x: left wheel, y: right wheel", "abstract": "x, y: components 1 and 2"}


class Scene:
    """The world, the robot, the active context's field and every level's maps, drawn by meshcat.

    ``world`` is read through ``cogarch.worlds.facts`` (its size and walls may be
    absent); ``shapes`` are a DART body's ``visual_shapes()``.
    """

    def __init__(self, world: Any, shapes: Mapping[str, Any] | None = None,
                 field_cells: int = 48) -> None:
        self.world = world
        facts = facts_of(world)
        self.size = facts.size
        self.bounded = facts.bounded
        self.shapes = dict(shapes or {})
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
        self.insets: dict[str, _Inset] = {}
        self.labels: set[str] = set()
        self.built_fields: set[tuple[str, int]] = set()
        self.view = (0.0, 0.0)
        self._inset_cache: dict[str, tuple[MapFrame, dict[str, Placement], dict[str, bool]]] = {}

    # -- frames -------------------------------------------------------------------
    def frame(self, runner: Runner, detail: Detail) -> Frame:
        """What ``runner`` shows now, its maps' content as ``detail`` asks of the snapshot.

        A controller without ``snapshot`` (a benchmark's baseline) shows the world and body.
        """
        x, y, h = runner.body.pose
        links = None
        transforms = getattr(runner.body, "transforms", None)
        if self.shapes and transforms is not None:
            links = {name: placement_of_matrix(m) for name, m in transforms().items()}
        snapshot = getattr(runner.controller, "snapshot", None)
        view: AgentView | None = snapshot(detail) if snapshot is not None else None
        return frame_of(int(runner.cycle), (float(x), float(y), float(h)), links, view,
                        self._field(view))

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

    # -- geometry -------------------------------------------------------------------
    def build(self, vis: meshcat.Visualizer) -> None:
        """Send the static scene: background, camera, ground, targets, home, title, robot."""
        vis["/Grid"].set_property("visible", False)
        vis["/Axes"].set_property("visible", False)
        vis["/Background"].set_property("top_color", [0.97, 0.97, 0.98])
        vis["/Background"].set_property("bottom_color", [0.80, 0.82, 0.85])
        span = self.size
        vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [0.0, 0.95 * span, 0.5 * span]
        )
        root = vis[ROOT]
        root.delete()
        root.set_transform(_tf(-self.centre[0], -self.centre[1]))
        w, half = self.world, self.half
        world = root["world"]
        if self.bounded:  # a plate with a dark rim: the walls
            world["ground"].set_object(g.Box([span + 0.6, span + 0.6, 0.1]),
                                       _lambert(COLORS["rim"]))
            world["ground"].set_transform(_tf(z=-0.06))
        else:  # a light floor under the whole view, without edges: the plane goes on
            root["floor"].set_object(g.Box([4 * span, 4 * span, 0.1]),
                                     g.MeshBasicMaterial(color=COLORS["floor"]))
            root["floor"].set_transform(_tf(self.centre[0], self.centre[1], -0.07))
        for i, t in enumerate(w.targets):
            color = COLORS["good" if t.value > 0 else "bad" if t.value < 0 else "neutral"]
            node = world[f"targets/{i}"]
            node.set_object(g.Cylinder(0.3, w.radius), _lambert(color))
            node.set_transform(_tf(t.x, t.y, 0.15, _Z_UP))
        world["home"].set_object(g.Cylinder(0.2, w.radius), _lambert(COLORS["home"]))
        world["home"].set_transform(_tf(w.home[0], w.home[1], 0.1, _Z_UP))
        self._label(root["labels/title"], "arena", -half, half + 0.9, 1.0, anchor="left")
        self._robot(world)
        self._reset()

    def require(self, vis: meshcat.Visualizer, frame: Frame) -> None:
        """Create what ``frame`` needs and is not built yet; take its maps' content.

        A map in a panel is built, or given new slots, only in a frame that carries
        its content while it runs (each label costs milliseconds to draw); in between,
        the panel shows the content it was last given.
        """
        running = {name for _, name in frame.active}
        for content in frame.maps:
            if content.space in PINNED:
                if self.content.get(content.name) is not content:
                    self.content[content.name] = content
                    self._require_pins(vis, content)
            elif content.name in running:
                inset = self.insets.get(content.level)
                if inset is None or inset.built.get(content.name) is not content:
                    self._require_inset_map(vis, content)
        if frame.context is not None and frame.context not in self.labels:
            color = _MAP_COLORS[len(self.labels) % len(_MAP_COLORS)]
            self._label(vis[ROOT][f"labels/context/{_safe(frame.context)}"],
                        f"context: {frame.context}", -self.half + 4.5, self.half + 0.9, 1.0,
                        anchor="left", color=color)
            self.labels.add(frame.context)
        if frame.field is not None and frame.field not in self.built_fields:
            self.require_field(vis, frame.field)

    def _require_pins(self, vis: meshcat.Visualizer, content: MapFrame) -> None:
        """Pins for every node of a world or body map (slots kept while a node exists)."""
        slots = self.pins.get(content.name)
        if slots is None:
            slots = self.pins[content.name] = Slots()
            self.colors[content.name] = _MAP_COLORS[len(self.colors) % len(_MAP_COLORS)]
        built = Slots.assign(slots.nodes, [n for n, _, _ in content.nodes])
        group = vis[ROOT][f"world/pins/{_safe(content.name)}"]
        for i in range(slots.built_nodes, built):
            self._pin(group[str(i)], self.colors[content.name])
        slots.built_nodes = max(slots.built_nodes, built)
        if content.space == "world":  # a map of places: its transitions drawn between them
            edges = Slots.assign(slots.edges, [(u, v) for u, v, _ in content.edges])
            for i in range(slots.built_edges, edges):
                group[f"edges/{i}"].set_object(g.Cylinder(1.0, 1.0),
                                               _lambert(self.colors[content.name], opacity=0.7))
            slots.built_edges = max(slots.built_edges, edges)

    def _require_inset_map(self, vis: meshcat.Visualizer, content: MapFrame) -> None:
        """Give a map's nodes and edges slots in its level's panel, creating slots as needed."""
        inset = self.insets.get(content.level)
        if inset is None:
            inset = self._panel(vis, content.level, content.space)
        group = vis[ROOT][f"insets/{_safe(content.level)}/maps/{_safe(content.name)}"]
        slots = inset.maps.get(content.name)
        if slots is None:
            slots = inset.maps[content.name] = Slots()
            cx, cy = inset.centre
            self._label(group["label"], f"{content.level}: {content.name}",
                        cx - self.panel_side / 2, cy + self.panel_side / 2 + 0.9, 0.8,
                        anchor="left")
        inset.built[content.name] = content
        nodes = Slots.assign(slots.nodes, [n for n, _, _ in content.nodes])
        edges = Slots.assign(slots.edges, [(u, v) for u, v, _ in content.edges])
        for i in range(slots.built_nodes, nodes):
            group[f"nodes/{i}"].set_object(g.Sphere(0.16), _lambert(COLORS["node"]))
        for i in range(slots.built_edges, edges):
            group[f"edges/{i}"].set_object(g.Cylinder(1.0, 1.0), _lambert(COLORS["edge"]))
        slots.built_nodes = max(slots.built_nodes, nodes)
        slots.built_edges = max(slots.built_edges, edges)

    def require_field(self, vis: meshcat.Visualizer, key: tuple[str, int]) -> None:
        """The coloured evaluation surface of field ``key[0]`` at version ``key[1]``."""
        values = self.fields[key]
        n = values.shape[0]
        xs = np.linspace(-self.half, self.half, n)
        gx, gy = np.meshgrid(xs, xs)
        verts = np.column_stack([gx.ravel(), gy.ravel(), np.full(n * n, 0.005)])
        scale = float(np.abs(values).max()) or 1.0
        t = (values / scale).ravel()[:, None]
        colors = np.where(t >= 0, _FIELD_MID + t * (_FIELD_HIGH - _FIELD_MID),
                          _FIELD_MID - t * (_FIELD_LOW - _FIELD_MID))
        idx = np.arange(n * n).reshape(n, n)
        a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
        c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
        faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
        vis[ROOT][f"world/fields/{_safe(key[0])}/{key[1]}"].set_object(
            g.TriangularMeshGeometry(verts, faces, color=colors),
            g.MeshBasicMaterial(vertexColors=True),
        )
        self.built_fields.add(key)

    def _robot(self, world: meshcat.Visualizer) -> None:
        """The kinematic robot (a disc with a nose), or a marker ring under a DART body's links."""
        robot = world["robot"]
        if not self.shapes:
            robot["body"].set_object(g.Cylinder(0.3, 0.45), _lambert(COLORS["robot"]))
            robot["body"].set_transform(_tf(z=0.2, base=_Z_UP))
            robot["nose"].set_object(g.Box([0.3, 0.14, 0.1]), _lambert(COLORS["nose"]))
            robot["nose"].set_transform(_tf(0.25, 0.0, 0.4))
            return
        robot["marker"].set_object(
            g.Cylinder(0.02, 0.45), _lambert(COLORS["robot"], opacity=0.6)
        )
        robot["marker"].set_transform(_tf(z=0.02, base=_Z_UP))
        for name, shape in self.shapes.items():
            self._link(world[f"links/{_safe(name)}/shape"], shape)

    @staticmethod
    def _link(node: meshcat.Visualizer, shape: Any) -> None:
        """One DART link's visual shape, at its offset inside the link's frame."""
        kind, size = shape.kind, tuple(shape.size)
        offset = np.asarray(shape.offset, dtype=float)
        if kind == "box":
            geom: g.Geometry = g.Box(list(size))
        elif kind == "sphere":
            geom = g.Sphere(size[0])
        else:
            geom = g.Cylinder(size[1], size[0])
            offset = offset @ _Z_UP
        node.set_object(geom, _lambert(_rgb_hex(shape.color)))
        node.set_transform(offset)

    def _panel(self, vis: meshcat.Visualizer, level: str, space: str) -> _Inset:
        """A level's plate, below the panels before it, with its axes and the firing highlight."""
        side = self.panel_side
        cx = self.half + 1.0 + side / 2
        cy = self.half - side / 2 - len(self.insets) * (side + _INSET_GAP)
        inset = self.insets[level] = _Inset((cx, cy), space)
        panel = vis[ROOT][f"insets/{_safe(level)}"]
        panel["plate"].set_object(g.Box([side, side, 0.08]), _lambert(COLORS["plate"]))
        panel["plate"].set_transform(_tf(cx, cy, -0.04))
        for name, dims in (("x", [side - 0.4, 0.03, 0.02]), ("y", [0.03, side - 0.4, 0.02])):
            panel[f"axis_{name}"].set_object(g.Box(dims), _lambert(0x6A707C))
            panel[f"axis_{name}"].set_transform(_tf(cx, cy, 0.01))
        self._label(panel["axes"], _AXES.get(space, _AXES["abstract"]), cx - side / 2,
                    cy - side / 2 - 0.7, 0.7, anchor="left")
        panel["firing"].set_object(g.Sphere(0.3), _lambert(COLORS["firing"], opacity=0.85))
        return inset

    @staticmethod
    def _pin(node: meshcat.Visualizer, color: int) -> None:
        """A pin standing on a prototype: a pole and a ball in its map's colour."""
        node["pole"].set_object(g.Cylinder(1.4, 0.04), _lambert(0x404040))
        node["pole"].set_transform(_tf(z=0.7, base=_Z_UP))
        node["ball"].set_object(g.Sphere(0.28), _lambert(color))
        node["ball"].set_transform(_tf(z=1.5))

    @staticmethod
    def _label(node: meshcat.Visualizer, text: str, x: float, y: float, height: float,
               anchor: str = "left", color: int = COLORS["text"]) -> None:
        """Upright text facing the camera, drawn into a texture (meshcat 0.3 has no text)."""
        font = ImageFont.load_default(size=64)
        left, _, right, _ = font.getbbox(text)
        w, h = int(right - left) + 16, 80
        img = Image.new("RGBA", (w, h), (0, 0, 0, 0))
        ImageDraw.Draw(img).text((8 - left, 8), text, font=font, fill=(*_rgb255(color), 255))
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        width = height * w / h
        texture = g.ImageTexture(g.PngImage(buf.getvalue()))
        node.set_object(g.Box([width, 0.001, height]),
                        g.MeshBasicMaterial(map=texture, transparent=True, side=0))
        cx = x + width / 2 if anchor == "left" else x - width / 2
        node.set_transform(_tf(cx, y, height / 2))

    # -- state ------------------------------------------------------------------
    def state(self, frame: Frame) -> tuple[dict[str, Placement], dict[str, bool]]:
        """Placements and visibilities of every moving or toggled path at ``frame``."""
        places: dict[str, Placement] = {}
        visible: dict[str, bool] = {}
        x, y, h = frame.pose
        if not self.bounded:
            cx, cy = self._follow(x, y)
            places["world"] = _place(-cx, -cy, 0.0)
        places["world/robot"] = _place(x, y, 0.0, h)
        if frame.links is not None:
            for name, p in frame.links.items():
                places[f"world/links/{_safe(name)}"] = p
        for name in self.labels:
            visible[f"labels/context/{_safe(name)}"] = name == frame.context
        firing, active = dict(frame.firing), dict(frame.active)
        for name, slots in self.pins.items():
            self._pin_state(self.content[name], slots, firing.get(name), frame.pose, places,
                            visible)
        for key in sorted(self.built_fields):
            visible[f"world/fields/{_safe(key[0])}/{key[1]}"] = key == frame.field
        for level, inset in self.insets.items():
            prefix = f"insets/{_safe(level)}"
            running = active.get(level)
            for name in inset.maps:
                visible[f"{prefix}/maps/{_safe(name)}"] = name == running
            at = None
            if running is not None and running in inset.built:
                map_places, map_visible = self._inset_state(level, inset, inset.built[running])
                places.update(map_places)
                visible.update(map_visible)
                slot = inset.maps[running].nodes.get(firing.get(running, -1), -1)
                at = map_places.get(f"{prefix}/maps/{_safe(running)}/nodes/{slot}")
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
        prefix = f"world/pins/{_safe(content.name)}"
        for node, vx, vy in content.nodes:
            if content.space == "body":
                vx, vy = x + _RING * (vx * cos - vy * sin), y + _RING * (vx * sin + vy * cos)
            size = 1.0 if node == firing else 0.6
            places[f"{prefix}/{slots.nodes[node]}"] = _place(vx, vy, 0.0, scale=(size,) * 3)
        used = set(slots.nodes.values())
        for slot in range(slots.built_nodes):
            visible[f"{prefix}/{slot}"] = slot in used
        if content.space != "world":
            return
        at = {node: (vx, vy) for node, vx, vy in content.nodes}
        for u, v, rel in content.edges:
            path = f"{prefix}/edges/{slots.edges[(u, v)]}"
            places[path] = _edge(at[u], at[v], 0.08, 0.03 + 0.12 * rel)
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

    def _inset_state(self, level: str, inset: _Inset, content: MapFrame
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
        prefix = f"insets/{_safe(level)}/maps/{_safe(content.name)}"
        at = {}
        for node, vx, vy in content.nodes:
            px = round(cx + reach * max(-1.1, min(1.1, vx / span)), 2)
            py = round(cy + reach * max(-1.1, min(1.1, vy / span)), 2)
            at[node] = (px, py)
            places[f"{prefix}/nodes/{slots.nodes[node]}"] = _place(px, py, 0.2)
        used = set(slots.nodes.values())
        for slot in range(slots.built_nodes):
            visible[f"{prefix}/nodes/{slot}"] = slot in used
        for u, v, rel in content.edges:
            path = f"{prefix}/edges/{slots.edges[(u, v)]}"
            places[path] = _edge(at[u], at[v], 0.2, 0.015 + 0.085 * rel)
        used = set(slots.edges.values())
        for slot in range(slots.built_edges):
            visible[f"{prefix}/edges/{slot}"] = slot in used
        self._inset_cache[content.name] = (content, places, visible)
        return places, visible

    # -- the trail --------------------------------------------------------------
    @staticmethod
    def trail_piece(vis: meshcat.Visualizer, key: int,
                    points: Sequence[tuple[float, float]]) -> None:
        """One piece of the robot's trail, a polyline sent once."""
        pos = np.array([[px, py, 0.04] for px, py in points], dtype=np.float32).T
        vis[ROOT][f"world/trail/{key}"].set_object(
            g.Line(g.PointsGeometry(pos), g.LineBasicMaterial(color=COLORS["trail"]))
        )


def _edge(a: tuple[float, float], b: tuple[float, float], z: float, radius: float) -> Placement:
    """A unit cylinder placed from ``a`` to ``b`` at height ``z``, kept to the right of the
    edge the other way (so ``u -> v`` and ``v -> u`` both show), ``radius`` thick."""
    (x0, y0), (x1, y1) = a, b
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    if length < 1e-6:
        return _place(x0, y0, z, scale=(0.0, 0.0, 0.0))
    nx, ny = dy / length * 0.07, -dx / length * 0.07
    r = round(radius, 3)
    return _place((x0 + x1) / 2 + nx, (y0 + y1) / 2 + ny, z, math.atan2(dy, dx) - math.pi / 2,
                  scale=(r, length, r))


def _rgb255(color: int) -> tuple[int, int, int]:
    return (color >> 16, (color >> 8) & 255, color & 255)


def _safe(name: str) -> str:
    """A scene path element for a name (no slashes)."""
    return name.replace("/", "_")
