"""The DART robot: drives and turns like a differential drive, deterministic, guarded, lean."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.bodies.base import CYCLE_SECONDS, Body, Pose
from cogarch.bodies.dart import DartBody, DartParams
from cogarch.bodies.kinematic import KinematicBody
from cogarch.compose.build import build_body
from cogarch.core.errors import ConfigError, NonFiniteError


def _run(body: DartBody, commands: np.ndarray) -> list[Pose]:
    """Apply ``commands`` one cycle each and return the pose after every cycle."""
    poses = []
    for motor in commands:
        body.apply(motor)
        poses.append(body.pose)
    return poses


def _commands(seed: int, n: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 2))


def _rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096 / 2**20


def test_is_a_body_built_by_name_with_documented_defaults() -> None:
    body = build_body("dart", {"substeps": 10, "time_step": 0.005})
    assert isinstance(body, Body)
    assert body.params.substeps == 10 and body.max_step == 0.1
    assert body.params.track == KinematicBody().params.track


def test_substeps_must_fill_one_cycle() -> None:
    message = r"^body\.dart\.time_step: substeps \* time_step must equal"
    with pytest.raises(ConfigError, match=message):
        DartParams.from_mapping({"substeps": 4, "time_step": 0.01}, "body.dart")


@pytest.mark.parametrize("heading", [0.0, 0.7, 2.5])
def test_drives_straight_the_ideal_distance(heading: float) -> None:
    """Command 0.48: rim speed 0.96 m/s, reached by the 8 m/s^2 ramp in 12 substeps of 0.01 s.

    Rolling without slip, the ramp covers sum(0.08 k * 0.01, k = 1..12) = 0.0624 m and the
    remaining 188 substeps 1.8048 m: 1.8672 m in 40 cycles, straight along the heading.
    """
    body = DartBody()
    body.reset(0, Pose(1.0, -2.0, heading))
    end = _run(body, np.full((40, 2), 0.48))[-1]
    dx, dy = end.x - 1.0, end.y + 2.0
    along = dx * math.cos(heading) + dy * math.sin(heading)
    across = -dx * math.sin(heading) + dy * math.cos(heading)
    assert along == pytest.approx(1.8672, rel=0.005)
    assert abs(across) < 3e-3
    assert abs(math.remainder(end.heading - heading, math.tau)) < 3e-3


def test_turns_like_a_differential_drive() -> None:
    """Spin at (-0.2, 0.2): (0.2 + 0.2) * 0.1 / 0.5 = 0.08 rad per cycle, 3.2 rad in 40 cycles."""
    body = DartBody()
    body.reset(0, Pose(0.0, 0.0, 0.0))
    turned, previous = 0.0, 0.0
    for pose in _run(body, np.tile([-0.2, 0.2], (40, 1))):
        turned += math.remainder(pose.heading - previous, math.tau)
        previous = pose.heading
    assert turned == pytest.approx(3.2, rel=0.05)
    assert math.hypot(*body.sense()) < 0.01  # spinning on the spot: the axle midpoint stays


def test_same_commands_give_bit_identical_runs() -> None:
    commands = _commands(1, 200)
    runs = []
    for _ in range(2):
        body = DartBody()
        body.reset(0, Pose(0.5, 0.5, 1.0))
        runs.append(_run(body, commands))
    assert runs[0] == runs[1]


@pytest.mark.parametrize("detector", ["dart", "fcl"])
def test_reset_gives_the_trajectory_of_a_fresh_body(detector: str) -> None:
    params = DartParams(detector=detector)
    commands = _commands(2, 150)
    used = DartBody(params)
    used.reset(0, Pose(0.0, 0.0, 0.0))
    _run(used, _commands(3, 150))
    used.reset(7, Pose(-1.0, 2.0, -0.4))
    fresh = DartBody(params)
    fresh.reset(7, Pose(-1.0, 2.0, -0.4))
    assert fresh.pose == used.pose == Pose(-1.0, 2.0, -0.4)
    assert _run(used, commands) == _run(fresh, commands)


def test_non_finite_state_names_time_and_degree_of_freedom() -> None:
    body = DartBody()
    body.reset(0, Pose(0.0, 0.0, 0.0))
    _run(body, np.full((2, 2), 0.5))
    velocities = body.robot.getVelocities()
    velocities[6] = math.nan  # the left wheel
    body.robot.setVelocities(velocities)
    with pytest.raises(NonFiniteError, match=r"'left_wheel_joint'.*simulated time 0\.150 s"):
        body.apply((0.5, 0.5))


def test_slow_manoeuvres_agree_with_the_kinematic_body() -> None:
    """At most 0.3 of full speed (0.6 m/s) the DART robot lags the kinematic one only by its ramp.

    Each change of speed costs v / (2 a) s of travel: 0.6 / 16 = 0.0375 s, i.e. 0.0225 m
    and, on the arcs, a few hundredths of a radian; the tolerance is 0.03 m and 0.04 rad
    on a 1.5 m path.
    """
    plan = [(0.3, 0.3)] * 20 + [(0.2, 0.3)] * 20 + [(-0.1, 0.1)] * 10 + [(0.25, 0.15)] * 20
    kinematic, dart = KinematicBody(), DartBody()
    for body in (kinematic, dart):
        body.reset(0, Pose(0.0, 0.0, 0.0))
    for motor in plan:
        kinematic.apply(motor)
        dart.apply(motor)
        k, d = kinematic.pose, dart.pose
        assert math.hypot(k.x - d.x, k.y - d.y) < 0.03
        assert abs(math.remainder(k.heading - d.heading, math.tau)) < 0.04


def test_walls_stop_the_robot_at_the_bound() -> None:
    """The chassis reaches 0.15 m ahead of the axle, so the axle stops 0.15 m before the wall.

    The contact lets an impact sink in a little and pushes it back out over later cycles.
    """
    body = DartBody(DartParams(bound=2.0))
    body.reset(0, Pose(0.0, 0.0, 0.0))
    _run(body, np.full((120, 2), 0.3))
    assert body.pose.x == pytest.approx(2.0 - 0.15, abs=0.005)
    assert abs(body.pose.y) < 0.01


def test_every_link_has_a_transform_and_a_shape() -> None:
    body = DartBody()
    body.reset(0, Pose(3.0, 4.0, math.pi / 2))
    transforms, shapes = body.transforms(), body.visual_shapes()
    robot = {"chassis", "left_wheel", "right_wheel", "caster"}
    assert set(transforms) == robot | {"ground"}
    assert set(shapes) == robot  # the ground is drawn by the viewer's own floor
    assert shapes["left_wheel"].kind == "cylinder" and shapes["caster"].kind == "sphere"
    # heading +y: the left wheel sits track / 2 = 0.25 m towards -x, at axle height 0.1 m
    np.testing.assert_allclose(transforms["left_wheel"][:3, 3], [2.75, 4.0, 0.1], atol=1e-9)
    np.testing.assert_allclose(transforms["chassis"][:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-9)


def test_many_resets_do_not_grow_memory() -> None:
    body = DartBody()
    body.reset(0, Pose(0.0, 0.0, 0.0))
    body.apply((1.0, -1.0))
    before = _rss_mb()
    for i in range(2000):
        body.reset(i, Pose(0.0, 0.0, 0.0))
        body.apply((1.0, -1.0))
    assert _rss_mb() - before < 5.0


def test_one_cycle_is_the_documented_simulated_time() -> None:
    body = DartBody()
    body.reset(0, Pose(0.0, 0.0, 0.0))
    _run(body, np.zeros((3, 2)))
    assert body.world.getTime() == pytest.approx(3 * CYCLE_SECONDS)
