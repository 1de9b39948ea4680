"""Directions around the robot, in degrees counter-clockwise from straight ahead."""

from __future__ import annotations

import numpy as np

__all__ = ["around", "label"]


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
