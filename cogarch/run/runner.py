"""The loop body <-> world <-> controller, iteration bookkeeping and observer calls."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Protocol, runtime_checkable

from cogarch.bodies.base import Actuated, Body, Pose
from cogarch.core.errors import CheckpointError, NonFiniteError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.signal import HIDDEN, Feedback, Percept
from cogarch.levels.snapshot import AgentView
from cogarch.run.observer_events import Cycle, End, Start
from cogarch.run.observers import Observer
from cogarch.run.older_observers import event_observers
from cogarch.sensors.suite import SensedBody
from cogarch.worlds.base import World
from cogarch.worlds.facts import facts_of
from cogarch.worlds.tasks import PhaseEnd, tasks_of

__all__ = ["Controller", "Counted", "IterationRecord", "RunResult", "Runner", "Staged", "Viewed",
           "motor_nodes_of"]


class Controller(Protocol):
    """Anything that maps (percept, feedback) to a motor vector: the agent, baselines."""

    def step(self, percept: Percept, feedback: Feedback) -> Sequence[float]: ...


@runtime_checkable
class Viewed(Protocol):
    """A controller viewers may see (the agent; a baseline is not): plain data of its levels."""

    def snapshot(self, detail: Any = "all") -> AgentView: ...


@runtime_checkable
class Staged(Protocol):
    """A controller of levels, each standing in a role; observers are told the roles."""

    @property
    def roles(self) -> dict[str, str]: ...


@runtime_checkable
class Counted(Protocol):
    """A controller that counts its motor prototypes; each iteration's record gives them."""

    @property
    def motor_nodes(self) -> int: ...


def motor_nodes_of(controller: Controller) -> int:
    """The controller's motor prototypes (0 for one without levels)."""
    return int(controller.motor_nodes) if isinstance(controller, Counted) else 0


@dataclass(frozen=True)
class IterationRecord:
    """One iteration of the world's tasks (thesis: explore + retreat), as observers get it.

    ``iteration`` counts from 1; ``cycles`` it took; ``optimal_cycles`` the fewest it could
    have taken from where it started at the body's ``max_step`` (the physical limit;
    ``optimal_cycles / cycles`` is its path efficiency); ``target`` the index of the last
    target reached in it (-1 for none) and ``target_value`` what that earned (0.0);
    ``motor_nodes`` the controller's motor prototypes at its end (0 if it counts none).
    """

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


@dataclass
class _Loop:
    """The run loop's state at a cycle boundary: what a checkpoint needs to go on from."""

    iterations: list[IterationRecord]
    cycle: int
    sensor: tuple[float, ...]
    motor: list[float]
    feedback: Feedback
    start: tuple[float, float]
    iteration_start: int
    phase: PhaseEnd | None
    wall_s: float


class Runner:
    """Drive ``controller`` in ``arena`` with ``body``, telling ``observers`` what happens
    (each callback given an event of :mod:`cogarch.run.observer_events`).

    Every random draw of the run (start heading, noise, baselines) comes from ``rng``.
    Setting ``stop_reason`` (a signal handler does) ends the run at the next cycle boundary.
    ``checkpoint``, if set, is called every ``checkpoint_every`` cycles (0: never) and once
    when the run ends; :meth:`state` then describes the loop, and :meth:`restore` on a
    fresh runner makes the next ``run`` go on from there.
    """

    def __init__(
        self,
        controller: Controller,
        body: Body,
        arena: World,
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
        self.tasks = tasks_of(arena)
        self._visible = facts_of(arena).task_visible
        self.cycle = 0
        self.sensor: tuple[float, ...] = ()
        self.motor: Sequence[float] = ()
        self.stop_reason: str | None = None
        self.checkpoint: Callable[[Runner], None] | None = None
        self.checkpoint_every = 0
        self._loop: _Loop | None = None  # restored, or parked for a checkpoint

    def run(self, iterations: int) -> RunResult:
        """Run until ``iterations`` iterations of the world's tasks are done or ``max_cycles``
        are spent (a phase whose end says ``ends_iteration`` completes one).

        After :meth:`restore` the run goes on from the restored cycle instead of starting.
        """
        if iterations < 1:
            raise ValidationError(f"run.iterations: must be >= 1 (got {iterations!r})")
        result = RunResult(seed=self.rng.seed)
        started = time.perf_counter()
        loop, self._loop = self._loop, None
        if loop is None:
            heading = (self.rng.uniform() * 2.0 - 1.0) * math.pi
            self.body.reset(self.rng.seed, Pose(self.arena.home[0], self.arena.home[1], heading))
            self.tasks.reset()
        hooks = event_observers(self.observers, self)
        watchers = [h for o, h in zip(self.observers, hooks, strict=True)
                    if getattr(type(o), "on_cycle", Observer.on_cycle) is not Observer.on_cycle]
        controller = self.controller
        snapshot = controller.snapshot if isinstance(controller, Viewed) else None
        roles = controller.roles if isinstance(controller, Staged) else {}
        begun = Start(self.cycle, self.body.pose, self.sensor, self.tasks.task, snapshot,
                      self.arena, self.body, tuple(loop.iterations) if loop else (), roles)
        for o in hooks:
            o.on_start(begun)
        told = {task: task if self._visible else HIDDEN for task in self.tasks.names}
        feedback = {task: Feedback(told[task]) for task in self.tasks.names}
        body, tasks, controller = self.body, self.tasks, self.controller
        sensed = _Senses(body)
        if loop is None:
            percept = sensed(0)
            fb = feedback[tasks.task]
            start = body.pose[:2]
            iteration_start = 0
            phase: PhaseEnd | None = None
            cycle = 0
            earlier_s = 0.0
        else:
            result.iterations = list(loop.iterations)
            percept = sensed(loop.cycle, loop.sensor)
            fb, start = loop.feedback, loop.start
            iteration_start, phase, cycle = loop.iteration_start, loop.phase, loop.cycle
            earlier_s = loop.wall_s
        every = self.checkpoint_every if self.checkpoint is not None else 0
        mark = (cycle // every + 1) * every if every else -1
        saved = -1
        done = len(result.iterations) >= iterations
        while cycle < self.max_cycles and not done and self.stop_reason is None:
            motor = controller.step(percept, fb)
            body.apply(motor)
            cycle += 1
            percept = sensed(cycle)
            self.cycle, self.sensor, self.motor = cycle, percept.sensor, motor
            pose = body.pose
            end = tasks.check(pose)  # tasks are judged at the chassis, not the sensor
            if end is None:
                fb = feedback[tasks.task]
            else:
                fb = Feedback(told[tasks.task], end.value, told[end.task])
                for o in hooks:
                    o.on_phase(end)
                if end.target >= 0:  # the iteration's target: the last one reached in it
                    phase = end
                if end.ends_iteration:
                    record = IterationRecord(
                        iteration=len(result.iterations) + 1,
                        cycles=cycle - iteration_start,
                        optimal_cycles=self.arena.optimal_cycles(start, body.max_step),
                        target=phase.target if phase else -1,
                        target_value=phase.value if phase else 0.0,
                        motor_nodes=motor_nodes_of(controller),
                    )
                    result.iterations.append(record)
                    for o in hooks:
                        o.on_iteration(record)
                    iteration_start, start, phase = cycle, body.pose[:2], None
                    done = len(result.iterations) == iterations
            if watchers:
                now = Cycle(cycle, pose, percept.sensor, tasks.task, snapshot, motor)
                for o in watchers:
                    o.on_cycle(now)
            if cycle == mark:
                self._park(
                    result, cycle, percept.sensor, fb, start, iteration_start, phase, earlier_s,
                    started,
                )
                self.checkpoint(self)  # type: ignore[misc]
                mark, saved = mark + every, cycle
        result.cycles = cycle
        result.completed = len(result.iterations) >= iterations
        if not result.completed:
            cap = f"stopped at the cycle cap ({self.max_cycles:,} cycles)"
            result.stopped = self.stop_reason or cap
        result.wall_s = earlier_s + time.perf_counter() - started
        if self.checkpoint is not None and saved != cycle:
            self._park(
                result, cycle, percept.sensor, fb, start, iteration_start, phase, earlier_s,
                started,
            )
            self.checkpoint(self)
        ended = End(self.cycle, body.pose, self.sensor, tasks.task, snapshot, result)
        for o in hooks:
            o.on_end(ended)
        return result

    def _park(
        self,
        result: RunResult,
        cycle: int,
        sensor: tuple[float, ...],
        fb: Feedback,
        start: Sequence[float],
        iteration_start: int,
        phase: PhaseEnd | None,
        earlier_s: float,
        started: float,
    ) -> None:
        """Keep the loop's locals where :meth:`state` finds them (at a cycle boundary)."""
        self._loop = _Loop(
            list(result.iterations), cycle, sensor, [float(m) for m in self.motor], fb,
            (float(start[0]), float(start[1])), iteration_start, phase,
            earlier_s + time.perf_counter() - started,
        )

    def state(self) -> dict[str, Any]:
        """The loop at the last checkpoint: cycle, sensing, feedback, iterations so far."""
        loop = self._loop
        if loop is None:
            raise CheckpointError("runner: no cycle boundary to describe (the run has not begun)")
        return {
            "cycle": loop.cycle,
            "sensor": list(loop.sensor),
            "motor": loop.motor,
            "feedback": asdict(loop.feedback),
            "start": list(loop.start),
            "iteration_start": loop.iteration_start,
            "phase": asdict(loop.phase) if loop.phase is not None else None,
            "iterations": [asdict(r) for r in loop.iterations],
            "wall_s": loop.wall_s,
        }

    def restore(self, f: Fields) -> None:
        """Make the next ``run`` go on from the loop of :meth:`state` (read through ``f``)."""
        cycle = f.integer("cycle", 0)
        sensor, motor = f.numbers("sensor"), f.numbers("motor")
        fb = f.sub("feedback")
        feedback = Feedback(fb.text("task"), fb.number("value"), fb.optional_text("ended"))
        names = self.tasks.names if self._visible else (HIDDEN,)
        if feedback.task not in names or feedback.ended not in (*names, None):
            raise CheckpointError(f"checkpoint {f.where}.feedback: unknown task {fb.data!r}")
        phase = None
        if f.data.get("phase") is not None:
            ph = f.sub("phase")
            ends = ph.flag("ends_iteration") if "ends_iteration" in ph.data else False
            phase = PhaseEnd(ph.text("task"), ph.integer("target", -1), ph.number("value"), ends)
        records = f.data.get("iterations")
        if not isinstance(records, list):
            raise CheckpointError(f"checkpoint {f.where}.iterations: expected a list")
        iterations = []
        for i, rec in enumerate(records):
            r = Fields(rec, f"{f.where}.iterations[{i}]")
            iterations.append(IterationRecord(
                r.integer("iteration", 1), r.integer("cycles", 0), r.number("optimal_cycles"),
                r.integer("target", -1), r.number("target_value"), r.integer("motor_nodes", 0),
            ))
        if [r.iteration for r in iterations] != list(range(1, len(iterations) + 1)):
            raise CheckpointError(f"checkpoint {f.where}.iterations: not numbered 1, 2, ...")
        start = f.numbers("start", 2)
        iteration_start = f.integer("iteration_start", 0)
        if cycle > self.max_cycles:
            raise CheckpointError(
                f"checkpoint {f.where}.cycle: {cycle} is past run.max_cycles {self.max_cycles}"
            )
        if iteration_start > cycle or iteration_start != sum(r.cycles for r in iterations):
            raise CheckpointError(
                f"checkpoint {f.where}.iteration_start: {iteration_start} is not the cycles of "
                f"its iterations ({sum(r.cycles for r in iterations)}) within cycle {cycle}"
            )
        self._loop = _Loop(
            iterations, cycle, tuple(sensor), motor, feedback, (start[0], start[1]),
            iteration_start, phase, f.number("wall_s"),
        )
        self.cycle, self.sensor, self.motor = cycle, tuple(sensor), motor


class _Senses:
    """What ``body`` lets the agent sense each cycle, every channel checked finite; what the
    body can report (actuators, declared sensors) is read once, not probed every cycle."""

    def __init__(self, body: Body) -> None:
        self.body = body
        self.actuated = isinstance(body, Actuated)
        declared = body if isinstance(body, SensedBody) else None  # sensors in the agent file
        self.layout = declared.layout if declared is not None else None
        self.positional = declared.positional if declared is not None else True
        self.cut = declared.position_slice if declared is not None else None

    def __call__(self, cycle: int, sensor: Sequence[float] | None = None) -> Percept:
        """The percept at ``cycle``; ``sensor`` replaces ``body.sense()`` (a restored loop's
        saved sensor vector)."""
        body = self.body
        values = tuple(body.sense() if sensor is None else sensor)
        pose = body.pose
        channels = {"sensor": values, "heading": (pose[2],)}
        if self.actuated:
            channels["actuated"] = tuple(body.actuated)  # type: ignore[attr-defined]
        seen: Sequence[float] | None = pose
        if self.layout is not None:  # (cogarch.sensors.suite)
            channels.update(_sensor_channels(self.layout, self.cut, values))
            seen = pose if self.positional else None
        if math.isfinite(sum(values) + sum(channels.get("actuated", ())) + pose[2]):
            return Percept(values, channels, seen)  # (a NaN or infinity anywhere makes it one)
        for name, channel in channels.items():
            for i, v in enumerate(channel):
                if not math.isfinite(v):
                    what = "sensor value" if name == "sensor" else f"{name} value"
                    raise NonFiniteError(
                        f"{what} {i} is {v!r} at cycle {cycle}: "
                        "the body produced a non-finite state"
                    )
        return Percept(values, channels, seen)


def _sensor_channels(
    layout: Sequence[tuple[str, int, int]], cut: tuple[int, int] | None,
    values: tuple[float, ...]
) -> dict[str, tuple[float, ...]]:
    """Each declared sensor's readings as the channel ``sensors.<name>``; the position
    sensor's (``cut``) also as ``position``, where levels that need the position read it."""
    out = {f"sensors.{name}": values[lo:hi] for name, lo, hi in layout}
    if cut is not None:
        out["position"] = values[cut[0]:cut[1]]
    return out
