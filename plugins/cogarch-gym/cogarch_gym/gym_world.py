"""A gymnasium environment as a cogarch body and world: body kind ``gym``, world kind ``gym``.

The body steps the env: its motor vector, rescaled from [-1, 1] to the env's action Box,
is the action, and its sensor vector is its place in the plane followed by the env's
observation. The world's one task, ``episode``, ends when the env's episode does (it
terminates or is truncated), with the feedback value the sign of the episode's return
(or the return itself); each episode is one iteration. The body hands each step's outcome
to the world's tasks on the pose the runner judges tasks at (:class:`GymPose`).
"""

from __future__ import annotations

import difflib
import importlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Self

import gymnasium
import numpy as np
from gymnasium import spaces

from cogarch.bodies.base import Pose
from cogarch.core.errors import CheckpointError, ConfigError, ValidationError, shown
from cogarch.core.fields import Fields
from cogarch.core.params import Params, param
from cogarch.worlds.arena import Target
from cogarch.worlds.tasks import PhaseEnd

__all__ = [
    "DRIVE",
    "GymBody",
    "GymBodyParams",
    "GymPose",
    "GymTasks",
    "GymWorld",
    "GymWorldParams",
    "Outcome",
    "make_env",
]

DRIVE = "gym"
"""The drive of a gym body: its motor vector is an env's action, not two wheel speeds."""

DEFAULT_ENV = "MountainCarContinuous-v0"

TASK = "episode"
"""The gym world's one task: it ends when the env's episode ends."""


def make_env(env_id: str, where: str) -> gymnasium.Env[Any, Any]:
    """The env ``env_id`` (``"module:Id"`` imports ``module`` first), checked Box/Box.

    Any fault is a one-line :class:`ConfigError` naming ``where`` and the id.
    """
    module, _, name = env_id.rpartition(":")
    if module:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise ConfigError(f"{where}: cannot import {module!r} for {env_id!r}: {exc}") from None
    if name not in gymnasium.registry:
        close = difflib.get_close_matches(name, list(gymnasium.registry), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ConfigError(f"{where}: unknown gymnasium env {env_id!r}{hint}")
    try:
        env = gymnasium.make(name)
    except Exception as exc:  # a third-party env's constructor may raise anything
        cause = " ".join(str(exc).split())  # one line, whatever the env's message
        raise ConfigError(f"{where}: gymnasium could not make {env_id!r}: {cause}") from None
    obs, act = env.observation_space, env.action_space
    if not isinstance(obs, spaces.Box) or not isinstance(act, spaces.Box):
        env.close()
        raise ConfigError(
            f"{where}: {env_id!r} must have Box observation and action spaces "
            f"(got {type(obs).__name__} and {type(act).__name__})"
        )
    if not (np.all(np.isfinite(act.low)) and np.all(np.isfinite(act.high))):
        env.close()
        raise ConfigError(
            f"{where}: {env_id!r} has an unbounded action Box ({act}); the motor vector in "
            "[-1, 1] is rescaled to its bounds"
        )
    return env


@dataclass(frozen=True)
class Outcome:
    """What the env's last step told: whether the episode ended, how, and its return so far."""

    env: str
    terminated: bool
    truncated: bool
    episode_return: float


class GymPose(Pose):
    """The gym body's pose in the plane (it stays where it was reset), carrying the outcome
    of the env's last step, which the gym world's tasks read."""

    outcome: Outcome | None

    def __new__(
        cls, x: float, y: float, heading: float, outcome: Outcome | None = None
    ) -> GymPose:
        self = super().__new__(cls, x, y, heading)
        self.outcome = outcome
        return self


@dataclass(frozen=True)
class GymBodyParams(Params):
    """The ``[body.gym]`` table: which env the body steps."""

    prefix = "body.gym"

    env: str = param(
        DEFAULT_ENV,
        doc="gymnasium id of the env (\"module:Id\" imports module first); a gym world gives "
        "its own",
    )


class GymBody:
    """A gymnasium env as a body: the motor vector is its action, the observation its sense.

    ``sense()`` is the body's place in the plane ``(x, y)``, where it was reset (a gym env
    has no place in cogarch's plane), followed by the flattened observation. The motor
    vector's first components, as many as the action has, are rescaled from [-1, 1] to the
    action Box. When an episode ends the env starts the next one at the following cycle.
    """

    Params = GymBodyParams
    drive = DRIVE
    select_with = ("--set", 'world={kind = "gym"}', "--set", 'levels.sensor.prototypes="context"')
    """On the default agent it needs a gym world and a sensor level that senses no bearings."""
    max_step = 1.0
    """The body never moves in the plane; a positive step only satisfies the protocol."""

    def __init__(self, params: GymBodyParams | None = None) -> None:
        self.params = params or GymBodyParams()
        self.env = make_env(self.params.env, "body.gym.env")
        box = self.env.action_space
        assert isinstance(box, spaces.Box)  # make_env checked it
        self._box = box
        self.actions = int(np.prod(box.shape))
        self._pose = GymPose(0.0, 0.0, 0.0)
        self._obs = np.zeros(0)
        self._done = True
        self._return = 0.0

    def reset(self, seed: int, pose: Pose) -> None:
        """Start the env's first episode under ``seed``; the body stays at ``pose``."""
        obs, _ = self.env.reset(seed=int(seed))
        self._obs = np.asarray(obs, dtype=float).ravel()
        self._done, self._return = False, 0.0
        self._pose = GymPose(float(pose[0]), float(pose[1]), float(pose[2]))

    def apply(self, motor: Sequence[float]) -> None:
        """One env step with the motor vector rescaled to the action Box (a new episode first
        if the last one ended)."""
        if len(motor) < self.actions:
            raise ValidationError(
                f"body.gym: {self.params.env} takes {self.actions} action values and the motor "
                f"vector has {len(motor)} (set levels.motor.dim = {self.actions})"
            )
        if self._done:
            obs, _ = self.env.reset()
            self._obs, self._done, self._return = np.asarray(obs, dtype=float).ravel(), False, 0.0
        unit = np.clip(np.asarray(motor[: self.actions], dtype=float), -1.0, 1.0)
        low, high = self._box.low.ravel(), self._box.high.ravel()
        action = (low + (unit + 1.0) * 0.5 * (high - low)).reshape(self._box.shape)
        obs, reward, terminated, truncated, _ = self.env.step(action.astype(self._box.dtype))
        self._obs = np.asarray(obs, dtype=float).ravel()
        self._return += float(reward)
        self._done = bool(terminated or truncated)
        outcome = Outcome(self.params.env, bool(terminated), bool(truncated), self._return)
        x, y, heading = self._pose
        self._pose = GymPose(x, y, heading, outcome)

    def sense(self) -> tuple[float, ...]:
        """Where the body is, then the env's observation."""
        return (self._pose.x, self._pose.y, *map(float, self._obs))

    @property
    def pose(self) -> GymPose:
        return self._pose


@dataclass(frozen=True)
class GymWorldParams(Params):
    """The ``[world]`` table of a gym world."""

    prefix = "world"

    env: str = param(
        DEFAULT_ENV, doc="gymnasium id of the env (\"module:Id\" imports module first)"
    )
    value: str = param(
        "sign",
        choices=("sign", "return"),
        doc="feedback when an episode ends: the sign of its return (+1, 0, -1) or the return",
    )


@dataclass(frozen=True)
class GymWorld:
    """A gymnasium env as a world: one task, ``episode``, ending when the env's episode ends.

    Home is the origin and the one target, the end of an episode, is drawn there; the
    context of ``episode`` is a single point of value 0 at the centre of the observation
    Box (finite bounds; 0 elsewhere), so that a context level learns its evaluated points
    (``points = "learned"``). There is no known shortest episode: ``optimal_cycles`` is 0.
    """

    select_with: ClassVar[tuple[str, ...]] = (
        "--body", "gym", "--set", 'levels.sensor.prototypes="context"'
    )
    """On the default agent it needs the gym body and a sensor level that senses no bearings."""

    params: GymWorldParams
    observations: int = field(default=0, compare=False)
    centre: tuple[float, ...] = field(default=(), compare=False)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], path: str = "world") -> Self:
        """Validate the table and read the env's observation Box (the env is made once)."""
        params = GymWorldParams.from_mapping(data, path)
        env = make_env(params.env, f"{path}.env")
        box = env.observation_space
        env.close()
        if not isinstance(box, spaces.Box):
            raise ConfigError(f"{path}.env: {params.env!r} observes a "
                              f"{type(box).__name__}; a cogarch world reads a Box")
        low, high = (np.asarray(b, dtype=float).ravel() for b in (box.low, box.high))
        finite = np.isfinite(low) & np.isfinite(high)
        centre = np.where(finite, (np.where(finite, low, 0) + np.where(finite, high, 0)) / 2, 0.0)
        return cls(params, int(low.size), tuple(float(c) for c in centre))

    def to_dict(self) -> dict[str, Any]:
        return self.params.to_dict()

    def body_params(self) -> dict[str, Any]:
        """The env a body with an ``env`` parameter (the gym body) should step."""
        return {"env": self.params.env}

    @property
    def home(self) -> tuple[float, float]:
        return (0.0, 0.0)

    @property
    def radius(self) -> float:
        return 1.0

    @property
    def targets(self) -> tuple[Target, ...]:
        return (Target(0.0, 0.0, 1.0),)

    def contexts(self) -> dict[str, tuple[list[tuple[float, ...]], list[float]]]:
        return {TASK: ([(*self.home, *self.centre)], [0.0])}

    def tasks(self) -> GymTasks:
        return GymTasks(self.params)

    def optimal_cycles(self, start: Sequence[float], max_step: float) -> float:
        return 0.0


class GymTasks:
    """The task ``episode``: it ends (and with it an iteration) when the env's episode ends.

    Its value is the sign of the episode's return, or the return (``world.value``); its
    target is 0 when the episode terminated (reached an end state), -1 when truncated.
    """

    names: tuple[str, ...] = (TASK,)
    task: str = TASK

    def __init__(self, params: GymWorldParams) -> None:
        self.params = params

    def reset(self) -> None:
        """There is one task: nothing to start again."""

    def check(self, pose: Sequence[float]) -> PhaseEnd | None:
        """The end of the episode the body's last step finished, if it finished one."""
        outcome = getattr(pose, "outcome", None)
        if outcome is None or not (outcome.terminated or outcome.truncated):
            return None
        if outcome.env != self.params.env:
            raise ValidationError(
                f"world.env: the world is {self.params.env!r} and the body steps "
                f"{outcome.env!r}; leave body.gym.env out so that it takes the world's"
            )
        ret = outcome.episode_return
        value = math.copysign(1.0, ret) if ret else 0.0
        if self.params.value == "return":
            value = ret
        return PhaseEnd(TASK, 0 if outcome.terminated else -1, value, ends_iteration=True)

    def state(self) -> dict[str, Any]:
        return {"task": TASK}

    def restore(self, fields: Fields) -> None:
        task = fields.text("task")
        if task != TASK:
            raise CheckpointError(f"checkpoint {fields.where}.task: {shown(task)} is not {TASK!r}")
