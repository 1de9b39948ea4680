"""A learned sensor level: sensor prototypes grown from the stream, each owning a motor map.

What it senses is the body's sensor vector (the planar position on the thesis bodies;
whatever the declared sensors read on a body that declares them: range rays, beacons, no
position needed) followed by the heading as ``heading_weight * (cos, sin)``. Per context of the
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

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

from cogarch.checkpoint.fields import Fields, Stateful
from cogarch.errors import CheckpointError, ValidationError
from cogarch.levels.base import Wiring
from cogarch.levels.components import Choice, choose
from cogarch.levels.handover import PROGRESS_DOC, SLOPE_MIN_DOC, NodeMeans, handover_credit
from cogarch.levels.sensed import SensedWidth
from cogarch.levels.signal import Fragments, Signal
from cogarch.levels.slope import reading_param, slope_min_param, slope_wiring
from cogarch.levels.snapshot import Detail, LevelView, map_view, wanted
from cogarch.maps import PrototypeMap
from cogarch.params import LENGTH_LIMIT, Params, param
from cogarch.rng import RandomStream
from cogarch.rules.base import Generalisation
from cogarch.rules.decisions import apply_prune
from cogarch.sensors.base import Space
from cogarch.worlds.base import World

__all__ = ["LearnedSensor", "LearnedSensorParams",
           "LearnedSensorReadings"]

ONE = "all"
"""The name of the one sensor map of ``maps = "one"`` (its motor maps are ``all.s<node>``)."""


@dataclass(frozen=True)
class LearnedSensorReadings(Params):
    """Readings of the learned sensor level (docs/model.md, "The learned sensor level")."""

    prefix = "sensor"

    heading_weight: float = param(
        1.0, lo=0.0, hi=100.0,
        doc="weight of the heading's (cos, sin) beside the sensor vector (0: position only; "
        "sanity limit: heading would swamp any position by then)",
    )
    scope: str = param(
        "all",
        choices=("all", "successors"),
        doc="1-NN over every prototype, or over the active prototype and its successors",
    )
    reach: float = param(
        2.0, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="an input further than this from the active prototype, with no other prototype "
        "available, forces a new one (sensor-space distance)",
    )
    factual: str = param(
        "feedback",
        choices=("feedback", "context"),
        doc="the factual evaluation: the world's feedback when a phase ends, against the "
        "context's evaluation a cycle before; or the context's evaluation every cycle, "
        "against the firing prototype's own",
    )
    threshold: float = param(
        0.5, lo=0.0, hi=1e6,
        doc="a new prototype when expected and factual evaluation differ by more than this",
    )
    motor_start: str = param(
        "empty",
        choices=("empty", "copy"),
        doc="a new prototype's motor map starts empty, or as a copy of its nearest "
        "neighbour's",
    )
    hysteresis: float = param(
        0.6, lo=0.0, hi=LENGTH_LIMIT,
        doc="another prototype fires only when nearer than the firing one by this (without "
        "it two prototypes at one place, each turning the robot into the other, dither)",
    )
    handover: str = param(
        "progress",
        choices=("none", "progress"),
        doc="what a motor map earns when another prototype takes over: nothing (thesis), "
        "or horizon x the change in the prototypes' mean progress",
    )
    horizon: float = param(10.0, lo=0.0, hi=1e4,
                           doc="progress mode: cycles of progress a handover is worth")
    progress_rate: float = param(0.01, lo=0.0, lo_open=True, hi=1.0,
                                 doc="progress mode: weight of each cycle in a prototype's mean")
    progress: str = reading_param(PROGRESS_DOC)
    slope_min: float = slope_min_param(SLOPE_MIN_DOC)
    maps: str = param(
        "per-context",
        choices=("per-context", "one"),
        doc="one sensor map per context of the level above, or one map for all, whose "
        "fragments a learned context level above reads as its contexts",
    )
    feedback_edge: str = param(
        "learn",
        choices=("learn", "cut", "enter"),
        doc="across a phase's feedback the transition is learned; or cut: the prototype "
        "after it (a surprise's, or the nearest) has no edge from the one before; or enter: "
        "no edge, and no surprise prototype: the nearest fires as on entering a map",
    )
    trace_weight: float = param(
        0.0, lo=0.0, hi=100.0,
        doc="weight of a decaying trace of the last feedback value, sensed after the heading "
        "(0: not sensed)",
    )
    trace_decay: float = param(0.999, lo=0.0, hi=1.0,
                               doc="factor of the feedback trace each cycle")
    recall_weight: float = param(
        0.0, lo=0.0, hi=100.0,
        doc="weight of the sensor vector where the last feedback came, sensed last (0: not "
        "sensed)",
    )


_GENERALISATION = {"kind": "thesis", "drop_fragments": False}
"""The generalisation of a level without a table: orphans go, fragments stay (they are
what a context level above may split off)."""


@dataclass(frozen=True)
class LearnedSensorParams:
    """The readings, the ``activation`` and the ``generalisation`` component tables."""

    readings: LearnedSensorReadings = field(default_factory=LearnedSensorReadings)
    activation: Choice | None = None
    generalisation: Choice | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "sensor"
                     ) -> LearnedSensorParams:
        """Build from the level's table (without ``kind``)."""
        data = dict(data or {})
        activation = choose("activation", data.pop("activation", None), f"{path}.activation",
                            "nearest")
        generalisation = choose("generalisation", data.pop("generalisation", _GENERALISATION),
                                f"{path}.generalisation", "thesis")
        return cls(LearnedSensorReadings.from_mapping(data, path), activation, generalisation)

    def to_dict(self) -> dict[str, Any]:
        """The table this is read from."""
        built = self.with_defaults()
        assert built.activation is not None and built.generalisation is not None
        return {**self.readings.to_dict(), "activation": built.activation.to_dict(),
                "generalisation": built.generalisation.to_dict()}

    def with_defaults(self) -> LearnedSensorParams:
        """The same, with the default components where none was chosen."""
        return LearnedSensorParams(
            self.readings,
            self.activation or choose("activation", None, "sensor.activation", "nearest"),
            self.generalisation or choose("generalisation", _GENERALISATION,
                                          "sensor.generalisation", "thesis"),
        )


_BRUTE = 32
"""Up to this many prototypes the index compares them all; beyond, it searches its grid."""

_MARGIN = 0.5
"""Cells beyond the nearest distance within which a search keeps every prototype."""


class _Grid:
    """A uniform grid over the position part of the prototypes: exact 1-NN in near-flat time.

    Its cells are the level's ``reach`` wide: about the spacing of the prototypes.
    Prototypes never move in this level, so the grid changes only when one is added or
    removed. A prototype beyond the ring of cells ``r`` around the input's cell is at least
    ``r * cell`` away, so a search stops at the first ring that bounds what it must see.
    """

    def __init__(self, cell: float) -> None:
        self.cell = cell
        self.cells: dict[tuple[int, int], dict[int, tuple[float, ...]]] = {}
        self.points: dict[int, tuple[float, ...]] = {}  # every node's vector
        self.keys: dict[int, tuple[int, int]] = {}  # each node's cell
        self.extent = 0  # the largest |cell index| in use: no ring beyond it holds anything
        self._ref: tuple[tuple[float, ...], float, list[tuple[int, tuple[float, ...]]]] | None = (
            None)  # the last search: its input, its radius and the prototypes within it

    def _key(self, x: Sequence[float]) -> tuple[int, int]:
        return math.floor(x[0] / self.cell), math.floor(x[1] / self.cell)

    def add(self, node: int, x: Sequence[float]) -> None:
        key = self._key(x)
        self.cells.setdefault(key, {})[node] = self.points[node] = tuple(x)
        self.keys[node] = key
        self._ref = None
        self.extent = max(self.extent, abs(key[0]), abs(key[1]))

    def remove(self, node: int) -> None:
        key = self.keys.pop(node)
        del self.points[node]
        self._ref = None
        cell = self.cells[key]
        del cell[node]
        if not cell:
            del self.cells[key]

    def nearest(self, x: Sequence[float]) -> int:
        """The node nearest to ``x`` over every dimension (the grid must hold one).

        The last search kept every prototype within ``rho`` of its input ``q``. While the
        nearest of those to ``x`` is within ``rho - |x - q|``, no other prototype can be
        nearer (triangle inequality); the input moves a little each cycle, so most cycles
        compare a handful of prototypes.
        """
        ref = self._ref
        if ref is not None:
            q, rho, near = ref
            slack = rho - math.dist(q, x)
            if slack > 0.0:
                best, best_d = -1, math.inf
                for node, v in near:
                    d = math.dist(v, x)
                    if d < best_d:
                        best, best_d = node, d
                if best_d <= slack:
                    return best
        best, near, rho = self._search(x)
        self._ref = (tuple(x), rho, near)
        return best

    def _search(self, x: Sequence[float]) -> tuple[int, list[tuple[int, tuple[float, ...]]], float]:
        """The nearest node, every node within ``rho`` of ``x``, and ``rho``: the nearest
        distance plus ``_MARGIN`` cells."""
        brute = len(self.points) <= _BRUTE
        ix, iy = self._key(x)
        last = self.extent + max(abs(ix), abs(iy))
        cells, cell = self.cells, self.cell
        seen: list[tuple[int, tuple[float, ...], float]] = []
        best, best_d = -1, math.inf
        for r in range(last + 1):
            rows = [self.points.items()] if brute else [
                cells[ix + dx, iy + dy].items() for dx, dy in _ring(r)
                if (ix + dx, iy + dy) in cells]
            for row in rows:
                for node, v in row:
                    d = math.dist(v, x)
                    seen.append((node, v, d))
                    if d < best_d:
                        best, best_d = node, d
            # every node beyond this ring is at least r * cell away
            if brute or best_d + _MARGIN * cell <= r * cell:
                break
        rho = best_d + _MARGIN * cell
        return best, [(node, v) for node, v, d in seen if d <= rho], rho


@functools.cache
def _ring(r: int) -> tuple[tuple[int, int], ...]:
    """The offsets of the cells at Chebyshev distance ``r`` from a cell."""
    if r == 0:
        return ((0, 0),)
    out = [(dx, dy) for dx in range(-r, r + 1) for dy in (-r, r)]
    out += [(dx, dy) for dx in (-r, r) for dy in range(-r + 1, r)]
    return tuple(out)


class _Cells:
    """One context's sensor map and its grid, generalisation rule, firing prototype, clock."""

    def __init__(self, pmap: PrototypeMap, rule: Generalisation, cell: float) -> None:
        self.map = pmap
        self.rule = rule
        self.grid = _Grid(cell)
        self.firing = -1
        self.clock = 0

    def add(self, x: list[float], **attrs: Any) -> int:
        node = self.map.add_node(x, **attrs)
        self.grid.add(node, x)
        return node

    def reindex(self) -> None:
        """Rebuild the grid from the map (after a restore)."""
        self.grid = _Grid(self.grid.cell)
        ids, vectors = self.map.vectors()
        for node, v in zip(ids, vectors.tolist(), strict=True):
            self.grid.add(node, v)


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
        return Wiring((*cls.needs, *slope), cls.gives,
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
        self.space = "world" if senses is None else "abstract"
        self.cells: dict[str, _Cells] = {}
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
        return (self.sensor_dim + 2 + (1 if r.trace_weight else 0)
                + (self.sensor_dim if r.recall_weight else 0))

    def _key(self, ctx: str) -> str:
        """The map that serves context ``ctx``."""
        return ONE if self.one else ctx

    def _cells(self, ctx: str) -> _Cells:
        cells = self.cells.get(ctx)
        if cells is None:
            assert self.params.generalisation is not None
            rule = self.params.generalisation.build()
            pmap = PrototypeMap(self.dim, name=f"{ctx}.sensor")
            cells = self.cells[ctx] = _Cells(pmap, rule, self.readings.reach)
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
        """The sensor vector, then ``heading_weight * (cos, sin)``."""
        sensor = list(signal.percept.sensor)
        misfit = self.sized.misfit(len(sensor))
        if misfit is not None:
            raise ValidationError(f"levels.{self.name}: {misfit}")
        w = self.readings.heading_weight
        heading = signal.percept.channel("heading")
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

    def _fire(self, cells: _Cells, x: list[float], evaluation: float, signal: Signal,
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

    def _nearest(self, cells: _Cells, x: list[float]) -> int:
        """The activation's choice over the whole map (by the grid index for the built-in)."""
        if self._indexed:
            return cells.grid.nearest(x)
        return int(self.activation.fire(cells.map, x))

    def _candidate(self, cells: _Cells, active: int, x: list[float]) -> int:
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

    def _feedback(self, cells: _Cells, x: list[float], value: float, signal: Signal, *,
                  cut: bool) -> None:
        """A phase ended: feedback the agent's own evaluation did not expect makes a prototype
        (connected from the firing one unless the transition across feedback is ``cut``)."""
        active = cells.firing
        if abs(value - self._last_eval) <= self.readings.threshold:
            return
        self.surprises += 1
        connect = active in cells.map and not cut
        cells.firing = self._grow(cells, x, value, signal, active if connect else -1)

    def _grow(self, cells: _Cells, x: list[float], value: float, signal: Signal,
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

    def _transition(self, cells: _Cells, active: int, node: int, signal: Signal) -> None:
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
