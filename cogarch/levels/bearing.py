"""The bearing of the rising evaluation in the body's frame: what bearing prototypes sense.

The level above gives where its evaluation rises (``signal.gradient``, a direction in the
plane, in the world's or the compass frame); turned by the body's heading it says whether
the evaluation rises ahead, to the left or behind.
"""

from __future__ import annotations

import math

from cogarch.core.errors import ValidationError
from cogarch.levels.signal import Signal

__all__ = ["bearing"]


def bearing(signal: Signal, where: str) -> tuple[float, float]:
    """``(cos, sin)`` of the rising evaluation's bearing from the heading (straight ahead for a
    flat evaluation). ``where`` names the level's setting (``levels.sensor: place =
    'bearing'``) in the error for a missing heading or a gradient not in the plane."""
    heading = signal.percept.channel("heading")
    if heading is None:
        raise ValidationError(f"{where} needs the body's heading, and the percept has no "
                              "heading channel")
    gradient = signal.gradient() if signal.gradient is not None else (0.0, 0.0)
    if len(gradient) != 2:
        raise ValidationError(
            f"{where} reads the evaluation's gradient as a direction in the plane, and the "
            f"level above gives one of {len(gradient)} values"
        )
    gx, gy = gradient
    if gx == 0.0 and gy == 0.0:
        return (1.0, 0.0)
    angle = math.atan2(gy, gx) - heading[0]
    return (math.cos(angle), math.sin(angle))
