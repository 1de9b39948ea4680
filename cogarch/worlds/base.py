"""The World protocol every world implements (the thesis arena, plugins)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol, Self, runtime_checkable

__all__ = ["TargetLike", "World"]


class TargetLike(Protocol):
    """An evaluated point: reaching it within the world's ``radius`` ends the explore task."""

    x: float
    y: float
    value: float


@runtime_checkable
class World(Protocol):
    """A plane with a home and evaluated targets, built from its ``[world]`` table."""

    home: tuple[float, float]
    targets: Sequence[TargetLike]
    radius: float

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], path: str = "world") -> Self:
        """Build from the ``[world]`` table (without ``kind``); bad values name ``path.key``."""
        ...

    def to_dict(self) -> dict[str, Any]:
        """The table this world is read from."""
        ...

    def contexts(self) -> dict[str, tuple[list[tuple[float, float]], list[float]]]:
        """The hand-made contexts, ``explore`` and ``retreat``: their points and values."""
        ...

    def optimal_cycles(self, start: Sequence[float], max_step: float) -> float:
        """Cycles of the shortest iteration from ``start`` at ``max_step`` per cycle."""
        ...
