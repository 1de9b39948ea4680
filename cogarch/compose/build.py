"""Turn a validated agent file into the parts of a run: agent, body, runner."""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from typing import Any

from cogarch.bodies.base import Body, Obstructable, Paced
from cogarch.bodies.mount import SensorMount
from cogarch.compose.config import AgentConfig
from cogarch.compose.sensor_config import build_sensors, sensed_space
from cogarch.core.deprecation import deprecated
from cogarch.core.errors import ConfigError
from cogarch.core.rng import RandomStream
from cogarch.levels.agent import Agent
from cogarch.levels.base import Level, Owning
from cogarch.plugins import registry
from cogarch.run.observers import Observer
from cogarch.run.runner import Runner
from cogarch.sensors.base import Space
from cogarch.sensors.suite import SensedBody
from cogarch.worlds.obstacles import obstacles_of, robot_radius_of

__all__ = ["build_agent", "build_body", "build_levels", "build_runner", "build_sensed_body",
           "handed_to", "stride_of"]


def build_body(kind: str, params: dict[str, Any], sensor_offset: float = 0.0) -> Body:
    """The registered body ``kind`` with its parameters (validated under ``body.<kind>``).

    With ``sensor_offset > 0`` the body senses the point that far ahead of its axle.
    """
    registry().spec("body", kind, where="body.kind")
    body: Body = registry().build("body", kind, params, where=f"body.{kind}")
    return SensorMount(body, sensor_offset) if sensor_offset else body


def build_sensed_body(config: AgentConfig, rng: RandomStream, *, sensors: bool = True) -> Body:
    """The body of ``config`` among its world's obstacles, sensing through its declared
    sensors (``sensors=False``: its own ``sense()``, for controllers that need no senses).

    Sensor noise is drawn from ``rng``, the run's random stream.
    """
    body = build_body(config.body, config.body_params, config.sensor_offset)
    boxes = obstacles_of(config.world)
    if boxes:
        if not isinstance(body, Obstructable):
            raise ConfigError(
                f"world.obstacles: body {config.body!r} cannot be kept out of obstacles (it has "
                "no set_obstacles(boxes, radius)); use a world without obstacles"
            )
        body.set_obstacles(boxes, robot_radius_of(config.world))
    if sensors and config.sensors:
        body = SensedBody(body, build_sensors(config.sensors, config.world, body.max_step), rng)
    return body


def stride_of(config: AgentConfig) -> float | None:
    """The body's ``max_step`` as its validated parameters give it (None: they have none)."""
    cls = registry().params_class("body", config.body, where="body.kind")
    params = cls.from_mapping(config.body_params, f"body.{config.body}")
    if not isinstance(params, Paced):
        return None
    step = params.max_step
    return float(step) if isinstance(step, (int, float)) else None


def build_levels(config: AgentConfig) -> list[Level]:
    """The stack of ``config``, top first: each level built knowing, as plain data, the
    owners the level above will ask it for."""
    levels: list[Level] = []
    owners: tuple[str, ...] = ()
    sensors = tuple(build_sensors(config.sensors, config.world, stride_of(config)))
    senses = sensed_space(sensors)
    for spec in config.levels:
        handed = handed_to(registry().load("level", spec.kind, where=f"{spec.where}.kind"),
                           spec, owners, levels, senses, sensors)
        level: Level = registry().build(
            "level", spec.kind, spec.params, where=spec.where,
            context={"name": spec.name, "world": config.world, **handed},
        )
        levels.append(level)
        owners = tuple(level.owners()) if isinstance(level, Owning) else ()
    return levels


def handed_to(kind: Any, spec: Any, owners: Sequence[str], built: Sequence[object],
              senses: Space | None = None,
              sensors: Sequence[tuple[str, Any]] = ()) -> dict[str, Any]:
    """The keywords a level class of ``kind`` takes for what the level above names:
    ``owners`` (the names, as data); a class written for the older ``above`` (the levels
    themselves) still gets them, with a warning naming the new form. A class that takes
    ``senses`` also gets the space of the percept's sensor vector (None: the body declares
    no sensors); one that takes ``sensors``, the declared sensors as ``(name, sensor)``
    pairs (built for the world, apart from the body's: for their geometry, not to read)."""
    try:
        taken = set(inspect.signature(kind).parameters)
    except (TypeError, ValueError):  # a factory whose signature cannot be read
        taken = set()
    if "above" in taken and "owners" not in taken:
        deprecated(f"{spec.where}: level kind {spec.kind!r} takes above= (the levels above "
                   "it); take owners= instead, the names the level above will ask for")
        handed: dict[str, Any] = {"above": tuple(built)}
    else:
        handed = {"owners": tuple(owners)}
    if "senses" in taken:
        handed["senses"] = senses
    if "sensors" in taken:
        handed["sensors"] = tuple(sensors)
    return handed


def build_agent(config: AgentConfig, rng: RandomStream, *, frozen: bool = False) -> Agent:
    """The agent of ``config`` (``frozen``: with optimisation off, the frozen baseline)."""
    return Agent(build_levels(config.frozen() if frozen else config), rng)


def build_runner(
    config: AgentConfig,
    *,
    seed: int | None = None,
    observers: Sequence[Observer] = (),
    body: Body | None = None,
) -> Runner:
    """A ready runner for ``config`` (seed from the file unless given)."""
    rng = RandomStream(config.run.seed if seed is None else seed)
    if body is None:
        body = build_sensed_body(config, rng)
    agent = build_agent(config, rng)
    return Runner(agent, body, config.world, rng, observers, config.run.max_cycles)
