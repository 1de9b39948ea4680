"""Bodies among obstacles: the kinematic body slides along them, the DART robot collides with
them, and the oracle of ``bench learning`` goes round them along the shortest path."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from cogarch.bench.learning import run_controller
from cogarch.bodies.base import Pose
from cogarch.bodies.dart import DartBody
from cogarch.bodies.kinematic import KinematicBody, KinematicParams
from cogarch.compose.build import build_sensed_body
from cogarch.compose.config import load_config
from cogarch.core.errors import ConfigError
from cogarch.core.rng import RandomStream
from cogarch.worlds.geometry import Box, Scene

EXAMPLES = Path(__file__).parents[1] / "examples"
WALL = Box(0.0, 0.0, 0.4, 6.0)  # faces at x = -0.2 and 0.2, from y = -3 to 3


def _gap(x: float, y: float) -> float:
    return min(Scene((WALL,), None).nearest(x, y))[0]


def test_the_kinematic_body_never_comes_nearer_an_obstacle_than_its_radius() -> None:
    body = KinematicBody()
    body.set_obstacles([WALL], 0.3)
    body.reset(0, Pose(-2.0, 0.0, 0.0))
    for _ in range(100):  # straight at the wall
        body.apply([1.0, 1.0])
        assert _gap(*body.pose[:2]) >= 0.3 - 1e-12
    assert body.pose.x == pytest.approx(-0.5) and body.pose.y == pytest.approx(0.0)


def test_the_kinematic_body_slides_along_an_obstacle_it_drives_into() -> None:
    body = KinematicBody()
    body.set_obstacles([WALL], 0.3)
    body.reset(0, Pose(-0.5, 0.0, math.pi / 4))  # touching, heading 45 degrees into the wall
    for _ in range(10):
        body.apply([1.0, 1.0])
    x, y, _ = body.pose
    assert x == pytest.approx(-0.5) and y == pytest.approx(10 * 0.1 * math.sin(math.pi / 4))
    for _ in range(60):  # past the wall's end at y = 3 it goes on at 45 degrees
        body.apply([1.0, 1.0])
    assert body.pose.x > 0.0 and _gap(*body.pose[:2]) >= 0.3 - 1e-12


def test_a_kinematic_step_as_long_as_the_radius_is_refused() -> None:
    body = KinematicBody(KinematicParams(max_step=0.3))
    with pytest.raises(ConfigError) as info:
        body.set_obstacles([WALL], 0.3)
    assert str(info.value) == (
        "world.robot_radius: must be more than body.kinematic.max_step = 0.3 among obstacles, "
        "or one step could cross a corner of one (got 0.3)"
    )


def test_the_dart_robot_is_stopped_by_an_obstacle() -> None:
    body = DartBody()
    body.set_obstacles([WALL, Box(3.0, 3.0, 1.0, 1.0, 30.0)], 0.3)
    assert {"obstacle_0", "obstacle_1"} <= set(body.visual_shapes())
    body.reset(0, Pose(-2.0, 0.0, 0.0))
    for _ in range(150):
        body.apply([1.0, 1.0])
    x, y, _ = body.pose
    assert -0.4 < x < -0.2 and abs(y) < 0.3  # the chassis's front is 0.15 ahead of the axle


def test_a_body_that_cannot_hold_obstacles_is_refused_in_a_world_with_some(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    config = load_config(None, ["body.kind=kinematic"], world=EXAMPLES / "world-wall.toml")

    class Unwalled:
        """A body with the Body protocol's members and no set_obstacles."""

        max_step = 0.1
        pose = Pose(0.0, 0.0, 0.0)

        def reset(self, seed: int, pose: Pose) -> None: ...

        def apply(self, motor: object) -> None: ...

        def sense(self) -> tuple[float, ...]:
            return (0.0, 0.0)

    monkeypatch.setattr("cogarch.compose.build.build_body", lambda *args: Unwalled())
    with pytest.raises(ConfigError) as info:
        build_sensed_body(config, RandomStream(0))
    assert str(info.value) == (
        "world.obstacles: body 'kinematic' cannot be kept out of obstacles (it has no "
        "set_obstacles(boxes, radius)); use a world without obstacles"
    )


@pytest.mark.parametrize("world", ["world-wall", "world-rooms"])
def test_the_oracle_goes_round_the_obstacles_near_the_shortest_path(world: str) -> None:
    config = load_config(None, ["body.kind=kinematic"], world=EXAMPLES / f"{world}.toml")
    result = run_controller("oracle", config, seed=0, iterations=3, max_cycles=3000)
    assert result.completed
    for it in result.iterations:  # turning costs a little beyond the shortest path
        assert it.optimal_cycles <= it.cycles <= 1.15 * it.optimal_cycles
        assert it.target_value > 0
