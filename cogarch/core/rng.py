"""The one seeded random source of a run; buffered so per-cycle draws stay cheap."""

from __future__ import annotations

from typing import Any

import numpy as np

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields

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

    def state(self) -> dict[str, Any]:
        """The generator's state, the blocks drawn ahead and how far each is used."""
        return {
            "seed": self.seed,
            "generator": self.generator.bit_generator.state,
            "normal": np.array(self._normal),
            "uniform": np.array(self._uniform),
            "normal_used": self._ni,
            "uniform_used": self._ui,
        }

    def restore(self, f: Fields) -> None:
        """Continue exactly where the stream of :meth:`state` stood (read through checked ``f``)."""
        if f.integer("seed") != self.seed:
            raise CheckpointError(
                f"checkpoint {f.where}.seed: {f.data['seed']} is not the run's seed {self.seed}"
            )
        normal, uniform = f.array("normal", (_BLOCK,)), f.array("uniform", (_BLOCK,))
        ni, ui = f.integer("normal_used", 0), f.integer("uniform_used", 0)
        if ni > _BLOCK or ui > _BLOCK:
            raise CheckpointError(f"checkpoint {f.where}: draws used beyond the block of {_BLOCK}")
        generator = f.sub("generator").data
        try:
            self.generator.bit_generator.state = generator
        except (TypeError, ValueError, KeyError) as exc:
            raise CheckpointError(
                f"checkpoint {f.where}.generator: not a generator state ({exc})"
            ) from None
        self._normal, self._uniform = normal.tolist(), uniform.tolist()
        self._ni, self._ui = ni, ui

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
