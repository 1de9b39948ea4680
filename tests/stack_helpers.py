"""Small stacks of levels over a world of given contexts, for unit tests of levels."""

from __future__ import annotations

from collections.abc import Sequence

from cogarch.core.rng import RandomStream
from cogarch.levels.hand_made_contexts import HandMadeContexts
from cogarch.levels.hand_made_sensor import HandMadeSensor, HandMadeSensorParams, SensorReadings
from cogarch.levels.motor import MotorSettings
from cogarch.levels.motor_maps import MotorMaps
from cogarch.levels.signal import Feedback, Percept, Signal


class ContextsWorld:
    """Just what the levels read of a world: its hand-made contexts, and the facts that
    say the world is drawn on a 20 x 20 square, open, with its task told."""

    size = 20.0
    bounded = False
    task_visible = True

    def __init__(self, contexts: dict[str, tuple[list[tuple[float, float]], list[float]]]):
        self._contexts = contexts

    def contexts(self) -> dict[str, tuple[list[tuple[float, float]], list[float]]]:
        return self._contexts


def percept(xy: Sequence[float], heading: float | None = 0.0) -> Percept:
    channels = {"sensor": tuple(xy)}
    if heading is not None:
        channels["heading"] = (heading,)
    return Percept(tuple(xy), channels)


def stack(contexts, motor: MotorSettings | None = None, **sensor):
    """(context level, sensor level, motor level) over ``contexts``, sensor readings given."""
    world = ContextsWorld(contexts)
    ctx = HandMadeContexts(world=world)
    sense = HandMadeSensor(
        HandMadeSensorParams(SensorReadings(**sensor)), world=world, owners=ctx.owners()
    )
    maps = MotorMaps(motor, world=world, owners=sense.owners())
    return ctx, sense, maps


def through(levels, xy, task="explore", heading: float | None = 0.0, rng=None) -> Signal:
    """One cycle's signal passed down ``levels``."""
    signal = Signal(percept(xy, heading), Feedback(task))
    for level in levels:
        signal = level.step(signal, rng or RandomStream(0))
    return signal
