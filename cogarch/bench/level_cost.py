"""Step cost of the learned sensor level as its map grows: pre-filled maps, one stream of input.

Each size's map is filled with that many prototypes at one density (positions and headings
drawn from one seeded generator, a chain of transitions between them), then the level runs
``cycles`` cycles of a robot driving a circle through them at 0.1 units per cycle, so that
every size sees as many prototypes per cycle and only the map's size differs; the best of
``repeats`` rounds, in microseconds per cycle, is reported beside the ratio to the smallest.
The same stream is then run through two whole agents over the filled level, whose cycles
per second are reported alike: hand-made contexts above it and its motor maps below
(``agent_*``), and the learned agent's stack, learned contexts above a one-map level whose
fragments they are (``learned_agent_*``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from cogarch.core.errors import ValidationError
from cogarch.core.rng import RandomStream
from cogarch.levels.agent import Agent
from cogarch.levels.hand_made_contexts import HandMadeContexts
from cogarch.levels.learned_contexts import LearnedContexts
from cogarch.levels.learned_sensor import LearnedSensor, LearnedSensorParams, LearnedSensorReadings
from cogarch.levels.motor_maps import MotorMaps
from cogarch.levels.signal import Feedback, Percept, Signal

__all__ = ["level_cost", "text_report"]


class _World:
    """What the level reads of a world: one context, evaluated at home."""

    @staticmethod
    def contexts() -> dict[str, tuple[list[tuple[float, float]], list[float]]]:
        return {"explore": ([(0.0, 0.0)], [1.0])}


def _filled(size: int, readings: LearnedSensorReadings) -> LearnedSensor:
    """A level whose explore map holds ``size`` prototypes, one per ``_AREA`` square units."""
    level = LearnedSensor(LearnedSensorParams(readings), world=_World())  # type: ignore[arg-type]
    level.readings = readings.replace(reach=1e6)  # the grid as at reach 2; no growth
    cells = level.cells[level._key("explore")]
    pmap = cells.map
    gen = np.random.default_rng(size)
    w = readings.heading_weight
    half = _half(size)
    for k in range(size):
        x, y = gen.uniform(-half, half, 2)
        h = gen.uniform(-math.pi, math.pi)
        cells.add([float(x), float(y), w * math.cos(h), w * math.sin(h)], value=0.0)
        if k:
            pmap.transition(k - 1, k)
    return level


_AREA = 4.0
"""Square units per prototype: about the spacing that ``reach = 2`` gives a learned map."""


def _half(size: int) -> float:
    """Half the side of the square that holds ``size`` prototypes at one per ``_AREA``."""
    return math.sqrt(size * _AREA) / 2.0


def _signals(cycles: int, size: int) -> list[Signal]:
    """A robot driving a circle through the filled square at 0.1 units per cycle."""
    out = []
    radius = _half(size) / 2.0
    for k in range(cycles):
        a = 0.1 * k / radius
        xy = (radius * math.cos(a), radius * math.sin(a))
        p = Percept(xy, {"sensor": xy, "heading": (a + math.pi / 2,)})
        s = Signal(p, Feedback("explore"))
        s.context, s.evaluation, s.delta = "explore", 0.0, 0.0
        out.append(s)
    return out


def level_cost(
    prototypes: Sequence[int] = (10, 100, 1000), *, cycles: int = 5000, repeats: int = 3,
    scope: str = "all",
) -> dict[str, Any]:
    """Microseconds per cycle of the learned sensor level at each map size (``scope`` reading)."""
    if not prototypes or any(n < 1 for n in prototypes):
        raise ValidationError(f"level_cost: prototypes must be sizes >= 1 (got {list(prototypes)})")
    readings = LearnedSensorReadings(scope=scope, reach=2.0, factual="context", threshold=1e6)
    rng = RandomStream(0)
    best = {n: math.inf for n in prototypes}
    whole = {n: math.inf for n in prototypes}
    learned = {n: math.inf for n in prototypes}
    for _ in range(repeats):
        for n in prototypes:
            level, signals = _filled(n, readings), _signals(cycles, n)
            start = time.perf_counter()
            for s in signals:
                s.extra.clear()
                level.step(s, rng)
            best[n] = min(best[n], (time.perf_counter() - start) / cycles * 1e6)
            percepts, feedback = [s.percept for s in signals], signals[0].feedback
            for times, agent in ((whole, _agent(n, readings, rng)),
                                 (learned, _agent(n, readings, rng, learned=True))):
                start = time.perf_counter()
                for p in percepts:
                    agent.step(p, feedback)
                times[n] = min(times[n], (time.perf_counter() - start) / cycles * 1e6)
    first = prototypes[0]
    return {
        "scope": scope,
        "cycles": cycles,
        "sizes": [
            {"prototypes": n, "us_per_cycle": round(best[n], 3),
             "ratio": round(best[n] / best[first], 3),
             **_agent_row("agent", whole[n], whole[first]),
             **_agent_row("learned_agent", learned[n], learned[first])}
            for n in prototypes
        ],
    }


def _agent_row(name: str, us: float, base: float) -> dict[str, float]:
    """One agent's figures at one size: cycles per second, microseconds, ratio to the first."""
    return {f"{name}_cycles_per_s": round(1e6 / us, 1), f"{name}_us_per_cycle": round(us, 3),
            f"{name}_ratio": round(us / base, 3)}


def _agent(size: int, readings: LearnedSensorReadings, rng: RandomStream, *,
           learned: bool = False) -> Agent:
    """The filled level over its motor maps, under the hand-made contexts of ``_World`` or,
    ``learned``, as the one map whose fragments the learned contexts above it are."""
    world = _World()
    if learned:
        context: Any = LearnedContexts(world=world)  # type: ignore[arg-type]
        sensor = _filled(size, readings.replace(maps="one"))
    else:
        context = HandMadeContexts(world=world)  # type: ignore[arg-type]
        sensor = _filled(size, readings)
    motor = MotorMaps(world=world, owners=sensor.owners())  # type: ignore[arg-type]
    return Agent([context, sensor, motor], rng)


def text_report(report: dict[str, Any]) -> str:
    """The report as lines of text."""
    lines = [f"learned sensor level, scope {report['scope']!r}, {report['cycles']} cycles:"]
    for row in report["sizes"]:
        lines.append(f"  {row['prototypes']:>6} prototypes: {row['us_per_cycle']:8.2f} us/cycle "
                     f"({row['ratio']:.2f}x); the whole agent {row['agent_cycles_per_s']:,.0f} "
                     f"cycles/s, {row['agent_us_per_cycle']:.2f} us/cycle "
                     f"({row['agent_ratio']:.2f}x); with learned contexts "
                     f"{row['learned_agent_cycles_per_s']:,.0f} cycles/s, "
                     f"{row['learned_agent_us_per_cycle']:.2f} us/cycle "
                     f"({row['learned_agent_ratio']:.2f}x)")
    return "\n".join(lines)
