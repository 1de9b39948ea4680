"""The thesis's sensor level: hand-made sensor prototypes per context, each owning a motor map.

In each context of the level above, one sensor prototype per evaluated point
(``points``), one for the whole context (``context``, the thesis's static mode), or one
per bearing sector of the rising evaluation in the body's frame (``bearing``). The
firing prototype, picked by the ``activation`` component with hysteresis, names the
motor map that runs (``owner``).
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
from cogarch.levels.base import Wiring
from cogarch.levels.bearing import bearing
from cogarch.levels.components import Choice, choose
from cogarch.levels.handover import (
    handover_credit,
    horizon_param,
    progress_param,
    progress_rate_param,
    progress_slope_min_param,
)
from cogarch.levels.signal import Signal
from cogarch.levels.slope import slope_wiring
from cogarch.levels.snapshot import Detail, LevelView, map_view, wanted
from cogarch.model.maps import PrototypeMap
from cogarch.worlds.base import World

__all__ = ["HandMadeSensor", "HandMadeSensorParams", "SensorReadings"]


@dataclass(frozen=True)
class SensorReadings(Params):
    """Readings of the hand-made sensor level."""

    prefix = "sensor"

    prototypes: str = param(
        "bearing",
        choices=("context", "points", "bearing"),
        doc="one motor map per context, one per evaluated point (nearest fires), or one per "
        "bearing sector of the rising evaluation in the body's frame",
    )
    sectors: int = param(
        8, lo=1, hi=360,
        doc="bearing mode: sensor prototypes evenly spaced in bearing, each owning a motor map "
        "built up front (sanity limit: one per degree; a map must see a sector often to learn)",
    )
    hysteresis: float = param(
        0.2, lo=0.0, hi=LENGTH_LIMIT,
        doc="a new sensor prototype fires only when nearer than the firing one by this "
        "(bearing mode: < 2, the widest gap between unit bearings)",
    )
    dwell: int = param(
        0, lo=0, hi=1000,
        doc="cycles a newly firing prototype fires at least before another may take over "
        "(0: hysteresis alone decides, as before)",
    )
    handover: str = param(
        "none",
        choices=("none", "progress"),
        doc="what a motor map earns when another sensor prototype takes over: nothing "
        "(thesis), or horizon x the change in the prototypes' mean progress",
    )
    horizon: float = horizon_param()
    progress_rate: float = progress_rate_param()
    progress: str = progress_param()
    slope_min: float = progress_slope_min_param()

    def conflict(self) -> tuple[str, str] | None:
        """In bearing mode a hysteresis of 2 or more would never let the first sector go."""
        if self.prototypes == "bearing" and self.hysteresis >= 2.0:
            return "hysteresis", (
                f"must be < 2 with prototypes = 'bearing': bearings are unit vectors, never "
                f"further apart than 2 (got {self.hysteresis})"
            )
        return None


@dataclass(frozen=True)
class HandMadeSensorParams:
    """The level's readings and its activation component (``[levels.<name>.activation]``)."""

    readings: SensorReadings = field(default_factory=SensorReadings)
    activation: Choice | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "sensor"
                     ) -> HandMadeSensorParams:
        """Build from the level's table (without ``kind``)."""
        data = dict(data or {})
        activation = choose("activation", data.pop("activation", None), f"{path}.activation",
                            "nearest")
        return cls(SensorReadings.from_mapping(data, path), activation)

    def to_dict(self) -> dict[str, Any]:
        """The table this is read from."""
        choice = self.activation or _default_activation()
        return {**self.readings.to_dict(), "activation": choice.to_dict()}


def _planar(contexts: Mapping[str, tuple[Sequence[Sequence[float]], Any]], name: str) -> None:
    """Refuse bearing prototypes in a world whose points are not planar ``(x, y)``."""
    for ctx, (points, _) in contexts.items():
        if points and len(points[0]) != 2:
            raise ConfigError(
                f"levels.{name}.prototypes: 'bearing' needs the world's points in the plane "
                f"(x, y), and context {ctx!r} has points of {len(points[0])} values: choose "
                "'context' or 'points'"
            )


def _default_activation() -> Choice:
    return choose("activation", None, "sensor.activation", "nearest")


class _Cells:
    """One context's sensor map, its prototypes' motor-map names and the firing prototype."""

    def __init__(self, pmap: PrototypeMap, owners: dict[int, str]) -> None:
        self.map = pmap
        self.owners = owners
        self.firing = -1
        self.held = 0  # cycles the firing prototype has fired since it took over
        self.single = len(owners) == 1
        self.progress: dict[int, float] = {}  # mean change of evaluation while a node fired


class HandMadeSensor:
    """Sensor prototypes made by hand in each context above; the firing one names a motor map.

    With ``handover = "progress"`` a motor map that hands over to another prototype's
    map within one context earns the cycle's change of evaluation plus ``horizon`` times
    the difference of the two prototypes' mean progress (``signal.handover``): turning
    towards a sector where the agent makes headway pays at once.
    """

    role: ClassVar[str] = "sensor"
    needs: ClassVar[tuple[str, ...]] = ("context", "delta", "gradient")
    gives: ClassVar[tuple[str, ...]] = ("owner",)  # and handover, when a handover pays

    @classmethod
    def uses_position(cls, params: HandMadeSensorParams | None) -> str | None:
        """Points are the world's; a bearing reads the gradient the level above gives (which
        needs the position only where that level does); one prototype a context senses
        nothing."""
        mode = (params or HandMadeSensorParams()).readings.prototypes
        return "its prototypes are the world's points" if mode == "points" else None

    @classmethod
    def wiring(cls, params: HandMadeSensorParams | None) -> Wiring:
        """Its fields; progress up the slope needs the slope too."""
        r = (params or HandMadeSensorParams()).readings
        slope = slope_wiring(r.progress) if r.handover == "progress" else ()
        return Wiring((*cls.needs, *slope), cls.gives)

    def __init__(
        self,
        params: HandMadeSensorParams | None = None,
        *,
        name: str = "sensor",
        world: World,
        owners: Sequence[str] = (),
    ) -> None:
        self.params = params or HandMadeSensorParams()
        self.name = name
        r = self.params.readings
        self.readings = r
        self.activation = (self.params.activation or _default_activation()).build()
        evaluated = world.contexts()
        if r.prototypes == "bearing":
            _planar(evaluated, name)
        contexts = list(owners) or list(evaluated)
        self.cells: dict[str, _Cells] = {}
        for ctx in contexts:
            points, _ = evaluated.get(ctx, ([], []))
            self.cells[ctx] = self._cells(ctx, points)
        self.space = "body" if r.prototypes == "bearing" else "world"
        self._context: str | None = None
        self._firing = -1  # the prototype that fired last cycle, in the last context

    def _cells(self, ctx: str, points: Sequence[Sequence[float]]) -> _Cells:
        r = self.readings
        dim = len(points[0]) if points else 2
        pmap = PrototypeMap(2 if r.prototypes == "bearing" else dim, name=f"{ctx}.sensor")
        owners: dict[int, str] = {}
        if r.prototypes == "bearing":
            for k in range(r.sectors):
                angle = 2.0 * math.pi * k / r.sectors
                owners[pmap.add_node([math.cos(angle), math.sin(angle)])] = f"{ctx}.motor{k}"
        elif r.prototypes == "points" and points:
            for i, point in enumerate(points):
                owners[pmap.add_node(point)] = f"{ctx}.motor{i}"
        else:
            centre = (
                [sum(c) / len(points) for c in zip(*points, strict=True)] if points else [0.0] * dim
            )
            owners[pmap.add_node(centre)] = f"{ctx}.motor"
        return _Cells(pmap, owners)

    def owners(self) -> list[str]:
        """Every motor map a prototype of this level owns, context by context."""
        return [name for cells in self.cells.values() for name in cells.owners.values()]

    def step(self, signal: Signal, rng: RandomStream) -> Signal:
        """Fire the prototype nearest the input (with hysteresis) and name its motor map."""
        ctx = signal.context
        if ctx not in self.cells:
            raise ValidationError(f"levels.{self.name}: no sensor prototypes for context {ctx!r}")
        cells = self.cells[ctx]
        same = ctx == self._context
        before = self._firing
        now = self._fire(cells, signal)
        signal.owner = cells.owners[now]
        signal.handover = None
        if same and self.readings.handover == "progress" and before in cells.owners:
            signal.handover = handover_credit(cells.progress, before, now, signal,
                                             self.readings, self.name)
        self._context, self._firing = ctx, now
        return signal

    def _fire(self, cells: _Cells, signal: Signal) -> int:
        """The firing prototype: the activation's choice, once nearer by ``hysteresis`` and
        once the firing one has fired ``dwell`` cycles."""
        if cells.single:
            return next(iter(cells.owners))
        x = self._input(signal)
        best = self.activation.fire(cells.map, x)
        cells.held += 1
        if cells.firing == -1:
            cells.firing, cells.held = best, 0  # the first call always fires
        elif best != cells.firing and cells.held > self.readings.dwell:
            gap = math.dist(cells.map.vector_list(cells.firing), x) - math.dist(
                cells.map.vector_list(best), x
            )
            if gap > self.readings.hysteresis:
                cells.firing, cells.held = best, 0
        return cells.firing

    def _input(self, signal: Signal) -> Sequence[float]:
        """The sensor vector, or in bearing mode the unit bearing of the rising evaluation."""
        if self.readings.prototypes != "bearing":
            return signal.percept.position
        return bearing(signal, f"levels.{self.name}: prototypes = 'bearing'")

    @staticmethod
    def _progress(f: Fields, cells: _Cells) -> dict[int, float]:
        """The prototypes' mean progress of a checkpoint; older ones kept it on the map."""
        if "progress" not in f.data:
            attrs = cells.map.graph.nodes
            return {n: float(attrs[n].pop("progress")) for n in cells.map if "progress" in attrs[n]}
        saved = f.sub("progress")
        out = {}
        for key in saved.data:
            if not key.isdigit() or int(key) not in cells.owners:
                raise CheckpointError(f"checkpoint {saved.where}: no sensor prototype {key!r}")
            out[int(key)] = saved.number(key)
        return out

    def snapshot(self, detail: Detail = "all") -> LevelView:
        """Each context's sensor map; the active context's firing prototype."""
        maps = tuple(
            map_view(c.map, self.space, self._firing if ctx == self._context else None,
                     wanted(detail, ctx == self._context))
            for ctx, c in self.cells.items()
        )
        active = f"{self._context}.sensor" if self._context is not None else None
        return LevelView(self.name, "hand-made-sensor", maps, active, self._context)

    def state(self) -> dict[str, Any]:
        """Each context's sensor map and firing prototype, and which fired last cycle."""
        return {
            "cells": {
                ctx: {
                    "firing": c.firing,
                    "held": c.held,
                    "map": c.map.snapshot(),
                    "progress": {str(node): mean for node, mean in c.progress.items()},
                }
                for ctx, c in self.cells.items()
            },
            "context": self._context,
            "firing": self._firing,
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`; the prototypes are made by hand, so the
        checkpoint must hold the same ones."""
        cells = f.sub("cells")
        if set(cells.data) != set(self.cells):
            raise CheckpointError(
                f"checkpoint {f.where}.cells: contexts {sorted(cells.data)} are not this "
                f"agent's {sorted(self.cells)}"
            )
        context = f.optional_text("context")
        if context is not None and context not in self.cells:
            raise CheckpointError(f"checkpoint {f.where}.context: no context {context!r}")
        for ctx, c in self.cells.items():
            sub = cells.sub(ctx)
            firing = sub.integer("firing", -1)
            if firing != -1 and firing not in c.owners:
                raise CheckpointError(f"checkpoint {sub.where}.firing: no sensor prototype "
                                      f"{firing}")
            c.map.restore(sub.sub("map"))
            if list(c.map) != list(c.owners):
                raise CheckpointError(f"checkpoint {sub.where}.map: not this agent's prototypes")
            c.firing = firing
            c.held = sub.integer("held", 0) if "held" in sub.data else 0  # older: no dwell
            c.progress = self._progress(sub, c)
        firing = f.integer("firing", -1)
        if firing != -1 and (context is None or firing not in self.cells[context].owners):
            raise CheckpointError(f"checkpoint {f.where}.firing: no sensor prototype "
                                  f"{firing} in context {context!r}")
        self._context, self._firing = context, firing
