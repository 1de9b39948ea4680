"""Directions around the robot, in degrees counter-clockwise from straight ahead."""

from __future__ import annotations

from typing import Any

import numpy as np

from cogarch.core.params import param

__all__ = ["FRAMES", "around", "facing", "frame_param", "label"]

FRAMES = ("robot", "compass")
"""Where a sensor's directions are counted from: straight ahead, or the world's +x axis."""


def frame_param() -> Any:
    """A sensor's choice of :data:`FRAMES` (default ``"robot"``)."""
    return param(
        "robot", choices=FRAMES,
        doc="robot: directions counted from straight ahead, turning with the robot; compass: "
        "from the world's +x axis, fixed as a compass fixes them (the heading is not position)",
    )


def facing(frame: str, heading: float) -> float:
    """The direction, in world radians, that a sensor's direction 0 points to."""
    return heading if frame == "robot" else 0.0


def around(count: int, fov: float = 360.0) -> np.ndarray:
    """``count`` directions (degrees in (-180, 180]): evenly round the full circle from straight
    ahead, or spread from ``-fov/2`` to ``fov/2`` for a narrower field of view."""
    if fov >= 360.0:
        angles = 360.0 * np.arange(count) / count
        return np.where(angles > 180.0, angles - 360.0, angles)
    if count == 1:
        return np.zeros(1)
    return np.linspace(-fov / 2.0, fov / 2.0, count)


def label(angle: float) -> str:
    """A direction as it names a reading: ``+0``, ``+22.5``, ``-90``."""
    return f"{float(angle):+g}"
