"""``check_evaluation``: an evaluation and its gradient on seeded contexts."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cogarch.testing.common import finite, name_of

__all__ = ["check_evaluation"]


def check_evaluation(evaluation: Any, *, dims: Sequence[int] = (2, 5), samples: int = 200,
                     seed: int = 0) -> None:
    """Check an evaluation component: ``f(vs, points, values) -> float`` and its ``gradient``.

    On ``samples`` seeded contexts of each dimension in ``dims`` (1 to 8 points within
    10 of the origin, values in [-1, 1], and ``vs`` anywhere near them, on a point too),
    ``f`` must give a finite number, the same for the same arguments, and leave them
    unchanged. A ``gradient`` attribute, if there is one, must give ``len(vs)`` finite
    numbers, the same for the same arguments, pointing where ``f`` rises (its central
    differences may not fall along it).
    """
    name = name_of(evaluation)
    assert callable(evaluation), f"{name} (evaluation): must be callable as f(vs, points, values)"
    gradient = getattr(evaluation, "gradient", None)
    assert gradient is None or callable(gradient), (
        f"{name} (evaluation): its gradient attribute must be callable as "
        f"gradient(vs, points, values) (got {gradient!r})"
    )
    for dim in dims:
        rng = np.random.default_rng(seed)
        for sample in range(samples):
            count = int(rng.integers(1, 9))
            points = [tuple(rng.uniform(-10.0, 10.0, dim).tolist()) for _ in range(count)]
            values = rng.uniform(-1.0, 1.0, count).tolist()
            vs = points[0] if sample % 10 == 0 else tuple(rng.uniform(-12.0, 12.0, dim).tolist())
            at = f"{name} (evaluation, dim {dim}), sample {sample}"
            value = _evaluated(evaluation, vs, points, values, at)
            assert isinstance(value, (int, float, np.floating)) and not isinstance(value, bool), (
                f"{at}: f(vs, points, values) must return a number (got {value!r})"
            )
            finite([value], f"{at}: f(vs, points, values)")
            again = _evaluated(evaluation, vs, points, values, at)
            assert again == value, (
                f"{at}: f gave {value!r}, then {again!r} for the same arguments; an "
                "evaluation depends on its arguments only"
            )
            if gradient is not None and sample % 10 != 0:  # not on a point, where f may kink
                _check_gradient(evaluation, gradient, vs, points, values, at)


def _evaluated(f: Callable[..., Any], vs: Sequence[float], points: list[tuple[float, ...]],
               values: list[float], at: str, what: str = "f") -> Any:
    """``f(vs, points, values)``, failing if it raises or changes its arguments."""
    args = (list(vs), [tuple(p) for p in points], list(values))
    try:
        out = f(*args)
    except Exception as exc:
        raise AssertionError(f"{at}: {what} raised {type(exc).__name__}: {exc}") from exc
    assert args == (list(vs), points, values), (
        f"{at}: {what} changed its arguments (vs, points or values); leave them as given"
    )
    return out


def _check_gradient(f: Callable[..., Any], gradient: Callable[..., Any], vs: Sequence[float],
                    points: list[tuple[float, ...]], values: list[float], at: str) -> None:
    """``gradient`` at ``vs``: finite, repeatable, of ``len(vs)``, never pointing downhill."""
    grad = _evaluated(gradient, vs, points, values, at, "gradient")
    assert isinstance(grad, Sequence | np.ndarray) and len(grad) == len(vs), (
        f"{at}: gradient(vs, points, values) must give {len(vs)} numbers (got {grad!r})"
    )
    finite(grad, f"{at}: gradient(vs, points, values)")
    again = _evaluated(gradient, vs, points, values, at, "gradient")
    assert list(again) == list(grad), f"{at}: gradient changed for the same arguments"
    g = np.asarray(grad, dtype=float)
    norm = float(np.linalg.norm(g))
    if norm == 0.0:
        return
    h = 1e-4 * max(1.0, float(np.abs(vs).max()))
    up = float(f(list(np.asarray(vs) + h * g / norm), points, values))
    down = float(f(list(np.asarray(vs) - h * g / norm), points, values))
    assert up >= down - 1e-9 * max(1.0, abs(up)), (
        f"{at}: gradient {g.tolist()} points where f falls (f {down!r} behind, {up!r} ahead); "
        "it must point where the evaluation rises"
    )
