"""What flows through the stack in one cycle: the percept at the top, a signal level to level."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["HIDDEN", "Feedback", "Fragments", "Percept", "Signal"]

HIDDEN = "hidden"
"""The task name the agent is told when the world hides its tasks (``task_visible = false``)."""


@dataclass(frozen=True)
class Feedback:
    """What the world tells the agent each cycle: the current task and any discrete evaluation."""

    task: str
    value: float = 0.0
    ended: str | None = None  # the task that just ended and earned ``value``
    # (both HIDDEN when the world hides its tasks: the agent learns only that a phase ended)


@dataclass(frozen=True)
class Percept:
    """Everything the body lets the agent sense this cycle, each channel checked finite.

    ``sensor`` is what ``body.sense()`` returned; ``channels`` holds it under
    ``"sensor"`` beside what else the body reports: ``"heading"`` (one value, radians)
    and, for bodies that report it, ``"actuated"`` (what the actuators did last cycle).
    A body with declared sensors (docs/sensors.md) adds each sensor's readings as
    ``"sensors.<name>"`` and the position sensor's, if it has one, as ``"position"``.
    """

    sensor: tuple[float, ...]
    channels: Mapping[str, tuple[float, ...]]
    pose: Sequence[float] | None = (0.0, 0.0, 0.0)
    """The body's pose ``(x, y, heading)`` when sensed (for observers, not the agent); None
    for a body whose sensors do not give its position away."""

    def channel(self, name: str) -> tuple[float, ...] | None:
        """The channel ``name``, or None when the body does not report it."""
        return self.channels.get(name)

    @property
    def position(self) -> tuple[float, ...]:
        """What a level that needs the position compares with the world's points: the
        position sensor's readings, or the sensor vector of a body that declares no sensors."""
        return self.channels.get("position", self.sensor)


@dataclass(frozen=True)
class Fragments:
    """What a level with one map reports to the levels above, on the way up: its fragments.

    ``map`` names the map, ``firing`` its firing prototype; ``signature`` changes
    whenever a node or an edge came or went (only then can the fragments have changed);
    ``parts()`` computes the map's weakly connected components.
    """

    map: str
    firing: int
    signature: tuple[int, int, int, int]
    parts: Callable[[], list[set[int]]]


@dataclass(slots=True)
class Signal:
    """What a level hands to the level below it (the top level gets one with the percept).

    Fields the thesis's levels read and write, each ``None`` until a level above sets it:

    - ``context``: the active context's name;
    - ``evaluation`` and ``delta``: the evaluation of the sensor vector in that context
      and its change since the last cycle (0 when the context changed);
    - ``gradient``: a function giving where the evaluation rises, at the sensor vector;
    - ``slope``: a function giving the length of that gradient (computed once a cycle, by
      the level that evaluates, for every level that measures progress up the slope);
    - ``owner``: the name of the map below that must run (a sensor prototype's motor map);
    - ``handover``: what a map that stops running has earned by handing over, in
      evaluation, the unit of ``delta``;
    - ``motor``: the motor command for the body (set by the bottom level).

    Set now and then, for the level below: ``copies`` (``{new owner: owner}``: a new map
    starts as a copy of another's) and ``dropped`` (owners that will never be named
    again). Set for the levels above, heard on the way up (``ascend``): ``fragments``.
    ``extra`` carries what plugin levels pass to each other.
    """

    percept: Percept
    feedback: Feedback
    context: str | None = None
    evaluation: float | None = None
    delta: float | None = None
    gradient: Callable[[], Sequence[float]] | None = None
    owner: str | None = None
    slope: Callable[[], float] | None = None
    handover: float | None = None
    motor: Sequence[float] | None = None
    copies: dict[str, str] | None = None
    dropped: list[str] | None = None
    fragments: Fragments | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def copy_map(self, new: str, source: str) -> None:
        """Ask the level below to start the map ``new`` as a copy of ``source``'s."""
        if self.copies is None:
            self.copies = {}
        self.copies[new] = source

    def drop_maps(self, owners: Sequence[str]) -> None:
        """Tell the level below that ``owners`` will never be named again."""
        if self.dropped is None:
            self.dropped = []
        self.dropped.extend(owners)
