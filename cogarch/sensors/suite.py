"""A body with the sensors its agent file declares: what it senses is their readings, in order.

:class:`SensedBody` wraps a body so that ``sense()`` returns the concatenation of
its sensors' readings (``[[body.sensors]]`` in file order), each sensor's noise
drawn from the run's one random stream and a noisy reading clipped to its bounds.
Everything else (pose, commands, state, viewer hooks) is the wrapped body's. The
runner also gives the agent each sensor's readings as the percept channel of the
sensor's name (:attr:`SensedBody.layout`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cogarch.bodies.base import Body, Pose
from cogarch.core.errors import ConfigError
from cogarch.core.rng import RandomStream
from cogarch.sensors.base import Sensor, Space

__all__ = ["SensedBody"]


class SensedBody:
    """``body`` sensing through ``sensors`` (``(name, sensor)`` pairs, in order).

    ``positional`` is false when no sensor gives the body's place away: the runner then
    hands the agent no pose, and levels that need the position are refused before.
    """

    def __init__(self, body: Body, sensors: Sequence[tuple[str, Sensor]], rng: RandomStream,
                 where: str = "body.sensors") -> None:
        for i, (_, sensor) in enumerate(sensors):
            missing = [m for m in getattr(sensor, "body_needs", ()) if not hasattr(body, m)]
            if missing:
                raise ConfigError(
                    f"{where}[{i}].kind: {type(sensor).__name__} reads the body's "
                    f"{', '.join(missing)}, which body {type(body).__name__} does not report"
                )
        self.body = body
        self.sensors = list(sensors)
        self.rng = rng
        self.max_step = body.max_step
        self.space = Space.joined([s.space.prefixed(name) for name, s in sensors])
        layout: list[tuple[str, int, int]] = []
        self.position_slice: tuple[int, int] | None = None
        """Where the first positional sensor's readings lie in the sensor vector."""
        start = 0
        for name, s in sensors:
            layout.append((name, start, start + len(s.space)))
            if self.position_slice is None and getattr(s, "positional", False):
                self.position_slice = (start, start + len(s.space))
            start += len(s.space)
        self.layout: tuple[tuple[str, int, int], ...] = tuple(layout)
        self.positional = self.position_slice is not None
        self._noise = [self._noise_of(s) for _, s in sensors]

    @staticmethod
    def _noise_of(sensor: Sensor) -> tuple[str, float]:
        params = getattr(sensor, "params", None)
        return (getattr(params, "noise", "none"), float(getattr(params, "noise_scale", 0.0)))

    def reset(self, seed: int, pose: Pose) -> None:
        self.body.reset(seed, pose)

    def apply(self, motor: Sequence[float]) -> None:
        self.body.apply(motor)

    def sense(self) -> tuple[float, ...]:
        """Every sensor's readings, in order; noise where a sensor has some."""
        out: list[float] = []
        for (_, sensor), (noise, scale) in zip(self.sensors, self._noise, strict=True):
            values = [float(v) for v in sensor.read(self.body)]
            if noise != "none" and scale > 0.0:
                values = self._noisy(values, sensor.space, noise, scale)
            out.extend(values)
        return tuple(out)

    def _noisy(self, values: list[float], space: Space, noise: str, scale: float) -> list[float]:
        rng = self.rng
        draw = rng.normal if noise == "gaussian" else (lambda: 2.0 * rng.uniform() - 1.0)
        return [min(hi, max(lo, v + scale * draw()))
                for v, lo, hi in zip(values, space.low, space.high, strict=True)]

    @property
    def pose(self) -> Pose:
        return self.body.pose

    def __getattr__(self, name: str) -> Any:
        if name == "body":  # not set yet (a copy being made)
            raise AttributeError(name)
        return getattr(self.body, name)
