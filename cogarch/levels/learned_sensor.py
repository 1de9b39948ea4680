"""A learned sensor level: sensor prototypes grown from the stream, each owning a motor map.

What it senses is the body's sensor vector (the planar position on the thesis bodies;
whatever the declared sensors read on a body that declares them: range rays, beacons, no
position needed) followed by the heading as ``heading_weight * (cos, sin)``; or, with
``place = "bearing"``, the bearing of the rising evaluation in the body's frame, as the
hand-made bearing level reads it (the recall and trace follow either). Per context of the
level above it keeps one PrototypeMap (thesis 3.3.4, model-spec section 6): the firing prototype
is the 1-NN of the ``activation`` component, over the whole map or over the active
prototype and its successors (``scope``); a new prototype is made at the input when the
expected and the factual evaluation differ by more than ``threshold`` (``factual`` names
the reading), or when the input is further than ``reach`` from the active prototype and no
other is available. Transitions between successive prototypes are the map's temporal
Hebbian edges; the ``generalisation`` component prunes, and a pruned prototype's motor map
is dropped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

from cogarch.core.errors import CheckpointError, ValidationError
from cogarch.core.fields import Fields, Stateful
from cogarch.core.rng import RandomStream
from cogarch.levels.base import Wiring
from cogarch.levels.bearing import bearing
from cogarch.levels.handover import NodeMeans, handover_credit
from cogarch.levels.learned_sensor_params import LearnedSensorParams, LearnedSensorReadings
from cogarch.levels.prototype_grid import ContextCells
from cogarch.levels.sensed import SensedWidth
from cogarch.levels.signal import Fragments, Signal
from cogarch.levels.slope import slope_wiring
from cogarch.levels.snapshot import Detail, LevelView, map_view, wanted
from cogarch.model.maps import PrototypeMap
from cogarch.rules.decisions import apply_prune
from cogarch.sensors.base import Space
from cogarch.worlds.base import World

__all__ = ["LearnedSensor", "LearnedSensorParams", "LearnedSensorReadings"]

ONE = "all"
"""The name of the one sensor map of ``maps = "one"`` (its motor maps are ``all.s<node>``)."""


class LearnedSensor:
    """Sensor prototypes learned per context; the firing one names its motor map (``owner``).

    A prototype carries ``value`` (the context's evaluation where it was made) and
    ``progress`` (the mean change of evaluation while it fired). Its motor map is
    ``f"{context}.s{node}"``; ids are never reused, so a name never passes to another.
    """

    role: ClassVar[str] = "sensor"
    needs: ClassVar[tuple[str, ...]] = ("context", "evaluation", "delta")
    gives: ClassVar[tuple[str, ...]] = ("owner",)  # and handover, when a handover pays

    @classmethod
    def wiring(cls, params: LearnedSensorParams | None) -> Wiring:
        """Its fields; progress up the slope needs the slope; one map reports its fragments."""
        r = (params or LearnedSensorParams()).with_defaults().readings
        slope = slope_wiring(r.progress) if r.handover == "progress" else ()
        bearing = ("gradient",) if r.place == "bearing" else ()
        return Wiring((*cls.needs, *slope, *bearing), cls.gives,
                      reports=("fragments",) if r.maps == "one" else ())

    def __init__(
        self,
        params: LearnedSensorParams | None = None,
        *,
        name: str = "sensor",
        world: World,
        owners: Sequence[str] = (),
        senses: Space | None = None,
    ) -> None:
        self.params = (params or LearnedSensorParams()).with_defaults()
        self.name = name
        self.readings = self.params.readings
        assert self.params.activation is not None
        self.activation = self.params.activation.build()
        # the built-in 1-NN on vectors is answered by the grid index (the same answer)
        self._indexed = (self.params.activation.id == "nearest"
                         and getattr(self.activation.params, "key", "") == "vector")
        evaluated = world.contexts()
        self.sized = SensedWidth.of(world, senses)
        self.sensor_dim = self.sized.width
        # prototypes lead with the position only where the body's own sense() is read
        self.space = ("body" if self.readings.place == "bearing" else
                      "world" if senses is None else "abstract")
        self.cells: dict[str, ContextCells] = {}
        self.one = self.readings.maps == "one"
        for ctx in [ONE] if self.one else list(owners) or list(evaluated):
            self._cells(ctx)
        self._context: str | None = None
        self._last_eval = 0.0  # the context's evaluation last cycle, in that context
        self.created = 0  # prototypes made, over all contexts
        self.surprises = 0  # of which for a gap of evaluation
        self._trace = 0.0  # the last feedback value, decaying
        self._recall: list[float] | None = None  # the sensor vector at the last feedback

    @property
    def dim(self) -> int:
        """Dimensions of what the level senses: the sensor vector, the heading's two, then the
        feedback trace and the recalled sensor vector where they are weighted."""
        r = self.readings
        placed = 2 if r.place == "bearing" else self.sensor_dim + 2
        return (placed + (1 if r.trace_weight else 0)
                + (self.sensor_dim if r.recall_weight else 0))

    def _key(self, ctx: str) -> str:
        """The map that serves context ``ctx``."""
        return ONE if self.one else ctx

    def _cells(self, ctx: str) -> ContextCells:
        cells = self.cells.get(ctx)
        if cells is None:
            assert self.params.generalisation is not None
            rule = self.params.generalisation.build()
            pmap = PrototypeMap(self.dim, name=f"{ctx}.sensor")
            cells = self.cells[ctx] = ContextCells(pmap, rule, self.readings.reach)
        return cells

    def owners(self) -> list[str]:
        """The motor maps of the prototypes there are now (none before the first cycle)."""
        return [f"{ctx}.s{node}" for ctx, c in self.cells.items() for node in c.map]

    def _remember(self, signal: Signal) -> None:
        """Keep the feedback trace and the sensor vector where the last feedback came."""
        fb = signal.feedback
        if fb.ended is not None:
            self._trace, self._recall = fb.value, list(signal.percept.sensor)
        else:
            self._trace *= self.readings.trace_decay
            if self._recall is None:  # before any feedback: where the agent started
                self._recall = list(signal.percept.sensor)

    def sensed(self, signal: Signal) -> list[float]:
        """What the level senses: the sensor vector, then ``heading_weight * (cos, sin)``,
        then ``trace_weight * trace`` and ``recall_weight * recalled`` where weighted."""
        x = self._sensed(signal)
        r = self.readings
        if r.trace_weight:
            x.append(r.trace_weight * self._trace)
        if r.recall_weight:
            x.extend(r.recall_weight * v for v in self._recall or signal.percept.sensor)
        return x

    def _sensed(self, signal: Signal) -> list[float]:
        """The sensor vector, then ``heading_weight * (cos, sin)``; or the bearing."""
        sensor = list(signal.percept.sensor)
        misfit = self.sized.misfit(len(sensor))
        if misfit is not None:
            raise ValidationError(f"levels.{self.name}: {misfit}")
        if self.readings.place == "bearing":
            w = self.readings.bearing_weight
            c, s = bearing(signal, f"levels.{self.name}: place = 'bearing'")
            return [w * c, w * s]
        heading = signal.percept.channel("heading")
        w = self.readings.heading_weight
        if heading is None:
            if w:
                raise ValidationError(
                    f"levels.{self.name}: heading_weight = {w} needs the body's heading, and "
                    "the percept has no heading channel (set heading_weight = 0)"
                )
            return [*sensor, 0.0, 0.0]
        return [*sensor, w * math.cos(heading[0]), w * math.sin(heading[0])]

    def step(self, signal: Signal, rng: RandomStream) -> Signal:
        """Fire a prototype (growing one when surprised or forced), learn the transition."""
        ctx = signal.context
        if ctx is None:
            raise ValidationError(f"levels.{self.name}: the level above gave no context")
        self._remember(signal)
        x = self.sensed(signal)
        fb = signal.feedback
        cut = fb.ended is not None and self.readings.feedback_edge != "learn"
        if (self.readings.factual == "feedback" and fb.ended is not None
                and self.readings.feedback_edge != "enter"
                and self._context is not None and self._key(self._context) in self.cells):
            self._feedback(self.cells[self._key(self._context)], x, fb.value, signal, cut=cut)
        key = self._key(ctx)
        cells = self._cells(key)
        same = ctx == self._context
        before = cells.firing if same else -1
        evaluation = signal.evaluation or 0.0
        now = self._fire(cells, x, evaluation, signal,
                         continuing=(same or self.one) and not cut)
        signal.owner = f"{key}.s{now}"
        if self.one:
            pmap = cells.map
            signal.fragments = Fragments(
                pmap.name, now, (pmap.added, pmap.cuts, len(pmap), pmap.linked),
                pmap.components)
        signal.handover = None
        if same and self.readings.handover == "progress" and before in cells.map:
            signal.handover = handover_credit(
                NodeMeans(cells.map.graph.nodes), before, now, signal, self.readings,
                self.name)
        self._context, self._last_eval = ctx, evaluation
        return signal

    def _fire(self, cells: ContextCells, x: list[float], evaluation: float, signal: Signal,
              *, continuing: bool) -> int:
        """The firing prototype of ``cells`` for input ``x``: fired, or grown and fired."""
        pmap, r = cells.map, self.readings
        cells.clock += 1
        active = cells.firing if continuing and cells.firing in pmap else -1
        if len(pmap) == 0:
            node = self._grow(cells, x, evaluation, signal, -1)
        elif active == -1:  # entering the context: the nearest of all, no transition learned
            node = self._nearest(cells, x)
            if math.dist(pmap.vector_list(node), x) > r.reach:
                node = self._grow(cells, x, evaluation, signal, -1)
        else:
            best = self._candidate(cells, active, x)
            node = self._held(pmap, active, best, x)
            if node == active:
                gap = r.factual == "context" and abs(
                    evaluation - pmap.graph.nodes[active]["value"]) > r.threshold
                forced = math.dist(pmap.vector_list(active), x) > r.reach
                if forced and not gap and best != active and (
                        math.dist(pmap.vector_list(best), x) <= r.reach):
                    node = best  # held by hysteresis beyond reach: the nearest takes over
                    self._transition(cells, active, node, signal)
                elif gap or forced:
                    self.surprises += int(gap)
                    node = self._grow(cells, x, evaluation, signal, active)
            else:
                self._transition(cells, active, node, signal)
        cells.firing = node
        cells.rule.touch(pmap, node, cells.clock)
        return node

    def _nearest(self, cells: ContextCells, x: list[float]) -> int:
        """The activation's choice over the whole map (by the grid index for the built-in)."""
        if self._indexed:
            return cells.grid.nearest(x)
        return int(self.activation.fire(cells.map, x))

    def _candidate(self, cells: ContextCells, active: int, x: list[float]) -> int:
        """The activation's choice (``scope = "all"``) or the nearest of the active prototype
        and its successors."""
        pmap = cells.map
        if self.readings.scope == "all":
            best = self._nearest(cells, x)
        else:
            best, best_d = active, math.inf
            for node in (active, *pmap.graph.succ[active]):
                d = math.dist(pmap.vector_list(node), x)
                if d < best_d:
                    best, best_d = node, d
        return best

    def _held(self, pmap: PrototypeMap, active: int, best: int, x: list[float]) -> int:
        """``best``, unless it is nearer than the active prototype by ``hysteresis`` or less."""
        if best == active or not self.readings.hysteresis:
            return best
        gap = math.dist(pmap.vector_list(active), x) - math.dist(pmap.vector_list(best), x)
        return best if gap > self.readings.hysteresis else active

    def _feedback(self, cells: ContextCells, x: list[float], value: float, signal: Signal, *,
                  cut: bool) -> None:
        """A phase ended: feedback the agent's own evaluation did not expect makes a prototype
        (connected from the firing one unless the transition across feedback is ``cut``)."""
        active = cells.firing
        if abs(value - self._last_eval) <= self.readings.threshold:
            return
        self.surprises += 1
        connect = active in cells.map and not cut
        cells.firing = self._grow(cells, x, value, signal, active if connect else -1)

    def _grow(self, cells: ContextCells, x: list[float], value: float, signal: Signal,
              active: int) -> int:
        """A new prototype at ``x`` holding ``value``, connected from ``active`` (if any)."""
        pmap = cells.map
        source = self._nearest(cells, x) if len(pmap) else -1
        node = cells.add(x, value=float(value))
        self.created += 1
        ctx = pmap.name.removesuffix(".sensor")
        if self.readings.motor_start == "copy" and source != -1:
            signal.copy_map(f"{ctx}.s{node}", f"{ctx}.s{source}")
        if active != -1:
            self._transition(cells, active, node, signal)
        return node

    def _transition(self, cells: ContextCells, active: int, node: int, signal: Signal) -> None:
        """Learn ``active -> node``; prune what local pressure left and drop its motor maps."""
        pmap = cells.map
        pmap.transition(active, node)
        cells.rule.touch(pmap, node, cells.clock)
        gone = apply_prune(pmap, node, cells.rule.prune(pmap, node, cells.clock),
                           rule=cells.rule)
        if gone:
            for n in gone:
                cells.grid.remove(n)
            ctx = pmap.name.removesuffix(".sensor")
            signal.drop_maps([f"{ctx}.s{n}" for n in gone])

    def prototypes(self) -> int:
        """Sensor prototypes over all contexts."""
        return sum(len(c.map) for c in self.cells.values())

    def snapshot(self, detail: Detail = "all") -> LevelView:
        """Each context's sensor map (position first: drawn on the arena; declared sensors:
        abstract), the firing one."""
        key = None if self._context is None else self._key(self._context)
        maps = tuple(
            map_view(c.map, self.space, c.firing if name == key else None,
                     wanted(detail, name == key))
            for name, c in self.cells.items()
        )
        active = f"{key}.sensor" if key is not None else None
        return LevelView(self.name, "learned-sensor", maps, active, self._context)

    def state(self) -> dict[str, Any]:
        """Each context's map, rule state, firing prototype and clock; the counters."""
        return {
            "cells": {
                ctx: {
                    "map": c.map.snapshot(),
                    "rule": c.rule.state() if isinstance(c.rule, Stateful) else None,
                    "firing": c.firing,
                    "clock": c.clock,
                }
                for ctx, c in self.cells.items()
            },
            "context": self._context,
            "last_eval": self._last_eval,
            "created": self.created,
            "surprises": self.surprises,
            "trace": self._trace,
            "recall": self._recall,
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state` (contexts it names that this level lacks are made)."""
        cells = f.sub("cells")
        for ctx in cells.data:
            sub = cells.sub(ctx)
            c = self._cells(ctx)
            c.map.restore(sub.sub("map"))
            c.reindex()
            firing = sub.integer("firing", -1)
            if firing != -1 and firing not in c.map:
                raise CheckpointError(f"checkpoint {sub.where}.firing: no sensor prototype "
                                      f"{firing}")
            if isinstance(c.rule, Stateful):
                c.rule.restore(sub.sub("rule"))
            c.firing, c.clock = firing, sub.integer("clock", 0)
        context = f.optional_text("context")
        if context is not None and self._key(context) not in self.cells:
            raise CheckpointError(f"checkpoint {f.where}.context: no context {context!r}")
        self._context, self._last_eval = context, f.number("last_eval")
        self.created, self.surprises = f.integer("created", 0), f.integer("surprises", 0)
        self._trace = f.number("trace") if "trace" in f.data else 0.0  # older checkpoints
        recall = f.data.get("recall")
        self._recall = None if recall is None else f.numbers("recall", self.sensor_dim)
