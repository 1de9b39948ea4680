"""Evaluation-dependent exploration noise on motor activations (thesis IV-VIII)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from cogarch.core.params import Params, param
from cogarch.core.rng import RandomStream

__all__ = ["ExplorationParams", "Ranged", "noise_radius", "randomise"]


@runtime_checkable
class Ranged(Protocol):
    """An exploration's parameters that bound every motor dimension (default [-1, 1])."""

    @property
    def lo(self) -> float: ...

    @property
    def hi(self) -> float: ...


@dataclass(frozen=True)
class ExplorationParams(Params):
    """Constants of the exploration noise (thesis 3.4.1)."""

    prefix = "exploration"

    radius_max: float = param(
        0.9, lo=0.0, hi=10.0,
        doc="largest noise radius, at very negative evaluation (thesis 0.6; sanity limit: five "
        "times the width of the motor range)",
    )
    steep: float = param(
        2.0, lo=0.0, hi=1000.0,
        doc="steepness of the radius over evaluation (VIII; sanity limit: tanh is a step by then)",
    )
    noise: str = param(
        "gaussian",
        choices=("gaussian", "squared"),
        doc="gaussian: N(0, radius) per dimension; squared: the thesis's rnd^2 reading of IV-VII",
    )
    lo: float = param(
        -1.0, lo=-1.0, hi=1.0, doc="lower bound of a motor dimension (-1: full speed backwards)"
    )
    hi: float = param(
        1.0, lo=-1.0, hi=1.0, doc="upper bound of a motor dimension (1: full speed forwards)"
    )

    def conflict(self) -> tuple[str, str] | None:
        """The motor range must not be empty."""
        if self.lo >= self.hi:
            return "lo", f"must be < hi (got lo={self.lo}, hi={self.hi})"
        return None


def noise_radius(evaluation: float, p: ExplorationParams) -> float:
    """``-(rmax/2) tanh(steep eval) + rmax/2``: wide when bad, narrow when good (VIII)."""
    half = p.radius_max / 2.0
    return -half * math.tanh(p.steep * evaluation) + half


def randomise(
    vector: Sequence[float], evaluation: float, p: ExplorationParams, rng: RandomStream
) -> list[float]:
    """The executed activation: ``vector`` plus noise of ``noise_radius(eval)``, in bounds."""
    radius = noise_radius(evaluation, p)
    lo, hi = p.lo, p.hi
    out = []
    if p.noise == "gaussian":
        for v in vector:
            x = v + radius * rng.normal()
            out.append(hi if x > hi else lo if x < lo else x)
        return out
    for v in vector:
        r_pos = radius * (rng.uniform() ** 2 + rng.uniform() ** 2) / 2.0  # IV
        r_neg = radius * (rng.uniform() ** 2 + rng.uniform() ** 2) / 2.0
        if v + r_pos >= hi:  # V
            r_pos *= hi - v
        if v - r_neg < lo:  # VI
            r_neg *= v - lo
        x = v + r_pos - r_neg  # VII
        out.append(hi if x > hi else lo if x < lo else x)
    return out
