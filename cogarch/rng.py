"""The one seeded random source of a run; buffered so per-cycle draws stay cheap."""

from __future__ import annotations

import numpy as np

__all__ = ["RandomStream"]

_BLOCK = 4096


class RandomStream:
    """All random draws of a run come from here, so the same seed gives the same run.

    Scalar draws are served from blocks drawn ahead from one ``numpy.random.Generator``;
    the sequence depends only on the seed and the order of the draws.
    """

    def __init__(self, seed: int) -> None:
        self.seed = int(seed)
        self.generator = np.random.default_rng(self.seed)
        self._normal = self.generator.standard_normal(_BLOCK).tolist()
        self._uniform = self.generator.random(_BLOCK).tolist()
        self._ni = 0
        self._ui = 0

    def normal(self) -> float:
        """One standard-normal draw."""
        if self._ni == _BLOCK:
            self._normal = self.generator.standard_normal(_BLOCK).tolist()
            self._ni = 0
        value = self._normal[self._ni]
        self._ni += 1
        return value

    def uniform(self) -> float:
        """One draw uniform in [0, 1)."""
        if self._ui == _BLOCK:
            self._uniform = self.generator.random(_BLOCK).tolist()
            self._ui = 0
        value = self._uniform[self._ui]
        self._ui += 1
        return value

    def integer(self, high: int) -> int:
        """One integer uniform in [0, high)."""
        return min(int(self.uniform() * high), high - 1)
