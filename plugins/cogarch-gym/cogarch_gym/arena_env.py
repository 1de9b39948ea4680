"""A cogarch world and body as a gymnasium environment: what the agent senses, wheels to drive.

The world's tasks, body and feedback are cogarch's own (built through ``cogarch.compose.build`` and
``cogarch.worlds.tasks``), so a policy trained here faces the run ``cogarch run`` makes.
With ``observation="egocentric"`` the policy senses through the sensors an agent file
declares (``[[body.sensors]]``, docs/sensors.md), as Safety Gym's policies sense through
lidar: nothing in the world's frame but what a declared sensor reads.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from cogarch.bodies.base import Body, Pose
from cogarch.compose.build import build_sensed_body
from cogarch.compose.config import AgentConfig, build_config, load_config, load_world
from cogarch.compose.sensor_config import build_sensors, read_sensors
from cogarch.core.errors import ValidationError, shown
from cogarch.core.params import CYCLE_LIMIT
from cogarch.core.rng import RandomStream
from cogarch.sensors.suite import SensedBody
from cogarch.worlds.fit import misfit, point_dims
from cogarch.worlds.tasks import PhaseEnd, Tasks, tasks_of

__all__ = ["ArenaEnv", "EPISODES", "OBSERVATIONS", "REWARDS"]

REWARDS = ("sparse", "shaped")
"""``sparse``: the feedback value when a phase ends, else 0; ``shaped``: plus the decrease in
distance to the current goal."""

EPISODES = ("stream", "iteration")
"""``stream``: one episode truncated at ``max_steps``; ``iteration``: one per iteration."""

OBSERVATIONS = ("position", "egocentric")
"""``position``: the sensed position, the heading and the task on; ``egocentric``: the declared
sensors' readings and the task on."""


class ArenaEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """The cogarch world ``world`` driven by the cogarch body ``body``, one cycle a step.

    Observation (float32), ``position``: the body's sensor vector (``sense()``, the sensed
    ``(x, y)``), its heading as ``(cos, sin)``, then the task on as a one-hot in
    ``tasks.names`` order. ``egocentric``: the readings of ``sensors`` (``[[body.sensors]]``
    tables, in order; none may sense the position), then the same one-hot; its bounds are
    the sensors' declared space, so a heading is in it only where a ``heading`` sensor is.
    Action: the two wheel commands in [-1, 1] (clipped). The current goal of the shaped
    reward is the nearest point of positive value in the context of the task on (the thesis:
    the nearest good target while exploring, home while retreating).
    """

    metadata = {"render_modes": []}  # noqa: RUF012 (gymnasium's Env declares it per instance)

    def __init__(
        self,
        world: str | Path | Mapping[str, Any] | None = None,
        body: str = "kinematic",
        body_params: Mapping[str, Any] | None = None,
        reward: str = "sparse",
        episodes: str = "stream",
        max_steps: int = 500_000,
        observation: str = "position",
        sensors: Sequence[Mapping[str, Any]] | None = None,
    ) -> None:
        if reward not in REWARDS:
            raise ValidationError(
                f"ArenaEnv.reward: must be one of {REWARDS} (got {shown(reward)})"
            )
        if episodes not in EPISODES:
            raise ValidationError(
                f"ArenaEnv.episodes: must be one of {EPISODES} (got {shown(episodes)})"
            )
        if observation not in OBSERVATIONS:
            raise ValidationError(
                f"ArenaEnv.observation: must be one of {OBSERVATIONS} (got {shown(observation)})"
            )
        if observation == "egocentric" and not sensors:
            raise ValidationError(
                "ArenaEnv.sensors: observation 'egocentric' is the declared sensors' readings, "
                f"and none is declared (got {shown(sensors)}); give [[body.sensors]] tables "
                "such as [{'kind': 'range'}]"
            )
        if observation == "position" and sensors:
            raise ValidationError(
                "ArenaEnv.sensors: only observation 'egocentric' reads declared sensors (got "
                f"observation 'position' with {len(sensors)} sensors)"
            )
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or not (
            1 <= max_steps <= CYCLE_LIMIT
        ):
            raise ValidationError(
                f"ArenaEnv.max_steps: must be an integer from 1 to {CYCLE_LIMIT} "
                f"(got {shown(max_steps)})"
            )
        if body_params is not None and not isinstance(body_params, Mapping):
            raise ValidationError(
                f"ArenaEnv.body_params: must be a table of body parameters (got "
                f"{shown(body_params)})"
            )
        self.reward_mode, self.episodes, self.max_steps = reward, episodes, max_steps
        self.observation = observation
        config = _config(world, body, body_params or {}, observation)
        self.world = config.world
        inner = build_sensed_body(config, RandomStream(0), sensors=False)  # among obstacles
        self._sensed = _sensed(inner, sensors, config) if sensors else None
        self.body: Body = inner if self._sensed is None else self._sensed
        self.tasks: Tasks = tasks_of(self.world)
        self.task_names = tuple(self.tasks.names)
        contexts = self.world.contexts()
        self._goals = {
            task: [p for p, v in zip(*contexts[task], strict=True) if v > 0]
            for task in self.task_names
        }
        n = len(self.task_names)
        if self._sensed is not None:
            space = self._sensed.space
            low = np.array([*space.low] + [0.0] * n, dtype=np.float32)
            high = np.array([*space.high] + [1.0] * n, dtype=np.float32)
        else:
            low, high = self._position_bounds(body, config.sensor_offset, n)
        self.observation_space = spaces.Box(low, high)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._cycle = self._iterations = self._iteration_start = 0
        self._start: tuple[float, float] = (float(self.world.home[0]), float(self.world.home[1]))
        self._refusal: str | None = "ArenaEnv.step: called before reset(); call reset() first"
        """Why a step is refused now: before the first reset and after an episode's end."""

    def _position_bounds(self, body: str, offset: float, tasks: int
                         ) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of the positional observation; refused where the body's sensed vector
        does not fit the world's points, as the context levels of ``cogarch run`` refuse it."""
        self.body.reset(0, Pose(*self.world.home, 0.0))
        sensed = len(self.body.sense())
        for context, dim in point_dims(self.world).items():
            why = misfit(sensed, dim, context)
            if why is not None:
                raise ValidationError(f"ArenaEnv.body: {why} (got {shown(body)})")
        # no step goes further than max_step (plus a sensor ahead of the axle): the reach
        reach = max(abs(v) for v in self.world.home) + self.max_steps * self.body.max_step + offset
        high = np.array([reach] * sensed + [1.0, 1.0] + [1.0] * tasks, dtype=np.float32)
        low = np.array([-reach] * sensed + [-1.0, -1.0] + [0.0] * tasks, dtype=np.float32)
        return low, high

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """The body at home with a heading drawn from the env's seeded ``np_random``, and
        the sensors' noise seeded from it too."""
        super().reset(seed=seed)
        heading = float(self.np_random.uniform(-math.pi, math.pi))
        body_seed = int(self.np_random.integers(2**31))
        if self._sensed is not None:
            self._sensed.rng = RandomStream(int(self.np_random.integers(2**31)))
        hx, hy = (float(v) for v in self.world.home)
        self.body.reset(body_seed, Pose(hx, hy, heading))
        self.tasks.reset()
        self._cycle = self._iterations = self._iteration_start = 0
        self._start = (hx, hy)
        self._refusal = None
        return self._observation(), self._info(None)

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One control cycle: apply the wheel commands, judge the task at the chassis.

        Once an episode has ended (terminated or truncated), and before the first
        :meth:`reset`, it raises gymnasium's ``ResetNeeded``: what follows a step past the end
        is no episode (gymnasium's ``OrderEnforcing`` refuses only a step before any reset).
        """
        if self._refusal is not None:
            raise ResetNeeded(self._refusal)
        wheels = np.asarray(action, dtype=float)
        if wheels.size != 2:
            raise ValidationError(
                f"ArenaEnv.step: the action must be the 2 wheel commands (got {shown(action)})"
            )
        motor = np.clip(wheels.reshape(2), -1.0, 1.0).tolist()
        shaped, task = self.reward_mode == "shaped", self.tasks.task
        before = self._distance(task) if shaped else 0.0
        self.body.apply(motor)
        self._cycle += 1
        end = self.tasks.check(self.body.pose)
        reward = end.value if end is not None else 0.0
        if shaped:  # the approach to the goal of the task on at the start of the step
            reward += before - self._distance(task)
        info = self._info(end)
        terminated = False
        if end is not None and end.ends_iteration:
            self._iterations += 1
            info["iterations"] = self._iterations
            info["iteration_cycles"] = self._cycle - self._iteration_start
            optimal = self.world.optimal_cycles(self._start, self.body.max_step)
            info["optimal_cycles"] = float(optimal)
            self._iteration_start = self._cycle
            self._start = (float(self.body.pose.x), float(self.body.pose.y))
            terminated = self.episodes == "iteration"
        truncated = not terminated and self._cycle >= self.max_steps
        if terminated or truncated:
            how = "terminated" if terminated else "truncated"
            self._refusal = (f"ArenaEnv.step: the episode has ended ({how}); call reset() "
                             "before stepping again")
        return self._observation(), float(reward), terminated, truncated, info

    def _distance(self, task: str) -> float:
        """Distance from the chassis to the nearest positive point of ``task``'s context."""
        goals = self._goals[task]
        if not goals:
            return 0.0
        x, y = self.body.pose.x, self.body.pose.y
        return min(math.hypot(x - gx, y - gy) for gx, gy in goals)

    def _observation(self) -> np.ndarray:
        onehot = [1.0 if name == self.tasks.task else 0.0 for name in self.task_names]
        if self._sensed is not None:
            return np.array([*self._sensed.sense(), *onehot], dtype=np.float32)
        heading = self.body.pose.heading
        return np.array(
            [*self.body.sense(), math.cos(heading), math.sin(heading), *onehot], dtype=np.float32
        )

    def _info(self, end: PhaseEnd | None) -> dict[str, Any]:
        return {
            "cycle": self._cycle,
            "iterations": self._iterations,
            "phase_end": end.task if end is not None else None,
            "target": end.target if end is not None else -1,
        }


def _config(world: str | Path | Mapping[str, Any] | None, body: str,
            body_params: Mapping[str, Any], observation: str) -> AgentConfig:
    """The default agent file with the world and body ``cogarch run --body BODY --world WORLD``
    gives it (``world`` also as a ``[world]`` table).

    The default agent file supplies the body's parameters (``[body.<kind>]``),
    ``body_params`` overrides them, and a bounded world walls in a body that takes a
    ``bound``. A world that hides the position (``position_visible = false``) takes the
    egocentric observation only; the default agent's levels, which need the position, are
    not checked against it (the env runs none of them).
    """
    default = load_config(None)
    raw = copy.deepcopy(default.raw)
    if isinstance(world, Mapping):
        raw["world"] = copy.deepcopy(dict(world))
    elif world is not None:
        raw["world"] = load_world(world)
    if raw["world"].get("position_visible", True) is False:
        if observation != "egocentric":
            raise ValidationError(
                f"ArenaEnv.observation: world.position_visible = false hides the position, "
                f"which observation {observation!r} gives; use observation 'egocentric'"
            )
        del raw["world"]["position_visible"]
    tables = raw.setdefault("body", {})
    tables["kind"] = body
    tables[body] = {**tables.get(body, {}), **body_params}
    return build_config(raw, f"ArenaEnv(world={shown(world)})")


def _sensed(body: Body, sensors: Sequence[Mapping[str, Any]], config: AgentConfig
            ) -> SensedBody:
    """``body`` sensing through the ``sensors`` tables, none of which may sense the position."""
    if isinstance(sensors, (str, Mapping)):
        raise ValidationError(
            f"ArenaEnv.sensors: must be a list of [[body.sensors]] tables (got {shown(sensors)})"
        )
    specs = read_sensors(list(sensors), config.world, "ArenaEnv.sensors")
    sensed = SensedBody(body, build_sensors(specs, config.world, body.max_step), RandomStream(0),
                        where="ArenaEnv.sensors")
    if sensed.position_slice is not None:
        spec = next(s for (_, sensor), s in zip(sensed.sensors, specs, strict=True)
                    if getattr(sensor, "positional", False))
        raise ValidationError(
            f"{spec.where}.kind: {spec.kind!r} senses the position, which observation "
            "'egocentric' leaves out"
        )
    return sensed
