"""The DART robot: a simulated differential drive with mass, friction and contacts.

A chassis on a free joint carries two driven wheels (revolute joints with velocity
actuators) and a passive caster (a frictionless sphere welded under the rear). The
robot stands on a static ground box; with ``bound > 0`` four walls enclose a square
arena. One control cycle is :data:`~cogarch.bodies.base.CYCLE_SECONDS` of simulated
time made of ``substeps`` physics steps of ``time_step`` seconds.

The wheels touch the ground with spheres (one contact point each, no edge chatter);
they are drawn as cylinders. The chassis frame sits at the middle of the wheel axle,
which is the reference point of the kinematic body, so both report the same pose.
This module and :mod:`cogarch.bodies.dart_model` (its skeletons) are the only cogarch
modules that import dartpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import dartpy as dart
import numpy as np

from cogarch.bodies.base import CYCLE_SECONDS, DIFFERENTIAL, Pose
from cogarch.bodies.dart_model import GROUND_HALF_SIZE, DartModel, VisualShape
from cogarch.core.errors import NonFiniteError
from cogarch.core.fields import Fields
from cogarch.core.params import Params, param

__all__ = ["DETECTORS", "DartBody", "DartParams", "VisualShape"]

DETECTORS = {
    "dart": dart.collision.DARTCollisionDetector,
    "fcl": dart.collision.FCLCollisionDetector,
    "bullet": dart.collision.BulletCollisionDetector,
    "ode": dart.collision.OdeCollisionDetector,
}
"""Collision detectors by name; all four give bit-identical repeated runs."""

_GRAVITY = np.array([0.0, 0.0, -9.81])


@dataclass(frozen=True)
class DartParams(Params):
    """Geometry, masses, friction and integration of the DART robot (SI units, world = metres)."""

    prefix = "body"

    max_step: float = param(
        0.1, lo=0.0, lo_open=True, hi=10.0,
        doc="distance per 0.05 s cycle at full forward command (m); sets the wheel speed scale "
        "(sanity limit: 10 m a cycle is 200 m/s)",
    )
    track: float = param(
        0.5, lo=0.0, lo_open=True, hi=100.0,
        doc="distance between the wheel centres (m; sanity limit: a robot, not a building)",
    )
    wheel_radius: float = param(
        0.1, lo=0.0, lo_open=True, hi=10.0, doc="radius of the driven wheels (m; sanity limit)"
    )
    chassis_mass: float = param(
        2.0, lo=0.0, lo_open=True, hi=10_000.0, doc="mass of the chassis (kg; sanity limit)"
    )
    wheel_mass: float = param(
        0.3, lo=0.0, lo_open=True, hi=10_000.0, doc="mass of each driven wheel (kg; sanity limit)"
    )
    caster_mass: float = param(
        0.1, lo=0.0, lo_open=True, hi=10_000.0, doc="mass of the caster ball (kg; sanity limit)"
    )
    friction: float = param(
        2.0, lo=0.0, hi=100.0,
        doc="friction coefficient of wheels and ground (DART takes the lower of two; sanity "
        "limit: real coefficients stay below 2)",
    )
    caster_friction: float = param(
        0.0, lo=0.0, hi=100.0, doc="friction coefficient of the caster ball (sanity limit)"
    )
    max_accel: float = param(
        8.0, lo=0.0, hi=10_000.0,
        doc="limit of the wheel rim acceleration (m/s^2), kept within the grip so the wheels "
        "hardly slip (0: wheel speeds jump to the command and the wheels skid; sanity limit: "
        "1,000 g)",
    )
    substeps: int = param(
        5, lo=1, hi=1000,
        doc="physics steps per control cycle (sanity limit: a 50 microsecond step)",
    )
    time_step: float = param(
        0.01, lo=0.0, lo_open=True, hi=CYCLE_SECONDS,
        doc="physics step (s); substeps * time_step must equal the 0.05 s cycle",
    )
    detector: str = param(
        "dart", choices=tuple(DETECTORS), doc="collision detector: dart, fcl, bullet or ode"
    )
    bound: float = param(
        0.0, lo=0.0, hi=GROUND_HALF_SIZE,
        doc="half-size of a square arena of walls around the origin (0: unbounded); "
        "walls stop the robot, they do not reflect it like the kinematic body's bound "
        "(at most the ground's half-size)",
    )

    def conflict(self) -> tuple[str, str] | None:
        """The physics steps must fill one control cycle exactly."""
        if not math.isclose(self.substeps * self.time_step, CYCLE_SECONDS, rel_tol=1e-9):
            return "time_step", (
                f"substeps * time_step must equal the cycle of {CYCLE_SECONDS} s "
                f"(got {self.substeps} * {self.time_step} = {self.substeps * self.time_step:g})"
            )
        return None


class DartBody(DartModel):
    """The DART differential-drive robot behind the :class:`~cogarch.bodies.base.Body` protocol.

    A full command (1, 1) turns the wheels at ``max_step / CYCLE_SECONDS / wheel_radius``
    rad/s, so the robot's nominal speed and turn rate equal the kinematic body's with
    the same ``max_step`` and ``track``. It reaches that speed only after accelerating
    through the ``max_accel`` ramp (five cycles from rest to full speed by default).
    """

    Params = DartParams
    cycle_seconds = CYCLE_SECONDS
    drive = DIFFERENTIAL

    def __init__(self, params: DartParams | None = None) -> None:
        self.params = params or DartParams()
        p = self.params
        self.max_step = p.max_step
        self._omega = p.max_step / CYCLE_SECONDS / p.wheel_radius
        self._dw = p.max_accel * p.time_step / p.wheel_radius
        self._wl = self._wr = 0.0
        self._actuated = [0.0, 0.0]
        self._shapes: dict[str, VisualShape] = {}
        self._links: dict[str, dart.dynamics.BodyNode] = {}
        self.world = dart.simulation.World()
        self.world.setTimeStep(p.time_step)
        self.world.setGravity(_GRAVITY)
        sleep = self.world.getDeactivationOptions()
        sleep.mEnabled = False  # a reset body must behave like a fresh one, asleep or not
        self.world.setDeactivationOptions(sleep)
        self.world.addSkeleton(self._build_ground())
        self.robot = self._build_robot()
        self.world.addSkeleton(self.robot)
        self._dof_names = [
            self.robot.getDof(i).getName() for i in range(self.robot.getNumDofs())
        ]
        self._zero = np.zeros(self.robot.getNumDofs())
        self._x = self._y = self._h = 0.0
        self.reset(0, Pose(0.0, 0.0, 0.0))

    # -- the Body protocol ----------------------------------------------------------

    def reset(self, seed: int, pose: Pose) -> None:
        """Put the robot at rest at ``pose`` with the wheels on the ground; time restarts at 0.

        The body has no randomness (``seed`` is unused). A fresh collision detector drops
        any contact state FCL keeps, so a reset run is bit-identical to a fresh body's.
        """
        x, y, h = float(pose[0]), float(pose[1]), float(pose[2])
        q = self._zero.copy()
        q[2], q[3], q[4], q[5] = h, x, y, self.params.wheel_radius
        robot = self.robot
        robot.setPositions(q)
        robot.setVelocities(self._zero)
        robot.resetAccelerations()
        robot.resetCommands()
        robot.clearExternalForces()
        robot.clearInternalForces()
        robot.clearConstraintImpulses()
        self.world.reset()
        self.world.getConstraintSolver().setCollisionDetector(DETECTORS[self.params.detector]())
        self._x, self._y, self._h = x, y, math.remainder(h, math.tau)
        self._wl = self._wr = 0.0
        self._actuated = [0.0, 0.0]

    def apply(self, motor: Sequence[float]) -> None:
        """Drive both wheels at ``motor * omega_max`` for one cycle, then check the state."""
        target_l = float(motor[0]) * self._omega
        target_r = float(motor[1]) * self._omega
        wl, wr, dw = self._wl, self._wr, self._dw
        left, right = self.wheels
        world = self.world
        sum_l = sum_r = 0.0
        for _ in range(self.params.substeps):
            if dw:
                wl += min(max(target_l - wl, -dw), dw)
                wr += min(max(target_r - wr, -dw), dw)
            else:
                wl, wr = target_l, target_r
            left.setCommand(0, wl)  # World.step clears every command after the step
            right.setCommand(0, wr)
            world.step()
            sum_l += wl
            sum_r += wr
        self._wl, self._wr = wl, wr
        scale = self.params.substeps * self._omega
        self._actuated = [sum_l / scale, sum_r / scale]
        q = self.robot.getPositions()
        v = self.robot.getVelocities()
        if not math.isfinite(q.sum() + v.sum()):
            self._blow_up(q, v)
        self._x, self._y = float(q[3]), float(q[4])
        self._h = _heading(q[0], q[1], q[2])

    def _blow_up(self, q: np.ndarray, v: np.ndarray) -> None:
        """Raise a NonFiniteError naming the simulated time and the first bad degree of freedom."""
        t = self.world.getTime()
        for label, values in (("position", q), ("velocity", v)):
            for name, value in zip(self._dof_names, values, strict=True):
                if not math.isfinite(value):
                    raise NonFiniteError(
                        f"DART body: {label} of degree of freedom {name!r} is {float(value)!r} at "
                        f"simulated time {t:.3f} s (time_step {self.params.time_step} s): "
                        "the physics diverged"
                    )
        i = int(np.argmax(np.abs(np.concatenate([q, v]))))
        label, name = ("position", self._dof_names[i]) if i < len(q) else (
            "velocity", self._dof_names[i - len(q)])
        raise NonFiniteError(
            f"DART body: {label} of degree of freedom {name!r} overflowed at simulated "
            f"time {t:.3f} s: the physics diverged"
        )

    def sense(self) -> tuple[float, float]:
        return (self._x, self._y)

    def state(self) -> dict[str, np.ndarray]:
        """What carries over between cycles: the skeleton's positions and velocities, the
        simulated time, the wheel-speed ramp, the last actuated speeds and the pose read.

        Accelerations and constraint impulses are recomputed at every step, and the
        collision detectors keep no contact state that a fresh one lacks (the same fact
        that makes ``reset`` bit-identical), so these restore the run exactly.
        """
        return {
            "positions": self.robot.getPositions().copy(),
            "velocities": self.robot.getVelocities().copy(),
            "time": np.array([self.world.getTime()]),
            "ramp": np.array([self._wl, self._wr]),
            "actuated": np.array(self._actuated),
            "pose": np.array([self._x, self._y, self._h]),
        }

    @property
    def restore_caveat(self) -> str | None:
        """Why a restored run may differ from a straight one (None: it does not)."""
        if self.params.detector != "fcl":
            return None
        return ("the FCL collision detector keeps contact state that dartpy cannot read or set; "
                "a resumed run drifts from a straight one (about 1e-8 m after 1,800 cycles; "
                "docs/checkpoints.md)")

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state` into this (fresh) world, read through checked ``f``.

        Exact with the dart, bullet and ode detectors; see :attr:`restore_caveat` for FCL.
        """
        dofs = self.robot.getNumDofs()
        q, v = f.array("positions", (dofs,)), f.array("velocities", (dofs,))
        (t,), ramp = f.array("time", (1,)).tolist(), f.array("ramp", (2,)).tolist()
        actuated, pose = f.array("actuated", (2,)).tolist(), f.array("pose", (3,)).tolist()
        self.reset(0, Pose(0.0, 0.0, 0.0))  # rest, no forces, a fresh collision detector
        self.robot.setPositions(q)
        self.robot.setVelocities(v)
        self.world.setTime(t)
        self._wl, self._wr = ramp
        self._actuated = actuated
        self._x, self._y, self._h = pose

    @property
    def actuated(self) -> list[float]:
        """The wheels' mean speed over the last cycle, in command units: the ramp makes it lag."""
        return list(self._actuated)

    @property
    def pose(self) -> Pose:
        return Pose(self._x, self._y, self._h)


def _heading(a: float, b: float, c: float) -> float:
    """Heading ``atan2(R[1,0], R[0,0])`` of the rotation with rotation vector ``(a, b, c)``."""
    theta = math.sqrt(a * a + b * b + c * c)
    if theta < 1e-12:
        return 0.0
    kx, ky, kz = a / theta, b / theta, c / theta
    cos, one_minus = math.cos(theta), 1.0 - math.cos(theta)
    return math.atan2(math.sin(theta) * kz + one_minus * kx * ky, cos + one_minus * kx * kx)
