"""The evaluation's slope where the robot is: the unit of progress measured up the slope.

A change of evaluation mixes how well the robot moved with how steep the evaluation is
where it moved (a hundredfold across the arena). Over the slope it is the distance gained
up the slope, which depends on the heading and speed only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from cogarch.core.errors import ValidationError
from cogarch.core.params import param
from cogarch.levels.signal import Signal

__all__ = ["SLOPE_READINGS", "reading_param", "rises", "slope_min_param", "slope_unit",
           "slope_wiring"]

_T = TypeVar("_T")

SLOPE_READINGS = ("change", "slope")
"""Progress counted as change of evaluation, or as distance up the evaluation's slope."""


def reading_param(doc: str) -> Any:
    """A level's choice of :data:`SLOPE_READINGS` (default ``"change"``, the thesis's)."""
    return param("change", choices=SLOPE_READINGS, doc=doc)


def slope_min_param(doc: str) -> Any:
    """A level's smallest slope to measure progress up (default 1e-6; sanity limit 1e6)."""
    return param(1e-6, lo=0.0, lo_open=True, hi=1e6, doc=doc)


def rises(signal: Signal, gradient: Callable[[], Sequence[float]]) -> None:
    """Give ``signal`` the evaluation's ``gradient`` and its ``slope``, each computed at most
    once a cycle, however many levels read them."""
    cached = _once(gradient)
    signal.gradient = cached
    signal.slope = _once(lambda: math.hypot(*cached()))


def _once(compute: Callable[[], _T]) -> Callable[[], _T]:
    """``compute`` called at most once, its value kept (cheaper than functools.cache, made
    anew every cycle)."""
    kept: list[_T] = []

    def value() -> _T:
        if not kept:
            kept.append(compute())
        return kept[0]

    return value


def slope_wiring(reading: str) -> tuple[str, ...]:
    """The signal fields a level measuring progress with ``reading`` needs for it."""
    return ("slope",) if reading == "slope" else ()


def slope_unit(reading: str, signal: Signal, slope_min: float, level: str,
               setting: str) -> float | None:
    """Evaluation per unit of progress: 1 for ``"change"``; for ``"slope"`` the slope of the
    evaluation at the sensor vector, or None where it is below ``slope_min`` or not finite
    (no way up to measure along). ``levels.<level>.<setting>`` is named when no level above
    gives the slope (a stack checked before the run never gets here)."""
    if reading == "change":
        return 1.0
    if signal.slope is None:
        raise ValidationError(
            f"levels.{level}.{setting}: 'slope' needs the evaluation's slope from a level "
            "above, and no level above gives one: choose 'change'"
        )
    slope = signal.slope()
    return slope if math.isfinite(slope) and slope >= slope_min else None
