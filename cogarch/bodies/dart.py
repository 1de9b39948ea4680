"""The DART robot: a simulated differential drive with mass, friction and contacts.

A chassis on a free joint carries two driven wheels (revolute joints with velocity
actuators) and a passive caster (a frictionless sphere welded under the rear). The
robot stands on a static ground box; with ``bound > 0`` four walls enclose a square
arena. One control cycle is :data:`~cogarch.bodies.base.CYCLE_SECONDS` of simulated
time made of ``substeps`` physics steps of ``time_step`` seconds.

The wheels touch the ground with spheres (one contact point each, no edge chatter);
they are drawn as cylinders. The chassis frame sits at the middle of the wheel axle,
which is the reference point of the kinematic body, so both report the same pose.
This is the only cogarch module that imports dartpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import dartpy as dart
import numpy as np

from cogarch.bodies.base import CYCLE_SECONDS, DIFFERENTIAL, Pose
from cogarch.checkpoint.fields import Fields
from cogarch.errors import NonFiniteError
from cogarch.params import Params, param
from cogarch.worlds.geometry import Box

__all__ = ["DETECTORS", "DartBody", "DartParams", "VisualShape"]

DETECTORS = {
    "dart": dart.collision.DARTCollisionDetector,
    "fcl": dart.collision.FCLCollisionDetector,
    "bullet": dart.collision.BulletCollisionDetector,
    "ode": dart.collision.OdeCollisionDetector,
}
"""Collision detectors by name; all four give bit-identical repeated runs."""

GROUND_HALF_SIZE = 1.0e5
"""Half-size of the ground box (m): farther than 500,000 cycles at full speed can reach."""

_WALL_THICKNESS = 0.2
_WALL_HEIGHT = 0.5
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


class VisualShape(NamedTuple):
    """How to draw one link: world pose of the shape is ``transforms()[link] @ offset``.

    ``kind`` is ``"box"`` (``size`` = full extents x, y, z), ``"sphere"`` (``size`` =
    (radius,)) or ``"cylinder"`` (``size`` = (radius, height), axis along the shape's
    local z as in DART). ``color`` is RGB in [0, 1].
    """

    kind: str
    size: tuple[float, ...]
    color: tuple[float, float, float]
    offset: np.ndarray


def _iso(translation: Sequence[float] = (0.0, 0.0, 0.0), rotation: np.ndarray | None = None):
    """An Eigen isometry from a translation and an optional 3x3 rotation."""
    t = dart.math.Isometry3()
    t.set_translation(np.asarray(translation, dtype=float))
    if rotation is not None:
        t.set_rotation(rotation)
    return t


_WHEEL_TILT = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
"""Rotation taking a cylinder's axis (local z) onto the wheel axle (y)."""


class DartBody:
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

    # -- construction -------------------------------------------------------------

    def _shape(
        self,
        link: dart.dynamics.BodyNode,
        shape: dart.dynamics.Shape,
        offset,
        *,
        friction: float | None,
        visual: VisualShape | None,
    ) -> None:
        """Attach ``shape`` to ``link``: collides if ``friction`` is given, drawn if ``visual``."""
        node = link.createShapeNode(shape)
        node.setRelativeTransform(offset)
        if friction is not None:
            node.createCollisionAspect()
            node.createDynamicsAspect().setFrictionCoeff(friction)
        if visual is not None:
            node.createVisualAspect().setColor(np.array(visual.color))
            self._shapes[link.getName()] = visual

    def _box_link(
        self,
        skeleton: dart.dynamics.Skeleton,
        name: str,
        size: Sequence[float],
        centre: Sequence[float],
        color: tuple[float, float, float],
        angle: float = 0.0,
    ) -> None:
        """A static box link welded to the world (ground, walls, obstacles), turned ``angle``
        radians about the vertical."""
        joint, link = skeleton.createWeldJointAndBodyNodePair()
        joint.setName(f"{name}_weld")
        c, s = math.cos(angle), math.sin(angle)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) if angle else None
        joint.setTransformFromParentBodyNode(_iso(centre, turn))
        link.setName(name)
        self._links[name] = link
        visual = VisualShape("box", tuple(size), color, np.eye(4))
        box = dart.dynamics.BoxShape(np.array(size))
        self._shape(link, box, _iso(), friction=self.params.friction, visual=visual)

    def _build_ground(self) -> dart.dynamics.Skeleton:
        """The static ground box (top face at z = 0) and, with a bound, the four walls."""
        ground = dart.dynamics.Skeleton("ground")
        g = GROUND_HALF_SIZE
        self._box_link(ground, "ground", (2 * g, 2 * g, 1.0), (0.0, 0.0, -0.5), (0.8, 0.8, 0.8))
        b = self.params.bound
        if b:
            c, t, h = b + _WALL_THICKNESS / 2, _WALL_THICKNESS, _WALL_HEIGHT
            span = 2 * b + 2 * t
            for name, size, centre in (
                ("wall_east", (t, span, h), (c, 0.0, h / 2)),
                ("wall_west", (t, span, h), (-c, 0.0, h / 2)),
                ("wall_north", (span, t, h), (0.0, c, h / 2)),
                ("wall_south", (span, t, h), (0.0, -c, h / 2)),
            ):
                self._box_link(ground, name, size, centre, (0.55, 0.45, 0.35))
        ground.setMobile(False)
        return ground

    def set_obstacles(self, boxes: Sequence[Box], radius: float) -> None:
        """Put static boxes of wall height into the world: the robot collides with them as
        with the walls (``radius``, the disc the world takes the robot for, is not needed)."""
        if not boxes:
            return
        obstacles = dart.dynamics.Skeleton("obstacles")
        h = _WALL_HEIGHT
        for i, b in enumerate(boxes):
            self._box_link(obstacles, f"obstacle_{i}", (b.w, b.h, h), (b.x, b.y, h / 2),
                           (0.55, 0.45, 0.35), math.radians(b.angle))
        obstacles.setMobile(False)
        self.world.addSkeleton(obstacles)

    def _build_robot(self) -> dart.dynamics.Skeleton:
        """Chassis on a free joint, two velocity-driven wheels, a welded caster ball."""
        p = self.params
        r, track = p.wheel_radius, p.track
        robot = dart.dynamics.Skeleton("robot")
        free, chassis = robot.createFreeJointAndBodyNodePair()
        free.setName("chassis_joint")
        chassis.setName("chassis")
        self._links["chassis"] = chassis
        # The box lies behind the axle so the centre of mass rests on wheels and caster.
        length, width, height = 1.2 * track, 0.72 * track, r
        centre = (-0.3 * track, 0.0, 0.0)
        box = dart.dynamics.BoxShape(np.array([length, width, height]))
        mass = p.chassis_mass
        chassis.setInertia(dart.dynamics.Inertia(mass, np.array(centre), box.computeInertia(mass)))
        self._shape(chassis, box, _iso(centre), friction=p.friction,
                    visual=VisualShape("box", (length, width, height), (0.54, 0.17, 0.89),
                                       _iso(centre).matrix()))
        self.chassis = chassis
        wheel_width = 0.1 * track
        self.wheels = []
        for side, y in (("left", track / 2), ("right", -track / 2)):
            props = dart.dynamics.RevoluteJointProperties()
            props.mName = f"{side}_wheel_joint"
            props.mAxis = np.array([0.0, 1.0, 0.0])
            props.mT_ParentBodyToJoint = _iso((0.0, y, 0.0))
            joint, wheel = robot.createRevoluteJointAndBodyNodePair(chassis, props)
            wheel.setName(f"{side}_wheel")
            self._links[f"{side}_wheel"] = wheel
            drawn = dart.dynamics.CylinderShape(r, wheel_width)
            wheel.setInertia(
                dart.dynamics.Inertia(p.wheel_mass, np.zeros(3), drawn.computeInertia(p.wheel_mass))
            )
            tilt = _iso(rotation=_WHEEL_TILT)
            self._shape(wheel, dart.dynamics.SphereShape(r), _iso(), friction=p.friction,
                        visual=None)
            self._shape(wheel, drawn, tilt, friction=None,
                        visual=VisualShape("cylinder", (r, wheel_width), (0.1, 0.1, 0.1),
                                           tilt.matrix()))
            joint.setActuatorType(dart.dynamics.ActuatorType.VELOCITY)
            self.wheels.append(joint)
        caster_r = r / 2
        weld, caster = robot.createWeldJointAndBodyNodePair(chassis)
        weld.setName("caster_weld")
        weld.setTransformFromParentBodyNode(_iso((-0.6 * track + caster_r, 0.0, caster_r - r)))
        caster.setName("caster")
        self._links["caster"] = caster
        ball = dart.dynamics.SphereShape(caster_r)
        caster.setInertia(
            dart.dynamics.Inertia(p.caster_mass, np.zeros(3), ball.computeInertia(p.caster_mass))
        )
        self._shape(caster, ball, _iso(), friction=p.caster_friction,
                    visual=VisualShape("sphere", (caster_r,), (0.6, 0.6, 0.6), np.eye(4)))
        return robot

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

    # -- for viewers ------------------------------------------------------------------

    def transforms(self) -> dict[str, np.ndarray]:
        """World transform (4x4) of every link, by link name, for drawing the scene."""
        return {name: link.getWorldTransform().matrix() for name, link in self._links.items()}

    def visual_shapes(self) -> dict[str, VisualShape]:
        """The drawn shape of every link but the ground (viewers draw their own floor)."""
        return {name: shape for name, shape in self._shapes.items() if name != "ground"}


def _heading(a: float, b: float, c: float) -> float:
    """Heading ``atan2(R[1,0], R[0,0])`` of the rotation with rotation vector ``(a, b, c)``."""
    theta = math.sqrt(a * a + b * b + c * c)
    if theta < 1e-12:
        return 0.0
    kx, ky, kz = a / theta, b / theta, c / theta
    cos, one_minus = math.cos(theta), 1.0 - math.cos(theta)
    return math.atan2(math.sin(theta) * kz + one_minus * kx * ky, cos + one_minus * kx * kx)
