"""An evaluation component's results, checked where the context levels call it.

A NaN or an infinity that an evaluation component (a plugin's, say) returns would
otherwise travel down the stack and be blamed on the first level that checks its own
output (the motor level's exploration); here it is blamed on the component, by its key
and kind.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from cogarch.core.errors import NonFiniteError

__all__ = ["finite_evaluation", "finite_gradient"]


def finite_evaluation(value: float, where: str, kind: str, vs: Sequence[float]) -> float:
    """``value``, the evaluation of ``vs``, if finite; else a NonFiniteError naming ``where``.

    ``where`` is the component's key (``levels.context.evaluation``), ``kind`` its id.
    """
    if math.isfinite(value):
        return value
    raise NonFiniteError(
        f"{where}: {kind!r} returned {value!r} for a {len(vs)}-dimensional sensor vector"
    )


def finite_gradient(
    gradient: list[float], where: str, kind: str, vs: Sequence[float]
) -> list[float]:
    """``gradient``, where the evaluation rises at ``vs``, if every component is finite."""
    if all(math.isfinite(g) for g in gradient):
        return gradient
    raise NonFiniteError(
        f"{where}: {kind!r} gave the gradient {gradient!r} for a {len(vs)}-dimensional sensor "
        "vector"
    )
