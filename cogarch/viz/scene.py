"""What the viewer and the replay draw: the arena, the robot, the evaluation field, the maps.

A :class:`Scene` sends the geometry once (``build``, then ``require`` for pool
slots that a growing map needs) and turns a :class:`Snapshot` of the run into a
*state*: a placement (position, quaternion, scale) or a visibility per scene path.
The live viewer sends the paths whose state changed; the replay turns the same
states into animation tracks. Paths are relative to the scene's root node: the
arena's contents (ground, targets, home, robot, fields, pins, trail) under ``world``,
which on the unbounded plane moves to keep the robot in view; the labels and the
motor-map inset stay put.
"""

from __future__ import annotations

import base64
import io
import math
import uuid
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import meshcat
import meshcat.geometry as g
import numpy as np
import umsgpack
from meshcat.servers.tree import SceneTree, walk
from PIL import Image, ImageDraw, ImageFont

from cogarch.worlds.arena import Arena
from cogarch.worlds.shape import bounded, size_of

__all__ = [
    "COLORS",
    "Placement",
    "Snapshot",
    "Scene",
    "OfflineWindow",
    "placement_matrix",
    "placement_of_matrix",
    "anonymise_ids",
]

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
"""Radius (world units) of the ring of bearing cells drawn around the robot."""

_FOLLOW = 0.35
"""On the unbounded plane the view follows the robot once it is this many arena sizes off centre."""

_CONTEXT_COLORS = (0xFF9F1C, 0x17BECF, 0xE377C2, 0x8C564B)
_FIELD_LOW = np.array([0.36, 0.45, 0.60])
_FIELD_MID = np.array([0.86, 0.86, 0.84])
_FIELD_HIGH = np.array([0.72, 0.66, 0.38])
ROOT = "cogarch"
_MAIN_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"


class Placement(NamedTuple):
    """Where a scene node is: position, quaternion (x, y, z, w) and scale, rounded."""

    position: tuple[float, ...]  # x, y, z
    quaternion: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w
    scale: tuple[float, ...] = (1.0, 1.0, 1.0)


def _r(values: Sequence[float] | np.ndarray, digits: int = 3) -> tuple[float, ...]:
    return tuple(round(float(v), digits) for v in values)


def _place(x: float, y: float, z: float, yaw: float = 0.0,
           scale: Sequence[float] = (1.0, 1.0, 1.0)) -> Placement:
    """A placement rotated by ``yaw`` about z; rounding makes unchanged states compare equal."""
    return Placement(
        _r((x, y, z)), _r((0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)), 4), _r(scale)
    )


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
    return Placement(_r(m[:3, 3]), _r((q[1], q[2], q[3], q[0]), 4))


@dataclass(frozen=True)
class Snapshot:
    """What the scene shows at one moment of a run."""

    cycle: int
    pose: tuple[float, float, float]
    links: dict[str, Placement] | None = None
    context: str | None = None
    field: tuple[str, int] | None = None
    sensor: int | None = None
    motor: str | None = None
    active: int | None = None
    nodes: tuple[tuple[int, float, float], ...] = ()
    edges: tuple[tuple[int, int, float], ...] = ()
    has_map: bool = False


class Slots:
    """Stable pool slots of one motor map: a node or edge keeps its slot while it exists."""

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


class Scene:
    """The arena, the robot, the active context's field and the active motor map, drawn by meshcat.

    ``contexts`` maps context names to objects with ``evaluate(vs)``, ``points`` and
    ``sensors`` (a prototype map); ``shapes`` are a DART body's ``visual_shapes()``.
    """

    def __init__(
        self,
        arena: Arena,
        contexts: Mapping[str, Any] | None = None,
        shapes: Mapping[str, Any] | None = None,
        field_cells: int = 48,
    ) -> None:
        self.arena = arena
        self.contexts = dict(contexts or {})
        self.shapes = dict(shapes or {})
        self.field_cells = field_cells
        self.fields: dict[tuple[str, int], np.ndarray] = {}
        self.size = size = size_of(arena)  # optional world members, read with their defaults
        self.bounded = bounded(arena)
        half = size / 2
        self.half = half
        self.panel_side = 0.4 * size
        self.panel_centre = (half + 1.0 + self.panel_side / 2, half - self.panel_side / 2)
        self.panel_reach = self.panel_side / 2 - 0.6
        self.centre = ((1.0 + self.panel_side) / 2, -0.05 * size)
        self.context_colors = {
            name: _CONTEXT_COLORS[i % len(_CONTEXT_COLORS)] for i, name in enumerate(self.contexts)
        }
        self.maps: dict[str, Slots] = {}
        self.view = (0.0, 0.0)
        self._map_cache: tuple[Any, ...] | None = None
        self.built_fields: set[tuple[str, int]] = set()

    # -- snapshots ----------------------------------------------------------------
    def snapshot(self, runner: Any, with_map: bool = True) -> Snapshot:
        """What ``runner`` shows now; the motor map's nodes and edges only ``with_map``."""
        x, y, h = runner.body.pose
        links = None
        transforms = getattr(runner.body, "transforms", None)
        if self.shapes and transforms is not None:
            links = {name: placement_of_matrix(m) for name, m in transforms().items()}
        controller = runner.controller
        context = getattr(controller, "active_context", None)
        motor = getattr(controller, "active_motor", None)
        ctx_name = field = sensor = None
        if context is not None:
            ctx_name = context.name
            field = (ctx_name, len(context.points))
            if field not in self.fields:
                self.fields[field] = self._field_grid(context)
            sensor = context.firing
        nodes: tuple[tuple[int, float, float], ...] = ()
        edges: tuple[tuple[int, int, float], ...] = ()
        if motor is not None and with_map:
            ids, vecs = motor.map.vectors()
            nodes = tuple((i, float(v[0]), float(v[1]) if len(v) > 1 else 0.0)
                          for i, v in zip(ids, vecs, strict=True))
            edges = tuple(motor.map.edges())
        return Snapshot(
            has_map=motor is not None and with_map, cycle=int(runner.cycle),
            pose=(float(x), float(y), float(h)), links=links,
            context=ctx_name, field=field, sensor=sensor,
            motor=motor.map.name if motor is not None else None,
            active=motor.active if motor is not None else None, nodes=nodes, edges=edges,
        )

    def _field_grid(self, context: Any) -> np.ndarray:
        """Evaluation of ``context`` at the grid's vertices (computed once per version)."""
        xs = np.linspace(-self.half, self.half, self.field_cells + 1)
        return np.array([[context.evaluate((float(x), float(y))) for x in xs] for y in xs])

    # -- geometry, sent once ----------------------------------------------------
    def build(self, vis: meshcat.Visualizer) -> None:
        """Send the static scene: background, camera, ground, targets, home, labels, robot."""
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
        a, half = self.arena, self.half
        world = root["world"]
        if self.bounded:  # a plate with a dark rim: the walls
            world["ground"].set_object(g.Box([span + 0.6, span + 0.6, 0.1]),
                                       _lambert(COLORS["rim"]))
            world["ground"].set_transform(_tf(z=-0.06))
        else:  # a light floor under the whole view, without edges: the plane goes on
            root["floor"].set_object(g.Box([4 * span, 4 * span, 0.1]),
                                     g.MeshBasicMaterial(color=COLORS["floor"]))
            root["floor"].set_transform(_tf(self.centre[0], self.centre[1], -0.07))
        for i, t in enumerate(a.targets):
            color = COLORS["good" if t.value > 0 else "bad" if t.value < 0 else "neutral"]
            node = world[f"targets/{i}"]
            node.set_object(g.Cylinder(0.3, a.radius), _lambert(color))
            node.set_transform(_tf(t.x, t.y, 0.15, _Z_UP))
        world["home"].set_object(g.Cylinder(0.2, a.radius), _lambert(COLORS["home"]))
        world["home"].set_transform(_tf(a.home[0], a.home[1], 0.1, _Z_UP))
        self._label(root["labels/title"], "arena", -half, half + 0.9, 1.0, anchor="left")
        for name, context in self.contexts.items():
            self._label(root[f"labels/context/{name}"], f"context: {name}", -half + 4.5,
                        half + 0.9, 1.0, anchor="left", color=self.context_colors[name])
            for node in context.sensors:
                self._sensor_pin(world[f"sensors/{name}/{node}"], self.context_colors[name])
        self._robot(world)
        self._panel(root)
        self.maps, self.built_fields, self._map_cache = {}, set(), None
        self.view = (0.0, 0.0)

    def require(self, vis: meshcat.Visualizer, snap: Snapshot) -> None:
        """Create what ``snap`` needs and is not built yet: a motor map's slots, a field."""
        if snap.motor is not None and snap.has_map:
            self.require_map(vis, snap)
        if snap.field is not None and snap.field not in self.built_fields:
            self.require_field(vis, snap.field)

    def require_map(self, vis: meshcat.Visualizer, snap: Snapshot) -> None:
        """Assign ``snap``'s nodes and edges to slots of their map, creating slots as needed."""
        name = snap.motor
        assert name is not None
        group = vis[ROOT][f"motor/maps/{_safe(name)}"]
        slots = self.maps.get(name)
        if slots is None:
            slots = self.maps[name] = Slots()
            cx, cy = self.panel_centre
            self._label(group["label"], f"motor map: {name}", cx - self.panel_side / 2,
                        cy + self.panel_side / 2 + 0.9, 0.8, anchor="left")
        nodes = Slots.assign(slots.nodes, [n for n, _, _ in snap.nodes])
        edges = Slots.assign(slots.edges, [(u, v) for u, v, _ in snap.edges])
        for i in range(slots.built_nodes, nodes):  # built hidden: placed and shown per frame
            group[f"nodes/{i}"].set_object(g.Sphere(0.16), _lambert(COLORS["node"]))
            group[f"nodes/{i}"].set_property("visible", False)
        for i in range(slots.built_edges, edges):
            group[f"edges/{i}"].set_object(g.Cylinder(1.0, 1.0), _lambert(COLORS["edge"]))
            group[f"edges/{i}"].set_property("visible", False)
        slots.built_nodes = max(slots.built_nodes, nodes)
        slots.built_edges = max(slots.built_edges, edges)

    def require_field(self, vis: meshcat.Visualizer, key: tuple[str, int]) -> None:
        """The coloured evaluation surface of context ``key[0]`` at version ``key[1]``."""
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

    def _panel(self, root: meshcat.Visualizer) -> None:
        """The motor map's plate with its wheel axes, and the firing node's highlight."""
        cx, cy = self.panel_centre
        side = self.panel_side
        root["motor/plate"].set_object(g.Box([side, side, 0.08]), _lambert(COLORS["plate"]))
        root["motor/plate"].set_transform(_tf(cx, cy, -0.04))
        for name, dims in (("x", [side - 0.4, 0.03, 0.02]), ("y", [0.03, side - 0.4, 0.02])):
            root[f"motor/axis_{name}"].set_object(g.Box(dims), _lambert(0x6A707C))
            root[f"motor/axis_{name}"].set_transform(_tf(cx, cy, 0.01))
        self._label(root["labels/axes"], "x: left wheel, y: right wheel", cx - side / 2,
                    cy - side / 2 - 0.7, 0.7, anchor="left")
        root["motor/firing"].set_object(
            g.Sphere(0.3), _lambert(COLORS["firing"], opacity=0.85)
        )

    @staticmethod
    def _sensor_pin(node: meshcat.Visualizer, color: int) -> None:
        """A pin standing on a sensor prototype: a pole and a ball in the context's colour."""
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
    def state(self, snap: Snapshot) -> tuple[dict[str, Placement], dict[str, bool]]:
        """Placements and visibilities of every moving or toggled path at ``snap``."""
        places: dict[str, Placement] = {}
        visible: dict[str, bool] = {}
        x, y, h = snap.pose
        if not self.bounded:
            cx, cy = self._follow(x, y)
            places["world"] = _place(-cx, -cy, 0.0)
        places["world/robot"] = _place(x, y, 0.0, h)
        if snap.links is not None:
            for name, p in snap.links.items():
                places[f"world/links/{_safe(name)}"] = p
        for name, context in self.contexts.items():
            visible[f"labels/context/{name}"] = name == snap.context
            bearing = getattr(context.params, "prototypes", "") == "bearing"
            for node in context.sensors:
                vx, vy = context.sensors.vector(node)[:2]
                if bearing:  # a bearing cell stands on a ring around the robot, in its direction
                    vx, vy = (x + _RING * (vx * math.cos(h) - vy * math.sin(h)),
                              y + _RING * (vx * math.sin(h) + vy * math.cos(h)))
                on = name == snap.context and node == snap.sensor
                size = 1.0 if on else 0.6
                places[f"world/sensors/{name}/{node}"] = _place(vx, vy, 0.0, scale=(size,) * 3)
        for key in sorted(self.built_fields):
            visible[f"world/fields/{_safe(key[0])}/{key[1]}"] = key == snap.field
        for name in self.maps:
            visible[f"motor/maps/{_safe(name)}"] = name == snap.motor
        if snap.has_map and snap.motor in self.maps:
            map_key = (snap.motor, id(snap.nodes), id(snap.edges))
            if self._map_cache is None or self._map_cache[0] != map_key:
                drawn: tuple[dict[str, Placement], dict[str, bool]] = ({}, {})
                self._map_state(snap, self.maps[snap.motor], *drawn)
                self._map_cache = (map_key, snap.nodes, snap.edges, drawn)  # holds the ids' owners
            map_places, map_visible = self._map_cache[3]
            places.update(map_places)
            visible.update(map_visible)
            slots = self.maps[snap.motor].nodes
            slot = -1 if snap.active is None else slots.get(snap.active, -1)
            at = self._map_cache[3][0].get(f"motor/maps/{_safe(snap.motor)}/nodes/{slot}")
            if at is not None:
                places["motor/firing"] = at
            visible["motor/firing"] = at is not None
        return places, visible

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

    def _map_state(self, snap: Snapshot, slots: Slots, places: dict[str, Placement],
                   visible: dict[str, bool]) -> None:
        """The motor panel: nodes at their vectors, edges as thick as they are reliable."""
        cx, cy = self.panel_centre
        reach = self.panel_reach
        prefix = f"motor/maps/{_safe(snap.motor or '')}"
        at = {}
        for node, vx, vy in snap.nodes:
            px = round(cx + reach * max(-1.1, min(1.1, vx)), 2)
            py = round(cy + reach * max(-1.1, min(1.1, vy)), 2)
            at[node] = (px, py)
            places[f"{prefix}/nodes/{slots.nodes[node]}"] = _place(px, py, 0.2)
        used = set(slots.nodes.values())
        for slot in range(slots.built_nodes):
            visible[f"{prefix}/nodes/{slot}"] = slot in used
        for u, v, rel in snap.edges:
            (x0, y0), (x1, y1) = at[u], at[v]
            dx, dy = x1 - x0, y1 - y0
            length = math.hypot(dx, dy)
            path = f"{prefix}/edges/{slots.edges[(u, v)]}"
            if length < 1e-6:
                places[path] = _place(x0, y0, 0.2, scale=(0.0, 0.0, 0.0))
                continue
            nx, ny = dy / length * 0.07, -dx / length * 0.07  # keep u->v right of v->u
            radius = round(0.015 + 0.085 * rel, 3)
            places[path] = _place(
                (x0 + x1) / 2 + nx, (y0 + y1) / 2 + ny, 0.2, math.atan2(dy, dx) - math.pi / 2,
                scale=(radius, length, radius),
            )
        used = set(slots.edges.values())
        for slot in range(slots.built_edges):
            visible[f"{prefix}/edges/{slot}"] = slot in used

    # -- the trail --------------------------------------------------------------
    @staticmethod
    def trail_piece(vis: meshcat.Visualizer, key: int,
                    points: Sequence[tuple[float, float]]) -> None:
        """One piece of the robot's trail, a polyline sent once."""
        pos = np.array([[px, py, 0.04] for px, py in points], dtype=np.float32).T
        vis[ROOT][f"world/trail/{key}"].set_object(
            g.Line(g.PointsGeometry(pos), g.LineBasicMaterial(color=COLORS["trail"]))
        )


def _rgb255(color: int) -> tuple[int, int, int]:
    return (color >> 16, (color >> 8) & 255, color & 255)


def _safe(name: str) -> str:
    """A scene path element for a name (no slashes)."""
    return name.replace("/", "_")


class OfflineWindow:
    """Stands in for meshcat's viewer window: keeps the scene tree as meshcat's server does.

    ``html()`` renders the tree as one self-contained page, the animation last so
    that it finds the objects it moves.
    """

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.animation: bytes | None = None

    def send(self, command: Any) -> None:
        """Apply one meshcat command to the tree (the server's semantics)."""
        data = command.lower()
        kind = data["type"]
        if kind == "set_object":
            anonymise_ids(data)
        precision = "single" if kind == "set_animation" else "double"  # halves the page's tracks
        packed = umsgpack.packb(data, force_float_precision=precision)
        if kind == "set_animation":
            self.animation = packed
            return
        path = [p for p in data["path"].split("/") if p]
        if kind == "delete":
            if path:
                parent = _find(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = _find(self.tree, path)
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)

    def html(self, fps: int = 30) -> str:
        """The scene as a page that renders from ``file://`` with no server.

        ``replay.html?frame=N`` pauses the animation (``fps`` frames a second) at frame N.
        """
        blobs: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                blobs.append(node.object)
            blobs.extend(node.properties)
            if node.transform is not None:
                blobs.append(node.transform)
        if self.animation is not None:
            blobs.append(self.animation)
        main_js = _MAIN_JS.read_text(encoding="utf-8")
        commands = ",\n".join(f'"{base64.b64encode(b).decode("ascii")}"' for b in blobs)
        page = _PAGE.replace("{fps}", str(fps)).replace("{commands}", commands)
        return page.replace("{main}", main_js)


def anonymise_ids(command: dict[str, Any]) -> dict[str, Any]:
    """Replace a lowered set_object command's object ids (meshcat's uuid1: MAC and time).

    Each id becomes a name-based uuid5 of the command's path and the id's rank in
    the command, so the ids reveal nothing and one scene always gets the same ids.
    The command is changed in place and returned.
    """
    ids: dict[str, str] = {}

    def collect(value: Any) -> None:
        if isinstance(value, dict):
            if isinstance(value.get("uuid"), str) and value["uuid"] not in ids:
                ids[value["uuid"]] = str(uuid.uuid5(uuid.NAMESPACE_URL,
                                                    f"cogarch:{command['path']}#{len(ids)}"))
            for v in value.values():
                collect(v)
        elif isinstance(value, list):
            for v in value:
                collect(v)

    def rename(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: rename(v) for k, v in value.items()}
        if isinstance(value, list):
            return [rename(v) for v in value]
        return ids.get(value, value) if isinstance(value, str) else value

    collect(command["object"])
    command["object"] = rename(command["object"])
    return command


def _find(tree: Any, path: Sequence[str]) -> Any:
    node = tree
    for p in path:
        node = node[p]
    return node


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>cogarch replay</title>
<style>body { margin: 0; } #meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>{main}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var fps = {fps};
var loading = 0;  // objects still being parsed (textures load asynchronously)
const setObjectFromJson = viewer.set_object_from_json.bind(viewer);
const setObject = viewer.set_object.bind(viewer);
viewer.set_object_from_json = (path, json) => { loading += 1; setObjectFromJson(path, json); };
viewer.set_object = (path, object) => { setObject(path, object); loading -= 1; };
var commands = [
{commands}
];
for (const text of commands) {
  const bytes = Uint8Array.from(atob(text), c => c.charCodeAt(0));
  viewer.handle_command_bytearray(bytes);
}
// replay.html?frame=N: once every object is loaded, pause at frame N, draw it, and
// mark the page (title "frame N drawn", <html data-frame="N">) for whoever waits on it.
const wanted = parseInt(new URLSearchParams(location.search).get("frame"), 10);
function seekWhenLoaded() {
  if (loading > 0) {
    requestAnimationFrame(seekWhenLoaded);
    return;
  }
  viewer.animator.pause();
  viewer.animator.seek(wanted / fps + 1e-6);  // just past the key: a step track shows it
  const render = viewer.render.bind(viewer);
  viewer.render = () => {
    render();
    viewer.render = render;
    document.title = "frame " + wanted + " drawn";
    document.documentElement.dataset.frame = String(wanted);
  };
  viewer.set_dirty();
}
if (Number.isInteger(wanted) && wanted >= 0) {
  seekWhenLoaded();
}
</script>
</body>
</html>
"""
