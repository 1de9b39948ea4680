"""The evaluation's slope where the robot is: the unit of progress measured up the slope.

A change of evaluation mixes how well the robot moved with how steep the evaluation is
where it moved (a hundredfold across the arena). Over the slope it is the distance gained
up the slope, which depends on the heading and speed only.
"""

from __future__ import annotations

import math
from typing import Any

from cogarch.errors import ValidationError
from cogarch.levels.signal import Signal
from cogarch.params import param

__all__ = ["SLOPE_READINGS", "reading_param", "slope_min_param", "slope_unit"]

SLOPE_READINGS = ("change", "slope")
"""Progress counted as change of evaluation, or as distance up the evaluation's slope."""


def reading_param(doc: str) -> Any:
    """A level's choice of :data:`SLOPE_READINGS` (default ``"change"``, the thesis's)."""
    return param("change", choices=SLOPE_READINGS, doc=doc)


def slope_min_param(doc: str) -> Any:
    """A level's smallest slope to measure progress up (default 1e-6; sanity limit 1e6)."""
    return param(1e-6, lo=0.0, lo_open=True, hi=1e6, doc=doc)


def slope_unit(reading: str, signal: Signal, slope_min: float, level: str,
               setting: str) -> float | None:
    """Evaluation per unit of progress: 1 for ``"change"``; for ``"slope"`` the slope of the
    evaluation at the sensor vector, or None where it is below ``slope_min`` or not finite
    (no way up to measure along). ``levels.<level>.<setting>`` is named when no level above
    gives a gradient."""
    if reading == "change":
        return 1.0
    if signal.gradient is None:
        raise ValidationError(
            f"levels.{level}.{setting}: 'slope' needs the evaluation's gradient from a level "
            "above, and no level above gives one: choose 'change'"
        )
    slope = math.hypot(*signal.gradient())
    return slope if math.isfinite(slope) and slope >= slope_min else None
