"""``check_world``: a built world's places, contexts, round trip and tasks."""

from __future__ import annotations

import json
import math
from typing import Any

from cogarch.bodies.base import Pose
from cogarch.core.errors import PluginError
from cogarch.core.fields import Fields
from cogarch.testing.common import finite
from cogarch.worlds.tasks import tasks_of

__all__ = ["check_world"]


def check_world(world: Any) -> None:
    """Check a built world (an instance: ``MyWorld.from_mapping(table)``, not the class).

    Home, targets and radius must be finite; every task of the world (``explore`` and
    ``retreat`` for a world without ``tasks()``) needs a context of finite points with
    one value each; ``optimal_cycles`` must be finite and non-negative, and repeat
    itself; ``type(world).from_mapping(world.to_dict())`` must give an equal world; the
    tasks must start on their first name and give back their state.
    """
    if isinstance(world, type):
        raise AssertionError(
            f"{world.__name__} (world): check_world takes a built world, not its class; "
            f"pass {world.__name__}.from_mapping(table) with a [world] table"
        )
    name = type(world).__name__
    for m in ("home", "targets", "radius", "contexts", "optimal_cycles", "to_dict"):
        assert hasattr(world, m), f"{name} (world): lacks '{m}' of the World protocol"
    assert len(world.home) == 2, f"{name} (world): home must be (x, y) (got {world.home!r})"
    finite(world.home, f"{name} (world): home")
    assert world.targets, f"{name} (world): needs at least one target"
    for i, t in enumerate(world.targets):
        finite([t.x, t.y, t.value], f"{name} (world): target {i}")
    assert math.isfinite(world.radius) and world.radius > 0, (
        f"{name} (world): radius must be positive and finite (got {world.radius!r})"
    )
    try:
        tasks = tasks_of(world)
    except PluginError as exc:
        raise AssertionError(str(exc)) from None
    contexts = world.contexts()
    missing = [t for t in tasks.names if t not in contexts]
    assert not missing, (
        f"{name} (world): contexts() must include every task, {', '.join(tasks.names)} "
        f"(got {sorted(contexts)})"
    )
    for ctx, pair in contexts.items():
        points, values = pair
        assert len(points) == len(values) and points, (
            f"{name} (world): context {ctx!r} needs points with one value each"
        )
        finite(points, f"{name} (world): points of context {ctx!r}")
        finite(values, f"{name} (world): values of context {ctx!r}")
    assert contexts == world.contexts(), f"{name} (world): contexts() changed between calls"
    for start in (world.home, (world.targets[0].x, world.targets[0].y), (3.0, -4.0)):
        cycles = world.optimal_cycles(start, 0.1)
        assert isinstance(cycles, (int, float)) and math.isfinite(cycles) and cycles >= 0, (
            f"{name} (world): optimal_cycles({start}, 0.1) must be finite and >= 0 (got {cycles!r})"
        )
        assert cycles == world.optimal_cycles(start, 0.1), (
            f"{name} (world): optimal_cycles({start}, 0.1) changed between calls"
        )
    again = type(world).from_mapping(world.to_dict())
    assert again == world, (
        f"{name} (world): from_mapping(to_dict()) gives {again!r}, not the same world"
    )
    _check_tasks(world, tasks, name)


def _check_tasks(world: Any, tasks: Any, name: str) -> None:
    """Reset starts on the first task; phase ends are well formed; state survives JSON.

    The tasks are checked at home and at every target in turn, which takes the thesis's
    explore/retreat through both tasks; after each check a fresh copy restored from
    ``state()`` (through JSON, as a checkpoint stores it) must have the same task on.
    """
    tasks.reset()
    assert tasks.task == tasks.names[0], (
        f"{name} (world): after reset() the task is {tasks.task!r}, not the first of "
        f"{list(tasks.names)}"
    )
    places = [world.home, *((t.x, t.y) for t in world.targets)]
    for _ in range(2):
        for x, y in places:
            before = tasks.task
            end = tasks.check(Pose(float(x), float(y), 0.0))
            at = f"{name} (world): tasks.check at ({x:g}, {y:g}) during {before!r}"
            if end is not None:
                for m in ("task", "target", "value", "ends_iteration"):
                    assert hasattr(end, m), f"{at}: gave {end!r}, which lacks '{m}' of PhaseEnd"
                assert end.task == before, f"{at}: ended task {end.task!r}, not the one on"
                finite([end.value], f"{at}: the value of the phase end")
            assert tasks.task in tasks.names, f"{at}: put on {tasks.task!r}, not one of its names"
            fresh = tasks_of(world)
            fresh.restore(Fields(json.loads(json.dumps(tasks.state())), "tasks"))
            assert fresh.task == tasks.task, (
                f"{at}: restore(state()) put on {fresh.task!r}, not {tasks.task!r}"
            )
