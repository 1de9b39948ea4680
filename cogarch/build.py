"""Turn a validated agent file into the parts of a run: agent, body, runner."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cogarch.agent import Agent
from cogarch.bodies.mount import SensorMount
from cogarch.config import AgentConfig
from cogarch.levels.context import HandMadeContexts
from cogarch.levels.motor import MotorLevel, MotorSettings
from cogarch.observers import Observer
from cogarch.plugins import registry
from cogarch.rng import RandomStream
from cogarch.runner import Runner

__all__ = ["build_agent", "build_body", "build_runner"]


def build_body(kind: str, params: dict[str, Any], sensor_offset: float = 0.0) -> Any:
    """The registered body ``kind`` with its parameters (validated under ``body.<kind>``).

    With ``sensor_offset > 0`` the body senses the point that far ahead of its axle.
    """
    registry().spec("body", kind, where="body.kind")
    body = registry().build("body", kind, params, where=f"body.{kind}")
    return SensorMount(body, sensor_offset) if sensor_offset else body


def build_agent(
    config: AgentConfig,
    rng: RandomStream,
    motor: MotorSettings | None = None,
    body: Any = None,
) -> Agent:
    """The agent of ``config``: hand-made contexts over motor levels (``motor`` overrides).

    ``body`` lends its heading to a sensor level that senses it (bearing mode), and what
    its actuators did to motor levels that optimise towards it (``toward = "actuated"``).
    """
    settings = motor or config.motor

    actuated = (lambda: body.actuated) if hasattr(body, "actuated") else None

    def make_motor(name: str) -> MotorLevel:
        return MotorLevel(settings, name=name, actuated=actuated)

    heading = (lambda: body.pose.heading) if body is not None else None
    contexts = HandMadeContexts(config.world.contexts(), config.sensor, make_motor, heading)
    return Agent(contexts, rng)


def build_runner(
    config: AgentConfig,
    *,
    seed: int | None = None,
    observers: Sequence[Observer] = (),
    body: Any = None,
) -> Runner:
    """A ready runner for ``config`` (seed from the file unless given)."""
    rng = RandomStream(config.run.seed if seed is None else seed)
    if body is None:
        body = build_body(config.body, config.body_params, config.sensor_offset)
    agent = build_agent(config, rng, body=body)
    return Runner(agent, body, config.world, rng, observers, config.run.max_cycles)
