"""The agent: a stack of levels mapping (percept, feedback) to a motor vector."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cogarch.core.errors import CheckpointError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.base import Ascending, Level
from cogarch.levels.signal import Feedback, Percept, Signal
from cogarch.levels.snapshot import AgentView, Detail

__all__ = ["Agent", "Feedback"]


class Agent:
    """Levels, top first; ``step`` passes the cycle's signal down the stack to the motor command.

    Every random draw of the levels comes from ``rng``, the run's one generator.
    """

    def __init__(self, levels: Sequence[Level], rng: RandomStream) -> None:
        if not levels:
            raise ValidationError("levels: an agent needs at least one level")
        self.levels = list(levels)
        self.rng = rng
        # the levels with an ascend() method, bottom first: they hear the cycle's final signal
        self._ascending = [level for level in reversed(self.levels)
                           if isinstance(level, Ascending)]

    def step(self, percept: Percept, feedback: Feedback) -> Sequence[float]:
        """One cycle of every level, top to bottom; then, bottom to top, each level's
        ``ascend`` with the cycle's final signal; the bottom level's motor command."""
        signal = Signal(percept, feedback)
        rng = self.rng
        for level in self.levels:
            signal = level.step(signal, rng)
        if signal.motor is None:
            raise ValidationError(
                f"levels.{self.levels[-1].name}: the bottom level gave no motor command"
            )
        for level in self._ascending:
            level.ascend(signal)
        return signal.motor

    def level(self, name: str) -> Level:
        """The level called ``name``."""
        for level in self.levels:
            if level.name == name:
                return level
        raise KeyError(name)

    def snapshot(self, detail: Detail = "all") -> AgentView:
        """Plain data for viewers: every level's view, top first, and the active context."""
        views = tuple(level.snapshot(detail) for level in self.levels)
        context = next((v.context for v in views if v.context is not None), None)
        return AgentView(views, context)

    @property
    def roles(self) -> dict[str, str]:
        """Each level's role (the place in an agent file its kind usually stands in; empty
        for a plugin kind that declares none, which runs but cannot be selected)."""
        return {level.name: getattr(type(level), "role", "") for level in self.levels}

    @property
    def motor_nodes(self) -> int:
        """Prototypes over all maps in motor space."""
        return sum(
            len(m.nodes or ()) for v in self.snapshot("all").levels for m in v.maps
            if m.space == "motor"
        )

    def state(self) -> dict[str, Any]:
        """Each level's state, by name. The random stream is the run's, saved with the run."""
        return {"levels": {level.name: level.state() for level in self.levels}}

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f``."""
        levels = f.sub("levels")
        names = [level.name for level in self.levels]
        if list(levels.data) != names:
            raise CheckpointError(
                f"checkpoint {f.where}.levels: levels {list(levels.data)} are not this agent's "
                f"{names}"
            )
        for level in self.levels:
            level.restore(levels.sub(level.name))
