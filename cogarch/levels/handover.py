"""Handover credit by mean progress, shared by the sensor levels (docs/model.md, "Credit beyond
the thesis"): what a motor map earns when another sensor prototype takes over.

Progress is counted as change of evaluation per cycle (``"change"``) or as distance gained
up the evaluation's slope per cycle (``"slope"``): the change over the slope where the robot
is, so that what a prototype is worth does not depend on where in the arena it fired.
"""

from __future__ import annotations

from collections.abc import MutableMapping
from typing import Any, Protocol

from cogarch.core.params import param
from cogarch.levels.signal import Signal
from cogarch.levels.slope import reading_param, slope_min_param, slope_unit

__all__ = ["Means", "NodeMeans", "ProgressReadings", "handover_credit", "horizon_param",
           "progress_handover", "progress_param", "progress_rate_param",
           "progress_slope_min_param"]


def horizon_param() -> Any:
    """A sensor level's ``horizon``: cycles of progress a handover is worth (default 10)."""
    return param(10.0, lo=0.0, hi=1e4, doc="progress mode: cycles of progress a handover is worth")


def progress_rate_param() -> Any:
    """A sensor level's ``progress_rate``: the weight of a cycle in a prototype's mean."""
    return param(0.01, lo=0.0, lo_open=True, hi=1.0,
                 doc="progress mode: weight of each cycle in a prototype's mean")


def progress_param() -> Any:
    """A sensor level's ``progress``: how a prototype's progress is read."""
    return reading_param(
        "progress mode: a prototype's progress is its mean change of evaluation per cycle "
        "(change), or its mean distance gained up the evaluation's slope per cycle (slope)")


def progress_slope_min_param() -> Any:
    """A sensor level's ``slope_min``: the least slope progress is measured up."""
    return slope_min_param(
        "slope reading: a cycle where the evaluation's slope is below this neither counts "
        "towards progress nor pays a handover (no way up to measure along)")


class Means(Protocol):
    """Each sensor prototype's mean progress: read with a default, and set."""

    def get(self, node: int, default: float, /) -> float: ...

    def __setitem__(self, node: int, value: float, /) -> None: ...


class ProgressReadings(Protocol):
    """The sensor readings the handover credit reads."""

    @property
    def horizon(self) -> float: ...

    @property
    def progress_rate(self) -> float: ...

    @property
    def progress(self) -> str: ...

    @property
    def slope_min(self) -> float: ...


class NodeMeans:
    """Mean progress kept as the ``progress`` attribute of a map's nodes."""

    def __init__(self, nodes: MutableMapping[int, dict[str, Any]]) -> None:
        self.nodes = nodes

    def get(self, node: int, default: float, /) -> float:
        return float(self.nodes[node].get("progress", default))

    def __setitem__(self, node: int, value: float, /) -> None:
        self.nodes[node]["progress"] = value


def progress_handover(means: Means, before: int, now: int, delta: float, *, horizon: float,
                      rate: float, unit: float = 1.0) -> float | None:
    """Fold ``delta`` into ``before``'s mean; when ``now`` took over from it, return the credit.

    ``delta`` and the credit are in evaluation, the means in progress: ``delta / unit``
    (see :mod:`cogarch.levels.slope`). The credit is ``horizon`` times the new prototype's
    mean progress less the old one's, both as they stood before this cycle, times
    ``unit``; none when nothing changed hands or the evaluation did not move.
    """
    old = means.get(before, 0.0)
    credit = None
    if now != before and delta != 0.0:
        credit = horizon * (means.get(now, 0.0) - old) * unit
    means[before] = old + rate * (delta / unit - old)
    return credit


def handover_credit(means: Means, before: int, now: int, signal: Signal,
                    readings: ProgressReadings, level: str) -> float | None:
    """This cycle's :func:`progress_handover` under ``readings`` of the sensor level named
    ``level``; none (and no mean moved) on a cycle whose progress cannot be measured (see
    :func:`~cogarch.levels.slope.slope_unit`)."""
    unit = slope_unit(readings.progress, signal, readings.slope_min, level, "progress")
    if unit is None:
        return None
    return progress_handover(means, before, now, signal.delta or 0.0, horizon=readings.horizon,
                             rate=readings.progress_rate, unit=unit)
