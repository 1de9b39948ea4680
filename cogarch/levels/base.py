"""The Level protocol: one layer of the agent's stack, owning prototype maps and their rules."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.signal import Signal
from cogarch.levels.snapshot import Detail, LevelView

__all__ = ["Ascending", "Level", "Owning", "Wired", "Wiring", "wiring_of"]


@runtime_checkable
class Level(Protocol):
    """A level of the stack, built from its ``[levels.<name>]`` table.

    A level class is registered under ``cogarch.level`` and called as
    ``cls(params, name=..., world=..., owners=...)``: its parameter object (from the
    table without ``kind``), its name in the stack, the run's world, and the names of the
    maps the level above will ask it for (the level above's ``owners()``, see
    :class:`Owning`; empty when it says none). A level holds no reference to another.
    Each cycle ``step`` takes the signal from the level above (the top level gets the
    percept and feedback only) and returns the signal for the level below; the bottom
    level sets ``signal.motor``.

    ``needs`` names the :class:`~cogarch.levels.signal.Signal` fields it reads, ``gives``
    those it sets every cycle (a field set only now and then, such as ``handover``, is
    read where present and listed in neither); where they depend on the level's
    parameters, the class declares :class:`Wired`. The stack is refused before the first
    cycle when a need is not given above, when the bottom level does not give ``motor``,
    or when every field a level gives is set again by a level below before any level
    between needs it (that level's work would be lost every cycle: a second motor or
    context level). ``role`` names the place in an agent file this kind usually stands in
    (``context``, ``sensor`` or ``motor`` in the default agent); a kind with a role of
    its own stands anywhere its needs are met.

    A level class that needs the body's position (it compares what it senses with the
    world's points) says so with an optional class method ``uses_position(params) -> str |
    None``: why it needs it, or None when these parameters do not. Such a level reads
    ``signal.percept.position``; the stack is refused before the run where the body's
    sensors do not give the position, or the world hides it (``position_visible = false``).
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


@dataclass(frozen=True)
class Wiring:
    """What a level reads and writes on the signal, for its parameters.

    ``needs`` and ``gives`` as on :class:`Level`; ``hears`` names the fields it reads on
    the way up (:class:`Ascending`), which a level below must ``report``.
    """

    needs: tuple[str, ...] = ()
    gives: tuple[str, ...] = ()
    hears: tuple[str, ...] = ()
    reports: tuple[str, ...] = ()


@runtime_checkable
class Wired(Protocol):
    """A level kind whose fields depend on its parameters: ``wiring(params)`` says which."""

    @classmethod
    def wiring(cls, params: Any) -> Wiring: ...


@runtime_checkable
class Owning(Protocol):
    """A level that names maps of the level below: ``owners()`` lists those it will name."""

    def owners(self) -> list[str]: ...


@runtime_checkable
class Ascending(Protocol):
    """A level that hears what the levels below reported (``reports``), on the way up.

    After the descent the agent calls ``ascend(signal)``, bottom level first, with the
    cycle's final signal. What a level learns there acts from the next cycle's ``step``:
    one cycle of lag. It must draw no random numbers and keep in ``state`` whatever it
    carries.
    """

    def ascend(self, signal: Signal) -> None: ...


def wiring_of(kind: type, params: Any) -> Wiring:
    """The fields a level of class ``kind`` built with ``params`` reads and writes."""
    if isinstance(kind, type) and issubclass(kind, Wired):
        return kind.wiring(params)
    needs: tuple[str, ...] = kind.needs  # type: ignore[attr-defined]
    gives: tuple[str, ...] = kind.gives  # type: ignore[attr-defined]
    return Wiring(needs, gives)
