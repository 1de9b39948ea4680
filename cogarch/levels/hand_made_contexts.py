"""The thesis's context level: contexts made by hand, one per task, selected by the task.

A context ("explore", "retreat") is the set of evaluated points that count in it
(the world's ``contexts()``); its evaluation of the sensor vector is extrapolated
from them by the selected ``evaluation`` component (thesis IX-XI).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

from cogarch.core.errors import CheckpointError, ConfigError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.components import Choice, choose
from cogarch.levels.finite_evaluation import finite_evaluation, finite_gradient
from cogarch.levels.point_memory import MemoryParams, PointMemory
from cogarch.levels.signal import Signal
from cogarch.levels.slope import rises
from cogarch.levels.snapshot import Detail, FieldView, LevelView
from cogarch.model.evaluation import Evaluate, gradient_of
from cogarch.worlds.base import World
from cogarch.worlds.facts import facts_of
from cogarch.worlds.fit import misfit, point_dims

__all__ = ["HandMadeContexts", "HandMadeContextsParams"]


ContextReadings = MemoryParams
"""The hand-made context level's readings: how each context gets its evaluated points."""


@dataclass(frozen=True)
class HandMadeContextsParams:
    """The level's readings and its evaluation component (``[levels.<name>.evaluation]``)."""

    readings: ContextReadings = field(default_factory=ContextReadings)
    evaluation: Choice | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "context"
                     ) -> HandMadeContextsParams:
        """Build from the level's table (without ``kind``)."""
        data = dict(data or {})
        evaluation = data.pop("evaluation", None)
        if isinstance(evaluation, str):
            raise ConfigError(
                f"{path}.evaluation: must be a table such as {{kind = \"extrapolated\"}} "
                f"(got {evaluation!r}); to learn evaluated points write {path}.points = "
                f"{evaluation!r}"
            )
        return cls(ContextReadings.from_mapping(data, path),
                   choose("evaluation", evaluation, f"{path}.evaluation", "extrapolated"))

    def to_dict(self) -> dict[str, Any]:
        """The table this is read from."""
        choice = self.evaluation or _default_evaluation()
        return {**self.readings.to_dict(), "evaluation": choice.to_dict()}


def _default_evaluation() -> Choice:
    return choose("evaluation", None, "context.evaluation", "extrapolated")


class HandMadeContexts:
    """Contexts given by the world, one per task; the active one evaluates the sensor vector.

    Gives the active ``context``, its ``evaluation`` of the sensor vector, the change
    ``delta`` since the last cycle (taken within one context: a change of task gives no
    spurious gradient) and a ``gradient`` function: where the evaluation rises.
    """

    role: ClassVar[str] = "context"
    needs: ClassVar[tuple[str, ...]] = ()
    gives: ClassVar[tuple[str, ...]] = ("context", "evaluation", "delta", "gradient", "slope")

    @classmethod
    def uses_position(cls, params: HandMadeContextsParams | None) -> str | None:
        """Supplied points are the world's: the level evaluates the position among them."""
        readings = params.readings if params is not None else ContextReadings()
        if readings.points == "supplied":
            return "it evaluates the position among the world's points"
        return None

    def __init__(
        self,
        params: HandMadeContextsParams | None = None,
        *,
        name: str = "context",
        world: World,
        owners: Sequence[str] = (),
    ) -> None:
        self.params = params or HandMadeContextsParams()
        self.name = name
        choice = self.params.evaluation or _default_evaluation()
        self.evaluation_kind = choice.id
        self._where = f"levels.{name}.evaluation"  # the component's key, in its errors
        self._evaluate: Evaluate = choice.build()
        self._gradient = gradient_of(self._evaluate)
        if not facts_of(world).task_visible:
            raise ConfigError(
                f"levels.{name}: hand-made contexts are chosen by the task's name, which "
                "world.task_visible = false hides from the agent; use a level that learns its "
                "contexts"
            )
        readings = self.params.readings.for_world(world)
        supplied = readings.points == "supplied"
        self._readings = readings
        self.contexts: dict[str, PointMemory] = {}
        self.dims = point_dims(world)
        for ctx, (points, values) in world.contexts().items():
            self.contexts[ctx] = (PointMemory(readings, points, values) if supplied
                                  else PointMemory(readings))
        self._active: str | None = None
        self._prev_eval = 0.0

    def owners(self) -> list[str]:
        """The contexts, by name: what a level below keeps apart."""
        return list(self.contexts)

    def step(self, signal: Signal, rng: RandomStream) -> Signal:
        """Learn from a task that ended, select the task's context, evaluate the sensor vector."""
        fb, vs = signal.feedback, signal.percept.position
        if fb.ended is not None:
            self._context(fb.ended).learn(vs, fb.value)
        name = fb.task
        context = self._context(name)
        if len(vs) != self.dims[name]:
            raise ValidationError(f"levels.{self.name}: {misfit(len(vs), self.dims[name], name)}")
        context.visit(vs)
        where, kind = self._where, self.evaluation_kind
        evaluation = finite_evaluation(context.evaluate(self._evaluate, vs), where, kind, vs)
        same = name == self._active
        signal.context = name
        signal.evaluation = evaluation
        signal.delta = evaluation - self._prev_eval if same else 0.0
        gradient = self._gradient  # computed once a cycle, however many levels read it
        rises(signal, lambda: finite_gradient(context.gradient(gradient, vs), where, kind, vs))
        self._active, self._prev_eval = name, evaluation
        return signal

    def _context(self, task: str) -> PointMemory:
        context = self.contexts.get(task)
        if context is None:
            raise ValidationError(
                f"levels.{self.name}: the world's task {task!r} has no context (world.contexts() "
                f"gives {', '.join(self.contexts)})"
            )
        return context

    def evaluate(self, context: str, vs: Sequence[float]) -> float:
        """The evaluation of ``vs`` in ``context``."""
        return self.contexts[context].evaluate(self._evaluate, vs)

    def snapshot(self, detail: Detail = "all") -> LevelView:
        """The contexts' evaluation fields and the active context (this level has no map)."""
        supplied = self.params.readings.points == "supplied"
        fields = []
        for name, c in self.contexts.items():
            fields.append(FieldView(name, tuple(c.points), tuple(c.values), self.evaluation_kind,
                                    c.version, supplied=supplied))
        return LevelView(self.name, "hand-made-contexts", (), None, self._active, tuple(fields))

    def state(self) -> dict[str, Any]:
        """Each context's points and values, the active context and its last evaluation."""
        return {
            "contexts": {name: c.state() for name, c in self.contexts.items()},
            "active": self._active,
            "prev_eval": self._prev_eval,
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`; the checkpoint must hold the same contexts."""
        contexts = f.sub("contexts")
        if set(contexts.data) != set(self.contexts):
            raise CheckpointError(
                f"checkpoint {f.where}.contexts: contexts {sorted(contexts.data)} are not this "
                f"agent's {sorted(self.contexts)}"
            )
        active = f.optional_text("active")
        if active is not None and active not in self.contexts:
            raise CheckpointError(f"checkpoint {f.where}.active: no context {active!r}")
        restored = {}
        for name in self.contexts:
            memory = PointMemory(self._readings)
            memory.restore(contexts.sub(name), self.dims[name])
            restored[name] = memory
        self.contexts = restored
        self._active, self._prev_eval = active, f.number("prev_eval")
