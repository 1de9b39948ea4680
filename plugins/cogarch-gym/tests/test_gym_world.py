"""gymnasium envs as the cogarch body and world ``gym``: actions, senses, episodes as tasks."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
import pytest
from click.testing import CliRunner
from cogarch_gym.gym_world import GymBody, GymBodyParams, GymWorld
from gymnasium import spaces

from cogarch.bodies.base import Pose
from cogarch.cli import cli
from cogarch.compose.config import load_config
from cogarch.core.errors import ConfigError, ValidationError
from cogarch.testing import check_body, check_world
from cogarch.worlds.tasks import PhaseEnd

EXAMPLE = Path(__file__).parents[1] / "examples" / "mountaincar.toml"
ECHO = "CogarchGymEcho-v0"


class EchoEnv(gymnasium.Env):
    """Observes the action it was given and its step count; rewards action[0]; terminates
    when action[1] reaches 9. Truncated after 4 steps by its registration."""

    observation_space = spaces.Box(-100.0, 100.0, shape=(3,), dtype=np.float32)
    action_space = spaces.Box(np.array([-2.0, 0.0]), np.array([2.0, 10.0]), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.count = 0
        return np.zeros(3, dtype=np.float32), {}

    def step(self, action):
        self.count += 1
        obs = np.array([*action, self.count], dtype=np.float32)
        return obs, float(action[0]), bool(action[1] >= 9.0), False, {}


if ECHO not in gymnasium.registry:
    gymnasium.register(ECHO, entry_point=EchoEnv, max_episode_steps=4)


def echo() -> tuple[GymBody, GymWorld]:
    body = GymBody(GymBodyParams(env=ECHO))
    body.reset(0, Pose(0.0, 0.0, 0.0))
    return body, GymWorld.from_mapping({"env": ECHO})


@pytest.mark.parametrize("env", ["MountainCarContinuous-v0", "Pendulum-v1", ECHO])
def test_body_and_world_conform(env):
    check_body(GymBody(GymBodyParams(env=env)))
    check_world(GymWorld.from_mapping({"env": env}))


def test_the_motor_vector_is_rescaled_to_the_action_box_and_observed():
    body, _ = echo()
    body.apply([0.5, -1.0])
    assert body.sense() == (0.0, 0.0, 1.0, 0.0, 1.0)  # place, then action (1, 0), step 1
    body.apply([3.0, 0.0])  # clipped to 1: the top of the box
    assert body.sense() == (0.0, 0.0, 2.0, 5.0, 2.0)


def test_a_motor_vector_shorter_than_the_action_is_refused():
    body, _ = echo()
    with pytest.raises(ValidationError, match=r"takes 2 action values and the motor vector has 1 "
                       r"\(set levels.motor.dim = 2\)"):
        body.apply([0.0])


def test_an_episode_ends_the_task_with_the_sign_of_its_return():
    body, world = echo()
    tasks = world.tasks()
    ends = []
    for _ in range(4):
        body.apply([-0.5, -1.0])  # reward -1 a step; truncated at the 4th
        ends.append(tasks.check(body.pose))
    assert ends == [None, None, None, PhaseEnd("episode", -1, -1.0, ends_iteration=True)]
    body.apply([0.5, 1.0])  # a new episode, terminated at once with reward +1
    assert body.sense()[-1] == 1.0  # its first step
    assert tasks.check(body.pose) == PhaseEnd("episode", 0, 1.0, ends_iteration=True)


def test_the_value_may_be_the_return():
    body = GymBody(GymBodyParams(env=ECHO))
    body.reset(0, Pose(0.0, 0.0, 0.0))
    tasks = GymWorld.from_mapping({"env": ECHO, "value": "return"}).tasks()
    for _ in range(3):
        body.apply([-0.5, -1.0])
        assert tasks.check(body.pose) is None
    body.apply([0.25, -1.0])
    assert tasks.check(body.pose) == PhaseEnd("episode", -1, -2.5, ends_iteration=True)


def test_the_world_gives_its_env_to_the_body():
    config = load_config(EXAMPLE, ['world.env="Pendulum-v1"'])
    assert config.body_params == {"env": "Pendulum-v1"}
    explicit = load_config(EXAMPLE, ['world.env="Pendulum-v1"', f'body.gym.env="{ECHO}"'])
    assert explicit.body_params == {"env": ECHO}


def run(*args: str):
    return CliRunner().invoke(cli, ["run", *args, "--quiet"])


def test_the_example_runs_the_agent_on_mountaincar(tmp_path):
    result = run(str(EXAMPLE), "--iterations", "2", "--out", str(tmp_path / "run"))
    assert result.exit_code == 0, result.output
    assert "2/2 iterations" in result.output
    assert (tmp_path / "run" / "replay.html").stat().st_size > 0  # drawn without a size


def test_pendulum_episodes_are_iterations_of_200_cycles():
    world = 'world={kind = "gym", env = "Pendulum-v1"}'
    result = run(str(EXAMPLE), "--iterations", "2", "--body", "gym", "--set", world)
    assert result.exit_code == 0, result.output
    assert "2/2 iterations in 400 cycles" in result.output  # Pendulum truncates at 200


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--set", 'world.env="MountainCar-v9"'],
         "world.env: unknown gymnasium env 'MountainCar-v9'; did you mean 'MountainCar-v0'?"),
        (["--set", 'world.env="CartPole-v1"'],
         "world.env: 'CartPole-v1' must have Box observation and action spaces (got Box and "
         "Discrete)"),
        (["--set", 'world.env="no_such_module:Thing-v0"'],
         "world.env: cannot import 'no_such_module' for 'no_such_module:Thing-v0'"),
        (["--set", 'world.value="mean"'], "world.value: must be one of"),
        (["--set", 'body.gym.env="Pendulum-v1"'],
         "levels.context: the body senses 5 values and the points of the world's context "
         "'episode' have 4: body and world do not fit"),
        (["--set", 'world.env="Pendulum-v1"', "--set", f'body.gym.env="{ECHO}"'],
         f"world.env: the world is 'Pendulum-v1' and the body steps '{ECHO}'"),
        (["--set", "levels.sensor.prototypes='bearing'"],
         "levels.sensor.prototypes: 'bearing' needs the world's points in the plane"),
    ],
)
def test_bad_input_is_one_line_naming_the_key(args, message):
    result = run(str(EXAMPLE), "--iterations", "1", *args)
    assert result.exit_code == 1
    assert result.output.startswith(f"Error: {message}"), result.output
    assert len(result.output.strip().splitlines()) == 1


def test_the_default_agent_is_refused_saying_what_to_change():
    world = 'world={kind = "gym", env = "MountainCarContinuous-v0"}'
    result = run("--body", "gym", "--set", world, "--iterations", "1")
    assert (result.exit_code, result.output) == (1, (
        "Error: levels.sensor.prototypes: 'bearing' needs the world's points in the plane "
        "(x, y), and context 'episode' has points of 4 values: choose 'context' or 'points'\n"
    ))
    result = run("--body", "gym", "--set", world, "--set", 'levels.sensor.prototypes="context"',
                 "--iterations", "1", "--set", "run.max_cycles=1000")
    assert result.exit_code == 0, result.output  # an episode is 999 cycles at most


def test_an_unbounded_action_box_is_refused():
    with pytest.raises(ConfigError, match=r"body.gym.env: 'CogarchGymFree-v0' has an unbounded"):
        if "CogarchGymFree-v0" not in gymnasium.registry:
            gymnasium.register("CogarchGymFree-v0", entry_point=FreeEnv)
        GymBody(GymBodyParams(env="CogarchGymFree-v0"))


def test_an_env_that_fails_to_be_made_is_named_in_one_line():
    if "CogarchGymBroken-v0" not in gymnasium.registry:
        gymnasium.register("CogarchGymBroken-v0", entry_point=BrokenEnv)
    with pytest.raises(ConfigError) as info:
        GymWorld.from_mapping({"env": "CogarchGymBroken-v0"})
    assert str(info.value) == ("world.env: gymnasium could not make 'CogarchGymBroken-v0': "
                               "no simulator here; install one")


class BrokenEnv(EchoEnv):
    """An env whose constructor fails with a message of two lines."""

    def __init__(self):
        raise RuntimeError("no simulator here;\n  install one")


class FreeEnv(EchoEnv):
    """An env whose actions have no bounds."""

    action_space = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
