"""Reference controllers for the learning benchmark: a random floor and a hand-made oracle.

Each controller class declares the drives it fits (``drives``: body drives, see
:func:`cogarch.bodies.base.drive_of`; ``None``: any body); :func:`misfit` says why a
controller does not fit a body, so that the benchmark skips it with that note.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

from cogarch.bodies.base import DIFFERENTIAL, Body, drive_of
from cogarch.core.errors import ValidationError
from cogarch.core.rng import RandomStream
from cogarch.levels.signal import Feedback, Percept
from cogarch.worlds.base import World
from cogarch.worlds.facts import facts_of
from cogarch.worlds.obstacles import obstacles_of, robot_radius_of
from cogarch.worlds.paths import planner_for

__all__ = ["OracleController", "PathOracle", "Phases", "RandomController", "misfit"]


class RandomController:
    """Random motor commands, uniform in [-1, 1]^2, each held for ``hold`` cycles: the floor.

    Uniform over the motor range every body takes, it is the floor of any drive.
    """

    drives: ClassVar[tuple[str, ...] | None] = None

    def __init__(self, rng: RandomStream, hold: int = 20) -> None:
        self.rng = rng
        self.hold = hold
        self._left = 0
        self._motor = [0.0, 0.0]

    def step(self, percept: Percept, feedback: Feedback) -> list[float]:
        if self._left == 0:
            self._motor = [self.rng.uniform() * 2.0 - 1.0, self.rng.uniform() * 2.0 - 1.0]
            self._left = self.hold
        self._left -= 1
        return self._motor


class OracleController:
    """Steers up the extrapolated evaluation's gradient, knowing its heading: no learning.

    It uses what the agent does not have (the body's heading and the analytic
    gradient of XI) and shows how close to the straight-line limit driving can get. It
    steers with wheel speeds, so it fits differential drives only. Among obstacles it
    follows the shortest obstacle-free path instead (:class:`PathOracle`), the one
    ``optimal_cycles`` measures.
    """

    drives: ClassVar[tuple[str, ...] | None] = (DIFFERENTIAL,)

    def __init__(self, world: World, body: Body, gain: float = 2.0) -> None:
        self.contexts = world.contexts()
        self.body = body
        self.gain = gain
        self.paths = PathOracle(world, body, gain) if obstacles_of(world) else None
        self.phases = Phases()

    def step(self, percept: Percept, feedback: Feedback) -> list[float]:
        if self.paths is not None:
            return self.paths.step(percept, feedback)
        points, values = self.contexts[self.phases.task(feedback)]
        gx = gy = 0.0
        x, y = percept.sensor[0], percept.sensor[1]
        for (px, py), value in zip(points, values, strict=True):
            dx, dy = x - px, y - py
            d = math.hypot(dx, dy)
            if d > 1e-9:
                k = -value / (d * (1.0 + d) * (1.0 + d))  # d/dx of value / (1 + d)
                gx += k * dx
                gy += k * dy
        return _steer(math.atan2(gy, gx), self.body.pose.heading, self.gain)


def _steer(bearing: float, heading: float, gain: float) -> list[float]:
    """Wheel speeds turning ``heading`` towards ``bearing``, forward as far as it faces it."""
    error = math.remainder(bearing - heading, math.tau)
    turn = max(-1.0, min(1.0, gain * error))
    forward = max(0.0, math.cos(error))
    left, right = forward - turn, forward + turn
    scale = max(1.0, abs(left), abs(right))
    return [left / scale, right / scale]


class Phases:
    """The thesis's task on, as a controller can tell it: the task it is told, or, when the
    world hides it, counted from the feedback (explore first, then each phase end turns
    explore into retreat and back)."""

    def __init__(self) -> None:
        self.retreat = False

    def task(self, feedback: Feedback) -> str:
        """``"explore"`` or ``"retreat"`` this cycle."""
        if feedback.task in ("explore", "retreat"):
            self.retreat = feedback.task == "retreat"
        elif feedback.ended is not None:
            self.retreat = not self.retreat
        return "retreat" if self.retreat else "explore"


class PathOracle:
    """Follows the shortest obstacle-free path into the goal of the phase, knowing its pose.

    Explore: the good target whose path from the phase's start is shortest (chosen once a
    phase); retreat: home. It heads for the path's next corner (:meth:`Planner.waypoint`).
    """

    def __init__(self, world: World, body: Body, gain: float = 2.0) -> None:
        facts = facts_of(world)
        half = facts.size / 2.0 if facts.bounded else None
        self.planner = planner_for(obstacles_of(world), robot_radius_of(world), half)
        self.world = world
        self.body = body
        self.gain = gain
        self.phases = Phases()
        self.retreat = False
        self.goal: tuple[float, float] | None = None

    def step(self, percept: Percept, feedback: Feedback) -> list[float]:
        retreat = self.phases.task(feedback) == "retreat"
        if retreat != self.retreat or self.goal is None:
            self.retreat, self.goal = retreat, self._goal(retreat)
        x, y, heading = self.body.pose
        reach = float(self.world.radius)
        point = self.planner.waypoint((x, y), self.goal, reach) or self.goal
        return _steer(math.atan2(point[1] - y, point[0] - x), heading, self.gain)

    def _goal(self, retreat: bool) -> tuple[float, float]:
        """Home, or the good target nearest along the shortest paths from here."""
        if retreat:
            return (float(self.world.home[0]), float(self.world.home[1]))
        here = self.body.pose[:2]
        best, goal = math.inf, None
        for t in self.world.targets:
            if t.value > 0:
                path = self.planner.path(here, (t.x, t.y), float(self.world.radius))
                if path is not None and path.length < best:
                    best, goal = path.length, (float(t.x), float(t.y))
        if goal is None:
            raise ValidationError("oracle: no good target can be reached from the robot")
        return goal


def misfit(controller: type[Any], body: Body) -> str | None:
    """Why ``controller`` (a class with ``drives``) does not fit ``body``; None when it does."""
    drives = controller.drives
    drive = drive_of(body)
    if drives is None or drive in drives:
        return None
    return f"it fits {' or '.join(drives)} drives only, and the body's drive is {drive!r}"
