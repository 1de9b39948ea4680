"""The protocols a map rule implements; plugins provide their own classes of these shapes.

Rules read a map and return a decision (:mod:`cogarch.rules.decisions`); the level that
owns the map applies it. State a rule keeps is its own, saved by ``state()`` and put back
by ``restore(fields)`` when it has any; one rule object serves one map.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from cogarch.model.maps import PrototypeMap, Vector
from cogarch.rules.decisions import Merge, Remove, Successor

__all__ = ["Activation", "Generalisation", "Releasing", "Specialisation"]


@runtime_checkable
class Specialisation(Protocol):
    """Picks the next node when the active one stops paying off, growing one if none fits."""

    def successor(self, pmap: PrototypeMap, active: int, probe: Vector) -> Successor:
        """Return ``Fire(node, origin=None)`` or ``Grow(vector, origin)``: what fires next.

        ``probe`` is the vector the level uses for the search (for motor maps, the
        executed activation of this cycle). The level sets a fired node's new origin,
        or adds the grown node, and learns the transition from ``active``; the rule
        leaves ``pmap`` as it found it.
        """
        ...


@runtime_checkable
class Generalisation(Protocol):
    """Removes what the map no longer needs, never the active node."""

    def prune(self, pmap: PrototypeMap, active: int, clock: int) -> Remove:
        """Return ``Remove(ids)``: the nodes (never ``active``) the level is to remove, in order.

        ``clock`` counts map cycles. The rule leaves ``pmap`` as it found it.
        """
        ...

    def touch(self, pmap: PrototypeMap, node: int, clock: int) -> None:
        """Record that ``node`` fired at ``clock`` (in the rule's own state, not on ``pmap``)."""
        ...



@runtime_checkable
class Releasing(Protocol):
    """A generalisation rule that may fold a map as it hands over to another."""

    def release(self, pmap: PrototypeMap, active: int, clock: int) -> Merge | None:
        """Return ``Merge(...)`` to fold nodes into one (it fires when the map runs again),
        or None to leave the map as it is."""
        ...


@runtime_checkable
class Activation(Protocol):
    """Picks the node of a map that fires for an input vector."""

    def fire(self, pmap: PrototypeMap, x: Vector) -> int:
        """Return the id of the firing node of the non-empty ``pmap`` for ``x``."""
        ...
