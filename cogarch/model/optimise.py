"""Bidirectional random optimisation of a motor prototype (thesis 3.4.4, pseudocode 32-34)."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["optimise"]


def optimise(
    stored: Sequence[float],
    executed: Sequence[float],
    gain: float,
    lo: float,
    hi: float,
) -> list[float]:
    """``stored + (executed - stored) * gain`` in ``[lo, hi]``; ``gain = gradient_smooth * fac``.

    A positive gain moves the prototype towards the probe that was executed, the
    further the better it went; a negative gain moves it away.
    """
    out = []
    for a, m in zip(stored, executed, strict=True):
        x = a + (m - a) * gain
        out.append(hi if x > hi else lo if x < lo else x)
    return out
