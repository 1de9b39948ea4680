"""What the viewer draws of a robot's senses: obstacles, range rays as they read, beacon bins,
and the prototypes of a map of readings where they fired."""

from __future__ import annotations

import base64
import math
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import meshcat
import numpy as np
import pytest
import umsgpack

from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.snapshot import AgentView, Detail, LevelView, MapView, wanted
from cogarch.sensors import SensedBody
from cogarch.sensors.beacons import BeaconsParams, BeaconsSensor
from cogarch.sensors.range import RangeParams, RangeSensor
from cogarch.viz.firing_places import FiringPlaces
from cogarch.viz.frame import Frame, MapFrame, placement_matrix
from cogarch.viz.offline import OfflineWindow
from cogarch.viz.paths import IterationPath
from cogarch.viz.plots import map_figure, paths_figure
from cogarch.viz.recording_state import frame_from, frame_state
from cogarch.viz.scene import Scene, scene_of
from cogarch.viz.senses import drawn_sensors, position_first, ray_ends
from cogarch.viz.senses_drawing import BIN_LENGTH, BIN_RING
from cogarch.worlds.arena import Arena

CLI = [sys.executable, "-c", "from cogarch.cli import main; main()"]


def _world() -> Arena:
    """An unbounded plane with one wall whose south face is y = 4 (x from -5 to 5), a box
    turned 30 degrees at (-6, -6), a blue target north of home and a red one to its east."""
    return Arena.from_mapping({
        "home": [0.0, 0.0], "size": 20.0,
        "obstacles": [{"at": [0.0, 4.2], "size": [10.0, 0.4]},
                      {"at": [-6.0, -6.0], "size": [2.0, 1.0], "angle": 30.0}],
        "targets": [{"at": [0.0, 8.0], "value": 1.0, "look": "blue"},
                    {"at": [3.0, 0.0], "value": -1.0, "look": "red"}],
    })


def _sensed(world: Arena, pose: tuple[float, float, float]) -> SensedBody:
    """A body standing at ``pose`` with four range rays and the beacons of four bins."""
    body = SimpleNamespace(pose=pose, max_step=0.1, sense=lambda: pose[:2])
    sensors = [("range", RangeSensor(RangeParams(rays=4, max_range=5.0), world=world)),
               ("beacons", BeaconsSensor(BeaconsParams(bins=4, max_range=10.0), world=world))]
    return SensedBody(body, sensors, RandomStream(0))  # type: ignore[arg-type]


def _far_end(places: dict[str, Any], path: str) -> tuple[float, float]:
    """Where the far end of the unit rod at ``path`` (a child of the robot) lies in the world
    (placements are rounded: positions to 3 digits, quaternions to 4, so within 1e-3)."""
    m = placement_matrix(places["world/robot"]) @ placement_matrix(places[path])
    x, y, _, _ = m @ np.array([0.5, 0.0, 0.0, 1.0])
    return (float(x), float(y))


def test_a_range_ray_is_drawn_from_the_robot_to_the_wall_it_reads() -> None:
    world = _world()
    pose = (1.0, 1.0, math.pi / 2)  # facing north, 3 below the wall's face
    body = _sensed(world, pose)
    readings = body.sense()
    assert readings[:4] == pytest.approx((3.0, 5.0, 5.0, 5.0))  # ahead, left, behind, right
    sensors = drawn_sensors(body)
    assert [(s.name, s.kind, s.start, s.stop) for s in sensors] == [
        ("range", "range", 0, 4), ("beacons", "beacons", 4, 12)]
    assert ray_ends(pose, sensors[0].angles, readings[:4])[0] == pytest.approx((1.0, 4.0))
    scene = Scene(world, sensors=sensors, position_first=False)
    places, _ = scene.state(Frame(cycle=1, pose=pose, senses=tuple(readings)))
    assert _far_end(places, "world/robot/senses/range/0") == pytest.approx((1.0, 4.0), abs=1e-3)
    east = _far_end(places, "world/robot/senses/range/3")  # nothing within reach: max_range
    assert east == pytest.approx((6.0, 1.0), abs=1e-3)


def test_a_compass_ray_keeps_its_world_direction_whatever_the_heading() -> None:
    world = _world()
    pose = (1.0, 1.0, math.pi / 2)  # facing north; compass ray 0 points east, ray 1 north
    body = SimpleNamespace(pose=pose, max_step=0.1, sense=lambda: pose[:2])
    sensor = RangeSensor(RangeParams(rays=4, max_range=5.0, frame="compass"), world=world)
    sensed = SensedBody(body, [("range", sensor)], RandomStream(0))  # type: ignore[arg-type]
    readings = sensed.sense()
    assert readings == pytest.approx((5.0, 3.0, 5.0, 5.0))
    (drawn,) = drawn_sensors(sensed)
    assert ray_ends(pose, drawn.angles, readings, drawn.frame)[1] == pytest.approx((1.0, 4.0))
    places, _ = Scene(world, sensors=(drawn,)).state(Frame(1, pose, senses=tuple(readings)))
    north = _far_end(places, "world/robot/senses/range/1")
    assert north == pytest.approx((1.0, 4.0), abs=1e-3)
    assert _far_end(places, "world/robot/senses/range/0") == pytest.approx((6.0, 1.0), abs=1e-3)


def test_a_beacon_bin_is_as_long_as_its_reading_and_points_at_its_sector() -> None:
    world = _world()
    pose = (0.0, 0.0, 0.0)  # facing east: the red target 3 ahead, the blue one 8 to the left
    body = _sensed(world, pose)
    readings = body.sense()[4:]
    assert readings == pytest.approx((0.0, 0.2, 0.0, 0.0, 0.7, 0.0, 0.0, 0.0))  # blue, red
    scene = Scene(world, sensors=drawn_sensors(body), position_first=False)
    places, _ = scene.state(Frame(cycle=1, pose=pose, senses=tuple(body.sense())))
    red = places["world/robot/senses/beacons/red/0"]
    assert red.scale[0] == pytest.approx(0.7 * BIN_LENGTH)
    assert _far_end(places, "world/robot/senses/beacons/red/0") == pytest.approx(
        (BIN_RING + 0.7 * BIN_LENGTH, 0.0), abs=1e-3)
    assert _far_end(places, "world/robot/senses/beacons/blue/1") == pytest.approx(
        (0.0, BIN_RING + 0.2 * BIN_LENGTH), abs=1e-3)
    assert places["world/robot/senses/beacons/blue/0"].scale[0] == 0.0  # nothing blue ahead


def _commands(page: str) -> list[dict[str, Any]]:
    """Every meshcat command of a page, decoded."""
    return [umsgpack.unpackb(base64.b64decode(blob))
            for blob in re.findall(r'^"([A-Za-z0-9+/=]+)",?$', page, flags=re.M)]


def _obstacles_in(page: str) -> dict[str, tuple[list[float], list[float]]]:
    """The size of each obstacle box the page draws, and its transform, by path."""
    sizes, moves = {}, {}
    for c in _commands(page):
        path = c.get("path", "")
        if "/world/obstacles/" not in path:
            continue
        if c["type"] == "set_object":
            geom = c["object"]["geometries"][0]
            sizes[path] = [geom["width"], geom["height"], geom["depth"]]
        elif c["type"] == "set_transform":
            moves[path] = list(c["matrix"])
    return {path: (sizes[path], moves[path]) for path in sizes}


def test_the_scene_draws_every_obstacle_as_a_box_at_its_place_and_angle() -> None:
    window = OfflineWindow()
    Scene(_world()).build(meshcat.Visualizer(window=window))
    drawn = _obstacles_in(window.html())
    assert sorted(drawn) == ["/meshcat/cogarch/world/obstacles/0",
                             "/meshcat/cogarch/world/obstacles/1"]
    size, matrix = drawn["/meshcat/cogarch/world/obstacles/1"]
    assert size == pytest.approx([2.0, 1.0, 0.5])
    m = np.array(matrix).reshape(4, 4).T  # column-major
    assert m[:3, 3] == pytest.approx([-6.0, -6.0, 0.25])
    assert math.degrees(math.atan2(m[1, 0], m[0, 0])) == pytest.approx(30.0, abs=0.05)


def test_a_prototype_of_a_map_of_readings_is_drawn_at_the_mean_place_where_it_fired() -> None:
    places = FiringPlaces()
    places.add("blue.sensor", 3, 1.0, 2.0)
    places.add("blue.sensor", 3, 3.0, 6.0)
    assert places.mean("blue.sensor", 3) == (2.0, 4.0) and places.mean("blue.sensor", 4) is None
    content = MapFrame("sensor", "blue.sensor", "world", ((3, 0.9, 0.1), (4, 0.5, 0.5)),
                       ((3, 4, 1.0),))
    assert places.placed(content).nodes == ((3, 2.0, 4.0),)  # 4 never fired: not drawn
    assert places.placed(content).edges == ()
    view = MapView("blue.sensor", "world", 2, 4, ((3, (0.9, 0.1)), (4, (0.5, 0.5))), ((3, 4, 1.0),))
    shown = places.placed_view(view)  # as map.png draws it
    assert (shown.nodes, shown.edges, shown.firing) == (((3, (2.0, 4.0)),), (), None)


def test_where_prototypes_fired_and_what_the_senses_read_go_through_a_checkpoint() -> None:
    places = FiringPlaces()
    for x, y in ((1.0, 2.0), (3.0, 6.0)):
        places.add("blue.sensor", 3, x, y)
    places.add("red.sensor", 0, -1.5, 0.5)
    back = FiringPlaces()
    back.restore(Fields(places.state(), "places"))
    assert back.sums == places.sums and back.mean("blue.sensor", 3) == (2.0, 4.0)
    frame = Frame(cycle=7, pose=(1.0, 1.0, 0.5), senses=(3.0, 5.0, 0.2))
    assert frame_from(Fields(frame_state(frame), "sample")) == frame
    older = frame_state(frame)
    del older["senses"]  # a recording made before the senses were drawn
    assert frame_from(Fields(older, "sample")).senses == ()


class _Readings:
    """An agent with one map of readings whose firing node the test sets."""

    def __init__(self, space: str) -> None:
        self.firing, self.space = 3, space

    def snapshot(self, detail: Detail = "all") -> AgentView:
        nodes = ((3, (0.9, 0.1)), (4, (0.5, 0.5))) if wanted(detail, True) else None
        view = MapView("blue.sensor", self.space, 2, self.firing, nodes, () if nodes else None)
        return AgentView((LevelView("sensor", "learned-sensor", (view,), "blue.sensor"),))


@pytest.mark.parametrize("space", ["world", "abstract"])
def test_the_scene_tracks_where_each_prototype_fires_only_without_the_position_first(
        space: str) -> None:
    world = _world()
    agent = _Readings(space)
    body = _sensed(world, (1.0, 2.0, 0.0))
    now = SimpleNamespace(cycle=0, world=world, sensor=(), snapshot=agent.snapshot,
                          body=body, pose=body.pose)
    scene = scene_of(now, 8)
    assert not scene.position_first and len(scene.sensors) == 2
    scene.track(now)
    now.pose = (3.0, 6.0, 0.0)
    scene.track(now)
    agent.firing = 4
    now.pose = (-5.0, -5.0, 0.0)
    scene.track(now)
    window = OfflineWindow()
    vis = meshcat.Visualizer(window=window)
    scene.build(vis)
    frame = scene.frame(now, "all")
    (content,) = frame.maps
    assert content.nodes == ((3, 2.0, 4.0), (4, -5.0, -5.0))
    scene.require(vis, frame)
    shown, _ = scene.state(frame)
    pins = sorted(p.position[:2] for k, p in shown.items() if k.startswith("world/pins/"))
    assert pins == [(-5.0, -5.0), (2.0, 4.0)]

    positional = Scene(world, position_first=True)  # a map of places: drawn at its vectors
    positional.track(now)
    assert positional.places.sums == {}
    assert positional.frame(now, "all").maps[0].nodes == ((3, 0.9, 0.1), (4, 0.5, 0.5))


def test_a_body_senses_its_position_first_only_with_the_position_sensor_first() -> None:
    world = _world()
    assert position_first(SimpleNamespace(pose=(0.0, 0.0, 0.0)))  # no declared sensors
    assert not position_first(_sensed(world, (0.0, 0.0, 0.0)))


def test_map_and_paths_pictures_draw_the_obstacles() -> None:
    world = _world()
    view = MapView("blue.sensor", "world", 2, 3, ((3, (2.0, 4.0)),), ())
    for fig in (map_figure([], [view], world.obstacles),
                paths_figure(world, [(IterationPath(1, [(0.0, 0.0), (1.0, 1.0)], [0, 1]),
                                      "only")])):
        boxes = {p.get_gid(): p for ax in fig.axes for p in ax.patches
                 if (p.get_gid() or "").startswith("obstacle-")}
        assert sorted(boxes) == ["obstacle-0", "obstacle-1"]
        corners = boxes["obstacle-0"].get_corners()
        assert sorted(map(tuple, corners.round(6).tolist())) == [
            (-5.0, 4.0), (-5.0, 4.4), (5.0, 4.0), (5.0, 4.4)]


@pytest.mark.slow
def test_a_run_among_obstacles_writes_a_replay_with_its_boxes_and_rays(tmp_path: Path) -> None:
    here = Path(__file__).resolve().parents[1]
    agent = tmp_path / "agent.toml"
    agent.write_text(f'''extends = "thesis"

[[body.sensors]]
kind = "position"

[[body.sensors]]
kind = "range"
rays = 4

[world]
{(here / "examples" / "world-wall.toml").read_text().split("[world]", 1)[1]}
''')
    done = subprocess.run(
        [*CLI, "run", str(agent), "--body", "kinematic", "--quiet", "--iterations", "1",
         "--set", "run.max_cycles=200", "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=240,
    )
    assert done.returncode in (0, 3), done.stderr
    page = (tmp_path / "out" / "replay.html").read_text()
    drawn = _obstacles_in(page)
    assert list(drawn) == ["/meshcat/cogarch/world/obstacles/0"]
    assert drawn["/meshcat/cogarch/world/obstacles/0"][0] == pytest.approx([12.0, 0.4, 0.5])
    commands = _commands(page)
    rays = sorted(c["path"] for c in commands if c["type"] == "set_object"
                  and "/world/robot/senses/range/" in c["path"])
    assert rays == [f"/meshcat/cogarch/world/robot/senses/range/{i}" for i in range(4)]
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    ray = next(a for a in animation["animations"] if a["path"] == rays[0])
    lengths = next(t for t in ray["clip"]["tracks"] if t["name"] == ".scale")
    assert len(lengths["times"]) > 2  # the ray's length changes as the robot moves
