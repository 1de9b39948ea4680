"""Looks: what a thing of the world looks like to a beacon sensor, never what it is worth.

A target may carry ``look = "name"`` and home ``world.home_look = "name"``. Which look
is good is for the agent to learn from feedback. Any world's targets may declare a
``look`` (:class:`Looked`) and the world a ``home_look`` (:mod:`cogarch.worlds.facts`);
:func:`things_of` reads them.
"""

from __future__ import annotations

import re
from typing import Any, Protocol, runtime_checkable

import numpy as np

from cogarch.core.errors import ConfigError, shown
from cogarch.worlds.base import World
from cogarch.worlds.facts import facts_of

__all__ = ["LOOK_PATTERN", "Looked", "looks_of", "read_look", "things_of"]


@runtime_checkable
class Looked(Protocol):
    """A target with a look a beacon sensor sees (``None``: it is not seen)."""

    @property
    def look(self) -> str | None: ...

LOOK_PATTERN = re.compile(r"[A-Za-z0-9_-]{1,64}")
"""A look's name: letters, digits, ``_`` and ``-``, 1 to 64 of them (it names readings)."""


def read_look(value: Any, where: str) -> str:
    """``value`` as a look's name, or a ConfigError naming ``where``."""
    if not isinstance(value, str) or not LOOK_PATTERN.fullmatch(value):
        raise ConfigError(
            f"{where}: must be a look's name of 1 to 64 letters, digits, '_' or '-' "
            f"(got {shown(value)})"
        )
    return value


def things_of(world: World) -> dict[str, np.ndarray]:
    """Where the things of each look are: ``{look: (k, 2) array}``, targets then home."""
    found: dict[str, list[tuple[float, float]]] = {}
    for t in world.targets:
        look = t.look if isinstance(t, Looked) else None
        if look is not None:
            found.setdefault(look, []).append((float(t.x), float(t.y)))
    home_look = facts_of(world).home_look
    if home_look is not None:
        found.setdefault(home_look, []).append((float(world.home[0]), float(world.home[1])))
    return {look: np.array(points, dtype=float) for look, points in found.items()}


def looks_of(world: Any) -> tuple[str, ...]:
    """Every look of the world, sorted."""
    return tuple(sorted(things_of(world)))
