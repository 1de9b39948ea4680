"""The thesis's activation rule: the nearest prototype fires (1-NN, thesis 3.3)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from cogarch.core.params import Params, param
from cogarch.model.maps import PrototypeMap

__all__ = ["ActivationParams", "NearestActivation"]


@dataclass(frozen=True)
class ActivationParams(Params):
    """Which vector of each node the input is compared with."""

    prefix = "activation"

    key: str = param(
        "vector", choices=("vector", "origin"), doc="compare with nodes' vectors or origins"
    )


class NearestActivation:
    """Fire the node whose vector (or origin) is nearest to the input."""

    def __init__(self, params: ActivationParams | None = None) -> None:
        self.params = params or ActivationParams()

    def fire(self, pmap: PrototypeMap, x: Sequence[float]) -> int:
        """The id of the nearest node to ``x``."""
        return pmap.nearest(x, key=self.params.key)
