"""What observers are told: one small frozen event per callback, carrying what they read.

``on_start(start: Start)``, ``on_cycle(cycle: Cycle)``, ``on_phase(end: PhaseEnd)``,
``on_iteration(record: IterationRecord)`` and ``on_end(end: End)``. Each event holds the
run as it is at that moment; the agent's levels are read lazily through ``snapshot``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cogarch.bodies.base import Body, Pose
    from cogarch.levels.snapshot import AgentView, Detail
    from cogarch.run.runner import IterationRecord, RunResult
    from cogarch.worlds.base import World

__all__ = ["Cycle", "End", "Moment", "Start"]


@dataclass(frozen=True, slots=True)
class Moment:
    """The run at a cycle boundary: ``cycle`` cycles done, the chassis ``pose`` (x, y,
    heading), the ``sensor`` vector the agent was given last, the ``task`` on now."""

    cycle: int
    pose: Pose
    sensor: tuple[float, ...]
    task: str
    snapshot: Callable[[Detail], AgentView] | None
    """The controller's levels as plain data, read only when called (None: a baseline's)."""

    def __getattr__(self, name: str) -> Any:
        """A runner's attribute asked of an event: say what observers are given now."""
        raise AttributeError(
            f"{type(self).__name__} has no {name!r}: observers are given the events of "
            "cogarch.run.observer_events, not the runner (docs/plugins.md, Observers)"
        )


@dataclass(frozen=True, slots=True)
class Start(Moment):
    """The run begins (a resumed run: at its checkpoint's cycle, with its ``iterations``
    done already). ``world`` and ``body`` are there to be read, never changed; ``roles``
    names each of the agent's levels' role (empty for a controller without levels)."""

    world: World
    body: Body
    iterations: tuple[IterationRecord, ...]
    roles: Mapping[str, str]


@dataclass(frozen=True, slots=True)
class Cycle(Moment):
    """A cycle ended: ``motor`` moved the body to ``pose``, where it sensed ``sensor``."""

    motor: Sequence[float]


@dataclass(frozen=True, slots=True)
class End(Moment):
    """The run ended (finished, capped or stopped by a signal), after its last checkpoint."""

    result: RunResult
