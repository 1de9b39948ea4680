"""``check_body``: a body reset, driven with seeded commands and held to its ``max_step``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from cogarch.bodies.base import Pose
from cogarch.testing.common import finite, fresh, name_of

__all__ = ["check_body"]


def check_body(body: Any, *, cycles: int = 300, seed: int = 0) -> None:
    """Check a body (an instance, or a class / factory making one with no arguments).

    It must offer ``reset``, ``apply``, ``sense``, ``pose`` and a positive ``max_step``;
    from a reset it must report the reset pose, keep every sense and pose finite,
    travel at most ``max_step`` per cycle, and repeat itself exactly under one seed.
    """
    members = ("reset", "apply", "sense", "pose", "max_step")
    make = fresh(body, members)
    name = name_of(body)
    runs = []
    for _ in range(2):
        try:
            runs.append(_drive_body(make(), cycles, seed, name))
        except AssertionError:
            raise
        except Exception as exc:
            raise AssertionError(f"{name} (body): raised {type(exc).__name__}: {exc}") from exc
    assert runs[0] == runs[1], (
        f"{name} (body): two runs with seed {seed} and the same commands differ; "
        "all randomness must come from reset(seed, ...)"
    )


def _drive_body(body: Any, cycles: int, seed: int, name: str) -> list[Any]:
    for m in ("reset", "apply", "sense", "pose", "max_step"):
        assert hasattr(body, m), f"{name} (body): lacks '{m}' of the Body protocol"
    step = body.max_step
    assert isinstance(step, (int, float)) and math.isfinite(step) and step > 0, (
        f"{name} (body): max_step must be a positive finite number (got {step!r})"
    )
    rng = np.random.default_rng(seed)
    start = Pose(1.0, -2.0, 0.5)
    body.reset(seed, start)
    pose = tuple(body.pose)
    assert len(pose) == 3, f"{name} (body): pose must be (x, y, heading) (got {pose!r})"
    finite(pose, f"{name} (body): pose after reset")
    assert math.dist(pose[:2], start[:2]) < 1e-6, (
        f"{name} (body): after reset(seed, {tuple(start)}) the pose is {pose}"
    )
    trace = []
    last = body.sense()
    for cycle in range(cycles):
        motor = rng.uniform(-1.0, 1.0, 2).tolist()
        body.apply(motor)
        sense = body.sense()
        at = f"{name} (body), cycle {cycle}"
        assert isinstance(sense, Sequence) and len(sense) >= 2, (
            f"{at}: sense() must return a sequence of at least (x, y) (got {sense!r})"
        )
        finite(sense, f"{at}: sense()")
        pose = tuple(body.pose)
        finite(pose, f"{at}: pose")
        moved = math.dist(pose[:2], tuple(last[:2])) if cycle else 0.0
        assert moved <= step * 1.05 + 1e-9, (
            f"{at}: moved {moved:.4g} in one cycle, more than max_step {step}"
        )
        last = sense
        trace.append(tuple(round(float(v), 9) for v in (*sense, *pose)))
    return trace
