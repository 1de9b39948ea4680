"""The scene: walls only for a bounded world, a view that keeps the robot near on the plane,
and any level drawn from the agent's snapshot alone."""

from __future__ import annotations

import base64
import math
import re
from types import SimpleNamespace

import meshcat
import numpy as np
import pytest
import umsgpack

from cogarch.core.errors import CogarchError
from cogarch.levels.snapshot import AgentView, FieldView, LevelView, MapView
from cogarch.viz.frame import Frame
from cogarch.viz.offline import OfflineWindow
from cogarch.viz.scene import COLORS, Scene
from cogarch.worlds.arena import Arena, Target


def arena(bounded: bool) -> Arena:
    return Arena((0.0, 0.0), (Target(6.0, 6.0, 1.0),), size=20.0, bounded=bounded)


def built(bounded: bool) -> tuple[Scene, str]:
    scene = Scene(arena(bounded))
    window = OfflineWindow()
    scene.build(meshcat.Visualizer(window=window))
    return scene, window.html()


def colours_of(page: str) -> set[int]:
    """The colour of every material the page's objects use."""
    found = set()
    for blob in re.findall(r'^"([A-Za-z0-9+/=]+)",?$', page, flags=re.M):
        command = umsgpack.unpackb(base64.b64decode(blob))
        if command.get("type") == "set_object":
            found |= {m["color"] for m in command["object"].get("materials", []) if "color" in m}
    return found


def test_only_a_bounded_world_is_drawn_with_a_rim() -> None:
    _, walled = built(bounded=True)
    _, plane = built(bounded=False)
    assert COLORS["rim"] in colours_of(walled)
    assert COLORS["rim"] not in colours_of(plane)
    assert COLORS["floor"] in colours_of(plane)


def robot_in_view(scene: Scene, x: float, y: float) -> tuple[float, float]:
    """Where the robot at (x, y) is drawn, relative to the view's centre."""
    places, _ = scene.state(Frame(cycle=0, pose=(x, y, 0.0)))
    wx, wy, _ = places["world"].position
    return x + wx, y + wy


def test_the_view_follows_the_robot_on_the_unbounded_plane() -> None:
    scene, _ = built(bounded=False)
    reach = 0.35 * 20.0
    assert robot_in_view(scene, 3.0, -2.0) == (3.0, -2.0)  # near home: the view is still
    rng = np.random.default_rng(5)
    x = y = 0.0
    for _ in range(500):  # a walk that ends far from home
        x, y = x + rng.normal(0.4, 1.0), y + rng.normal(-0.2, 1.0)
        dx, dy = robot_in_view(scene, x, y)
        assert abs(dx) <= reach + 0.01 and abs(dy) <= reach + 0.01, (x, y, dx, dy)
    assert math.hypot(x, y) > 100
    before = robot_in_view(scene, x, y)
    assert robot_in_view(scene, x - 1.0, y) == (before[0] - 1.0, before[1])  # back a bit: still


def test_a_bounded_world_stays_put() -> None:
    scene, _ = built(bounded=True)
    places, _ = scene.state(Frame(cycle=0, pose=(9.0, 9.0, 0.0)))
    assert "world" not in places and places["world/robot"].position[:2] == (9.0, 9.0)


def test_object_ids_are_the_same_for_the_same_scene_and_not_uuid1() -> None:
    ids = []
    for _ in range(2):
        _, page = built(bounded=False)
        ids.append(re.findall(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}",
                              " ".join(str(umsgpack.unpackb(base64.b64decode(b)))
                                       for b in re.findall(r'^"([A-Za-z0-9+/=]+)",?$', page,
                                                           flags=re.M))))
    assert ids[0] == ids[1] and len(ids[0]) > 10
    assert all(i[14] == "5" for i in ids[0])  # the version nibble: name-based, not time + MAC


class _PluginAgent:
    """A controller cogarch has never seen: a motor level and a plugin level of its own kind.

    The plugin level holds a map in world space, one in body space and one in an
    abstract space (the running one); only its snapshot says so.
    """

    def __init__(self) -> None:
        self.motor = MapView("m.motor", "motor", 2, 0, ((0, (0.5, -0.5)),), ())
        self.world = MapView("p.places", "world", 2, 7, ((4, (3.0, -4.0)), (7, (-5.0, 2.0))),
                             ((4, 7, 0.5),))
        self.body = MapView("p.cells", "body", 2, None, ((0, (1.0, 0.0)),), ())
        self.abstract = MapView("p.plan", "abstract", 3, 9,
                                ((2, (2.0, -4.0, 0.0)), (9, (-1.0, 1.0, 5.0))), ((2, 9, 1.0),))

    def snapshot(self, detail: str = "all") -> AgentView:
        field = FieldView("seek", ((0.0, 0.0),), (1.0,), "extrapolated", 1)
        return AgentView((
            LevelView("plugin", "my-planner", (self.world, self.body, self.abstract), "p.plan",
                      fields=(field,)),
            LevelView("motor", "motor", (self.motor,), "m.motor"),
        ), context="seek")


def drawn(controller: object, heading: float = 0.0) -> tuple[Scene, dict, dict]:
    """The state of the scene of a run at (1, 2) with ``controller``, after one frame."""
    now = SimpleNamespace(cycle=5, pose=(1.0, 2.0, heading), sensor=(),
                          snapshot=getattr(controller, "snapshot", None))
    scene = Scene(arena(bounded=True))
    vis = meshcat.Visualizer(window=OfflineWindow())
    scene.build(vis)
    frame = scene.frame(now, "all")
    scene.require(vis, frame)
    places, visible = scene.state(frame)
    return scene, places, visible


def test_a_plugin_level_is_drawn_from_its_snapshot() -> None:
    scene, places, visible = drawn(_PluginAgent(), heading=math.pi / 2)
    # world map: a pin at each node's vector, the firing node (7) large
    assert places["world/pins/p.places/0"].position == (3.0, -4.0, 0.0)
    assert places["world/pins/p.places/1"].position == (-5.0, 2.0, 0.0)
    assert places["world/pins/p.places/0"].scale == (0.6,) * 3
    assert places["world/pins/p.places/1"].scale == (1.0,) * 3
    # its edge 4 -> 7 lies between the pins, 0.07 to its right, 0.03 + 0.12 x 0.5 thick:
    # from (3, -4) to (-5, 2), length 10, turned by atan2(6, -8) - pi/2
    edge = places["world/pins/p.places/edges/0"]
    assert edge.scale == (0.09, 10.0, 0.09)
    assert edge.position == (round(-1.0 + 6 / 10 * 0.07, 3), round(-1.0 + 8 / 10 * 0.07, 3), 0.08)
    yaw = math.atan2(6.0, -8.0) - math.pi / 2
    assert edge.quaternion == (0.0, 0.0, round(math.sin(yaw / 2), 4), round(math.cos(yaw / 2), 4))
    # body map: the pin stands on the ring (radius 1.2) turned by the heading: (1, 0) -> up
    assert places["world/pins/p.cells/0"].position == (1.0, 3.2, 0.0)
    # panels stack as levels first run, top first: the plugin's (centre (15, 6)), then motor's
    # (centre (15, -5)); a 3-D abstract map is drawn by its first two components, fitted in
    # (the largest component 4 at the panel's reach of 3.4)
    assert places["insets/plugin/maps/p.plan/nodes/0"].position == (16.7, 2.6, 0.2)
    assert places["insets/plugin/maps/p.plan/nodes/1"].position == (14.15, 6.85, 0.2)
    assert places["insets/plugin/firing"] == places["insets/plugin/maps/p.plan/nodes/1"]
    assert "insets/plugin/maps/p.plan/edges/0" in places
    assert places["insets/motor/maps/m.motor/nodes/0"].position == (16.7, -6.7, 0.2)
    assert visible["insets/plugin/maps/p.plan"] and visible["insets/motor/maps/m.motor"]
    assert visible["labels/context/seek"] and visible["world/fields/seek/1"]
    # the field is the registered evaluation at the grid's vertices: 1 / (1 + distance)
    grid = scene.fields[("seek", 1)]
    assert grid.shape == (49, 49)
    assert grid[24, 24] == 1.0 and math.isclose(grid[0, 0], 1.0 / (1.0 + math.hypot(10, 10)))


def test_a_controller_without_a_snapshot_shows_the_world_and_the_robot_only() -> None:
    _, places, visible = drawn(SimpleNamespace(step=None))
    assert set(places) == {"world/robot"} and places["world/robot"].position == (1.0, 2.0, 0.0)
    assert visible == {}


def test_a_world_without_size_or_walls_is_drawn_over_its_home_and_targets() -> None:
    world = SimpleNamespace(home=(1.0, -2.0), targets=(Target(6.0, -3.0, 1.0),), radius=0.5)
    scene = Scene(world)
    window = OfflineWindow()
    scene.build(meshcat.Visualizer(window=window))
    assert scene.size == 2 * (6.0 + 4 * 0.5) and not scene.bounded
    assert COLORS["floor"] in colours_of(window.html())


def test_a_field_naming_an_unknown_evaluation_is_refused_naming_its_level_and_field() -> None:
    field = FieldView("seek", ((0.0, 0.0),), (1.0,), "nope", 1)
    controller = SimpleNamespace(snapshot=lambda detail="all": AgentView(
        (LevelView("plugin", "my-planner", fields=(field,)),), context="seek"))
    with pytest.raises(CogarchError, match=r"^level 'plugin', field 'seek': unknown evaluation "
                                           r"'nope' \(known: extrapolated"):
        drawn(controller)
