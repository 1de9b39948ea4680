"""The conformance check of a sensor, ``check_sensor`` (exported by :mod:`cogarch.testing`).

The sensor is built for a walled world with a turned obstacle and three looks and read
from the kinematic body as it drives under seeded random commands. Its readings must
fill its space (one finite float a name, within the bounds), the same body state must
give the same readings, two drives must agree, and a sensor that is not ``positional``
must read the same when the whole world and the body are moved together.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cogarch.bodies.base import Pose
from cogarch.bodies.kinematic import KinematicBody
from cogarch.worlds.arena import Arena
from cogarch.worlds.obstacles import robot_radius_of

__all__ = ["check_sensor", "sensor_world"]

_SHIFT = (37.0, -11.5)


def sensor_world(shift: tuple[float, float] = (0.0, 0.0)) -> Arena:
    """The check's world, moved by ``shift``: four boxes as walls around a 16 x 16 square,
    a box turned 30 degrees, targets of two looks, home of a third."""
    dx, dy = shift

    def at(x: float, y: float) -> list[float]:
        return [x + dx, y + dy]

    return Arena.from_mapping({
        "home": at(0.0, 0.0),
        "home_look": "nest",
        "obstacles": [
            {"at": at(0.0, 8.5), "size": [18.0, 1.0]}, {"at": at(0.0, -8.5), "size": [18.0, 1.0]},
            {"at": at(8.5, 0.0), "size": [1.0, 16.0]}, {"at": at(-8.5, 0.0), "size": [1.0, 16.0]},
            {"at": at(3.0, 2.0), "size": [2.0, 1.0], "angle": 30.0},
        ],
        "targets": [
            {"at": at(5.0, 5.0), "value": 1.0, "look": "good"},
            {"at": at(-5.0, 4.0), "value": -1.0, "look": "bad"},
            {"at": at(-4.0, -5.0), "value": 1.0, "look": "good"},
        ],
    })


def _build(sensor: Any, params: Any, world: Arena) -> Any:
    return sensor(params, world=world, path="sensor") if params is not None else \
        sensor(world=world, path="sensor")


def _body(world: Arena, shift: tuple[float, float]) -> KinematicBody:
    body = KinematicBody()
    body.set_obstacles(world.obstacles, robot_radius_of(world))
    body.reset(0, Pose(shift[0], shift[1], 0.3))
    return body


def _readings(sensor: Any, body: Any, at: str) -> list[float]:
    values = sensor.read(body)
    space = sensor.space
    assert len(values) == len(space.names), (
        f"{at}: read() gave {len(values)} values for the {len(space.names)} names of its space"
    )
    arr = np.asarray(values, dtype=float)
    assert np.isfinite(arr).all(), f"{at}: readings must be finite (got {arr.tolist()})"
    low, high = np.asarray(space.low, dtype=float), np.asarray(space.high, dtype=float)
    out = np.flatnonzero((arr < low - 1e-9) | (arr > high + 1e-9))
    assert not len(out), (
        f"{at}: reading {space.names[out[0]]!r} is {arr[out[0]]}, outside its bounds "
        f"[{low[out[0]]}, {high[out[0]]}]"
    )
    return arr.tolist()


def _drive(sensor: Any, params: Any, shift: tuple[float, float], cycles: int, seed: int,
           name: str) -> list[list[float]]:
    world = sensor_world(shift)
    built = _build(sensor, params, world)
    space = getattr(built, "space", None)
    for member in ("names", "low", "high", "units"):
        assert isinstance(getattr(space, member, None), (tuple, list)), (
            f"{name} (sensor): space must have names, low, high and units (a Space)"
        )
    body = _body(world, shift)
    rng = np.random.default_rng(seed)
    trace = []
    for cycle in range(cycles):
        body.apply(rng.uniform(-0.5, 1.0, 2).tolist())
        at = f"{name} (sensor), cycle {cycle}"
        first = _readings(built, body, at)
        assert first == _readings(built, body, at), (
            f"{at}: two reads of one body state differ; a sensor keeps nothing between reads"
        )
        trace.append(first)
    return trace


def check_sensor(sensor: Any, params: Any = None, *, cycles: int = 200, seed: int = 0) -> None:
    """Check a sensor class (built as ``sensor(params, world=..., path=...)``).

    Raises ``AssertionError`` naming the sensor and what went wrong.
    """
    name = getattr(sensor, "__name__", type(sensor).__name__)
    assert callable(getattr(sensor, "read", None)), f"{name} (sensor): lacks read(body)"
    runs = [_drive(sensor, params, (0.0, 0.0), cycles, seed, name) for _ in range(2)]
    assert runs[0] == runs[1], f"{name} (sensor): two drives with seed {seed} read differently"
    if getattr(sensor, "positional", False):
        return
    moved = _drive(sensor, params, _SHIFT, cycles, seed, name)
    for cycle, (a, b) in enumerate(zip(runs[0], moved, strict=True)):
        worst = max((abs(u - v) for u, v in zip(a, b, strict=True)), default=0.0)
        assert worst <= 1e-6 * max(1.0, *map(abs, a)), (
            f"{name} (sensor), cycle {cycle}: with the world and the body moved by {_SHIFT} "
            f"a reading changed by {worst:.3g}; a sensor that is not positional must read "
            "only what is around the body (or declare positional = True)"
        )

