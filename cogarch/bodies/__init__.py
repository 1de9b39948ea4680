"""Bodies turn motor vectors into movement and report sensor vectors.

``cogarch.bodies.dart`` (the DART robot) is imported only when used.
"""

from cogarch.bodies.base import Body, Pose
from cogarch.bodies.kinematic import KinematicBody, KinematicParams

__all__ = ["Body", "Pose", "KinematicBody", "KinematicParams"]
