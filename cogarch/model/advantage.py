"""The advantage reading of the optimisation step: a probe's outcome against its level's norm.

The thesis moves a prototype by ``gradient_smooth * fac`` towards (or away from) its
probe, so the step grows with the evaluation's slope, which varies a hundredfold over
the arena, and every probe of a rising stretch pulls alike. The advantage reading
instead scores the probe by how much better than usual its cycle went: the change of
evaluation minus its running mean, in units of its running standard deviation, times
``scale``, and limited to [-1, 1] so a prototype never moves past its probe.
``away`` limits a step away from a probe further: a level whose every handover is
scored worse than its norm (one that leaves a sector it drives well in) is otherwise
thrown a full probe's offset away on each, and can lose a good command in a few.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from cogarch.core.params import Params, param

if TYPE_CHECKING:
    from cogarch.core.fields import Fields

__all__ = ["AdvantageParams", "Advantage"]


@dataclass(frozen=True)
class AdvantageParams(Params):
    """Constants of the advantage reading (``levels.motor.gain = "advantage"``)."""

    prefix = "advantage"

    scale: float = param(0.3, lo=0.0, lo_open=True, hi=10.0,
                         doc="step, as a share of the probe's offset, per standard deviation")
    rate: float = param(0.01, lo=0.0, lo_open=True, hi=1.0,
                        doc="weight of each new cycle in the running mean and variance")
    away: float = param(
        1.0, lo=0.0, hi=1.0,
        doc="largest step away from a probe that went worse than the norm, as a share of the "
        "probe's offset (1: as far as towards a good one)",
    )


class Advantage:
    """Running mean and variance of a level's per-cycle evaluation change; ``gain`` scores one."""

    def __init__(self, params: AdvantageParams) -> None:
        self.params = params
        self.mean = 0.0
        self.var = 0.0

    def gain(self, change: float) -> float:
        """Update the running moments with ``change``; return its clipped, scaled advantage."""
        p = self.params
        self.mean += (change - self.mean) * p.rate
        self.var += ((change - self.mean) ** 2 - self.var) * p.rate
        score = p.scale * (change - self.mean) / math.sqrt(max(self.var, 1e-14))
        return -p.away if score < -p.away else 1.0 if score > 1.0 else score

    def state(self) -> dict[str, float]:
        """The running mean and variance."""
        return {"mean": self.mean, "var": self.var}

    def restore(self, fields: Fields) -> None:
        """Take the moments of :meth:`state` (read through checked ``fields``)."""
        self.mean, self.var = fields.number("mean"), fields.number("var")
