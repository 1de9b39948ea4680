"""Reference controllers for the learning benchmark: a random floor and a hand-made oracle.

Each controller class declares the drives it fits (``drives``: body drives, see
:func:`cogarch.bodies.base.drive_of`; ``None``: any body); :func:`misfit` says why a
controller does not fit a body, so that the benchmark skips it with that note.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

from cogarch.bodies.base import DIFFERENTIAL, Body, drive_of
from cogarch.levels.signal import Feedback, Percept
from cogarch.rng import RandomStream
from cogarch.worlds.base import World

__all__ = ["RandomController", "OracleController", "misfit"]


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
    steers with wheel speeds, so it fits differential drives only.
    """

    drives: ClassVar[tuple[str, ...] | None] = (DIFFERENTIAL,)

    def __init__(self, world: World, body: Body, gain: float = 2.0) -> None:
        self.contexts = world.contexts()
        self.body = body
        self.gain = gain

    def step(self, percept: Percept, feedback: Feedback) -> list[float]:
        points, values = self.contexts[feedback.task]
        gx = gy = 0.0
        x, y = percept.sensor[0], percept.sensor[1]
        for (px, py), value in zip(points, values, strict=True):
            dx, dy = x - px, y - py
            d = math.hypot(dx, dy)
            if d > 1e-9:
                k = -value / (d * (1.0 + d) * (1.0 + d))  # d/dx of value / (1 + d)
                gx += k * dx
                gy += k * dy
        heading = self.body.pose.heading
        error = math.remainder(math.atan2(gy, gx) - heading, math.tau)
        turn = max(-1.0, min(1.0, self.gain * error))
        forward = max(0.0, math.cos(error))
        left, right = forward - turn, forward + turn
        scale = max(1.0, abs(left), abs(right))
        return [left / scale, right / scale]


def misfit(controller: type[Any], body: Body) -> str | None:
    """Why ``controller`` (a class with ``drives``) does not fit ``body``; None when it does."""
    drives = controller.drives
    drive = drive_of(body)
    if drives is None or drive in drives:
        return None
    return f"it fits {' or '.join(drives)} drives only, and the body's drive is {drive!r}"
