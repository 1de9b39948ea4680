"""``check_level``: drive a level kind in the default agent's stack, in the place of its role.

Used through :mod:`cogarch.testing`; a level author calls it from the plugin's tests.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from cogarch.compose.build import build_sensed_body, handed_to, stride_of
from cogarch.compose.config import AgentConfig, load_config
from cogarch.compose.sensor_config import build_sensors, sensed_space
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.agent import Agent
from cogarch.levels.base import Owning, wiring_of
from cogarch.levels.signal import Signal
from cogarch.levels.snapshot import SPACES, LevelView
from cogarch.plugins import registry
from cogarch.run.runner import Runner

__all__ = ["check_level"]

_FIELDS = {f.name for f in dataclasses.fields(Signal)}


def check_level(level: type, params: Any = None, *, cycles: int = 300, seed: int = 0,
                settings: Sequence[str] = ()) -> None:
    """Check a level class: its protocol, what it gives, snapshots, determinism, state round trip.

    The class is built as ``level(params, name=role, world=..., owners=...)`` in place of
    the default agent's level called ``role`` (its class attribute), on the kinematic
    body, and run for ``cycles`` cycles twice with seed ``seed``. ``settings`` are
    ``--set`` overrides of the default agent (``key=value``), for a level that needs
    others around it (a learned context level needs ``levels.sensor.maps="one"``). A
    level's optional ``ascend`` must be a method; the agent calls it every cycle.
    """
    name = getattr(level, "__name__", repr(level))
    role = getattr(level, "role", None)
    roles = [spec.name for spec in _config().levels]
    assert role in roles, f"{name} (level): role must be one of {roles} (got {role!r})"
    for attr in ("needs", "gives"):
        value = getattr(level, attr, None)
        assert isinstance(value, tuple) and all(isinstance(v, str) for v in value), (
            f"{name} (level): {attr} must be a tuple of signal field names (got {value!r})"
        )
    for member in ("step", "snapshot", "state", "restore"):
        assert callable(getattr(level, member, None)), f"{name} (level): lacks {member}()"
    if hasattr(level, "ascend"):
        assert callable(level.ascend), f"{name} (level): ascend must be a method"
    first = _drive(level, params, cycles, seed, name, settings)
    again = _drive(level, params, cycles, seed, name, settings)
    assert first[0] == again[0], f"{name} (level): two runs with seed {seed} differ"
    fresh = _stack(level, params, settings)[1]
    fresh.restore(Fields(first[1], "level"))
    assert _plain(fresh.state()) == _plain(first[1]), (
        f"{name} (level): restore(state()) does not give back the same state"
    )


def _config(settings: Sequence[str] = ()) -> AgentConfig:
    return load_config(None, ['body.kind="kinematic"', *settings])


def _stack(level: type, params: Any, settings: Sequence[str] = ()
           ) -> tuple[Any, Any, list[Any]]:
    """The default agent's levels with ``level`` in the place of its role."""
    config = _config(settings)
    built: list[Any] = []
    mine = None
    owners: tuple[str, ...] = ()
    sensors = build_sensors(config.sensors, config.world, stride_of(config))
    senses = sensed_space(sensors)
    for spec in config.levels:
        context = {"name": spec.name, "world": config.world}
        if spec.name == level.role:  # type: ignore[attr-defined]
            mine = level(params, **context, **handed_to(level, spec, owners, built, senses,
                                                        sensors))
            built.append(mine)
        else:
            kind = registry().load("level", spec.kind, where=spec.where)
            built.append(registry().build("level", spec.kind, spec.params, where=spec.where,
                                          context={**context, **handed_to(kind, spec, owners,
                                                                          built, senses,
                                                                          sensors)}))
        owners = tuple(built[-1].owners()) if isinstance(built[-1], Owning) else ()
    return config, mine, built


def _drive(level: type, params: Any, cycles: int, seed: int, name: str,
           settings: Sequence[str]) -> tuple[list[Any], Any]:
    config, mine, built = _stack(level, params, settings)
    step = mine.step

    def checked(signal: Signal, rng: Any) -> Signal:
        out = step(signal, rng)
        assert isinstance(out, Signal), f"{name} (level): step() returned {out!r}, not a Signal"
        for field in wiring_of(type(mine), params).gives:
            value = getattr(out, field) if field in _FIELDS else out.extra.get(field)
            assert value is not None, f"{name} (level): gives {field!r} but left it unset"
        return out

    mine.step = checked
    rng = RandomStream(seed)
    body = build_sensed_body(config, rng)
    runner = Runner(Agent(built, rng), body, config.world, rng, max_cycles=cycles)
    result = runner.run(config.run.iterations)
    motors = [result.cycles, [r.cycles for r in result.iterations], list(runner.motor)]
    for detail in ("all", "active", "none"):
        _check_view(mine.snapshot(detail), name, detail)
    state = mine.state()
    try:
        json.dumps(_plain(state), allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise AssertionError(f"{name} (level): state() is not plain finite data ({exc})") from None
    return motors, state


def _check_view(view: Any, name: str, detail: str) -> None:
    assert isinstance(view, LevelView), (
        f"{name} (level): snapshot({detail!r}) returned {type(view).__name__}, not a LevelView"
    )
    for m in view.maps:
        assert m.space in SPACES, f"{name} (level): map {m.name!r} has space {m.space!r}"
        for node, vector in m.nodes or ():
            assert all(math.isfinite(x) for x in vector), (
                f"{name} (level): node {node} of map {m.name!r} is not finite: {vector!r}"
            )


def _plain(tree: Any) -> Any:
    """``tree`` with arrays as lists, for comparing and serialising."""
    if isinstance(tree, np.ndarray):
        return tree.tolist()
    if isinstance(tree, dict):
        return {str(k): _plain(v) for k, v in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [_plain(v) for v in tree]
    return tree
