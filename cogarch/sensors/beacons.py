"""The beacons sensor: per look, how near the nearest thing with that look is, in bins around.

Like Safety Gym's lidar of an object class: ``bins`` sectors around the robot, the first
centred straight ahead, counter-clockwise; each reads ``1 - distance / max_range`` for
the nearest thing of its look within the sector and ``max_range``, else 0. It sees
looks, never values (docs/sensors.md). Things are points: targets with a ``look`` and
home with ``world.home_look``. With ``occlusion``, an obstacle between the robot and a
thing hides it. With ``spread = "linear"`` a thing counts in the two bins whose centres
flank its bearing, each in proportion to how near the bearing is to its centre, so the
readings change smoothly as the robot turns instead of jumping from bin to bin.
The sensor can also say where the things it reads are (:meth:`BeaconsSensor.locate`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from cogarch.core.errors import ConfigError
from cogarch.core.params import LENGTH_LIMIT, param
from cogarch.sensors.angles import around, facing, frame_param, label
from cogarch.sensors.base import SensorParams, Space
from cogarch.sensors.seen import Seen
from cogarch.worlds.geometry import grown, segments_hit_polygons
from cogarch.worlds.looks import things_of
from cogarch.worlds.obstacles import obstacles_of

__all__ = ["BeaconsParams", "BeaconsSensor"]

_NOISE_FLOOR = {"none": 0.0, "gaussian": 3.0, "uniform": 1.0}
"""How many ``noise_scale`` a reading of nothing may read under each noise."""


@dataclass(frozen=True)
class BeaconsParams(SensorParams):
    """Which looks, in how many bins, how far."""

    bins: int = param(
        16, lo=1, hi=360, doc="sectors around the robot, the first centred straight ahead "
        "(sanity limit: one a degree)",
    )
    max_range: float = param(
        20.0, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="farthest distance seen (world units; sanity limit: the largest coordinate)",
    )
    looks: tuple[str, ...] = param(
        (), doc="the looks seen, in this order (empty: every look of the world, sorted)",
    )
    occlusion: bool = param(
        False, doc="obstacles hide what lies behind them (false: seen through them)",
    )
    spread: str = param(
        "sector", choices=("sector", "linear"),
        doc="sector: a thing counts in the bin its bearing falls in; linear: in the two "
        "nearest bins, weighted by closeness to their centres (smooth as the robot turns)",
    )
    frame: str = frame_param()


class BeaconsSensor:
    """The nearness of each look's nearest thing in each bin around the robot."""

    Params = BeaconsParams
    positional: ClassVar[bool] = False
    body_needs: ClassVar[tuple[str, ...]] = ()
    select_with: ClassVar[tuple[str, ...]] = ("--set", "world.home_look=home")  # a look to see

    def __init__(self, params: BeaconsParams | None = None, *, world: Any,
                 path: str = "sensor") -> None:
        self.params = p = params or BeaconsParams()
        things = things_of(world)
        looks = p.looks or tuple(sorted(things))
        if not looks:
            raise ConfigError(
                f"{path}: the world has no looks to see (give targets a look, or set "
                "world.home_look)"
            )
        for i, look in enumerate(p.looks):
            if look not in things:
                known = ", ".join(sorted(things)) or "none"
                raise ConfigError(
                    f"{path}.looks[{i}]: no thing of the world has the look {look!r}, so no "
                    f"sensor can see it (the world's looks: {known})"
                )
        if len(set(looks)) != len(looks):
            twice = next(look for look in looks if looks.count(look) > 1)
            raise ConfigError(f"{path}.looks: {twice!r} is named twice")
        self.looks = looks
        self._points = np.concatenate([things[look] for look in looks])
        self._slot = np.concatenate(
            [np.full(len(things[look]), i * p.bins) for i, look in enumerate(looks)]
        )
        self._width = 2.0 * math.pi / p.bins
        self._polygons = grown(obstacles_of(world), 0.0) if p.occlusion else None
        self._floor = _NOISE_FLOOR[p.noise] * p.noise_scale  # locate: below it, nothing
        centres = around(p.bins)
        names = tuple(f"{look}{label(a)}" for look in looks for a in centres)
        self.space = Space.uniform(names, 0.0, 1.0, "nearness (1 - distance / max_range)")

    def read(self, body: Any) -> list[float]:
        p = self.params
        x, y, h = body.pose
        rel = self._points - (x, y)
        dist = np.hypot(rel[:, 0], rel[:, 1])
        bearing = np.arctan2(rel[:, 1], rel[:, 0]) - facing(p.frame, h)
        near = 1.0 - dist / p.max_range
        seen = near > 0.0
        if self._polygons is not None and len(self._polygons.normals):
            seen &= ~segments_hit_polygons(np.broadcast_to((x, y), rel.shape), self._points,
                                           self._polygons)
        out = [0.0] * (len(self.looks) * p.bins)
        if p.spread == "sector":
            sector = np.floor(np.mod(bearing + self._width / 2.0, 2.0 * math.pi)
                              / self._width).astype(int) % p.bins
            shares = [(sector, near)]
        else:  # between the centres below and above the bearing, in proportion
            at = np.mod(bearing, 2.0 * math.pi) / self._width
            floor = np.floor(at)
            up = at - floor  # the share of the centre above
            below = floor.astype(int) % p.bins
            shares = [(below, near * (1.0 - up)), ((below + 1) % p.bins, near * up)]
        for sector, value in shares:
            for slot, v in zip((self._slot + sector)[seen].tolist(), value[seen].tolist(),
                               strict=True):
                if v > out[slot]:  # a world has few things: a loop beats np.maximum.at
                    out[slot] = v
        return out

    def locate(self, readings: Sequence[float], heading: float) -> list[Seen]:
        """The things ``readings`` show, each at ``max_range * (1 - nearness)`` in its bin's
        direction; with ``spread = "linear"`` two neighbouring bins make one thing, at the
        bearing their shares give (exact for things more than a bin apart). A reading within
        the sensor's noise of nothing (3 ``noise_scale`` for gaussian noise, 1 for uniform)
        is read as nothing."""
        p = self.params
        turn = facing(p.frame, heading)
        floor = self._floor
        out: list[Seen] = []
        for i, look in enumerate(self.looks):
            row = [v if v > floor else 0.0
                   for v in map(float, readings[i * p.bins:(i + 1) * p.bins])]
            for near, at in (_pairs(row) if p.spread == "linear" else _single(row)):
                d = p.max_range * max(0.0, 1.0 - near)
                angle = turn + at * self._width
                out.append(Seen(look, d * math.cos(angle), d * math.sin(angle)))
        return out


def _single(row: list[float]) -> list[tuple[float, float]]:
    """Each lit bin a thing at its centre: (nearness, bin)."""
    return [(v, float(k)) for k, v in enumerate(row) if v > 0.0]


def _pairs(row: list[float]) -> list[tuple[float, float]]:
    """Runs of lit bins read as things two bins each (a lone bin: a thing on its centre):
    (nearness, bearing in bins)."""
    n = len(row)
    lit = [v > 0.0 for v in row]
    if not any(lit):
        return []
    start = lit.index(False) if not all(lit) else 0
    runs: list[list[int]] = []
    for j in range(start, start + n):
        k = j % n
        if not lit[k]:
            continue
        if runs and (runs[-1][-1] + 1) % n == k and len(runs[-1]) < n:
            runs[-1].append(k)
        else:
            runs.append([k])
    out = []
    for run in runs:
        for a in range(0, len(run), 2):
            if a + 1 < len(run):
                lo, hi = row[run[a]], row[run[a + 1]]
                out.append((lo + hi, run[a] + hi / (lo + hi)))
            else:
                out.append((row[run[a]], float(run[a])))
    return out
