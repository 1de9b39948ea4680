"""A context level over what the robot sees: the looks are valued, learned from feedback.

The thesis extrapolates a context's evaluation from evaluated points (XI) and means the
agent to learn them by associating unexpected feedback with concurrent perceptions.
Here the points are the things a locating sensor sees (the beacons: each thing's look,
distance and direction, docs/sensors.md), placed around the robot, and each context
learns the *value of each look*: when a phase ends with feedback, the look of the
nearest thing seen is what the feedback came with. The evaluation is XI over the things
seen, ``sum value(look) / (1 + distance)``, and its gradient is where it rises as the
robot moves, in the compass frame: no position anywhere, and the same evaluation in a
world moved anywhere.

A context is recalled by the look where the last feedback came (``start`` before any):
"after a blue thing rewarded me" and "after home" are different situations. The contexts
are one per look the sensors see, named when the stack is built (``after-<look>``); each
is first used when feedback first comes at its look. While a context knows no look of
positive value it searches (beyond the thesis): a look it has not learned is worth
``curiosity``, less ``novelty`` for each cycle the robot spends within ``near`` of a thing
of that look, so that looks it has sat by without feedback lose their pull and the others
draw it on; once every unlearned look has lost it, the search starts again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

from cogarch.core.errors import CheckpointError, ConfigError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.params import LENGTH_LIMIT, Params, param
from cogarch.core.rng import RandomStream
from cogarch.levels.components import Choice, choose
from cogarch.levels.finite_evaluation import finite_evaluation, finite_gradient
from cogarch.levels.route import Route
from cogarch.levels.signal import Percept, Signal
from cogarch.levels.slope import rises
from cogarch.levels.snapshot import Detail, LevelView
from cogarch.model.evaluation import Evaluate, gradient_of
from cogarch.sensors.seen import Locating, Seen
from cogarch.worlds.arena import MAX_VALUE
from cogarch.worlds.base import World

__all__ = ["SeenContexts", "SeenContextsParams", "SeenReadings"]

START = "start"
"""The context before any feedback."""

_ORIGIN = (0.0, 0.0)  # the robot, among the offsets of the things it sees


@dataclass(frozen=True)
class SeenReadings(Params):
    """How a context values the looks it has not learned, and when feedback is unexpected."""

    prefix = "context"

    curiosity: float = param(
        0.5, lo=0.0, hi=MAX_VALUE,
        doc="value of a look the context has not learned, while it knows no look of positive "
        "value (0: nothing draws the robot before the first feedback, the thesis)",
    )
    novelty: float = param(
        0.01, lo=0.0, hi=1.0,
        doc="fall of an unlearned look's value per cycle spent near a thing of that look "
        "(sanity limit: 1, a target's value, per cycle)",
    )
    near: float = param(
        1.0, lo=0.0, hi=LENGTH_LIMIT,
        doc="how near a thing (world units) the robot spends the cycles that lower its "
        "look's value",
    )
    learn_tolerance: float = param(
        0.5, lo=0.0, hi=MAX_VALUE,
        doc="feedback within this of the value a context has learned for the look is expected, "
        "and changes nothing; further, the look takes the feedback's value",
    )
    steady: float = param(
        0.0, lo=0.0, hi=LENGTH_LIMIT,
        doc="the change of evaluation counts only the things seen last cycle within this of "
        "where a thing of their look is seen now, each paired once (world units; 0: every "
        "thing of both cycles): a thing that comes or goes as bins merge and part did not "
        "move",
    )
    harm: str = param(
        "anywhere", choices=("anywhere", "in-view"),
        doc="where a thing of negative value counts: 'anywhere' (XI's sum over all), or "
        "'in-view', only where the route leaves it where it is seen (its straight line open): "
        "behind a wall it cannot be run into, and its way would cancel the good things' "
        "through the same gap",
    )


@dataclass(frozen=True)
class SeenContextsParams:
    """The readings, the ``evaluation`` component (``[levels.<name>.evaluation]``) and the
    ``route`` component (``[levels.<name>.route]``)."""

    readings: SeenReadings = field(default_factory=SeenReadings)
    evaluation: Choice | None = None
    route: Choice | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "context"
                     ) -> SeenContextsParams:
        """Build from the level's table (without ``kind``)."""
        data = dict(data or {})
        evaluation = choose("evaluation", data.pop("evaluation", None), f"{path}.evaluation",
                            "extrapolated")
        route = choose("route", data.pop("route", None), f"{path}.route", "straight")
        return cls(SeenReadings.from_mapping(data, path), evaluation, route)

    def chosen(self) -> Choice:
        """The evaluation component: the one chosen, else the default, ``extrapolated``."""
        return self.evaluation or choose("evaluation", None, "context.evaluation",
                                         "extrapolated")

    def chosen_route(self) -> Choice:
        """The route component: the one chosen, else the default, ``straight``."""
        return self.route or choose("route", None, "context.route", "straight")

    def to_dict(self) -> dict[str, Any]:
        """The table this is read from."""
        return {**self.readings.to_dict(), "evaluation": self.chosen().to_dict(),
                "route": self.chosen_route().to_dict()}


class _Context:
    """The looks a context has learned the value of, and the pull left in the others."""

    def __init__(self, looks: Sequence[str], curiosity: float) -> None:
        self.learned: dict[str, float] = {}
        self.pull = dict.fromkeys(looks, curiosity)

    @property
    def searching(self) -> bool:
        return not any(v > 0.0 for v in self.learned.values())

    def value(self, look: str) -> float:
        if look in self.learned:
            return self.learned[look]
        return self.pull[look] if self.searching else 0.0


class SeenContexts:
    """Contexts recalled by the look of the last feedback, each valuing the looks it sees.

    Gives the active ``context``, its ``evaluation`` of what the sensors see, the change
    ``delta`` since the last cycle (0 when the context changed) and a ``gradient``
    function in the compass frame, as the hand-made contexts do: the thesis's bearing
    sensor level and motor level run below it unchanged.
    """

    role: ClassVar[str] = "context"
    needs: ClassVar[tuple[str, ...]] = ()
    gives: ClassVar[tuple[str, ...]] = ("context", "evaluation", "delta", "gradient", "slope")
    select_with: ClassVar[tuple[str, ...]] = (
        "--set", "world.home_look=home", "--set", 'body.sensors=[{kind = "beacons", '
        'max_range = 30.0}]', "--set", "world.task_visible=false",
    )

    def __init__(
        self,
        params: SeenContextsParams | None = None,
        *,
        name: str = "context",
        world: World,
        owners: Sequence[str] = (),
        sensors: Sequence[tuple[str, Any]] = (),
    ) -> None:
        self.params = params or SeenContextsParams()
        self.readings = self.params.readings
        self.name = name
        choice = self.params.chosen()
        self.evaluation_kind = choice.id
        self._where = f"levels.{name}.evaluation"
        self._evaluate: Evaluate = choice.build()
        self._gradient = gradient_of(self._evaluate)
        self._eyes = [(f"sensors.{n}", s) for n, s in sensors if isinstance(s, Locating)]
        if not self._eyes:
            raise ConfigError(
                f"levels.{name}: kind 'seen-contexts' evaluates the things a sensor sees, and "
                "body.sensors declares no sensor that places them (add { kind = \"beacons\" })"
            )
        route = self.params.chosen_route()
        self.route: Route = route.build()
        self.route.fit([(f"sensors.{n}", s) for n, s in sensors], f"levels.{name}.route")
        looks = list(dict.fromkeys(look for _, s in self._eyes for look in s.looks))
        self.looks = looks
        self.contexts = {ctx: _Context(looks, self.readings.curiosity)
                         for ctx in (START, *(f"after-{look}" for look in looks))}
        self._active = START
        self._last: list[Seen] | None = None  # what was seen last cycle

    def owners(self) -> list[str]:
        """The contexts, by name: what a level below keeps apart."""
        return list(self.contexts)

    def step(self, signal: Signal, rng: RandomStream) -> Signal:
        """Learn from a phase that ended, recall the context, evaluate what is seen."""
        heading = self._heading(signal.percept)
        seen = self.seen(signal.percept, heading)
        fb = signal.feedback
        same = True
        if fb.ended is not None and seen:
            look = min(seen, key=lambda s: math.hypot(s.dx, s.dy)).look
            self._learn(self.contexts[self._active], look, fb.value)
            self._active, same = f"after-{look}", False
        context = self.contexts[self._active]
        if context.searching:
            self._tire(context, seen)
        ways = self.route.way(seen, signal.percept, heading)
        if self.params.readings.harm == "in-view":
            ways = [w for w, s in zip(ways, seen, strict=True)
                    if w == s or context.value(w.look) >= 0.0]
        points = [(s.dx, s.dy) for s in ways]
        values = [context.value(s.look) for s in ways]
        where, kind = self._where, self.evaluation_kind
        evaluation = finite_evaluation(self._evaluate(_ORIGIN, points, values), where, kind,
                                       _ORIGIN)
        signal.context = self._active
        signal.evaluation = evaluation
        if not same or self._last is None:
            signal.delta = 0.0
        elif self.readings.steady > 0.0:
            signal.delta = self._steady_change(ways, self._last, context)
        else:
            signal.delta = evaluation - self._before(self._last, context)
        gradient = self._gradient
        rises(signal, lambda: finite_gradient(gradient(_ORIGIN, points, values), where, kind,
                                              _ORIGIN))
        self._last = ways
        return signal

    def _before(self, last: Sequence[Seen], context: _Context) -> float:
        """What was seen last cycle, evaluated with the values of now: the change of
        evaluation is the robot's doing, not the values' (they change as a context tires)."""
        return float(self._evaluate(_ORIGIN, [(s.dx, s.dy) for s in last],
                                    [context.value(s.look) for s in last]))

    def _steady_change(self, now: Sequence[Seen], last: Sequence[Seen],
                       context: _Context) -> float:
        """The change of evaluation over the things seen in both cycles: each thing of now
        paired with the nearest unpaired thing of its look seen last cycle within
        ``steady``."""
        free = list(last)
        here: list[Seen] = []
        there: list[Seen] = []
        for thing in now:
            best, nearest = -1, self.readings.steady
            for k, was in enumerate(free):
                if was.look == thing.look and (
                        d := math.hypot(was.dx - thing.dx, was.dy - thing.dy)) < nearest:
                    best, nearest = k, d
            if best >= 0:
                here.append(thing)
                there.append(free.pop(best))
        return self._before(here, context) - self._before(there, context)

    def _heading(self, percept: Percept) -> float:
        heading = percept.channel("heading")
        if not heading:
            raise ValidationError(
                f"levels.{self.name}: kind 'seen-contexts' turns what the sensors see into the "
                "compass frame by the body's heading, and the percept has no heading channel"
            )
        return float(heading[0])

    def seen(self, percept: Percept, heading: float | None = None) -> list[Seen]:
        """The things every locating sensor sees now, placed around the robot."""
        h = self._heading(percept) if heading is None else heading
        out: list[Seen] = []
        for channel, sensor in self._eyes:
            readings = percept.channel(channel)
            if readings is not None:
                out.extend(sensor.locate(readings, h))
        return out

    def _learn(self, context: _Context, look: str, value: float) -> None:
        """Feedback came with ``look``: learned unless the context expected it."""
        known = context.learned.get(look)
        if known is None or abs(value - known) > self.readings.learn_tolerance:
            context.learned[look] = float(value)

    def _tire(self, context: _Context, seen: Sequence[Seen]) -> None:
        """Each unlearned look with a thing within ``near`` loses ``novelty`` of its pull
        (never below 0)."""
        r = self.readings
        near = {s.look for s in seen
                if s.look not in context.learned and math.hypot(s.dx, s.dy) <= r.near}
        for look in near:
            context.pull[look] = max(0.0, context.pull[look] - r.novelty)
        unlearned = [look for look in context.pull if look not in context.learned]
        if near and all(context.pull[look] == 0.0 for look in unlearned):
            for look in unlearned:  # tired of everything: the search starts again
                context.pull[look] = r.curiosity

    def snapshot(self, detail: Detail = "all") -> LevelView:
        """The active context and what each context learned (no map: its points are the
        things seen)."""
        learned = tuple((name, look, value) for name, c in self.contexts.items()
                        for look, value in c.learned.items())
        return LevelView(self.name, "seen-contexts", (), None, self._active, learned=learned)

    def state(self) -> dict[str, Any]:
        """Each context's learned values and pulls, the active context, what it saw last."""
        return {
            "contexts": {name: {"learned": dict(c.learned), "pull": dict(c.pull)}
                         for name, c in self.contexts.items()},
            "active": self._active,
            "last": None if self._last is None else [list(s) for s in self._last],
            "route": self.route.state(),
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`; the checkpoint must hold the same contexts."""
        contexts = f.sub("contexts")
        if set(contexts.data) != set(self.contexts):
            raise CheckpointError(
                f"checkpoint {f.where}.contexts: contexts {sorted(contexts.data)} are not this "
                f"agent's {sorted(self.contexts)}"
            )
        for name, context in self.contexts.items():
            sub = contexts.sub(name)
            learned, pull = sub.sub("learned"), sub.sub("pull")
            for table in (learned, pull):
                stray = set(table.data) - set(self.looks)
                if stray:
                    raise CheckpointError(f"checkpoint {table.where}: no look {sorted(stray)[0]!r}")
            context.learned = {look: learned.number(look) for look in learned.data}
            context.pull = {look: pull.number(look) if look in pull.data else 0.0
                            for look in self.looks}
        active = f.text("active")
        if active not in self.contexts:
            raise CheckpointError(f"checkpoint {f.where}.active: no context {active!r}")
        self._active = active
        self._last = None if f.data.get("last") is None else self._seen_rows(f)
        if f.data.get("route") is not None:
            self.route.restore(f.sub("route"))

    def _seen_rows(self, f: Fields) -> list[Seen]:
        """The things seen last cycle, of a checkpoint: ``[look, dx, dy]`` rows."""
        rows = f.data["last"]
        if not isinstance(rows, list):
            raise CheckpointError(f"checkpoint {f.where}.last: expected a list of things seen")
        out = []
        for i, row in enumerate(rows):
            where = f"checkpoint {f.where}.last[{i}]"
            if not (isinstance(row, list) and len(row) == 3 and row[0] in self.looks):
                raise CheckpointError(f"{where}: expected [look, dx, dy] with a look of "
                                      f"{self.looks} (got {row!r})")
            dx, dy = Fields({"d": row[1:]}, where).numbers("d", 2)
            out.append(Seen(row[0], dx, dy))
        return out
