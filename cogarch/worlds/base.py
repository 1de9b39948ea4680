"""The World protocol every world implements (the thesis arena, plugins).

It names everything the core and the viewers read of a world. Three members are
optional, read through defaults where a world lacks them:

- ``size: float``, the side of the square centred on the origin that the world is drawn
  in (default: the square holding home and targets with a margin of four radii);
- ``bounded: bool``, walls at the edges of that square (default ``False``, the open
  plane); a bounded world walls in a body whose parameters have a ``bound``;
- ``tasks() -> Tasks``, the world's tasks and when a phase ends (default: the thesis's
  explore/retreat, :class:`cogarch.worlds.tasks.ExploreRetreat`).

:mod:`cogarch.worlds.facts` and :func:`cogarch.worlds.tasks.tasks_of` apply the defaults.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol, Self, runtime_checkable

__all__ = ["TargetLike", "World"]


class TargetLike(Protocol):
    """An evaluated point: reaching it within the world's ``radius`` ends the explore task."""

    @property
    def x(self) -> float: ...

    @property
    def y(self) -> float: ...

    @property
    def value(self) -> float:
        """What reaching it earns: > 0 desirable, < 0 harmful."""
        ...


@runtime_checkable
class World(Protocol):
    """A plane with a home and evaluated targets, built from its ``[world]`` table.

    ``home``, ``targets`` and ``radius`` may be attributes, dataclass fields or properties.
    """

    @property
    def home(self) -> tuple[float, float]:
        """Where each run starts, and where retreat ends."""
        ...

    @property
    def targets(self) -> Sequence[TargetLike]:
        """The evaluated points (at least one with a positive value)."""
        ...

    @property
    def radius(self) -> float:
        """Distance within which a target or home counts as reached (> 0)."""
        ...

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], path: str = "world") -> Self:
        """Build from the ``[world]`` table (without ``kind``); bad values name ``path.key``."""
        ...

    def to_dict(self) -> dict[str, Any]:
        """The table this world is read from: ``from_mapping(to_dict())`` gives an equal world."""
        ...

    def contexts(self) -> dict[str, tuple[list[tuple[float, float]], list[float]]]:
        """The hand-made contexts by task name: each a list of ``(x, y)`` points and a list
        of their values, one value a point (the thesis: ``explore`` and ``retreat``)."""
        ...

    def optimal_cycles(self, start: Sequence[float], max_step: float) -> float:
        """Cycles of the shortest iteration from ``start`` (x, y) at ``max_step`` per cycle."""
        ...
