"""Stable pool slots of a drawn map, and the inset panel that holds a level's maps."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from cogarch.viz.frame import MapFrame

__all__ = ["Inset", "Slots"]


class Slots:
    """Stable pool slots of one map: a node or edge keeps its slot while it exists."""

    def __init__(self) -> None:
        self.nodes: dict[int, int] = {}
        self.edges: dict[tuple[int, int], int] = {}
        self.built_nodes = 0
        self.built_edges = 0

    @staticmethod
    def assign(table: dict[Any, int], keys: Sequence[Any]) -> int:
        """Keep surviving keys' slots, give new keys the lowest free ones; return the pool size."""
        alive = set(keys)
        for key in [k for k in table if k not in alive]:
            del table[key]
        used = set(table.values())
        free = (i for i in range(len(keys) + len(used) + 1) if i not in used)
        for key in keys:
            if key not in table:
                table[key] = next(free)
        return max(table.values(), default=-1) + 1


@dataclass
class Inset:
    """One level's panel: its centre, the space of its maps, each map's slots and the copy
    of each map its slots were last given."""

    centre: tuple[float, float]
    space: str
    maps: dict[str, Slots] = field(default_factory=dict)
    built: dict[str, MapFrame] = field(default_factory=dict)
