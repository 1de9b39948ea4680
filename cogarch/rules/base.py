"""The protocols a map rule implements; plugins provide their own classes of these shapes."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from cogarch.maps import PrototypeMap, Vector

__all__ = ["Activation", "Generalisation", "Specialisation"]


@runtime_checkable
class Specialisation(Protocol):
    """Picks the next node when the active one stops paying off, creating one if none fits."""

    def successor(
        self, pmap: PrototypeMap, active: int, probe: Vector
    ) -> tuple[int, bool]:
        """Return ``(node, created)``: the node to fire next and whether it is new.

        ``probe`` is the vector the level uses for the search (for motor maps, the
        executed activation of this cycle). A new node is already added to ``pmap``
        and connected from ``active``; an existing node is returned unconnected.
        """
        ...


@runtime_checkable
class Generalisation(Protocol):
    """Removes what the map no longer needs, never the active node."""

    def prune(self, pmap: PrototypeMap, active: int, clock: int) -> list[int]:
        """Remove nodes (never ``active``) and return their ids; ``clock`` counts map cycles."""
        ...

    def touch(self, pmap: PrototypeMap, node: int, clock: int) -> None:
        """Record that ``node`` fired at ``clock``."""
        ...


@runtime_checkable
class Activation(Protocol):
    """Picks the node of a map that fires for an input vector."""

    def fire(self, pmap: PrototypeMap, x: Vector) -> int:
        """Return the id of the firing node of the non-empty ``pmap`` for ``x``."""
        ...
