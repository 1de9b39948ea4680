"""The live viewer: an observer that publishes the run to a meshcat server the run owns.

The observer looks at the run every ``check_every`` cycles and publishes at most once
per ``period`` seconds, sending only the transforms and visibilities that changed; it
reads the agent only through the events' ``snapshot`` (the running maps' content at most
once per ``map_period``). The server process is :mod:`cogarch.viz.server`'s.
"""

from __future__ import annotations

import contextlib
import sys
import time
import tomllib
from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import meshcat
import zmq

from cogarch.core.errors import ConfigError
from cogarch.core.params import Params, param
from cogarch.run.observers import Observer
from cogarch.viz.frame import Placement, placement_matrix
from cogarch.viz.scene import ROOT, Scene, scene_of
from cogarch.viz.server import LOOPBACK, MeshcatServer
from cogarch.viz.signals import exit_on_signals

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, End, Moment, Start

__all__ = ["ViewerParams", "MeshcatViewer", "live_viewer", "viewer_params"]


@dataclass(frozen=True)
class ViewerParams(Params):
    """How often the live viewer looks at the run and publishes, and how much it draws."""

    prefix = "viewer"

    period: float = param(0.05, lo=0.0, hi=60.0,
                          doc="least seconds between two publishes (sanity limit: a minute)")
    map_period: float = param(0.25, lo=0.0, hi=600.0,
                              doc="least seconds between two motor map publishes (limit: 10 min)")
    check_every: int = param(10, lo=1, hi=1_000_000,
                             doc="cycles between looks at the clock (and trail samples)")
    trail_points: int = param(3000, lo=0, hi=1_000_000,
                              doc="trail points kept on screen (0: no trail; limit: a million)")
    field_cells: int = param(48, lo=2, hi=400, doc="cells per side of the evaluation surface")
    max_cps: float = param(0.0, lo=0.0, hi=1e7,
                           doc="slow the run to this many cycles/s (0: no limit; above 1e7 "
                           "nothing is slowed)")
    timeout: float = param(10.0, lo=0.1, hi=600.0,
                           doc="seconds to wait for the meshcat server to answer (limit: 10 min)")


def viewer_params(overrides: Sequence[str] = ()) -> ViewerParams:
    """Viewer parameters from ``KEY=VALUE`` strings (values in TOML syntax), validated."""
    values: dict[str, Any] = {}
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep:
            raise ConfigError(f"--view-set {item!r}: expected KEY=VALUE")
        try:
            values[key.strip()] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            raise ConfigError(f"--view-set {item!r}: {text!r} is not a TOML value") from None
    return ViewerParams.from_mapping(values)


class MeshcatViewer(Observer):
    """Publishes the run to a meshcat visualizer: geometry once, then changed transforms only.

    A server that stops answering disables the viewer with one warning; the run goes on.
    """

    def __init__(self, vis: meshcat.Visualizer, params: ViewerParams | None = None,
                 url: str = "") -> None:
        self.vis = vis
        self.params = params or ViewerParams()
        self.url = url
        self.scene: Scene | None = None
        self.enabled = True
        self.publishes = 0
        self._sent_places: dict[str, Placement] = {}
        self._sent_visible: dict[str, bool] = {}
        self._trail: list[tuple[float, float]] = []
        self._pieces: deque[tuple[int, int]] = deque()
        self._piece_points = 0
        self._piece_key = 0
        self._left = 1
        self._next = 0.0
        self._next_map = 0.0
        self._t0 = 0.0
        self._c0 = 0

    def on_start(self, start: Start) -> None:
        self.scene = scene_of(start, self.params.field_cells)
        self._sent_places, self._sent_visible = {}, {}
        self._pieces.clear()
        self._piece_points = 0
        x, y, _ = start.pose
        self._trail = [(float(x), float(y))]
        self._left = self.params.check_every
        self._t0, self._c0 = time.perf_counter(), start.cycle
        self._next = self._next_map = 0.0
        self._guard(self._build, start)

    def _build(self, start: Start) -> None:
        """The static scene, then what the whole agent holds at the start (every map)."""
        assert self.scene is not None
        self.scene.build(self.vis)
        self.scene.require(self.vis, self.scene.frame(start, "all"))

    def on_cycle(self, cycle: Cycle) -> None:
        self._left -= 1
        if self._left:
            return
        p = self.params
        self._left = p.check_every
        x, y, _ = cycle.pose
        self._trail.append((x, y))
        if self.scene is not None:
            self.scene.track(cycle)
        now = time.perf_counter()
        if p.max_cps:
            ahead = (cycle.cycle - self._c0) / p.max_cps - (now - self._t0)
            if ahead > 0:
                time.sleep(ahead)
                now = time.perf_counter()
        if now >= self._next:
            self._next = now + p.period
            self.publish(cycle)

    def on_end(self, end: End) -> None:
        self._next_map = 0.0
        self.publish(end)
        if self.enabled:
            self._guard(self.vis.window.drain)

    def publish(self, now: Moment) -> None:
        """Send what changed since the last publish (the run as it is ``now``)."""
        if self.enabled and self.scene is not None:
            self._guard(self._publish, now)

    def _publish(self, now: Moment) -> None:
        scene, root = self.scene, self.vis[ROOT]
        assert scene is not None
        self.vis.window.drain(wait=False)
        clock = time.perf_counter()
        with_maps = clock >= self._next_map
        if with_maps:
            self._next_map = clock + self.params.map_period
        frame = scene.frame(now, "active" if with_maps else "none")
        scene.require(self.vis, frame)
        places, visible = scene.state(frame)
        for path, place in places.items():
            if self._sent_places.get(path) != place:
                root[path].set_transform(placement_matrix(place))
                self._sent_places[path] = place
        for path, on in visible.items():
            if self._sent_visible.get(path, True) != on:
                root[path].set_property("visible", on)
                self._sent_visible[path] = on
        self._publish_trail()
        self.publishes += 1

    def _publish_trail(self) -> None:
        """Send the trail's new points as one new piece; delete the oldest beyond the limit."""
        limit = self.params.trail_points
        if limit == 0 or len(self._trail) < 2 or self.scene is None:
            return
        points, self._trail = self._trail, self._trail[-1:]
        self.scene.trail_piece(self.vis, self._piece_key, points)
        self._pieces.append((self._piece_key, len(points)))
        self._piece_points += len(points)
        self._piece_key += 1
        while self._piece_points > limit and len(self._pieces) > 1:
            key, n = self._pieces.popleft()
            self.vis[ROOT][f"world/trail/{key}"].delete()
            self._piece_points -= n

    def _guard(self, fn: Any, *args: Any) -> None:
        """Run one publishing step; a server that stops answering turns the viewer off."""
        try:
            fn(*args)
        except zmq.ZMQError as exc:
            self.enabled = False
            print(f"viewer: meshcat server stopped answering ({exc}); viewing off",
                  file=sys.stderr)


@contextlib.contextmanager
def live_viewer(params: ViewerParams | None = None, host: str | None = None
                ) -> Iterator[MeshcatViewer]:
    """A running meshcat server (web page on ``host``, default 127.0.0.1) and its viewer observer.

    The server stops however the block ends; SIGTERM and SIGHUP end the block cleanly.
    """
    params = params or ViewerParams()
    server = MeshcatServer(params.timeout, LOOPBACK if host is None else host)
    with exit_on_signals():
        try:
            vis = server.start()
            yield MeshcatViewer(vis, params, url=server.url)
        finally:
            server.stop()
