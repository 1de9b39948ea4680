"""The Sensor protocol, the space a sensor's readings fill, and the parameters every sensor has.

A sensor is a component of kind ``sensor``, declared in the agent file as a
``[[body.sensors]]`` table (``kind = "range"`` beside its parameters). It is built as
``cls(params, world=..., path=...)`` (``path``: the key path of its table, for errors)
and each cycle reads the body: ``read(body)`` returns its readings, one float per name
of its :class:`Space`. It keeps nothing from one cycle to the next, so the same body
state gives the same readings. Noise is added by the body's sensors as a whole
(:mod:`cogarch.sensors.suite`), drawn from the run's one random stream.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

from cogarch.core.errors import ValidationError
from cogarch.core.params import LENGTH_LIMIT, Params, param

__all__ = ["NOISES", "Sensor", "SensorParams", "Space"]

NOISES = ("none", "gaussian", "uniform")
"""The noise a sensor's readings may carry: none, Gaussian or uniform, of ``noise_scale``."""


@dataclass(frozen=True)
class Space:
    """What a sensor's readings are, like a gymnasium ``Box``: one name, bound pair and unit
    a reading."""

    names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    units: tuple[str, ...]

    def __post_init__(self) -> None:
        n = len(self.names)
        if not (len(self.low) == len(self.high) == len(self.units) == n):
            raise ValidationError(
                f"Space: names, low, high and units must be as long as each other (got "
                f"{n}, {len(self.low)}, {len(self.high)}, {len(self.units)})"
            )
        bad = [i for i in range(n) if not self.low[i] <= self.high[i]]
        if bad:
            raise ValidationError(
                f"Space: reading {self.names[bad[0]]!r} has low {self.low[bad[0]]} above high "
                f"{self.high[bad[0]]}"
            )

    def __len__(self) -> int:
        return len(self.names)

    @classmethod
    def uniform(cls, names: Sequence[str], low: float, high: float, unit: str) -> Space:
        """A space whose readings share one pair of bounds and one unit."""
        n = len(names)
        return cls(tuple(names), (low,) * n, (high,) * n, (unit,) * n)

    def prefixed(self, prefix: str) -> Space:
        """The same space with every name as ``prefix.name``."""
        return Space(tuple(f"{prefix}.{n}" for n in self.names), self.low, self.high, self.units)

    @classmethod
    def joined(cls, spaces: Sequence[Space]) -> Space:
        """The spaces one after the other."""
        return cls(
            tuple(n for s in spaces for n in s.names), tuple(v for s in spaces for v in s.low),
            tuple(v for s in spaces for v in s.high), tuple(u for s in spaces for u in s.units),
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain lists, for viewers and JSON."""
        return {"names": list(self.names), "low": list(self.low), "high": list(self.high),
                "units": list(self.units)}


@dataclass(frozen=True)
class SensorParams(Params):
    """The parameters every built-in sensor has: its noise."""

    prefix = "sensor"

    noise: str = param(
        "none", choices=NOISES,
        doc="noise added to each reading: none, gaussian (standard deviation noise_scale) or "
        "uniform (within +-noise_scale); a noisy reading is clipped to its bounds",
    )
    noise_scale: float = param(
        0.01, lo=0.0, hi=LENGTH_LIMIT,
        doc="size of the noise, in the reading's units (sanity limit: the largest coordinate)",
    )


@runtime_checkable
class Sensor(Protocol):
    """A sensor: its readings' ``space`` and ``read(body)``, a reading for each name.

    ``positional`` is true for a sensor whose readings give away where the body is in
    the world's frame (the ``position`` sensor): an agent whose body has none never
    receives the position. ``body_needs`` names the body members it reads beyond
    ``pose`` (the odometry reads ``actuated``).
    """

    positional: ClassVar[bool]
    body_needs: ClassVar[tuple[str, ...]]
    space: Space

    def read(self, body: Any) -> Sequence[float]:
        """The readings now, one float per name of :attr:`space`, within its bounds."""
        ...
