"""The DART robot's model: the ground, walls, obstacles and robot links, and how each is drawn.

``DartModel`` builds the skeletons that :class:`~cogarch.bodies.dart.DartBody` simulates
and tells viewers where each link is and what it looks like.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

import dartpy as dart
import numpy as np

from cogarch.worlds.geometry import Box

if TYPE_CHECKING:
    from cogarch.bodies.dart import DartParams

__all__ = ["GROUND_HALF_SIZE", "DartModel", "VisualShape"]

GROUND_HALF_SIZE = 1.0e5
"""Half-size of the ground box (m): farther than 500,000 cycles at full speed can reach."""

_WALL_THICKNESS = 0.2
_WALL_HEIGHT = 0.5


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


class DartModel:
    """The construction of the DART body's skeletons, and the viewers' view of its links."""

    params: DartParams
    world: Any
    chassis: Any
    wheels: list[Any]
    _shapes: dict[str, VisualShape]
    _links: dict[str, Any]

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

    def transforms(self) -> dict[str, np.ndarray]:
        """World transform (4x4) of every link, by link name, for drawing the scene."""
        return {name: link.getWorldTransform().matrix() for name, link in self._links.items()}

    def visual_shapes(self) -> dict[str, VisualShape]:
        """The drawn shape of every link but the ground (viewers draw their own floor)."""
        return {name: shape for name, shape in self._shapes.items() if name != "ground"}
