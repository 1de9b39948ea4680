"""The egocentric observation: the declared sensors' readings and the task, no position."""

from __future__ import annotations

import math
import re
import warnings
from typing import Any

import gymnasium
import numpy as np
import pytest
from cogarch_gym.arena_env import ArenaEnv
from gymnasium.utils.env_checker import check_env

from cogarch.bodies.base import Pose
from cogarch.core.errors import ConfigError, ValidationError

SENSORS = [
    {"kind": "range", "rays": 4, "max_range": 5.0},
    {"kind": "heading"},
    {"kind": "beacons", "bins": 4, "max_range": 20.0},
]
"""Rays and bins at 0, 90, 180 and -90 degrees from straight ahead, and a compass."""


def world(dx: float = 0.0, dy: float = 0.0, walls: bool = False) -> dict[str, Any]:
    """An unbounded world whose only obstacle has its face at x = 3, moved by (dx, dy).

    With ``walls``, four boxes enclose the 20 x 20 square around home, as walls of boxes.
    """
    boxes = [((3.5, 0.0), (1.0, 4.0))]
    if walls:
        boxes += [((0.0, 10.25), (21.0, 0.5)), ((0.0, -10.25), (21.0, 0.5)),
                  ((10.25, 0.0), (0.5, 21.0)), ((-10.25, 0.0), (0.5, 21.0))]
    return {
        "home": [dx, dy], "home_look": "white", "radius": 1.0,
        "targets": [{"at": [dx - 6.0, dy], "value": 1.0, "look": "blue"},
                    {"at": [dx, dy - 6.0], "value": -1.0, "look": "red"}],
        "obstacles": [{"at": [dx + x, dy + y], "size": list(size)} for (x, y), size in boxes],
    }


def test_the_space_is_the_sensors_declared_space_and_the_task() -> None:
    env = ArenaEnv(world=world(), observation="egocentric", sensors=SENSORS)
    box = env.observation_space
    # 4 rays in [0, 5], the compass's cos and sin in [-1, 1], 4 bins of each look in [0, 1]
    # (blue, red, white: sorted), then explore and retreat in [0, 1]
    assert box.shape == (4 + 2 + 3 * 4 + 2,) and box.dtype == np.float32
    assert box.low.tolist() == [0.0] * 4 + [-1.0] * 2 + [0.0] * 12 + [0.0] * 2
    assert box.high.tolist() == [5.0] * 4 + [1.0] * 2 + [1.0] * 12 + [1.0] * 2
    obs, _ = env.reset(seed=0)
    assert box.contains(obs)


def observe(env: ArenaEnv, pose: Pose) -> np.ndarray:
    """The observation of the body put at ``pose`` (a step with the wheels at rest)."""
    env.reset(seed=0)
    env.body.reset(0, pose)
    return env.step(np.zeros(2, dtype=np.float32))[0]


@pytest.mark.parametrize(
    ("pose", "rays", "bins"),
    [
        # a unit from home, facing the face at x = 3: ray +0 reads 3; blue (-6, 0) behind at
        # sqrt(37), nearness 1 - sqrt(37)/20; red (0, -6) 7 away on the right, home 1 away there
        (Pose(0.0, 1.0, 0.0), [3.0, 5.0, 5.0, 5.0],
         [[0.0, 0.0, 1.0 - math.sqrt(37.0) / 20.0, 0.0], [0.0, 0.0, 0.0, 0.65],
          [0.0, 0.0, 0.0, 0.95]]),
        # turned left a quarter: the face on the right (ray -90); blue on the left, red and
        # home behind
        (Pose(0.0, 1.0, math.pi / 2), [5.0, 5.0, 5.0, 3.0],
         [[0.0, 1.0 - math.sqrt(37.0) / 20.0, 0.0, 0.0], [0.0, 0.0, 0.65, 0.0],
          [0.0, 0.0, 0.95, 0.0]]),
        # a unit ahead of home: the face 2 ahead; blue 7 away and home 1 away behind, red
        # sqrt(37) away on the right
        (Pose(1.0, 0.0, 0.0), [2.0, 5.0, 5.0, 5.0],
         [[0.0, 0.0, 0.65, 0.0], [0.0, 0.0, 0.0, 1.0 - math.sqrt(37.0) / 20.0],
          [0.0, 0.0, 0.95, 0.0]]),
    ],
)
def test_a_known_pose_reads_what_the_geometry_gives(pose: Pose, rays: list[float],
                                                     bins: list[list[float]]) -> None:
    env = ArenaEnv(world=world(), observation="egocentric", sensors=SENSORS)
    obs = observe(env, pose)
    assert obs[:4] == pytest.approx(rays, abs=1e-6)
    assert obs[4:6] == pytest.approx([math.cos(pose.heading), math.sin(pose.heading)], abs=1e-6)
    assert obs[6:18] == pytest.approx([v for look in bins for v in look], abs=1e-6)
    assert obs[18:].tolist() == [1.0, 0.0]  # explore on


def test_without_a_compass_no_heading_is_observed() -> None:
    env = ArenaEnv(world=world(), observation="egocentric", sensors=[SENSORS[0]])
    assert env.observation_space.shape == (4 + 2,)
    assert observe(env, Pose(0.0, 0.0, 1.0)).shape == (6,)


def run(env: ArenaEnv, steps: int = 400) -> list[tuple[Any, ...]]:
    """Observations, rewards and infos of ``steps`` seeded random steps from a seeded reset."""
    obs, info = env.reset(seed=3)
    out: list[tuple[Any, ...]] = [(obs, 0.0, info)]
    actions = np.random.default_rng(5).uniform(-1.0, 1.0, (steps, 2)).astype(np.float32)
    for action in actions:
        obs, reward, _, _, info = env.step(action)
        out.append((obs, reward, info))
    return out


def test_translating_the_world_leaves_every_observation_reward_and_info_as_it_was() -> None:
    here, there = (run(ArenaEnv(world=world(dx, dy, walls=True), reward="shaped",
                                observation="egocentric", sensors=SENSORS))
                   for dx, dy in ((0.0, 0.0), (37.5, -12.25)))
    for (obs, reward, info), (obs2, reward2, info2) in zip(here, there, strict=True):
        np.testing.assert_allclose(obs2, obs, atol=1e-4)
        assert reward2 == pytest.approx(reward, abs=1e-6)
        assert info2.keys() == info.keys()
        assert info2 == pytest.approx(info, abs=1e-6)
    assert sum(obs[0] < 5.0 for obs, _, _ in here) > 10  # the rays did meet walls on the way
    # the positional observation gives the translation away
    first, second = (run(ArenaEnv(world=world(dx, 0.0, walls=True)))[-1][0] for dx in (0.0, 37.5))
    assert second[0] == pytest.approx(first[0] + 37.5)


def test_gymnasiums_checker_passes() -> None:
    env = gymnasium.make("cogarch/ThesisArena-v0", world=world(walls=True),
                         observation="egocentric", sensors=SENSORS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker warns of anything doubtful
        check_env(env.unwrapped, skip_render_check=True)


def test_noise_is_seeded_by_reset() -> None:
    noisy = [{**SENSORS[0], "noise": "gaussian", "noise_scale": 0.1}]
    env = ArenaEnv(world=world(), observation="egocentric", sensors=noisy)
    first, again, other = (env.reset(seed=s)[0] for s in (4, 4, 5))
    assert np.array_equal(first, again) and not np.array_equal(first[:4], other[:4])


def test_the_body_is_kept_out_of_obstacles_under_either_observation() -> None:
    for observation, sensors in (("position", None), ("egocentric", SENSORS)):
        env = ArenaEnv(world=world(), observation=observation, sensors=sensors)
        env.reset(seed=0)
        env.body.reset(0, Pose(0.0, 0.0, 0.0))
        for _ in range(60):  # 6 units straight at the face at x = 3
            env.step(np.ones(2, dtype=np.float32))
        assert env.body.pose.x == pytest.approx(3.0 - 0.3)  # the robot's radius from it


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"observation": "lidar"}, ValidationError,
         "ArenaEnv.observation: must be one of ('position', 'egocentric') (got 'lidar')"),
        ({"observation": "egocentric"}, ValidationError,
         "ArenaEnv.sensors: observation 'egocentric' is the declared sensors' readings, and "
         "none is declared (got None); give [[body.sensors]] tables such as [{'kind': 'range'}]"),
        ({"observation": "egocentric", "sensors": []}, ValidationError,
         "ArenaEnv.sensors: observation 'egocentric' is the declared sensors' readings, and "
         "none is declared (got []); give [[body.sensors]] tables such as [{'kind': 'range'}]"),
        ({"sensors": SENSORS}, ValidationError,
         "ArenaEnv.sensors: only observation 'egocentric' reads declared sensors (got "
         "observation 'position' with 3 sensors)"),
        ({"observation": "egocentric", "sensors": [SENSORS[0], {"kind": "position"}]},
         ValidationError, "ArenaEnv.sensors[1].kind: 'position' senses the position, which "
         "observation 'egocentric' leaves out"),
        ({"observation": "egocentric", "sensors": {"kind": "range"}}, ValidationError,
         "ArenaEnv.sensors: must be a list of [[body.sensors]] tables (got {'kind': 'range'})"),
        ({"observation": "egocentric", "sensors": [{"kind": "range", "rays": 0}]},
         ValidationError, "ArenaEnv.sensors[0].rays: must be >= 1 (got 0)"),
    ],
)
def test_bad_observations_are_named(kwargs: dict[str, Any], error: type[Exception],
                                    message: str) -> None:
    with pytest.raises(error, match=f"^{re.escape(message)}"):
        ArenaEnv(world=world(), **kwargs)


def test_a_beacon_sensor_in_a_world_without_looks_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"^ArenaEnv\.sensors\[0\]: the world has no looks"):
        ArenaEnv(observation="egocentric", sensors=[{"kind": "beacons"}])


def test_a_world_that_hides_the_position_takes_the_egocentric_observation_only() -> None:
    hidden = {**world(), "position_visible": False}
    env = ArenaEnv(world=hidden, observation="egocentric", sensors=SENSORS)
    assert env.observation_space.shape == (20,)
    assert hidden["position_visible"] is False  # the caller's table is left as it was
    with pytest.raises(ValidationError, match=r"^ArenaEnv\.observation: world\.position_visible "
                       r"= false hides the position, which observation 'position' gives; use "
                       r"observation 'egocentric'$"):
        ArenaEnv(world=hidden)
