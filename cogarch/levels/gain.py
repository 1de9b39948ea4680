"""How far the optimiser moves a prototype for a cycle's outcome: the ``gain`` component kind.

``thesis`` is the thesis's step, ``gradient_smooth * fac`` (3.4.4); ``advantage`` scores
the cycle against the map's running norm (:mod:`cogarch.model.advantage`).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from cogarch.core.fields import Fields
from cogarch.model.advantage import Advantage, AdvantageParams

__all__ = ["AdvantageGain", "Gain", "ThesisGain"]


@runtime_checkable
class Gain(Protocol):
    """The optimisation step for a cycle: ``change`` of evaluation (or up the slope), the
    map's smoothed gradient and the motor level's step factor ``fac``."""

    def gain(self, change: float, smoothed: float, fac: float) -> float: ...


class ThesisGain:
    """``gradient_smooth * fac``: the step grows with the evaluation's smoothed slope."""

    def gain(self, change: float, smoothed: float, fac: float) -> float:
        """The smoothed gradient times the step factor."""
        return smoothed * fac


class AdvantageGain:
    """The cycle's advantage over the map's running mean change, in standard deviations."""

    def __init__(self, params: AdvantageParams | None = None) -> None:
        self.advantage = Advantage(params or AdvantageParams())

    def gain(self, change: float, smoothed: float, fac: float) -> float:
        """The clipped, scaled advantage of ``change`` (``smoothed`` and ``fac`` unread)."""
        return self.advantage.gain(change)

    def state(self) -> dict[str, float]:
        """The running mean and variance."""
        return self.advantage.state()

    def restore(self, fields: Fields) -> None:
        """Take the moments of :meth:`state`."""
        self.advantage.restore(fields)
