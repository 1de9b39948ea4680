"""The Level protocol: one layer of the agent's stack, owning prototype maps and their rules."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar, Protocol, runtime_checkable

from cogarch.checkpoint.fields import Fields
from cogarch.levels.signal import Signal
from cogarch.levels.snapshot import Detail, LevelView
from cogarch.rng import RandomStream

__all__ = ["Level", "owners_of"]


@runtime_checkable
class Level(Protocol):
    """A level of the stack, built from its ``[levels.<name>]`` table.

    A level class is registered under ``cogarch.level`` and called as
    ``cls(params, name=..., world=..., above=...)``: its parameter object (from the
    table without ``kind``), its name in the stack, the run's world, and the levels
    above it, top first. Each cycle ``step`` takes the signal from the level above
    (the top level gets the percept and feedback only) and returns the signal for the
    level below; the bottom level sets ``signal.motor``.

    ``needs`` names the :class:`~cogarch.levels.signal.Signal` fields it reads, ``gives``
    those it sets every cycle (a field set only now and then, such as ``handover``, is
    read where present and listed in neither); the stack is refused when a need is not
    given above, when the bottom level does not give ``motor``, or when every field a
    level gives is set again by a level below before any level between needs it (that
    level's work would be lost every cycle: a second motor or context level). ``role`` names
    the level of the default agent (``context``, ``sensor`` or ``motor``) that this kind
    can stand in for, which ``cogarch plugins`` uses to say how to select it.

    A level class that needs the body's position (it compares what it senses with the
    world's points) says so with an optional class method ``uses_position(params) -> str |
    None``: why it needs it, or None when these parameters do not. Such a level reads
    ``signal.percept.position``; the stack is refused before the run where the body's
    sensors do not give the position, or the world hides it (``position_visible = false``).

    A level may also define ``ascend(signal) -> None`` (optional, so not a member of the
    protocol): after the descent the agent calls it, bottom level first, on each level
    that has it, with the cycle's final signal, so that a level hears what the levels
    below it reported in ``signal.extra`` (a learned context level reads the sensor map's
    fragments so). What it learns there acts from the next cycle's ``step``: one cycle of
    lag. It must draw no random numbers and keep in :meth:`state` whatever it carries.
    """

    name: str
    role: ClassVar[str]
    needs: ClassVar[tuple[str, ...]]
    gives: ClassVar[tuple[str, ...]]

    def step(self, signal: Signal, rng: RandomStream) -> Signal:
        """One cycle: read what the level above set, return what the level below needs."""
        ...

    def snapshot(self, detail: Detail = "all") -> LevelView:
        """Plain data for viewers: maps (content as ``detail`` asks), what fired last cycle."""
        ...

    def state(self) -> dict[str, Any]:
        """Everything the level carries from one cycle to the next, as JSON-able data."""
        ...

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f`` (a fresh level)."""
        ...


def owners_of(above: Sequence[object]) -> list[str]:
    """The maps the level just above will ask for (its ``owners()``), if it says."""
    if not above:
        return []
    owners = getattr(above[-1], "owners", None)
    return list(owners()) if callable(owners) else []
