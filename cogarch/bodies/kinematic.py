"""A pure-Python kinematic differential-drive body: exact, cheap, for speed and unit tests."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.bodies.base import CYCLE_SECONDS, DIFFERENTIAL, Pose
from cogarch.core.errors import ConfigError, NonFiniteError
from cogarch.core.fields import Fields
from cogarch.core.params import LENGTH_LIMIT, Params, param
from cogarch.worlds.geometry import Box, Scene

__all__ = ["KinematicParams", "KinematicBody"]


@dataclass(frozen=True)
class KinematicParams(Params):
    """Geometry of the ideal differential drive, in world units per control cycle."""

    prefix = "body"

    max_step: float = param(
        0.1, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="distance per cycle at full forward command (units; sanity limit: the largest "
        "world coordinate)",
    )
    track: float = param(
        0.5, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="distance between the wheels (units; sanity limit: the largest world coordinate)",
    )
    bound: float = param(
        0.0, lo=0.0, hi=LENGTH_LIMIT,
        doc="half-size of a reflecting square arena around the origin (0: unbounded; "
        "sanity limit: the largest world coordinate)",
    )

    def conflict(self) -> tuple[str, str] | None:
        """One reflection brings back any step of at most twice the bound; a longer one escapes."""
        if self.bound and self.max_step > 2.0 * self.bound:
            return "bound", (
                f"must be 0 or at least max_step / 2 = {self.max_step / 2:g}, or one step "
                f"could leave the arena (got {self.bound})"
            )
        return None


class KinematicBody:
    """Unicycle integration of wheel speeds: ``v = (l + r)/2``, ``w = (r - l)/track`` per cycle.

    The wheels reach their commanded speed at once (no inertia, no slip). With a
    ``bound`` the body reflects off the walls of a square arena. Among obstacles
    (:meth:`set_obstacles`) it is a disc that slides along them.
    """

    Params = KinematicParams
    cycle_seconds = CYCLE_SECONDS
    drive = DIFFERENTIAL

    def __init__(self, params: KinematicParams | None = None) -> None:
        self.params = params or KinematicParams()
        self.max_step = self.params.max_step
        self._x = self._y = self._h = self._t = 0.0
        self._actuated = [0.0, 0.0]
        self._scene: Scene | None = None
        self._radius = 0.0

    def set_obstacles(self, boxes: Sequence[Box], radius: float) -> None:
        """Keep the body's centre ``radius`` from every box: a step that would come nearer
        slides along the box instead (the part of it into the box is taken away)."""
        if boxes and self.params.max_step >= radius:
            raise ConfigError(
                f"world.robot_radius: must be more than body.kinematic.max_step = "
                f"{self.params.max_step:g} among obstacles, or one step could cross a corner "
                f"of one (got {radius:g})"
            )
        self._scene = Scene(tuple(boxes), None) if boxes else None
        self._radius = float(radius)

    def reset(self, seed: int, pose: Pose) -> None:
        self._x, self._y, self._h = float(pose[0]), float(pose[1]), float(pose[2])
        self._t = 0.0
        self._actuated = [0.0, 0.0]

    def apply(self, motor: Sequence[float]) -> None:
        left, right = motor[0], motor[1]
        self._actuated = [float(left), float(right)]
        step = self.params.max_step
        v = (left + right) * 0.5 * step
        w = (right - left) * step / self.params.track
        if not (math.isfinite(v) and math.isfinite(w)):
            self._blow_up("wheel speeds", (v, w), motor)
        mid = self._h + 0.5 * w  # midpoint heading: exact for straight lines, 2nd order on arcs
        self._x += v * math.cos(mid)
        self._y += v * math.sin(mid)
        self._h = math.remainder(self._h + w, math.tau)
        self._t += CYCLE_SECONDS
        if self.params.bound:
            self._reflect(self.params.bound)
        if self._scene is not None:
            self._slide(self._scene)
        if not (math.isfinite(self._x) and math.isfinite(self._y)):
            self._blow_up("position", (self._x, self._y), motor)

    def _blow_up(self, what: str, values: tuple[float, float], motor: Sequence[float]) -> None:
        raise NonFiniteError(
            f"kinematic body: {what} became non-finite {values} at simulated time "
            f"{self._t:.2f} s (wheel commands {list(motor)}, max_step {self.params.max_step})"
        )

    def _reflect(self, b: float) -> None:
        if abs(self._x) > b:
            self._x = math.copysign(2 * b, self._x) - self._x
            self._h = math.remainder(math.pi - self._h, math.tau)
        if abs(self._y) > b:
            self._y = math.copysign(2 * b, self._y) - self._y
            self._h = -self._h

    def _slide(self, scene: Scene) -> None:
        """Move the centre out to ``radius`` from the nearest box it came nearer to, along
        the box's normal there; again for a second box at a corner between two."""
        r = self._radius
        for _ in range(3):
            d, nx, ny = min(scene.nearest(self._x, self._y))
            if d >= r or d == 0.0:  # clear (or inside, which a step shorter than r cannot reach)
                return
            self._x = nx + (self._x - nx) * r / d
            self._y = ny + (self._y - ny) * r / d

    def sense(self) -> tuple[float, float]:
        return (self._x, self._y)

    def state(self) -> dict[str, np.ndarray]:
        """Pose, simulated time and the last wheel commands: all the body carries."""
        return {
            "pose": np.array([self._x, self._y, self._h, self._t]),
            "actuated": np.array(self._actuated),
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f``."""
        self._x, self._y, self._h, self._t = f.array("pose", (4,)).tolist()
        self._actuated = f.array("actuated", (2,)).tolist()

    @property
    def actuated(self) -> list[float]:
        """The wheel commands of the last cycle: an ideal drive does exactly what it is told."""
        return list(self._actuated)

    @property
    def pose(self) -> Pose:
        return Pose(self._x, self._y, self._h)
