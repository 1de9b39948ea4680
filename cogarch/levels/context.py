"""Hand-made contexts with their sensor prototypes (thesis mode, model-spec section 6).

A context ("explore", "retreat") is the set of evaluated sensor points that count in
it. Its sensor map holds the prototypes that own motor levels: either one per
evaluated point (the firing one is the nearest to the sensor vector) or a single
one for the whole context.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.checkpoint.fields import Fields
from cogarch.errors import CheckpointError, ValidationError
from cogarch.evaluation import evaluation_gradient, extrapolated_evaluation
from cogarch.levels.motor import MotorLevel
from cogarch.maps import PrototypeMap
from cogarch.params import LENGTH_LIMIT, Params, param

__all__ = ["ContextParams", "Context", "HandMadeContexts"]


@dataclass(frozen=True)
class ContextParams(Params):
    """Readings of the sensor and context levels in thesis mode."""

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
    evaluation: str = param(
        "supplied",
        choices=("supplied", "learned"),
        doc="evaluated points given beforehand (thesis) or memorised on unexpected feedback",
    )
    handover: str = param(
        "none",
        choices=("none", "progress"),
        doc="what a motor level earns when another sensor prototype takes over: nothing "
        "(thesis), or horizon x the change in the prototypes' mean progress",
    )
    horizon: float = param(10.0, lo=0.0, hi=1e4,
                           doc="progress mode: cycles of progress a handover is worth")
    progress_rate: float = param(0.01, lo=0.0, lo_open=True, hi=1.0,
                                 doc="progress mode: weight of each cycle in a prototype's mean")
    learn_tolerance: float = param(
        0.5, lo=0.0, hi=LENGTH_LIMIT,
        doc="learned mode: feedback within this distance of a known point is expected",
    )

    def conflict(self) -> tuple[str, str] | None:
        """In bearing mode a hysteresis of 2 or more would never let the first sector go."""
        if self.prototypes == "bearing" and self.hysteresis >= 2.0:
            return "hysteresis", (
                f"must be < 2 with prototypes = 'bearing': bearings are unit vectors, never "
                f"further apart than 2 (got {self.hysteresis})"
            )
        return None


class Context:
    """One hand-made context: evaluated points (for XI) and a sensor map owning motor levels."""

    def __init__(
        self,
        name: str,
        points: Sequence[Sequence[float]],
        values: Sequence[float],
        params: ContextParams,
        make_motor: Callable[[str], MotorLevel],
        heading: Callable[[], float] | None = None,
    ) -> None:
        self.name = name
        self.params = params
        supplied = params.evaluation == "supplied"
        self.points: list[tuple[float, ...]] = (
            [tuple(map(float, p)) for p in points] if supplied else []
        )
        self.values: list[float] = [float(v) for v in values] if supplied else []
        dim = len(points[0]) if points else 2
        self.sensors = PrototypeMap(dim, name=f"{name}.sensor")
        self._heading = heading
        self._firing = -1
        if params.prototypes == "bearing":
            if heading is None:
                raise ValidationError("levels.sensor.prototypes: 'bearing' needs a body's heading")
            for k in range(params.sectors):
                angle = 2.0 * math.pi * k / params.sectors
                self.sensors.add_node(
                    [math.cos(angle), math.sin(angle)], motor=make_motor(f"{name}.motor{k}")
                )
        elif params.prototypes == "points" and points:
            for i, point in enumerate(points):
                self.sensors.add_node(point, motor=make_motor(f"{name}.motor{i}"))
        else:
            centre = (
                [sum(c) / len(points) for c in zip(*points, strict=True)] if points else [0.0] * dim
            )
            self.sensors.add_node(centre, motor=make_motor(f"{name}.motor"))
        self._motors: dict[int, MotorLevel] = dict(self.sensors.graph.nodes(data="motor"))
        ids, vectors = self.sensors.vectors()  # the hand-made sensor map does not change
        self._cells = list(zip(ids, vectors.tolist(), strict=True))

    def evaluate(self, vs: Sequence[float]) -> float:
        """Extrapolated evaluation of ``vs`` from this context's evaluated points (XI)."""
        return extrapolated_evaluation(vs, self.points, self.values)

    def motor(self, vs: Sequence[float]) -> MotorLevel:
        """The motor level of the firing sensor prototype (1-NN on the sensor vector).

        The firing prototype only changes when another one is nearer by more than
        ``hysteresis``, so a sensor vector on a cell border does not flip the motor
        level every cycle (each flip costs the new level a cycle of credit).
        """
        if len(self._cells) == 1:
            return self._motors[self._cells[0][0]]
        x = self.bearing(vs) if self.params.prototypes == "bearing" else vs
        best, best_d, current_d = -1, math.inf, math.inf
        for node, vector in self._cells:
            d = math.dist(vector, x)
            if d < best_d:
                best, best_d = node, d
            if node == self._firing:
                current_d = d
        if best != self._firing and current_d - best_d > self.params.hysteresis:
            self._firing = best  # (the first call always fires: current_d is infinite)
        return self._motors[self._firing]

    @property
    def firing(self) -> int:
        """The firing sensor prototype (the only one, or the last chosen by ``motor``)."""
        return self._cells[0][0] if len(self._cells) == 1 else self._firing

    def bearing(self, vs: Sequence[float]) -> tuple[float, float]:
        """Unit vector towards the rising evaluation, in the body's frame (bearing mode)."""
        gx, gy = evaluation_gradient(vs, self.points, self.values)
        if self._heading is None or (gx == 0.0 and gy == 0.0):
            return (1.0, 0.0)
        angle = math.atan2(gy, gx) - self._heading()
        return (math.cos(angle), math.sin(angle))

    def progress(self, node: int) -> float:
        """Mean change of evaluation per cycle while sensor prototype ``node`` fired."""
        return self.sensors.graph.nodes[node].get("progress", 0.0)

    def observe(self, node: int, change: float) -> None:
        """Fold one cycle's change of evaluation under ``node`` into its mean progress."""
        mean = self.progress(node)
        self.sensors.graph.nodes[node]["progress"] = mean + self.params.progress_rate * (
            change - mean
        )

    def feedback(self, vs: Sequence[float], value: float) -> None:
        """Learned mode: memorise ``vs`` with ``value`` unless a known point explains it."""
        if self.params.evaluation != "learned" or value == 0.0:
            return
        tol = self.params.learn_tolerance
        for p in self.points:
            if sum((a - b) ** 2 for a, b in zip(p, vs, strict=True)) <= tol * tol:
                return
        self.points.append(tuple(map(float, vs)))
        self.values.append(float(value))

    def motor_levels(self) -> list[MotorLevel]:
        """Every motor level owned by this context's sensor prototypes."""
        return [m for _, m in self.sensors.graph.nodes(data="motor")]

    def state(self) -> dict[str, Any]:
        """Evaluated points, the firing prototype, the sensor map and each motor level."""
        return {
            "points": [list(p) for p in self.points],
            "values": list(self.values),
            "firing": self._firing,
            "sensors": self.sensors.snapshot(exclude=("motor",)),
            "motors": {str(node): m.state() for node, m in self._motors.items()},
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f``; the sensor
        prototypes are made by hand, so the checkpoint must hold the same ones."""
        values = f.numbers("values")
        raw_points = f.data.get("points")
        if not isinstance(raw_points, list) or len(raw_points) != len(values):
            raise CheckpointError(f"checkpoint {f.where}.points: expected one point a value")
        dim = self.sensors.dim if self.params.prototypes != "bearing" else None
        points = [
            tuple(Fields({"p": p}, f"{f.where}.points").numbers("p", dim)) for p in raw_points
        ]
        firing = f.integer("firing", -1)
        if firing != -1 and firing not in self._motors:
            raise CheckpointError(f"checkpoint {f.where}.firing: no sensor prototype {firing}")
        motors = f.sub("motors")
        if set(motors.data) != {str(node) for node in self._motors}:
            raise CheckpointError(
                f"checkpoint {f.where}.motors: motor levels {sorted(motors.data)} are not "
                f"this agent's {sorted(map(str, self._motors))}"
            )
        self.sensors.restore(f.sub("sensors"))
        if list(self.sensors) != list(self._motors):
            raise CheckpointError(f"checkpoint {f.where}.sensors: not this agent's prototypes")
        for node, motor in self._motors.items():
            motor.restore(motors.sub(str(node)))
            self.sensors.graph.nodes[node]["motor"] = motor
        ids, vectors = self.sensors.vectors()
        self._cells = list(zip(ids, vectors.tolist(), strict=True))
        self.points, self.values, self._firing = points, values, firing


class HandMadeContexts:
    """The thesis's context level: contexts made by hand, selected by the current task."""

    def __init__(
        self,
        contexts: Mapping[str, tuple[Sequence[Sequence[float]], Sequence[float]]],
        params: ContextParams,
        make_motor: Callable[[str], MotorLevel],
        heading: Callable[[], float] | None = None,
    ) -> None:
        self.params = params
        self.contexts = {
            name: Context(name, pts, vals, params, make_motor, heading)
            for name, (pts, vals) in contexts.items()
        }

    def select(self, task: str) -> Context:
        """The context of ``task``."""
        return self.contexts[task]

    def state(self) -> dict[str, Any]:
        """Each context's state, by name."""
        return {name: c.state() for name, c in self.contexts.items()}

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`; the checkpoint must hold the same contexts."""
        if set(f.data) != set(self.contexts):
            raise CheckpointError(
                f"checkpoint {f.where}: contexts {sorted(f.data)} are not this agent's "
                f"{sorted(self.contexts)}"
            )
        for name, context in self.contexts.items():
            context.restore(f.sub(name))
