"""What map rules decide, and how a level applies it: rules read a map, levels change it.

A specialisation rule returns :class:`Fire` (an existing node, optionally with a new
origin) or :class:`Grow` (a new node, connected from the active one); a generalisation
rule returns :class:`Remove` (nodes to drop) and, when its map hands over, may return
:class:`Merge` (nodes folded into one). :func:`apply_successor`, :func:`apply_prune` and
:func:`apply_release` make the change. Rules written before decisions, which changed the
map themselves and returned ``(node, created)`` or the removed ids, still work, with one
deprecation warning per rule class.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from cogarch.core.deprecation import deprecated
from cogarch.core.errors import ValidationError, shown
from cogarch.model.maps import PrototypeMap, Vector

__all__ = [
    "Fire", "Grow", "Merge", "Remove", "Successor", "apply_prune", "apply_release",
    "apply_successor",
]


def _floats(vector: Vector) -> tuple[float, ...]:
    return tuple(np.asarray(vector, dtype=float).tolist())


@dataclass(frozen=True)
class Fire:
    """Fire the existing node ``node`` next; with ``origin``, first set that node's origin.

    The level learns the transition from the active node to ``node``.
    """

    node: int
    origin: Vector | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "node", int(self.node))
        if self.origin is not None:
            object.__setattr__(self, "origin", _floats(self.origin))


@dataclass(frozen=True)
class Grow:
    """Add a node at ``vector`` with ``origin`` and fire it, connected from the active node."""

    vector: Vector
    origin: Vector

    def __post_init__(self) -> None:
        object.__setattr__(self, "vector", _floats(self.vector))
        object.__setattr__(self, "origin", _floats(self.origin))


@dataclass(frozen=True)
class Remove:
    """Remove ``nodes``, in this order; the level always keeps the active node."""

    nodes: Iterable[int] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "nodes", tuple(int(n) for n in self.nodes))


@dataclass(frozen=True)
class Merge:
    """Move node ``into`` to ``vector`` and remove ``nodes``; ``into`` fires next."""

    into: int
    vector: Vector
    nodes: Iterable[int] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "into", int(self.into))
        object.__setattr__(self, "vector", _floats(self.vector))
        object.__setattr__(self, "nodes", tuple(int(n) for n in self.nodes))


Successor = Fire | Grow
"""What a specialisation rule's ``successor`` returns."""

_WARNED: set[tuple[type, str]] = set()
"""Rule classes (and method) already warned about for an old-style result."""


def _name(rule: object) -> str:
    kind = type(rule)
    return f"{kind.__module__}.{kind.__qualname__}"


def _first_old_form(rule: object, method: str) -> bool:
    """Whether this is the first old-style ``method`` result of ``rule``'s class (warn once)."""
    key = (type(rule), method)
    first = key not in _WARNED
    _WARNED.add(key)
    return first


def apply_successor(
    pmap: PrototypeMap, active: int, decision: object, *, rule: object
) -> tuple[int, bool]:
    """Make ``rule``'s ``decision`` for the node after ``active``; ``(node, created)``.

    An old-style ``(node, created)`` has changed the map already: only an existing
    node's transition is learned, as before decisions.
    """
    if isinstance(decision, Grow):
        node = pmap.add_node(decision.vector, origin=decision.origin)
        pmap.transition(active, node)
        return node, True
    if isinstance(decision, Fire):
        node = decision.node
        if node == active or node not in pmap:
            why = "is the active node" if node == active else f"is not in map {pmap.name!r}"
            raise ValidationError(f"{_name(rule)}.successor(): Fire({node}): node {node} {why}")
        if decision.origin is not None:
            pmap.set_origin(node, decision.origin)
        pmap.transition(active, node)
        return node, False
    if isinstance(decision, tuple) and len(decision) == 2:
        if _first_old_form(rule, "successor"):
            deprecated(
                f"{_name(rule)}: successor() changed the map and returned (node, created); "
                "return cogarch.rules.decisions.Fire(node, origin=None) or Grow(vector, origin) "
                "instead and leave adding and connecting nodes to the level"
            )
        node, created = int(decision[0]), bool(decision[1])
        if not created:
            pmap.transition(active, node)
        return node, created
    raise ValidationError(
        f"{_name(rule)}.successor(): must return Fire or Grow (got {shown(decision)})"
    )


def apply_prune(
    pmap: PrototypeMap, active: int, decision: object, *, rule: object
) -> list[int]:
    """Make ``rule``'s ``decision`` with ``active`` firing; the ids removed, in order.

    The active node is never removed. An old-style list holds ids already removed.
    """
    if isinstance(decision, Remove):
        gone = [n for n in dict.fromkeys(decision.nodes) if n != active]
        for node in gone:
            if node not in pmap:
                raise ValidationError(
                    f"{_name(rule)}.prune(): Remove({shown(list(decision.nodes))}): node {node} "
                    f"is not in map {pmap.name!r}"
                )
        for node in gone:
            pmap.remove_node(node)
        return gone
    if isinstance(decision, list):
        if _first_old_form(rule, "prune"):
            deprecated(
                f"{_name(rule)}: prune() removed nodes itself and returned their ids; return "
                "cogarch.rules.decisions.Remove(ids) instead and leave removing them to the level"
            )
        return decision
    raise ValidationError(f"{_name(rule)}.prune(): must return Remove (got {shown(decision)})")


def apply_release(
    pmap: PrototypeMap, active: int, decision: object, *, rule: object
) -> int:
    """Make ``rule``'s ``release`` decision as its map hands over; the node to fire next.

    ``None`` leaves the map as it is (``active`` stays the node).
    """
    if decision is None:
        return active
    if not isinstance(decision, Merge):
        raise ValidationError(
            f"{_name(rule)}.release(): must return Merge or None (got {shown(decision)})"
        )
    gone = list(dict.fromkeys(decision.nodes))
    for node in [decision.into, *gone]:
        if node not in pmap:
            raise ValidationError(
                f"{_name(rule)}.release(): Merge({decision.into}, ..., {shown(gone)}): node "
                f"{node} is not in map {pmap.name!r}"
            )
    if decision.into in gone:
        raise ValidationError(
            f"{_name(rule)}.release(): Merge({decision.into}, ...) would remove the node it "
            "merges into"
        )
    pmap.set_vector(decision.into, decision.vector)
    for node in gone:
        pmap.remove_node(node)
    return decision.into
