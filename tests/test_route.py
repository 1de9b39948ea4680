"""The way round what the rays show: rays and odometry read back, the free-space grid and the
``around`` route, each against values worked out by hand."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from cogarch.bodies.kinematic import KinematicBody
from cogarch.core.errors import CheckpointError, ConfigError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.free_space import FreeSpace
from cogarch.levels.route import AroundParams, AroundRoute, StraightRoute
from cogarch.levels.seen_contexts import SeenContexts, SeenContextsParams
from cogarch.levels.signal import HIDDEN, Feedback, Percept, Signal
from cogarch.plugins import registry
from cogarch.sensors.beacons import BeaconsParams, BeaconsSensor
from cogarch.sensors.odometry import OdometrySensor
from cogarch.sensors.range import RangeParams, RangeSensor
from cogarch.sensors.seen import Moving, Ranging, Ray, Seen
from cogarch.worlds.arena import Arena


def _world() -> Arena:
    return Arena.from_mapping({"home": [0.0, 0.0], "home_look": "white", "size": 40.0,
                               "targets": [{"at": [6.0, 0.0], "value": 1.0, "look": "blue"}]})


def test_range_rays_end_where_they_read_in_the_compass_frame() -> None:
    # Four rays in the robot's frame (0, 90, 180, -90 degrees), the robot facing +y: they
    # point +y, -x, -y and +x. The last reads its full range, 5: it met nothing.
    sensor = RangeSensor(RangeParams(rays=4, max_range=5.0), world=_world())
    rays = sensor.rays([1.0, 2.0, 3.0, 5.0], math.pi / 2)
    ends = [(r.dx, r.dy, r.hit) for r in rays]
    expected = [(0.0, 1.0, True), (-2.0, 0.0, True), (0.0, -3.0, True), (5.0, 0.0, False)]
    for (dx, dy, hit), (ex, ey, eh) in zip(ends, expected, strict=True):
        assert (dx, dy) == pytest.approx((ex, ey), abs=1e-12) and hit is eh
    assert isinstance(sensor, Ranging)


def test_the_odometry_says_how_far_the_robot_went_on_the_middle_heading() -> None:
    # Wheels at 1 and 0.5 of full speed, stride 0.1: 0.075 along the heading midway
    # between 0 and 90 degrees, 45 degrees.
    odo = OdometrySensor(stride=0.1)
    dx, dy = odo.moved([1.0, 0.5], 0.0, math.pi / 2)
    assert (dx, dy) == pytest.approx((0.075 / math.sqrt(2), 0.075 / math.sqrt(2)))
    # across the turn from 170 to -170 degrees the middle is 180, not 0
    dx, dy = odo.moved([1.0, 1.0], math.radians(170.0), math.radians(-170.0))
    assert (dx, dy) == pytest.approx((-0.1, 0.0), abs=1e-12)
    assert isinstance(odo, Moving)


def test_odometry_without_a_stride_is_refused_naming_the_sensor() -> None:
    with pytest.raises(ConfigError, match=r"body\.sensors\[2\].*max_step"):
        OdometrySensor(path="body.sensors[2]").moved([1.0, 1.0], 0.0, 0.0)


def test_adding_up_the_odometry_follows_the_kinematic_body_exactly_in_free_space() -> None:
    body = KinematicBody()
    body.reset(0, (3.0, -2.0, 0.4))
    odo = OdometrySensor(stride=body.max_step)
    rng = np.random.default_rng(7)
    at, heading = np.zeros(2), 0.4
    for _ in range(300):
        body.apply(rng.uniform(-1.0, 1.0, 2).tolist())
        after = body.pose[2]
        at += odo.moved(odo.read(body), heading, after)
        heading = after
    assert at == pytest.approx(np.array(body.pose[:2]) - (3.0, -2.0), abs=1e-9)


def test_a_ray_blocks_where_it_met_something_and_nothing_else() -> None:
    space = FreeSpace(cell=0.5, clearance=0.0, extent=10.0)
    space.look([Ray(2.2, 0.0, True), Ray(0.0, 3.0, False)])
    blocked = {tuple(c) for c in np.argwhere(space.blocked)}
    assert blocked == {space.cell_of((2.2, 0.0))}  # the ray of full range blocks nothing
    space.move(0.5, 0.0)
    space.look([Ray(2.7, 0.0, True)])  # crossing the first end does not clear it
    assert {tuple(c) for c in np.argwhere(space.blocked)} == {space.cell_of((2.2, 0.0)),
                                                              space.cell_of((3.2, 0.0))}


def test_neighbouring_rays_join_when_they_met_one_surface_within_join() -> None:
    # Two rays meeting x = 3 at y = 0 and y = 1 (1 apart) join; at y = 0 and y = 2 they do not.
    space = FreeSpace(cell=0.25, clearance=0.0, extent=10.0, join=1.5)
    space.look([Ray(3.0, 0.0, True), Ray(3.0, 1.0, True)])
    between = {space.cell_of((3.0, y)) for y in np.arange(0.0, 1.0, 0.125)}
    assert between <= {tuple(c) for c in np.argwhere(space.blocked)}
    apart = FreeSpace(cell=0.25, clearance=0.0, extent=10.0, join=1.5)
    apart.look([Ray(3.0, 0.0, True), Ray(3.0, 2.0, True)])
    assert int(apart.blocked.sum()) == 2


def test_a_cell_is_forgotten_memory_looks_after_a_ray_last_met_it() -> None:
    space = FreeSpace(cell=0.5, clearance=0.0, extent=10.0, memory=3)
    space.look([Ray(2.2, 0.0, True)])
    for _ in range(3):
        space.look([])
    assert space.blocked.any()
    space.look([])
    assert not space.blocked.any()


def test_way_lengths_on_an_open_grid_are_the_eight_connected_lengths() -> None:
    space = FreeSpace(cell=0.5, clearance=0.0, extent=10.0)
    closed = np.zeros((8, 8), dtype=bool)
    d = space.distances(closed, (0, 0))
    # to (3, 1): one diagonal step and two straight ones, (2 + sqrt 2) cells of 0.5
    assert d[3, 1] == pytest.approx(0.5 * (2.0 + math.sqrt(2.0)))
    closed[1, :7] = True  # a wall across, open at its far end
    d = space.distances(closed, (0, 0))
    assert math.isfinite(d[2, 0]) and d[2, 0] > 0.5 * 12


def _wall_space() -> FreeSpace:
    """A wall from x = -6 to 6 at y = 3, the robot at the origin, 0.5 clearance."""
    space = FreeSpace(cell=0.25, clearance=0.5, extent=20.0)
    space.looks = 1
    for x in np.arange(-6.0, 6.0001, 0.125):
        space.met[space.cell_of((x, 3.0))] = 1
    return space


def _around(space: FreeSpace) -> AroundRoute:
    route = AroundRoute(AroundParams(cell=space.cell, clearance=space.clearance,
                                     extent=space.extent, join=0.0))
    route.space = space
    route.fit([("sensors.odometry", OdometrySensor(stride=0.1)),
               ("sensors.range", RangeSensor(world=_world()))], "levels.context.route")
    return route


def _percept() -> Percept:
    return Percept((), {"sensors.odometry": (0.0, 0.0), "heading": (0.0,)}, None)


def test_a_thing_behind_a_wall_is_seen_where_the_way_round_an_end_leads() -> None:
    # The thing 6 ahead behind the wall: the way round an end of the wall (grown by the
    # clearance to x = +-6.5) is about 2 hypot(6.5, 3) = 14.3 long, its first leg towards
    # that end. The grid's 8-connected way is a little longer, never shorter.
    route = _around(_wall_space())
    (way,) = route._way_of([Seen("blue", 0.0, 6.0)])
    length = math.hypot(way.dx, way.dy)
    assert 2.0 * math.hypot(6.5, 3.0) - 0.5 <= length <= 1.15 * 2.0 * math.hypot(6.5, 3.0)
    bearing = math.degrees(math.atan2(way.dy, abs(way.dx)))
    assert bearing == pytest.approx(math.degrees(math.atan2(3.0, 6.5)), abs=8.0)


def test_where_the_straight_line_is_open_around_is_the_straight_line() -> None:
    route = _around(_wall_space())
    seen = [Seen("blue", 0.0, 2.0), Seen("red", -4.0, -1.0), Seen("white", 8.0, 2.0)]
    assert route._way_of(seen) == seen
    assert StraightRoute().way(seen, _percept(), 0.0) == seen


def test_with_associate_the_way_is_measured_to_where_the_thing_was_seen_on_average() -> None:
    # The thing behind the wall seen 1.5 to the left, then 1.5 to the right (a beacon's bin
    # turning with the robot): kept, the second way is measured to the mean, (0, 6), and is
    # as long as the way to (0, 6) seen once; without, it is the way to (1.5, 6).
    def route(associate: float) -> AroundRoute:
        r = _around(_wall_space())
        r.params = AroundParams(cell=0.25, clearance=0.5, extent=20.0, join=0.0,
                                associate=associate)
        r.landmarks.associate = associate
        return r

    kept, raw, once = route(3.0), route(0.0), route(0.0)
    for r in (kept, raw):
        r._way_of([Seen("blue", -1.5, 6.0)])
    (mean,) = kept._way_of([Seen("blue", 1.5, 6.0)])
    (right,) = raw._way_of([Seen("blue", 1.5, 6.0)])
    (centre,) = once._way_of([Seen("blue", 0.0, 6.0)])
    assert math.hypot(mean.dx, mean.dy) == pytest.approx(math.hypot(centre.dx, centre.dy))
    assert math.hypot(right.dx, right.dy) != pytest.approx(math.hypot(mean.dx, mean.dy))
    assert kept.landmarks.state() == [["blue", 0.0, 6.0, 2]]
    assert kept.state()["landmarks"] == [["blue", 0.0, 6.0, 2]]


def test_harm_in_view_leaves_out_a_harmful_thing_only_where_its_way_goes_round() -> None:
    # A red thing behind the wall (learned -1) and one in the open: "in-view" evaluates only
    # the one in the open; "anywhere" (XI's sum) both. By hand, XI's 1 / (1 + d): the red
    # in the open 2 away gives -1/3, and the white one (curiosity 0.5) 4 away 0.5/5.
    def evaluation(harm: str) -> float:
        level = SeenContexts(SeenContextsParams.from_mapping({"harm": harm}), world=_world(),
                             sensors=[("beacons", BeaconsSensor(world=_world()))])
        level.route = _around(_wall_space())
        level.contexts[level._active].learned["red"] = -1.0
        level.seen = lambda percept, heading=None: [  # type: ignore[method-assign]
            Seen("red", 0.0, 6.0), Seen("red", 2.0, 0.0), Seen("white", 0.0, -4.0)]
        return level.step(Signal(_percept(), Feedback(HIDDEN)), RandomStream(0)).evaluation

    assert evaluation("in-view") == pytest.approx(-1.0 / 3.0 + 0.5 / 5.0)
    assert evaluation("anywhere") < evaluation("in-view")


def test_the_odometry_counts_no_motion_into_what_the_robot_touches() -> None:
    # The robot touches a wall 0.3 ahead (+x). Having been 0.35 from it before, it came 0.05
    # nearer: of a motion of 0.1 towards it, 0.05 is kept; sideways motion is kept whole.
    route = _around(_wall_space())
    touching = [Ray(0.3, 0.0, True), Ray(0.0, 5.0, False)]
    was = [Ray(0.35, 0.0, True), Ray(0.0, 5.0, False)]
    assert route._unpressed((0.1, 0.05), touching, was) == pytest.approx((0.05, 0.05))
    assert route._unpressed((0.1, 0.05), touching, touching) == pytest.approx((0.0, 0.05))
    assert route._unpressed((-0.1, 0.05), touching, was) == (-0.1, 0.05)  # leaving it
    far = [Ray(0.6, 0.0, True)]
    assert route._unpressed((0.1, 0.05), far, far) == (0.1, 0.05)  # not touching


def test_the_around_route_resumes_from_its_state() -> None:
    route = _around(_wall_space())
    route.space.move(0.3, -0.2)
    route._rays = [Ray(0.0, 0.3, True), Ray(-5.0, 0.0, False)]  # touching the wall ahead
    route._way_of([Seen("blue", 0.5, 6.0)])  # a thing kept
    state = route.state()
    assert state["landmarks"] == [["blue", 0.8, 5.8, 1]]
    again = _around(FreeSpace(cell=0.25, clearance=0.5, extent=20.0))
    again.restore(Fields(state, "levels.context.route"))
    assert again.state() == state
    seen = [Seen("blue", 0.0, 6.0)]
    assert again._way_of(seen) == route._way_of(seen)
    state["rays"][0][2] = 0.5
    with pytest.raises(CheckpointError, match=r"levels\.context\.route\.rays\[0\]: hit"):
        _around(FreeSpace(cell=0.25, clearance=0.5, extent=20.0)).restore(
            Fields(state, "levels.context.route"))


def test_seen_contexts_refuse_around_without_odometry_naming_the_key() -> None:
    world = _world()
    params = SeenContextsParams.from_mapping({"route": {"kind": "around"}})
    beacons = BeaconsSensor(BeaconsParams(max_range=30.0), world=world)
    with pytest.raises(ConfigError, match=r"levels\.context\.route\.kind.*odometry"):
        SeenContexts(params, world=world, sensors=(("beacons", beacons),
                                                   ("range", RangeSensor(world=world))))


def test_both_routes_are_registered_under_their_kind() -> None:
    assert {"straight", "around"} <= set(registry().names("route"))


def test_an_around_agent_sees_its_wall_and_knows_where_it_went(tmp_path: Path) -> None:
    # The kinematic robot in the walled world for 300 cycles: its odometry stays within a
    # few steps of where it truly went, and its grid holds cells of the wall it saw (the
    # wall's face at y = 0.8 is 1.8 from the start, home, in the odometry's frame).
    from cogarch.compose.build import build_runner
    from cogarch.compose.config import load_config

    text = (
        'extends = "thesis"\n'
        '[[body.sensors]]\nkind = "beacons"\nmax_range = 30.0\n'
        '[[body.sensors]]\nkind = "range"\nrays = 32\n'
        '[[body.sensors]]\nkind = "odometry"\n'
        '[world]\nhome = [0.0, -1.0]\nhome_look = "white"\nsize = 20.0\nbounded = true\n'
        'task_visible = false\nposition_visible = false\n'
        'obstacles = [{ at = [0.0, 1.0], size = [12.0, 0.4] }]\n'
        'targets = [{ at = [0.0, 6.0], value = 1.0, look = "blue" }]\n'
        '[levels.context]\nkind = "seen-contexts"\n'
        '[levels.context.route]\nkind = "around"\n'
        '[levels.sensor]\nkind = "learned-sensor"\nplace = "bearing"\n'
    )
    path = tmp_path / "around.toml"
    path.write_text(text)
    config = load_config(path, ["body.kind=kinematic", "run.max_cycles=300"])
    runner = build_runner(config, seed=0)
    runner.run(1)
    route = runner.controller.levels[0].route
    x, y, _ = runner.body.pose
    assert route.space.at == pytest.approx((x - 0.0, y + 1.0), abs=0.5)
    wall = {route.space.cell_of((wx, wy)) for wx in np.arange(-6.0, 6.0, 0.25)
            for wy in (1.8, 2.0, 2.2)}
    seen = {tuple(c) for c in np.argwhere(route.space.blocked)}
    assert wall & seen


def test_a_thing_off_the_grid_keeps_its_straight_line() -> None:
    route = _around(_wall_space())
    far = [Seen("blue", 100.0, 0.0)]
    assert route._way_of(far) == far


def test_rays_built_for_a_pose_read_back_through_rays() -> None:
    # a range sensor's readings, turned back into rays, end on the box face they met
    world = Arena.from_mapping({"home": [0.0, 0.0], "size": 40.0,
                                "obstacles": [{"at": [4.0, 0.0], "size": [2.0, 10.0]}],
                                "targets": [{"at": [-6.0, 0.0], "value": 1.0}]})
    sensor = RangeSensor(RangeParams(rays=8, max_range=10.0), world=world)
    pose = SimpleNamespace(pose=(0.0, 0.0, 0.0))
    ahead = sensor.rays(sensor.read(pose), 0.0)[0]
    assert (ahead.dx, ahead.dy, ahead.hit) == pytest.approx((3.0, 0.0, True))


@pytest.mark.slow
def test_the_around_agent_resumes_bit_identically(tmp_path: Path) -> None:
    from test_resume import _differing, _resume, _summary

    from cogarch.compose.session import run_session
    from cogarch.viz.outputs import run_outputs

    def run(out: Path, iterations: int) -> None:
        run_session(Path("examples/egocentric-around.toml"), body="kinematic",
                    iterations=iterations, seed=1, out=out, progress=False,
                    outputs=run_outputs)

    straight, part = tmp_path / "straight", tmp_path / "part"
    run(straight, 4)
    run(part, 2)
    _resume(part, iterations=4)
    assert _differing(part, straight) == []
    assert _summary(part) == _summary(straight)
