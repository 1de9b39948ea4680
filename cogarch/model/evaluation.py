"""Extrapolated evaluation (thesis IX-XI) and the smoothed evaluation gradient (XII, XIII)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from cogarch.core.params import Params, param

if TYPE_CHECKING:
    from cogarch.core.fields import Fields

__all__ = ["Differentiable", "Evaluate", "Gradient", "GradientParams", "GradientSmoother",
           "evaluation_gradient", "extrapolated_evaluation", "gradient_of", "numeric_gradient"]

Evaluate = Callable[[Sequence[float], Sequence[Sequence[float]], Sequence[float]], float]
"""An evaluation component: ``f(vs, points, values)``, the evaluation of ``vs``."""

Gradient = Callable[[Sequence[float], Sequence[Sequence[float]], Sequence[float]], list[float]]
"""Where an evaluation rises: ``g(vs, points, values)``, its gradient at ``vs``."""


@runtime_checkable
class Differentiable(Protocol):
    """An evaluation component that offers its exact gradient as its ``gradient``."""

    gradient: Gradient

    def __call__(self, vs: Sequence[float], points: Sequence[Sequence[float]],
                 values: Sequence[float], /) -> float: ...


def extrapolated_evaluation(
    vs: Sequence[float], points: Sequence[Sequence[float]], values: Sequence[float]
) -> float:
    """``sum_r value_r / (1 + |vs - vr|)``: similarity-weighted sum of known evaluations (XI)."""
    total = 0.0
    if len(vs) == 2:  # the planar case, every cycle: math.hypot is several times cheaper
        x, y = vs
        for (rx, ry), value in zip(points, values, strict=True):
            total += value / (1.0 + math.hypot(x - rx, y - ry))
        return total
    for vr, value in zip(points, values, strict=True):
        dist = math.sqrt(sum((a - b) * (a - b) for a, b in zip(vs, vr, strict=True)))  # IX
        total += value / (1.0 + dist)  # X, XI
    return total


def evaluation_gradient(
    vs: Sequence[float], points: Sequence[Sequence[float]], values: Sequence[float]
) -> list[float]:
    """Spatial gradient of XI at ``vs``: where the extrapolated evaluation rises."""
    if len(vs) == 2:  # the planar case, every cycle in bearing mode
        x, y = vs
        gx = gy = 0.0
        for (rx, ry), value in zip(points, values, strict=True):
            dx, dy = x - rx, y - ry
            dist = math.hypot(dx, dy)
            if dist > 0.0:
                k = -value / (dist * (1.0 + dist) * (1.0 + dist))
                gx += k * dx
                gy += k * dy
        return [gx, gy]
    grad = [0.0] * len(vs)
    for vr, value in zip(points, values, strict=True):
        diff = [a - b for a, b in zip(vs, vr, strict=True)]
        dist = math.sqrt(sum(d * d for d in diff))
        if dist > 0.0:
            k = -value / (dist * (1.0 + dist) * (1.0 + dist))  # d/dvs of value / (1 + dist)
            grad = [g + k * d for g, d in zip(grad, diff, strict=True)]
    return grad


@dataclass(frozen=True)
class GradientParams(Params):
    """Constants of the evaluation gradient and its smoothing (thesis 3.4.3)."""

    prefix = "gradient"

    need: float = param(
        5e-5, lo=0.0, hi=10.0,
        doc="subtracted from every per-cycle gradient (thesis 0.1; XII), a cost, so not negative; "
        "see docs/model.md (sanity limit: 100 times the thesis's value, which already swamps it)",
    )
    ssc: float = param(
        4.0, lo=1.0, hi=1e6,
        doc="smoothing span in cycles (thesis 20; XIII; sanity limit: over a million cycles the "
        "smoothed gradient hardly moves)",
    )
    smoothing: str = param(
        "average", choices=("average", "leaky"), doc="XIII read as running average or leaky sum"
    )
    reset: float = param(
        1.0, lo=-100.0, hi=100.0,
        doc="smoothed gradient set on a new motor prototype (sanity limit: per-cycle gradients "
        "are far smaller)",
    )


class GradientSmoother:
    """Keeps ``gradient_smooth`` of XIII and answers whether evaluation declines."""

    def __init__(self, params: GradientParams) -> None:
        self.params = params
        self.value = params.reset

    def update(self, delta_eval: float) -> float:
        """Feed ``eval_t - eval_{t-1}``; return ``gradient_t`` (XII), updating the smooth value."""
        p = self.params
        gradient = delta_eval / 2.0 - p.need
        if p.smoothing == "average":
            self.value = (gradient + self.value * (p.ssc - 1.0)) / p.ssc
        else:
            self.value = gradient + self.value * (p.ssc - 1.0) / p.ssc
        return gradient

    def reset(self) -> None:
        """Set the smoothed gradient to ``reset`` (done when a new motor prototype is made)."""
        self.value = self.params.reset

    def state(self) -> dict[str, float]:
        """The smoothed gradient."""
        return {"value": self.value}

    def restore(self, fields: Fields) -> None:
        """Take the smoothed gradient of :meth:`state` (read through checked ``fields``)."""
        self.value = fields.number("value")


extrapolated_evaluation.gradient = evaluation_gradient  # type: ignore[attr-defined]
"""The exact gradient of XI, which the context level hands to levels that sense where the
evaluation rises (an evaluation component without one gets central differences)."""


def numeric_gradient(evaluate: Evaluate) -> Gradient:
    """Central differences of ``evaluate`` (for evaluation components without a gradient)."""

    def gradient(vs: Sequence[float], points: Sequence[Sequence[float]],
                 values: Sequence[float]) -> list[float]:
        out = []
        for i in range(len(vs)):
            h = 1e-6 * max(1.0, abs(vs[i]))
            up, down = list(vs), list(vs)
            up[i] += h
            down[i] -= h
            out.append((evaluate(up, points, values) - evaluate(down, points, values)) / (2 * h))
        return out

    return gradient


def gradient_of(evaluate: Evaluate) -> Gradient:
    """The gradient ``evaluate`` declares (:class:`Differentiable`), else central differences."""
    if isinstance(evaluate, Differentiable):
        return evaluate.gradient
    return numeric_gradient(evaluate)
