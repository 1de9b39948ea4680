"""What the scene sends to meshcat: the static arena, its obstacles, the robot and its senses,
then pins, panels, labels, evaluation surfaces and trail pieces as frames need them."""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Sequence
from typing import Any

import meshcat
import meshcat.geometry as g
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from cogarch.viz.drawing import COLORS, ROOT, Z_UP, lambert, place, rgb255, rgb_hex, safe, tf
from cogarch.viz.frame import PINNED, Frame, MapFrame, placement_matrix
from cogarch.viz.senses import DrawnSensor
from cogarch.viz.senses_drawing import build_senses
from cogarch.viz.slots import Inset, Slots
from cogarch.worlds.obstacles import obstacles_of

__all__ = ["OBSTACLE_HEIGHT", "OBSTACLE_LINK", "SceneGeometry"]

OBSTACLE_HEIGHT = 0.5
"""Height of a drawn obstacle (world units): the DART robot's walls and obstacles are as high."""

OBSTACLE_LINK = "obstacle_"
"""How a DART body's obstacle links are named; the scene draws the world's boxes instead."""


_MAP_COLORS = (0xFF9F1C, 0x17BECF, 0xE377C2, 0x8C564B)
"""Colours of pinned maps and context labels, in the order they first appear."""
_FIELD_LOW = np.array([0.36, 0.45, 0.60])
_FIELD_MID = np.array([0.86, 0.86, 0.84])
_FIELD_HIGH = np.array([0.72, 0.66, 0.38])


_INSET_GAP = 3.0
"""World units between two stacked inset panels (room for the lower one's map label)."""

_AXES = {"motor": "x: left wheel, y: right wheel", "abstract": "x, y: components 1 and 2"}


class SceneGeometry:
    """The meshcat geometry of a :class:`~cogarch.viz.scene.Scene`, built once or as needed."""

    world: Any
    size: float
    half: float
    bounded: bool
    shapes: dict[str, Any]
    sensors: tuple[DrawnSensor, ...]
    centre: tuple[float, float]
    panel_side: float
    fields: dict[tuple[str, int], np.ndarray]
    content: dict[str, MapFrame]
    pins: dict[str, Slots]
    colors: dict[str, int]
    insets: dict[str, Inset]
    labels: set[str]
    built_fields: set[tuple[str, int]]
    _reset: Callable[[], None]

    def build(self, vis: meshcat.Visualizer) -> None:
        """Send the static scene: background, camera, ground, obstacles, targets, home, title,
        the robot and its senses."""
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
        root.set_transform(tf(-self.centre[0], -self.centre[1]))
        w, half = self.world, self.half
        world = root["world"]
        if self.bounded:  # a plate with a dark rim: the walls
            world["ground"].set_object(g.Box([span + 0.6, span + 0.6, 0.1]),
                                       lambert(COLORS["rim"]))
            world["ground"].set_transform(tf(z=-0.06))
        else:  # a light floor under the whole view, without edges: the plane goes on
            root["floor"].set_object(g.Box([4 * span, 4 * span, 0.1]),
                                     g.MeshBasicMaterial(color=COLORS["floor"]))
            root["floor"].set_transform(tf(self.centre[0], self.centre[1], -0.07))
        for i, t in enumerate(w.targets):
            color = COLORS["good" if t.value > 0 else "bad" if t.value < 0 else "neutral"]
            node = world[f"targets/{i}"]
            node.set_object(g.Cylinder(0.3, w.radius), lambert(color))
            node.set_transform(tf(t.x, t.y, 0.15, Z_UP))
        world["home"].set_object(g.Cylinder(0.2, w.radius), lambert(COLORS["home"]))
        world["home"].set_transform(tf(w.home[0], w.home[1], 0.1, Z_UP))
        for i, b in enumerate(obstacles_of(w)):
            node = world[f"obstacles/{i}"]
            node.set_object(g.Box([b.w, b.h, OBSTACLE_HEIGHT]), lambert(COLORS["obstacle"]))
            node.set_transform(placement_matrix(
                place(b.x, b.y, OBSTACLE_HEIGHT / 2, math.radians(b.angle))))
        self._label(root["labels/title"], "arena", -half, half + 0.9, 1.0, anchor="left")
        self._robot(world)
        build_senses(world["robot"], self.sensors)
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
            self._label(vis[ROOT][f"labels/context/{safe(frame.context)}"],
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
        group = vis[ROOT][f"world/pins/{safe(content.name)}"]
        for i in range(slots.built_nodes, built):
            self._pin(group[str(i)], self.colors[content.name])
        slots.built_nodes = max(slots.built_nodes, built)
        if content.space == "world":  # a map of places: its transitions drawn between them
            edges = Slots.assign(slots.edges, [(u, v) for u, v, _ in content.edges])
            for i in range(slots.built_edges, edges):
                group[f"edges/{i}"].set_object(g.Cylinder(1.0, 1.0),
                                               lambert(self.colors[content.name], opacity=0.7))
            slots.built_edges = max(slots.built_edges, edges)

    def _require_inset_map(self, vis: meshcat.Visualizer, content: MapFrame) -> None:
        """Give a map's nodes and edges slots in its level's panel, creating slots as needed."""
        inset = self.insets.get(content.level)
        if inset is None:
            inset = self._panel(vis, content.level, content.space)
        group = vis[ROOT][f"insets/{safe(content.level)}/maps/{safe(content.name)}"]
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
            group[f"nodes/{i}"].set_object(g.Sphere(0.16), lambert(COLORS["node"]))
        for i in range(slots.built_edges, edges):
            group[f"edges/{i}"].set_object(g.Cylinder(1.0, 1.0), lambert(COLORS["edge"]))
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
        vis[ROOT][f"world/fields/{safe(key[0])}/{key[1]}"].set_object(
            g.TriangularMeshGeometry(verts, faces, color=colors),
            g.MeshBasicMaterial(vertexColors=True),
        )
        self.built_fields.add(key)

    def _robot(self, world: meshcat.Visualizer) -> None:
        """The kinematic robot (a disc with a nose), or a marker ring under a DART body's links."""
        robot = world["robot"]
        if not self.shapes:
            robot["body"].set_object(g.Cylinder(0.3, 0.45), lambert(COLORS["robot"]))
            robot["body"].set_transform(tf(z=0.2, base=Z_UP))
            robot["nose"].set_object(g.Box([0.3, 0.14, 0.1]), lambert(COLORS["nose"]))
            robot["nose"].set_transform(tf(0.25, 0.0, 0.4))
            return
        robot["marker"].set_object(
            g.Cylinder(0.02, 0.45), lambert(COLORS["robot"], opacity=0.6)
        )
        robot["marker"].set_transform(tf(z=0.02, base=Z_UP))
        for name, shape in self.shapes.items():
            self._link(world[f"links/{safe(name)}/shape"], shape)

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
            offset = offset @ Z_UP
        node.set_object(geom, lambert(rgb_hex(shape.color)))
        node.set_transform(offset)

    def _panel(self, vis: meshcat.Visualizer, level: str, space: str) -> Inset:
        """A level's plate, below the panels before it, with its axes and the firing highlight."""
        side = self.panel_side
        cx = self.half + 1.0 + side / 2
        cy = self.half - side / 2 - len(self.insets) * (side + _INSET_GAP)
        inset = self.insets[level] = Inset((cx, cy), space)
        panel = vis[ROOT][f"insets/{safe(level)}"]
        panel["plate"].set_object(g.Box([side, side, 0.08]), lambert(COLORS["plate"]))
        panel["plate"].set_transform(tf(cx, cy, -0.04))
        for name, dims in (("x", [side - 0.4, 0.03, 0.02]), ("y", [0.03, side - 0.4, 0.02])):
            panel[f"axis_{name}"].set_object(g.Box(dims), lambert(0x6A707C))
            panel[f"axis_{name}"].set_transform(tf(cx, cy, 0.01))
        self._label(panel["axes"], _AXES.get(space, _AXES["abstract"]), cx - side / 2,
                    cy - side / 2 - 0.7, 0.7, anchor="left")
        panel["firing"].set_object(g.Sphere(0.3), lambert(COLORS["firing"], opacity=0.85))
        return inset

    @staticmethod
    def _pin(node: meshcat.Visualizer, color: int) -> None:
        """A pin standing on a prototype: a pole and a ball in its map's colour."""
        node["pole"].set_object(g.Cylinder(1.4, 0.04), lambert(0x404040))
        node["pole"].set_transform(tf(z=0.7, base=Z_UP))
        node["ball"].set_object(g.Sphere(0.28), lambert(color))
        node["ball"].set_transform(tf(z=1.5))

    @staticmethod
    def _label(node: meshcat.Visualizer, text: str, x: float, y: float, height: float,
               anchor: str = "left", color: int = COLORS["text"]) -> None:
        """Upright text facing the camera, drawn into a texture (meshcat 0.3 has no text)."""
        font = ImageFont.load_default(size=64)
        left, _, right, _ = font.getbbox(text)
        w, h = int(right - left) + 16, 80
        img = Image.new("RGBA", (w, h), (0, 0, 0, 0))
        ImageDraw.Draw(img).text((8 - left, 8), text, font=font, fill=(*rgb255(color), 255))
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        width = height * w / h
        texture = g.ImageTexture(g.PngImage(buf.getvalue()))
        node.set_object(g.Box([width, 0.001, height]),
                        g.MeshBasicMaterial(map=texture, transparent=True, side=0))
        cx = x + width / 2 if anchor == "left" else x - width / 2
        node.set_transform(tf(cx, y, height / 2))

    @staticmethod
    def trail_piece(vis: meshcat.Visualizer, key: int,
                    points: Sequence[tuple[float, float]]) -> None:
        """One piece of the robot's trail, a polyline sent once."""
        pos = np.array([[px, py, 0.04] for px, py in points], dtype=np.float32).T
        vis[ROOT][f"world/trail/{key}"].set_object(
            g.Line(g.PointsGeometry(pos), g.LineBasicMaterial(color=COLORS["trail"]))
        )
