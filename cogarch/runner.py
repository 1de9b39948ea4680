"""The loop body <-> world <-> controller, iteration bookkeeping and observer calls."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

from cogarch.agent import Feedback
from cogarch.bodies.base import Body, Pose
from cogarch.errors import NonFiniteError, ValidationError
from cogarch.observers import Observer
from cogarch.rng import RandomStream
from cogarch.worlds.arena import Arena
from cogarch.worlds.tasks import ExploreRetreat, PhaseEnd

__all__ = ["Controller", "IterationRecord", "RunResult", "Runner"]


class Controller(Protocol):
    """Anything that maps (sensor vector, feedback) to a motor vector: the agent, baselines."""

    def step(self, sensor: Sequence[float], feedback: Feedback) -> Sequence[float]: ...


@dataclass(frozen=True)
class IterationRecord:
    """One explore + retreat: cycles spent, the physical limit, the target reached, map size."""

    iteration: int
    cycles: int
    optimal_cycles: float
    target: int
    target_value: float
    motor_nodes: int


@dataclass
class RunResult:
    """What a run produced: its iterations, cycles spent in all, and whether it finished."""

    seed: int
    iterations: list[IterationRecord] = field(default_factory=list)
    cycles: int = 0
    completed: bool = False
    wall_s: float = 0.0
    stopped: str | None = None
    """Why an unfinished run ended: the cycle cap, or ``Runner.stop_reason``."""

    @property
    def unfinished_cycles(self) -> int:
        """Cycles of the last iteration that did not finish before the cap."""
        return self.cycles - sum(r.cycles for r in self.iterations)


class Runner:
    """Drive ``controller`` in ``arena`` with ``body``, telling ``observers`` what happens.

    Every random draw of the run (start heading, noise, baselines) comes from ``rng``.
    Setting ``stop_reason`` (a signal handler does) ends the run at the next cycle boundary.
    """

    def __init__(
        self,
        controller: Controller,
        body: Body,
        arena: Arena,
        rng: RandomStream,
        observers: Sequence[Observer] = (),
        max_cycles: int = 500_000,
    ) -> None:
        if max_cycles < 1:
            raise ValidationError(f"run.max_cycles: must be >= 1 (got {max_cycles!r})")
        self.controller = controller
        self.body = body
        self.arena = arena
        self.rng = rng
        self.observers = list(observers)
        self.max_cycles = max_cycles
        self.tasks = ExploreRetreat(arena)
        self.cycle = 0
        self.sensor: tuple[float, ...] = ()
        self.motor: Sequence[float] = ()
        self.stop_reason: str | None = None

    def run(self, iterations: int) -> RunResult:
        """Run until ``iterations`` explore+retreat pairs are done or ``max_cycles`` are spent."""
        if iterations < 1:
            raise ValidationError(f"run.iterations: must be >= 1 (got {iterations!r})")
        result = RunResult(seed=self.rng.seed)
        started = time.perf_counter()
        heading = (self.rng.uniform() * 2.0 - 1.0) * math.pi
        self.body.reset(self.rng.seed, Pose(self.arena.home[0], self.arena.home[1], heading))
        self.tasks.reset()
        watchers = [o for o in self.observers if type(o).on_cycle is not Observer.on_cycle]
        for o in self.observers:
            o.on_start(self)
        feedback = {task: Feedback(task) for task in ("explore", "retreat")}
        body, tasks, controller = self.body, self.tasks, self.controller
        sensor = self._sensed(body.sense(), 0)
        fb = feedback[tasks.task]
        start = body.pose[:2]
        iteration_start = 0
        phase: PhaseEnd | None = None
        cycle = 0
        done = False
        while cycle < self.max_cycles and not done and self.stop_reason is None:
            motor = controller.step(sensor, fb)
            body.apply(motor)
            cycle += 1
            sensor = self._sensed(body.sense(), cycle)
            self.cycle, self.sensor, self.motor = cycle, sensor, motor
            end = tasks.check(body.pose)  # tasks are judged at the chassis, not the sensor
            if end is None:
                fb = feedback[tasks.task]
            else:
                fb = Feedback(tasks.task, end.value, end.task)
                for o in self.observers:
                    o.on_phase(self, end)
                if end.task == "explore":
                    phase = end
                else:
                    record = IterationRecord(
                        iteration=len(result.iterations) + 1,
                        cycles=cycle - iteration_start,
                        optimal_cycles=self.arena.optimal_cycles(start, body.max_step),
                        target=phase.target if phase else -1,
                        target_value=phase.value if phase else 0.0,
                        motor_nodes=int(getattr(controller, "motor_nodes", 0)),
                    )
                    result.iterations.append(record)
                    for o in self.observers:
                        o.on_iteration(self, record)
                    iteration_start, start = cycle, body.pose[:2]
                    done = len(result.iterations) == iterations
            for o in watchers:
                o.on_cycle(self)
        result.cycles = cycle
        result.completed = len(result.iterations) == iterations
        if not result.completed:
            cap = f"stopped at the cycle cap ({self.max_cycles:,} cycles)"
            result.stopped = self.stop_reason or cap
        result.wall_s = time.perf_counter() - started
        for o in self.observers:
            o.on_end(self, result)
        return result

    @staticmethod
    def _sensed(sensor: Sequence[float], cycle: int) -> tuple[float, ...]:
        values = tuple(sensor)
        for i, v in enumerate(values):
            if not math.isfinite(v):
                raise NonFiniteError(
                    f"sensor value {i} is {v!r} at cycle {cycle}: "
                    "the body produced a non-finite state"
                )
        return values
