"""The sensors: readings against geometry worked out by hand, on both bodies; the agent file's
``[[body.sensors]]``; the position hidden from agents that do not sense it."""

from __future__ import annotations

import importlib.metadata as metadata
import math
from pathlib import Path
from typing import Any

import pytest

from cogarch.bodies.base import Pose
from cogarch.bodies.dart import DartBody
from cogarch.bodies.kinematic import KinematicBody
from cogarch.compose.build import build_runner, build_sensed_body
from cogarch.compose.config import load_config
from cogarch.core.errors import CogarchError, ConfigError
from cogarch.core.rng import RandomStream
from cogarch.levels.signal import Feedback, Percept
from cogarch.plugins import Registry
from cogarch.run.runner import Runner
from cogarch.sensors import SensedBody, Space
from cogarch.sensors.base import SensorParams
from cogarch.sensors.beacons import BeaconsParams, BeaconsSensor
from cogarch.sensors.bumper import BumperSensor
from cogarch.sensors.heading import HeadingSensor
from cogarch.sensors.odometry import OdometrySensor
from cogarch.sensors.position import PositionSensor
from cogarch.sensors.range import RangeParams, RangeSensor
from cogarch.testing import check_sensor
from cogarch.testing.sensors import sensor_world
from cogarch.worlds.arena import Arena

EXAMPLES = Path(__file__).parents[1] / "examples"
LEARNED = EXAMPLES / "learned.toml"
BUILT_IN = {"position": PositionSensor, "heading": HeadingSensor, "range": RangeSensor,
            "beacons": BeaconsSensor, "bumper": BumperSensor, "odometry": OdometrySensor}


def _world(**extra: Any) -> Arena:
    """Home at the origin, a 2 x 2 box centred at (5, 0) (its west face at x = 4), a bounded
    20 x 20 square, good targets looking "blue" and a harmful one "red"."""
    table: dict[str, Any] = {
        "home": [0.0, 0.0], "home_look": "white", "size": 20.0, "bounded": True,
        "obstacles": [{"at": [5.0, 0.0], "size": [2.0, 2.0]}],
        "targets": [{"at": [0.0, 6.0], "value": 1.0, "look": "blue"},
                    {"at": [-3.0, -4.0], "value": 1.0, "look": "blue"},
                    {"at": [-8.0, 0.0], "value": -1.0, "look": "red"}],
    }
    table.update(extra)
    return Arena.from_mapping(table)


def _at(x: float, y: float, heading: float) -> KinematicBody:
    body = KinematicBody()
    body.reset(0, Pose(x, y, heading))
    return body


@pytest.mark.parametrize("kind", sorted(BUILT_IN))
def test_each_built_in_sensor_conforms(kind: str) -> None:
    check_sensor(BUILT_IN[kind])


def test_the_conformance_check_refuses_an_absolute_reading_that_claims_to_be_egocentric() -> None:
    class Compass(HeadingSensor):
        def read(self, body: Any) -> tuple[float, float]:
            return (math.tanh(body.pose[0] / 100.0), 0.0)  # the x coordinate, squashed

    with pytest.raises(AssertionError, match=r"moved by .* a reading changed"):
        check_sensor(Compass)


def test_range_rays_read_the_box_face_the_walls_and_their_cap() -> None:
    world = _world()
    sensor = RangeSensor(RangeParams(rays=4, max_range=8.0), world=world)
    assert sensor.space.names == ("ray+0", "ray+90", "ray+180", "ray-90")
    # at (1, 0.5) facing +x: the box's face x = 4 at 3; left the wall y = 10 at 9.5, capped at
    # 8; behind the wall x = -10 at 11, capped; right the wall y = -10 at 10.5, capped
    assert sensor.read(_at(1.0, 0.5, 0.0)) == pytest.approx([3.0, 8.0, 8.0, 8.0])
    # facing +y from (5, -6): ahead the box's face y = -1 at 5; left (-x) the wall at 15 -> 8
    assert sensor.read(_at(5.0, -6.0, math.pi / 2)) == pytest.approx([5.0, 8.0, 4.0, 5.0])


def test_in_the_compass_frame_rays_and_beacons_read_the_same_whichever_way_the_robot_faces(
        ) -> None:
    world = _world()
    rays = RangeSensor(RangeParams(rays=4, max_range=8.0, frame="compass"), world=world)
    beacons = BeaconsSensor(BeaconsParams(bins=4, max_range=10.0, frame="compass"),
                            world=world)
    for heading in (0.0, 1.0, math.pi / 2, -2.5):
        # at (1, 0.5): east the box's face x = 4 at 3, north and west and south capped at 8
        assert rays.read(_at(1.0, 0.5, heading)) == pytest.approx([3.0, 8.0, 8.0, 8.0])
        # from (0, 1): blue (0, 6) north at 5; blue (-3, -4) at atan2(-5, -3) = -121 deg, in
        # the south bin (centred at -90, from -135 to -45); red (-8, 0) west at hypot(8, 1);
        # home (0, 0) south at 1
        assert beacons.read(_at(0.0, 1.0, heading)) == pytest.approx(
            [0.0, 0.5, 0.0, 1 - math.hypot(3, 5) / 10,
             0.0, 0.0, 1 - math.hypot(8, 1) / 10, 0.0,
             0.0, 0.0, 0.0, 0.9])
    assert rays.space.names == ("ray+0", "ray+90", "ray+180", "ray-90")  # from +x, not ahead


def test_range_rays_meet_a_turned_box_at_its_corner() -> None:
    world = _world(obstacles=[{"at": [5.0, 0.0], "size": [2.0, 2.0], "angle": 45.0}])
    sensor = RangeSensor(RangeParams(rays=1), world=world)
    assert sensor.read(_at(0.0, 0.0, 0.0)) == pytest.approx([5.0 - math.sqrt(2.0)])


def test_a_narrow_field_of_view_spreads_its_rays_across_it() -> None:
    sensor = RangeSensor(RangeParams(rays=3, fov=90.0), world=_world())
    assert sensor.space.names == ("ray-45", "ray+0", "ray+45")
    # from (1, 0) facing +x: +45 deg meets the box's corner (4, 1)? no, y = 3 at x = 4: it misses
    d = sensor.read(_at(1.0, 0.0, 0.0))
    assert d[1] == pytest.approx(3.0) and d[2] == pytest.approx(5.0)  # capped at max_range


def test_beacons_read_each_look_in_its_bin_as_nearness() -> None:
    world = _world()
    sensor = BeaconsSensor(BeaconsParams(bins=4, max_range=10.0), world=world)
    assert sensor.looks == ("blue", "red", "white")  # every look of the world, sorted
    assert sensor.space.names[:4] == ("blue+0", "blue+90", "blue+180", "blue-90")
    # from (0, 1) facing +y, bins centred ahead, left, behind, right (90 degrees each):
    # blue (0, 6) ahead at 5; blue (-3, -4) at 149 deg, behind, hypot(3, 5) away;
    # red (-8, 0) at 97 deg, on the left, hypot(8, 1) away; home (0, 0) behind at 1
    got = sensor.read(_at(0.0, 1.0, math.pi / 2))
    assert got == pytest.approx([0.5, 0.0, 1 - math.hypot(3, 5) / 10, 0.0,
                                 0.0, 1 - math.hypot(8, 1) / 10, 0.0, 0.0,
                                 0.0, 0.0, 0.9, 0.0])


def test_linear_beacons_share_each_thing_between_the_two_bins_that_flank_its_bearing() -> None:
    sensor = BeaconsSensor(BeaconsParams(bins=4, max_range=10.0, spread="linear"), world=_world())
    # the things of the test above, from (0, 1) facing +y: in the robot's frame blue (-3, -4)
    # lies at atan2(3, -5) = 149.04 deg, between the bins at 90 and 180; red (-8, 0) at
    # atan2(8, -1) = 97.13 deg; blue (0, 6) and home, straight ahead and behind, on centres
    blue, red = math.degrees(math.atan2(3, -5)), math.degrees(math.atan2(8, -1))
    near_blue, near_red = 1 - math.hypot(3, 5) / 10, 1 - math.hypot(8, 1) / 10
    up_blue, up_red = (blue - 90) / 90, (red - 90) / 90
    got = sensor.read(_at(0.0, 1.0, math.pi / 2))
    assert got == pytest.approx([0.5, near_blue * (1 - up_blue), near_blue * up_blue, 0.0,
                                 0.0, near_red * (1 - up_red), near_red * up_red, 0.0,
                                 0.0, 0.0, 0.9, 0.0])
    # turning by less than a bin moves the readings by little: smooth, where sectors jump
    sector = BeaconsSensor(BeaconsParams(bins=4, max_range=10.0), world=_world())
    turn = math.radians(2.0)
    for spread, sensor_of in (("linear", sensor), ("sector", sector)):
        a = sensor_of.read(_at(0.0, 1.0, math.pi / 4 + turn / 2))
        b = sensor_of.read(_at(0.0, 1.0, math.pi / 4 - turn / 2))
        step = math.dist(a, b)
        assert (step < 0.05) if spread == "linear" else (step > 0.4), (spread, step)


def test_beacons_see_the_looks_they_name_in_that_order_and_obstacles_may_hide_them() -> None:
    world = _world()
    only = BeaconsSensor(BeaconsParams(bins=1, looks=("red", "blue")), world=world)
    assert only.space.names == ("red+0", "blue+0")
    assert only.read(_at(0.0, 0.0, 0.0)) == pytest.approx([1 - 8 / 20, 1 - 5 / 20])
    see = BeaconsSensor(BeaconsParams(bins=1, looks=("blue",)), world=world)
    hide = BeaconsSensor(BeaconsParams(bins=1, looks=("blue",), occlusion=True), world=world)
    # from (8, -1) the line to blue (0, 6) crosses the box's east face x = 6 at y = 0.75: the
    # farther blue (-3, -4) passes below the box, and is what an occluded sensor sees
    body = _at(8.0, -1.0, 0.0)
    assert see.read(body) == pytest.approx([1 - math.hypot(8, 7) / 20])
    assert hide.read(body) == pytest.approx([1 - math.hypot(11, 3) / 20])
    body = _at(7.0, 0.0, 0.0)  # both lines cross the face x = 6 (at y 0.86 and -0.4)
    assert see.read(body) == pytest.approx([1 - math.hypot(7, 6) / 20])
    assert hide.read(body) == [0.0]


def test_beacons_refuse_a_look_no_thing_has_and_a_world_without_looks() -> None:
    with pytest.raises(ConfigError) as info:
        BeaconsSensor(BeaconsParams(looks=("green",)), world=_world(), path="body.sensors[1]")
    assert str(info.value) == (
        "body.sensors[1].looks[0]: no thing of the world has the look 'green', so no sensor can "
        "see it (the world's looks: blue, red, white)"
    )
    plain = Arena.from_mapping({"targets": [{"at": [3.0, 0.0]}]})
    with pytest.raises(ConfigError, match=r"^body.sensors\[0\]: the world has no looks to see"):
        BeaconsSensor(world=plain, path="body.sensors[0]")


def test_the_bumper_reads_the_side_an_obstacle_or_wall_touches() -> None:
    world = _world()
    sensor = BumperSensor(world=world)  # 4 bins, touching within 0.3 + 0.05
    assert sensor.read(_at(3.7, 0.0, 0.0)) == [1.0, 0.0, 0.0, 0.0]  # the face 0.3 ahead
    assert sensor.read(_at(3.7, 0.0, math.pi / 2)) == [0.0, 0.0, 0.0, 1.0]  # on its right
    assert sensor.read(_at(3.6, 0.0, 0.0)) == [0.0, 0.0, 0.0, 0.0]  # 0.4 away
    assert sensor.read(_at(-9.7, 9.7, 0.0)) == [0.0, 1.0, 1.0, 0.0]  # a corner of the walls


def test_heading_and_odometry_read_the_compass_and_the_wheels() -> None:
    body = _at(0.0, 0.0, math.pi / 3)
    assert HeadingSensor().read(body) == pytest.approx((0.5, math.sqrt(3) / 2))
    body.apply([0.25, -0.5])
    assert OdometrySensor().read(body) == (0.25, -0.5)


def _sensed(sensors: list[tuple[str, Any]], body: Any = None, seed: int = 0) -> SensedBody:
    return SensedBody(body or _at(1.0, 0.5, 0.0), sensors, RandomStream(seed))


def test_the_sensor_vector_is_the_concatenation_in_order_with_prefixed_names() -> None:
    world = _world()
    body = _sensed([("front", RangeSensor(RangeParams(rays=1), world=world)),
                    ("compass", HeadingSensor()), ("where", PositionSensor())])
    assert body.sense() == pytest.approx((3.0, 1.0, 0.0, 1.0, 0.5))
    assert body.space.names == ("front.ray+0", "compass.cos", "compass.sin", "where.x", "where.y")
    assert body.layout == (("front", 0, 1), ("compass", 1, 3), ("where", 3, 5))
    assert body.positional and body.position_slice == (3, 5)
    assert not _sensed([("compass", HeadingSensor())]).positional


def test_noise_is_seeded_by_the_run_stream_and_clipped_to_the_bounds() -> None:
    world = _world()

    def noisy(seed: int) -> tuple[float, ...]:
        params = RangeParams(rays=8, max_range=3.0, noise="gaussian", noise_scale=0.5)
        return _sensed([("range", RangeSensor(params, world=world))], seed=seed).sense()

    clean = RangeSensor(RangeParams(rays=8, max_range=3.0), world=world).read(_at(1.0, 0.5, 0.0))
    assert noisy(3) == noisy(3) and noisy(3) != noisy(4)
    assert noisy(3) != pytest.approx(tuple(clean))
    assert all(0.0 <= v <= 3.0 for v in noisy(3))
    params = SensorParams(noise="uniform", noise_scale=0.01)
    compass = _sensed([("heading", HeadingSensor(params))]).sense()
    assert compass == pytest.approx((1.0, 0.0), abs=0.0101) and compass[0] <= 1.0


def test_a_sensor_the_body_cannot_feed_is_refused() -> None:
    class Stone:
        max_step = 0.1
        pose = Pose(0.0, 0.0, 0.0)

    with pytest.raises(ConfigError) as info:
        _sensed([("odometry", OdometrySensor())], body=Stone())
    assert str(info.value) == (
        "body.sensors[0].kind: OdometrySensor reads the body's actuated, which body Stone does "
        "not report"
    )


def test_the_same_sensors_read_the_same_on_both_bodies_and_as_geometry_says_on_dart() -> None:
    world = _world()
    sensors = [("range", RangeSensor(RangeParams(rays=16), world=world)),
               ("beacons", BeaconsSensor(world=world)), ("bumper", BumperSensor(world=world))]
    pose = Pose(2.0, 0.3, 0.1)
    readings = []
    for body in (KinematicBody(), DartBody()):
        body.set_obstacles(world.obstacles, world.robot_radius)
        body.reset(0, pose)
        readings.append(_sensed(sensors, body).sense())
    assert readings[0] == readings[1]
    dart = DartBody()
    dart.set_obstacles(world.obstacles, world.robot_radius)
    dart.reset(0, Pose(1.0, 0.0, 0.0))
    ahead = RangeSensor(RangeParams(rays=1, max_range=10.0), world=world)
    for _ in range(200):  # drive at the box's face x = 4: the chassis stops against it
        dart.apply([0.6, 0.6])
    x, y, h = dart.pose
    assert 3.7 < x < 4.0 and abs(y) < 0.5  # the front of the chassis is 0.15 ahead of the axle
    # the ray straight ahead meets the face x = 4 at (4 - x) / cos(h): within 1e-9
    assert ahead.read(dart)[0] == pytest.approx((4.0 - x) / math.cos(h), abs=1e-9)


def test_moving_the_whole_world_leaves_the_egocentric_readings_as_they_were() -> None:
    readings = []
    for shift in ((0.0, 0.0), (250.0, -1000.0)):
        world = sensor_world(shift)  # walls made of four boxes, a turned box, three looks
        sensors = [("range", RangeSensor(world=world)), ("beacons", BeaconsSensor(world=world)),
                   ("bumper", BumperSensor(world=world)), ("heading", HeadingSensor())]
        body = _at(shift[0] + 2.2, shift[1] + 1.1, 0.7)
        readings.append(_sensed(sensors, body).sense())
    assert readings[1] == pytest.approx(readings[0], abs=1e-9)
    assert any(0.0 < v < 1.0 for v in readings[0][16:64])  # the beacons see something


def _sensors(*kinds: str) -> str:
    return "body.sensors=[" + ", ".join(f'{{kind = "{k}"}}' for k in kinds) + "]"


def test_the_percept_carries_each_sensor_and_the_position_only_when_it_is_sensed() -> None:
    seen: list[Percept] = []

    class Watch:
        def step(self, percept: Percept, feedback: Feedback) -> list[float]:
            seen.append(percept)
            return [0.5, 0.4]

    for kinds, positional in ((("range", "position"), True), (("range", "heading"), False)):
        config = load_config(LEARNED, ["body.kind=kinematic", _sensors(*kinds)])
        rng = RandomStream(0)
        runner = Runner(Watch(), build_sensed_body(config, rng), config.world, rng, max_cycles=3)
        runner.run(1)
        last = seen[-1]
        assert len(last.channel("sensors.range") or ()) == 16
        if positional:
            assert last.pose is not None and last.position == last.channel("sensors.position")
            assert last.position == pytest.approx(last.pose[:2])
        else:
            assert last.pose is None and last.channel("position") is None
            assert last.channel("sensors.heading") == pytest.approx(
                (math.cos(last.channel("heading")[0]), math.sin(last.channel("heading")[0])))


def test_a_declared_position_sensor_runs_the_default_agent_cycle_for_cycle() -> None:
    results = []
    for extra in ([], [_sensors("position")]):
        config = load_config(None, ["body.kind=kinematic", "run.max_cycles=800", *extra])
        results.append([(r.cycles, r.optimal_cycles) for r in build_runner(config).run(2)
                        .iterations])
    assert results[0] == results[1]


@pytest.mark.parametrize(
    ("path", "overrides", "message"),
    [
        (None, [_sensors("range")],
         "levels.context: kind 'hand-made-contexts' needs the position (it evaluates the "
         "position among the world's points), and no sensor of body.sensors senses it (add "
         '{ kind = "position" })'),
        (None, ["world.position_visible=false"],
         "levels.context: kind 'hand-made-contexts' needs the position (it evaluates the "
         "position among the world's points), and world.position_visible = false hides it"),
        (None, ['levels.context.points="learned"', 'levels.sensor.prototypes="points"',
         "world.position_visible=false"],
         "levels.sensor: kind 'hand-made-sensor' needs the position (its prototypes are the "
         "world's points), and world.position_visible = false hides it"),
        (LEARNED, ["world.position_visible=false"],
         "body.sensors: none declared, so the body senses its position (the default), which "
         "world.position_visible = false hides: declare [[body.sensors]] without it"),
        (LEARNED, ["world.position_visible=false", _sensors("range", "position")],
         "body.sensors[1].kind: 'position' senses the position, which world.position_visible = "
         "false hides"),
        (LEARNED, ['body.sensors=[{kind = "range"}, {kind = "range"}]'],
         "body.sensors[1].name: 'range' already names body.sensors[0]; give this sensor a name of "
         "its own"),
        (LEARNED, ['body.sensors=[{kind = "rang"}]'],
         "body.sensors[0].kind: unknown sensor 'rang'; did you mean 'range'? (known: beacons, "
         "bumper, heading, odometry, position, range)"),
        (LEARNED, ['body.sensors=[{kind = "range", rays = 4.5}]'],
         "body.sensors[0].rays: must be an integer (got 4.5)"),
        (LEARNED, ["body.sensors=[]"],
         "body.sensors: must be a list of 1 to 32 tables like { kind = \"range\" } (got [])"),
        (LEARNED, ['body.sensors=[{kind = "beacons", looks = ["blue"]}]'],
         "body.sensors[0].looks[0]: no thing of the world has the look 'blue', so no sensor can "
         "see it (the world's looks: none)"),
    ],
)
def test_the_agent_file_is_refused_before_the_run_in_one_line(
    path: Path | None, overrides: list[str], message: str
) -> None:
    with pytest.raises(CogarchError) as info:
        load_config(path, overrides)
    assert str(info.value) == message


def test_levels_that_sense_nothing_of_the_plane_take_a_hidden_position() -> None:
    config = load_config(None, ['levels.context.points="learned"',
                                'levels.sensor.prototypes="context"',
                                "world.position_visible=false", _sensors("range", "bumper")])
    assert [s.kind for s in config.sensors] == ["range", "bumper"]


def test_cogarch_registers_its_sensors_by_entry_point() -> None:
    """Needs the installed metadata of this checkout (``pip install -e .``)."""
    specs = {s.id: s for s in Registry(metadata.distributions()).specs("sensor")
             if s.distribution == "cogarch"}
    assert set(specs) == set(BUILT_IN)
    for kind, cls in BUILT_IN.items():
        assert specs[kind].entry_point == f"{cls.__module__}:{cls.__name__}"


def test_a_space_refuses_parts_of_other_lengths_and_reversed_bounds() -> None:
    with pytest.raises(ValueError, match="as long as each other"):
        Space(("a", "b"), (0.0,), (1.0, 1.0), ("m", "m"))
    with pytest.raises(ValueError, match=r"'a' has low 2\.0 above high 1\.0"):
        Space(("a",), (2.0,), (1.0,), ("m",))
