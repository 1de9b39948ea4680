"""The agent: a stack of levels mapping (sensor vector, feedback) to a motor vector."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cogarch.checkpoint.fields import Fields
from cogarch.errors import CheckpointError
from cogarch.levels.context import Context, HandMadeContexts
from cogarch.levels.motor import MotorLevel
from cogarch.levels.signal import Feedback
from cogarch.levels.snapshot import AgentView, Detail, FieldView, LevelView, map_view, wanted
from cogarch.rng import RandomStream

__all__ = ["Feedback", "Agent"]


class Agent:
    """Contexts above sensor prototypes above motor maps; ``step`` runs one cycle of all levels.

    The evaluation gradient is taken within one context (both cycles evaluated in
    the context now active), so a change of task gives no spurious gradient. With
    ``handover = "progress"`` a motor level that hands over to another sensor
    prototype's level is credited with the cycle's change plus ``horizon`` times the
    difference of the two prototypes' mean progress: turning towards a sector where
    the agent makes headway pays at once, not only later under another level.
    """

    def __init__(self, contexts: HandMadeContexts, rng: RandomStream) -> None:
        self.contexts = contexts
        self.rng = rng
        self._context: Context | None = None
        self._motor: MotorLevel | None = None
        self._prev_eval = 0.0
        self._firing = -1  # the sensor prototype whose motor level ran the last cycle

    def step(self, sensor: Sequence[float], feedback: Feedback) -> list[float]:
        """One cycle: evaluate, pick the firing motor level, optimise it, return its command."""
        if feedback.ended is not None:
            self.contexts.select(feedback.ended).feedback(sensor, feedback.value)
        context = self.contexts.select(feedback.task)
        evaluation = context.evaluate(sensor)
        same_context = context is self._context
        self._context = context
        delta = evaluation - self._prev_eval if same_context else 0.0
        self._prev_eval = evaluation
        motor = context.motor(sensor)
        if same_context and context.params.handover == "progress":
            self._credit_handover(context, motor, delta)
        self._firing = context.firing
        if motor is not self._motor:
            motor.resume()
            self._motor = motor
        return motor.step(delta, evaluation, self.rng)

    def _credit_handover(self, context: Context, motor: MotorLevel, delta: float) -> None:
        """Credit a level that hands over; fold the cycle into its prototype's progress."""
        before, now = self._firing, context.firing
        if motor is not self._motor and self._motor is not None and delta != 0.0:
            worth = context.params.horizon * (context.progress(now) - context.progress(before))
            self._motor.settle(delta + worth)
        context.observe(before, delta)

    def state(self) -> dict[str, Any]:
        """The levels' state and which context and motor level ran the last cycle.

        The random stream is the run's and is saved with the run, not here.
        """
        return {
            "contexts": self.contexts.state(),
            "context": self._context.name if self._context is not None else None,
            "motor": self._motor.map.name if self._motor is not None else None,
            "prev_eval": self._prev_eval,
            "firing": self._firing,
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f``."""
        self.contexts.restore(f.sub("contexts"))
        context, motor = f.optional_text("context"), f.optional_text("motor")
        if context is not None and context not in self.contexts.contexts:
            raise CheckpointError(f"checkpoint {f.where}.context: no context {context!r}")
        levels = {m.map.name: m for m in self.motor_levels()}
        if motor is not None and motor not in levels:
            raise CheckpointError(f"checkpoint {f.where}.motor: no motor level {motor!r}")
        self._context = self.contexts.contexts[context] if context is not None else None
        self._motor = levels[motor] if motor is not None else None
        self._prev_eval = f.number("prev_eval")
        self._firing = f.integer("firing", -1)

    def snapshot(self, detail: Detail = "all") -> AgentView:
        """Plain data for viewers: the levels, their maps (content as ``detail`` asks)."""
        ctx = self._context.name if self._context is not None else None
        contexts = self.contexts.contexts.values()
        fields = tuple(
            FieldView(c.name, tuple(c.points), tuple(c.values), "extrapolated", len(c.points))
            for c in contexts
        )
        space = "body" if self.contexts.params.prototypes == "bearing" else "world"
        sensor_maps = tuple(
            map_view(c.sensors, space, c.firing if c.name == ctx else None,
                     wanted(detail, c.name == ctx))
            for c in contexts
        )
        running = self._motor.map.name if self._motor is not None else None
        motor_maps = tuple(
            map_view(m.map, "motor", m.active, wanted(detail, m.map.name == running))
            for m in self.motor_levels()
        )
        return AgentView(
            levels=(
                LevelView("context", "hand-made-contexts", context=ctx, fields=fields),
                LevelView("sensor", "hand-made-sensor", sensor_maps,
                          f"{ctx}.sensor" if ctx is not None else None),
                LevelView("motor", "motor", motor_maps, running),
            ),
            context=ctx,
        )

    @property
    def active_context(self) -> Context | None:
        """The context that ran the last cycle (None before the first)."""
        return self._context

    @property
    def active_motor(self) -> MotorLevel | None:
        """The motor level that ran the last cycle (None before the first)."""
        return self._motor

    def motor_levels(self) -> list[MotorLevel]:
        """Every motor level of every context."""
        return [m for c in self.contexts.contexts.values() for m in c.motor_levels()]

    @property
    def motor_nodes(self) -> int:
        """Motor prototypes over all motor maps."""
        return sum(len(m.map) for m in self.motor_levels())
