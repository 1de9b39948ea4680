"""The thesis world as a gymnasium environment: spaces, seeding, rewards, episodes, info."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings

import cogarch_gym
import gymnasium
import numpy as np
import pytest
from cogarch_gym.arena_env import ArenaEnv
from gymnasium.error import ResetNeeded
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.seeding import np_random

from cogarch.core.errors import ConfigError, PluginError, ValidationError

TURN = 0.4  # the kinematic body's turn per cycle at (-1, 1): 2 * max_step / track


def steer(obs: np.ndarray, goal: tuple[float, float]) -> np.ndarray:
    """Wheel commands that turn the kinematic body towards ``goal``, then drive straight at it."""
    x, y, c, s = obs[:4]
    err = math.remainder(math.atan2(goal[1] - y, goal[0] - x) - math.atan2(s, c), math.tau)
    if abs(err) > 1e-3:
        u = max(-1.0, min(1.0, err / TURN))
        return np.array([-u, u], dtype=np.float32)
    return np.array([1.0, 1.0], dtype=np.float32)


def drive_to(env: ArenaEnv, obs: np.ndarray, goal: tuple[float, float], limit: int = 2000):
    """Step towards ``goal`` until a phase ends; the steps' (reward, terminated, info)."""
    steps = []
    for _ in range(limit):
        obs, reward, terminated, truncated, info = env.step(steer(obs, goal))
        steps.append((reward, terminated, truncated, info, obs))
        if info["phase_end"] is not None:
            return obs, steps
    raise AssertionError(f"no phase ended driving to {goal}")


@pytest.mark.parametrize("env_id", sorted(cogarch_gym.ENV_IDS))
def test_registered_ids_pass_gymnasiums_checker(env_id):
    env = gymnasium.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker warns of anything doubtful
        check_env(env.unwrapped, skip_render_check=True)


def test_gymnasium_makes_the_ids_by_module_without_an_import():
    code = "import gymnasium; print(gymnasium.make('cogarch_gym:cogarch/ThesisArena-v0').spec.id)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "cogarch/ThesisArena-v0"


@pytest.mark.parametrize("body", ["kinematic", "dart"])
def test_same_seed_and_actions_repeat_exactly(body):
    actions = np.random.default_rng(3).uniform(-1, 1, (300, 2)).astype(np.float32)

    def trajectory(seed: int) -> list[np.ndarray]:
        env = ArenaEnv(body=body)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in actions:
            out.append(env.step(a)[0])
        return out

    first, again, other = trajectory(7), trajectory(7), trajectory(8)
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))
    assert not np.array_equal(first[0], other[0])  # another seed, another start heading
    assert not np.allclose(first[1], first[-1])  # the body did move


def test_reset_puts_the_body_at_home_with_the_seeded_heading():
    env = ArenaEnv()
    obs, info = env.reset(seed=11)
    heading = np_random(11)[0].uniform(-math.pi, math.pi)
    assert obs[:2].tolist() == [0.0, 0.0]
    assert obs[2:4] == pytest.approx([math.cos(heading), math.sin(heading)], abs=1e-6)
    assert obs[4:].tolist() == [1.0, 0.0]  # explore on, in tasks.names order
    assert info == {"cycle": 0, "iterations": 0, "phase_end": None, "target": -1}


def test_sparse_reward_and_info_through_one_iteration():
    env = ArenaEnv()
    obs, _ = env.reset(seed=0)
    obs, out = drive_to(env, obs, (-6.0, 6.0))  # point 2, value +1
    assert [r for r, *_ in out[:-1]] == [0.0] * (len(out) - 1)
    reward, terminated, _, info, _ = out[-1]
    assert (reward, terminated) == (1.0, False)
    assert info["phase_end"] == "explore" and info["target"] == 1
    assert "iteration_cycles" not in info
    assert obs[4:].tolist() == [0.0, 1.0]  # now retreat
    explore_cycles = len(out)
    obs, out = drive_to(env, obs, (0.0, 0.0))
    reward, terminated, _, info, _ = out[-1]
    assert (reward, terminated) == (1.0, False)  # a stream goes on after an iteration
    assert info["phase_end"] == "retreat" and info["target"] == -1
    assert info["iterations"] == 1 and info["cycle"] == explore_cycles + len(out)
    assert info["iteration_cycles"] == explore_cycles + len(out)
    # from home the best is point 5 at (0, 8): 8 - 1 out to its edge, 7 - 1 back, at 0.1
    assert info["optimal_cycles"] == pytest.approx((7 + 6) / 0.1)


def test_iteration_episodes_terminate_when_an_iteration_completes():
    env = ArenaEnv(episodes="iteration")
    obs, _ = env.reset(seed=0)
    obs, out = drive_to(env, obs, (-6.0, -6.0))
    assert not any(t for _, t, *_ in out)
    obs, out = drive_to(env, obs, (0.0, 0.0))
    assert [t for _, t, *_ in out] == [False] * (len(out) - 1) + [True]


def test_shaped_reward_is_the_approach_to_the_current_goal():
    env = ArenaEnv(reward="shaped")
    obs, _ = env.reset(seed=0)
    while steer(obs, (0.0, 8.0))[0] != 1.0:  # turn on the spot: no approach, no reward
        obs, reward, *_ = env.step(steer(obs, (0.0, 8.0)))
        assert reward == pytest.approx(0.0, abs=1e-9)
    obs, reward, *_ = env.step(np.array([1.0, 1.0], dtype=np.float32))
    assert reward == pytest.approx(0.1, abs=1e-4)  # full speed straight at point 5
    obs, reward, *_ = env.step(np.array([-1.0, -1.0], dtype=np.float32))
    assert reward == pytest.approx(-0.1, abs=1e-4)  # backing off costs as much
    obs, out = drive_to(env, obs, (0.0, 8.0))
    reward, *_ = out[-1]
    assert reward == pytest.approx(1.0 + 0.1, abs=1e-3)  # the feedback and the last approach


def test_stream_truncates_at_max_steps():
    env = ArenaEnv(max_steps=5)
    env.reset(seed=0)
    flags = [env.step(np.zeros(2, dtype=np.float32))[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]


def test_world_file_and_body_params(tmp_path):
    world = tmp_path / "near.toml"
    world.write_text("radius = 0.5\ntargets = [{ at = [1.0, 0.0], value = 1.0 }]\n")
    env = ArenaEnv(world=world, body_params={"max_step": 0.25})
    obs, _ = env.reset(seed=0)
    start = obs[:2].copy()
    while steer(obs, (1.0, 0.0))[0] != 1.0:
        obs = env.step(steer(obs, (1.0, 0.0)))[0]
    obs, *_ = env.step(np.array([1.0, 1.0], dtype=np.float32))
    assert math.dist(obs[:2], start) == pytest.approx(0.25, abs=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"reward": "dense"}, ValidationError, "ArenaEnv.reward: must be one of"),
        ({"episodes": "episode"}, ValidationError, "ArenaEnv.episodes: must be one of"),
        ({"max_steps": 0}, ValidationError,
         "ArenaEnv.max_steps: must be an integer from 1 to 1000000000 (got 0)"),
        ({"max_steps": 10**12}, ValidationError,
         "ArenaEnv.max_steps: must be an integer from 1 to 1000000000 (got 1000000000000)"),
        ({"body": "gym"}, ValidationError,
         "ArenaEnv.body: the body senses 4 values and the points of the world's context "
         "'explore' have 2: body and world do not fit (got 'gym')"),
        ({"body": "kinematc"}, PluginError, "unknown body 'kinematc'"),
        ({"body_params": {"max_step": -1.0}}, ValidationError, "max_step: must be > 0.0"),
        ({"world": "/nonexistent/world.toml"}, ConfigError, "/nonexistent/world.toml"),
        ({"body_params": 0.2}, ValidationError, "ArenaEnv.body_params: must be a table"),
        ({"body": 3}, ConfigError, "body.kind: must be a string"),
    ],
)
def test_bad_arguments_are_named(kwargs, error, message):
    with pytest.raises(error, match=re.escape(message)):
        ArenaEnv(**kwargs)


def test_an_action_that_is_not_two_wheel_commands_is_named():
    env = ArenaEnv()
    env.reset(seed=0)
    with pytest.raises(ValidationError, match=r"ArenaEnv.step: the action must be the 2 wheel "
                       r"commands \(got \[1.0, 0.0, 0.0\]\)"):
        env.step([1.0, 0.0, 0.0])


def test_gymnasium_make_refuses_a_body_that_does_not_fit_as_cogarch_run_does():
    with pytest.raises(ValidationError, match=r"^ArenaEnv\.body: the body senses 4 values and "
                       r"the points of the world's context 'explore' have 2: body and world do "
                       r"not fit \(got 'gym'\)$"):
        gymnasium.make("cogarch/ThesisArena-v0", body="gym")


@pytest.mark.parametrize(
    ("world", "message"),
    [
        ("targets = [{ at = [-6.0, 6.0], value = 1.0 }, { at = [-6.0, 6.0], value = -1.0 }]\n",
         r"world\.targets\[1\]\.at: \(-6, 6\) is also where targets\[0\] lies"),
        ("targets = [{ at = [0.0, 0.0], value = 1.0 }, { at = [6.0, -6.0], value = -1.0 }]\n",
         r"world\.targets\[0\]\.at: \(0, 0\) lies within radius 1 of home \(0, 0\)"),
    ],
)
def test_a_world_file_cogarch_refuses_is_refused_by_the_env_alike(tmp_path, world, message):
    path = tmp_path / "world.toml"
    path.write_text(world)
    with pytest.raises(ConfigError, match=message):
        ArenaEnv(world=path)


def test_a_step_after_the_episode_ended_needs_a_reset_first():
    env = ArenaEnv(episodes="iteration")
    obs, _ = env.reset(seed=0)
    obs, _ = drive_to(env, obs, (-6.0, -6.0))
    obs, out = drive_to(env, obs, (0.0, 0.0))
    assert out[-1][1] is True  # terminated: the iteration is complete
    cycle = out[-1][3]["cycle"]
    for _ in range(2):  # refused every time, and nothing moves on
        with pytest.raises(ResetNeeded, match=r"^ArenaEnv\.step: the episode has ended "
                           r"\(terminated\); call reset\(\) before stepping again$"):
            env.step(np.zeros(2, dtype=np.float32))
    assert env.unwrapped._cycle == cycle
    env.reset(seed=1)
    assert env.step(np.zeros(2, dtype=np.float32))[4]["cycle"] == 1


def test_a_step_after_truncation_or_before_any_reset_needs_a_reset_first():
    env = ArenaEnv(max_steps=2)
    with pytest.raises(ResetNeeded, match=r"^ArenaEnv\.step: called before reset\(\)"):
        env.step(np.zeros(2, dtype=np.float32))
    env.reset(seed=0)
    assert [env.step(np.zeros(2, dtype=np.float32))[3] for _ in range(2)] == [False, True]
    with pytest.raises(ResetNeeded, match=r"the episode has ended \(truncated\)"):
        env.step(np.zeros(2, dtype=np.float32))
