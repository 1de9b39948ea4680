"""Which way a thing seen is: the ``route`` component kind of the seen contexts.

The thesis's XI measures each evaluated point straight from the robot, and so rises
straight through a wall. A route says where each thing seen lies *for the evaluation*:
``straight`` leaves it where the sensor placed it (the thesis's reading); ``around``
moves it to where the way to it leads, in the direction of the way's first leg and as
far as the whole way is long, round what the range rays have shown (:mod:`free_space`).
Where the straight line is open, both readings are the same thing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from cogarch.core.errors import CheckpointError, ConfigError
from cogarch.core.fields import Fields
from cogarch.core.params import LENGTH_LIMIT, Params, param
from cogarch.levels.free_space import FreeSpace
from cogarch.levels.landmarks import Landmarks
from cogarch.levels.signal import Percept
from cogarch.sensors.seen import Moving, Ranging, Ray, Seen

__all__ = ["MAX_CELLS", "AroundParams", "AroundRoute", "Route", "StraightRoute"]

MAX_CELLS = 2000
"""Sanity limit of the around route's grid: cells a side (4 million cells, 32 MB)."""



@runtime_checkable
class Route(Protocol):
    """Where each thing seen lies for the evaluation; ``fit`` finds the sensors it reads."""

    def fit(self, sensors: Sequence[tuple[str, Any]], where: str) -> None:
        """Take the body's sensors (``(channel, sensor)`` pairs); refuse, naming ``where``,
        when those it needs are missing."""
        ...

    def way(self, seen: Sequence[Seen], percept: Percept, heading: float) -> list[Seen]:
        """The things ``seen`` (offsets from the robot, compass frame), each placed where
        the way to it leads; a thing whose straight line is open is given back as it was
        seen (the seen contexts' ``harm = "in-view"`` reads that as in view)."""
        ...

    def state(self) -> dict[str, Any]: ...

    def restore(self, f: Fields) -> None: ...


def _on_seen_contexts(route: str, sensors: str) -> tuple[str, ...]:
    """``cogarch run`` arguments putting the default agent's context level on what it sees
    (a route stands in a ``seen-contexts`` level), with ``route`` and the body ``sensors``."""
    return ("--set", f'levels.context={{kind = "seen-contexts", route = {{kind = "{route}"}}}}',
            "--set", f"body.sensors=[{sensors}]", "--set", "world.home_look=home",
            "--set", "world.task_visible=false")


_BEACONS = '{kind = "beacons", max_range = 30.0}'


class StraightRoute:
    """Each thing where the sensor saw it: the straight line (the thesis)."""

    select_with: ClassVar[tuple[str, ...]] = _on_seen_contexts("straight", _BEACONS)

    def fit(self, sensors: Sequence[tuple[str, Any]], where: str) -> None:
        """Reads no sensor."""

    def way(self, seen: Sequence[Seen], percept: Percept, heading: float) -> list[Seen]:
        return list(seen)

    def state(self) -> dict[str, Any]:
        return {}

    def restore(self, f: Fields) -> None:
        """Keeps nothing."""


@dataclass(frozen=True)
class AroundParams(Params):
    """The grid of free space the way round is measured on."""

    cell: float = param(
        0.5, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="width of a grid cell (world units); a gap narrower than two cells plus twice "
        "the clearance may be missed",
    )
    clearance: float = param(
        0.5, lo=0.0, hi=LENGTH_LIMIT,
        doc="how far from what a ray met the robot's centre keeps (world units; at least "
        "the robot's radius)",
    )
    extent: float = param(
        40.0, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="how far from where the run started the grid reaches, either way (world units)",
    )
    join: float = param(
        1.5, lo=0.0, hi=LENGTH_LIMIT,
        doc="neighbouring rays that met something at most this far apart met one surface "
        "(world units; less than the narrowest door)",
    )
    memory: int = param(
        500, lo=0, hi=10**9,
        doc="cycles a cell where a ray met something stays blocked without a ray meeting it "
        "again (0: for ever); the odometry drifts as the wheels slip, and so does the map",
    )
    touch: float = param(
        0.32, lo=0.0, hi=LENGTH_LIMIT,
        doc="a ray this short touches what it met: the odometry counts no motion into it "
        "(world units; world.robot_radius, 0.3 by default, and what a ray beside the "
        "wall's normal reads more)",
    )
    margin: float = param(
        2.0, lo=0.0, hi=LENGTH_LIMIT,
        doc="how far beyond the robot, the things seen and what the rays met a way may go",
    )
    associate: float = param(
        3.0, lo=0.0, hi=LENGTH_LIMIT,
        doc="a thing seen within this of one kept of its look is that thing, whose way "
        "is measured to the mean of its sightings (world units; 0: to where it is seen, "
        "which a beacon's bin turning with the robot moves by about a unit a cycle)",
    )

    def conflict(self) -> tuple[str, str] | None:
        """A grid of more than ``MAX_CELLS`` cells a side would not fit in memory."""
        side = math.ceil(2.0 * self.extent / self.cell)
        if side > MAX_CELLS:
            return "cell", (f"must be at least 2 extent / {MAX_CELLS} = "
                            f"{2.0 * self.extent / MAX_CELLS:g}, or the grid would have "
                            f"{side} cells a side, more than {MAX_CELLS} (got {self.cell:g})")
        return None


class AroundRoute:
    """Each thing where the shortest way round what the range rays showed leads.

    The grid is kept in the frame of the odometry (path integration from where the run
    started); every range sensor's rays mark it.
    """

    Params = AroundParams
    select_with: ClassVar[tuple[str, ...]] = _on_seen_contexts(
        "around", f'{_BEACONS}, {{kind = "range", rays = 32}}, {{kind = "odometry"}}')

    def __init__(self, params: AroundParams | None = None) -> None:
        self.params = p = params or AroundParams()
        self.space = FreeSpace(p.cell, p.clearance, p.extent, p.join, p.memory)
        self.landmarks = Landmarks(p.associate)
        self._heading: float | None = None
        self._rays: list[Ray] = []  # last cycle's, for what brought the robot to a touch
        self._moving: tuple[str, Moving] | None = None
        self._ranging: list[tuple[str, Ranging]] = []
        self._ways: tuple[Any, np.ndarray] | None = None  # distances, keyed by what they are of

    def fit(self, sensors: Sequence[tuple[str, Any]], where: str) -> None:
        """The first sensor that feels the robot's motion, and every one with rays."""
        moving = [(c, s) for c, s in sensors if isinstance(s, Moving)]
        self._ranging = [(c, s) for c, s in sensors if isinstance(s, Ranging)]
        if not moving or not self._ranging:
            lacks = "odometry" if not moving else "range"
            raise ConfigError(
                f"{where}.kind: 'around' measures the way round what range rays show, from "
                f"where the odometry says the robot is, and body.sensors declares no "
                f"{lacks} sensor (add {{ kind = \"{lacks}\" }})"
            )
        self._moving = moving[0]

    def way(self, seen: Sequence[Seen], percept: Percept, heading: float) -> list[Seen]:
        self._sense(percept, heading)
        return self._way_of(seen)

    def _way_of(self, seen: Sequence[Seen]) -> list[Seen]:
        """The things ``seen`` placed where the ways to them lead, on the grid as it is."""
        if not seen:
            return []
        space = self.space
        at = space.at
        goals = [space.cell_of(np.add(at, (s.dx, s.dy))) for s in seen]
        kept = [space.cell_of(self.landmarks.see(s.look, at[0] + s.dx, at[1] + s.dy))
                for s in seen] if self.params.associate > 0.0 else goals
        # the way starts half a cell off what the robot touches: in the cell beside the
        # wall's, so that the cells the robot may leave by are on its own side
        off = sum((np.array((ux, uy)) for ux, uy, _ in self._touches(self._rays)),
                  np.zeros(2))
        me = space.cell_of(at - 0.5 * space.cell * off)
        if not space.on_grid(me):  # beyond the grid: the straight line, as without one
            return list(seen)
        lo, hi = self._window([me, *goals, *kept])
        closed = space.closed(lo, hi, me)
        start = (me[0] - lo[0], me[1] - lo[1])
        def local(cells: list[tuple[int, int]]) -> list[tuple[int, int] | None]:
            return [(g[0] - lo[0], g[1] - lo[1]) if space.on_grid(g) else None for g in cells]

        inside = local(goals)
        ends = inside if kept is goals else local(kept)
        opened = closed.copy()  # each thing itself is reached, however near a wall
        for cell in {c for c in (*inside, *ends) if c is not None}:
            for i, j, _ in self._near(cell, closed.shape):
                opened[i, j] = False
        out = []
        for thing, g, end in zip(seen, inside, ends, strict=True):
            placed = None
            if g is not None and end is not None and not space.clear(opened, start, g):
                placed = self._around(thing, closed, start, end, lo)
            out.append(placed or thing)
        return out

    def _near(self, cell: tuple[int, int], shape: tuple[int, ...]
              ) -> list[tuple[int, int, float]]:
        """The cells within the clearance of ``cell`` in a window of ``shape``, each with
        its distance (world units)."""
        return [(cell[0] + di, cell[1] + dj, math.hypot(di, dj) * self.space.cell)
                for di, dj in self.space.disc
                if 0 <= cell[0] + di < shape[0] and 0 <= cell[1] + dj < shape[1]]

    def _sense(self, percept: Percept, heading: float) -> None:
        """Add up the last cycle's motion and mark what the rays show now."""
        assert self._moving is not None, "fit() before way()"
        channel, moving = self._moving
        readings = percept.channel(channel)
        rays = [ray for c, ranging in self._ranging if (r := percept.channel(c))
                for ray in ranging.rays(r, heading)]
        if self._heading is not None and readings:
            self.space.move(*self._unpressed(moving.moved(readings, self._heading, heading),
                                             rays, self._rays))
        self._heading = heading
        self._rays = rays
        if rays:
            self.space.look(rays)

    def _unpressed(self, moved: tuple[float, float], rays: Sequence[Ray],
                   before: Sequence[Ray]) -> tuple[float, float]:
        """The motion less its part into what the robot touches beyond what brought it there:
        wheels pushing against a wall turn, and move nothing into it. The ray ``before``
        the motion nearest a touch's direction says how far off it was."""
        mx, my = moved
        for ux, uy, length in self._touches(rays):
            into = mx * ux + my * uy
            came = max(0.0, _reach_along(before, ux, uy, length) - length)
            if into > came:
                mx, my = mx - (into - came) * ux, my - (into - came) * uy
        return (mx, my)

    def _touches(self, rays: Sequence[Ray]) -> list[tuple[float, float, float]]:
        """What the robot touches: each ray within ``touch`` that reads no more than both its
        neighbours (a wall's nearest point; two in a corner), as its direction and length."""
        n = len(rays)
        lengths = [math.hypot(r.dx, r.dy) for r in rays]
        out = []
        for k, ray in enumerate(rays):
            length = lengths[k]
            if not ray.hit or length > self.params.touch or length == 0.0 or (
                    n > 2 and (length > lengths[k - 1] or length > lengths[(k + 1) % n])):
                continue
            out.append((ray.dx / length, ray.dy / length, length))
        return out

    def _window(self, cells: Sequence[tuple[int, int]]) -> tuple[tuple[int, int],
                                                                  tuple[int, int]]:
        """The cells a way may use: round the robot, the things seen and what was met."""
        space = self.space
        rows, cols = np.flatnonzero(space.blocked.any(axis=1)), \
            np.flatnonzero(space.blocked.any(axis=0))
        xs = [c[0] for c in cells] + ([rows[0], rows[-1]] if len(rows) else [])
        ys = [c[1] for c in cells] + ([cols[0], cols[-1]] if len(cols) else [])
        pad = math.ceil(self.params.margin / space.cell)
        top = space.size - 1
        return ((max(0, min(xs) - pad), max(0, min(ys) - pad)),
                (min(top, max(xs) + pad), min(top, max(ys) + pad)))

    def _around(self, thing: Seen, closed: np.ndarray, start: tuple[int, int],
                goal: tuple[int, int], lo: tuple[int, int]) -> Seen | None:
        """``thing``, whose straight line is closed, moved to where the way to it leads;
        None where no way is known."""
        space = self.space
        d = self._distances(closed, start)
        i, j, last = min(self._near(goal, closed.shape), key=lambda c: d[c[0], c[1]] + c[2])
        if not math.isfinite(d[i, j]):
            return None
        turn = space.first_turn(d, closed, start, (i, j))
        lead = space.centre((turn[0] + lo[0], turn[1] + lo[1])) - space.at
        first = float(np.hypot(*lead))
        if first == 0.0:
            return None
        length = first + float(d[i, j] - d[turn]) + last
        return Seen(thing.look, float(lead[0]) * length / first, float(lead[1]) * length / first)

    def _distances(self, closed: np.ndarray, start: tuple[int, int]) -> np.ndarray:
        """The way lengths from the robot's cell, measured again only when that cell or the
        cells closed to it changed."""
        key = (start, closed.shape, closed.tobytes())
        if self._ways is None or self._ways[0] != key:
            self._ways = (key, self.space.distances(closed, start))
        return self._ways[1]

    def state(self) -> dict[str, Any]:
        """The odometry's place, the heading and rays it last read, the blocked cells, the
        things kept."""
        return {**self.space.state(), "heading": self._heading,
                "rays": [[r.dx, r.dy, float(r.hit)] for r in self._rays],
                "landmarks": self.landmarks.state()}

    def restore(self, f: Fields) -> None:
        self.space.restore(f.numbers("at", 2), f.integer("looks", lo=0),
                           f.integers("cells", lo=0), f.integers("met", lo=0), f.where)
        self._heading = None if f.data.get("heading") is None else f.number("heading")
        rows = f.data.get("rays", [])
        if not isinstance(rows, list):
            raise CheckpointError(f"checkpoint {f.where}.rays: expected a list of "
                                  f"[dx, dy, hit] (got {type(rows).__name__})")
        self._rays = [self._ray(Fields({"ray": row}, f"{f.where}.rays[{k}]"))
                      for k, row in enumerate(rows)]
        self.landmarks.restore(f.data.get("landmarks", []), f"{f.where}.landmarks")
        self._ways = None

    @staticmethod
    def _ray(f: Fields) -> Ray:
        """A ray of a checkpoint: ``[dx, dy, hit]``, hit 0 or 1."""
        dx, dy, hit = f.numbers("ray", 3)
        if hit not in (0.0, 1.0):
            raise CheckpointError(f"checkpoint {f.where}: hit must be 0 or 1 (got {hit:g})")
        return Ray(dx, dy, hit == 1.0)


def _reach_along(rays: Sequence[Ray], ux: float, uy: float, default: float) -> float:
    """How far the ray of ``rays`` whose direction is nearest ``(ux, uy)`` read (``default``
    without rays)."""
    best, reach = -2.0, default
    for r in rays:
        length = math.hypot(r.dx, r.dy)
        if length > 0.0 and (c := (r.dx * ux + r.dy * uy) / length) > best:
            best, reach = c, length
    return reach
