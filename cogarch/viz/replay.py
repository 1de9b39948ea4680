"""The replay: a recording observer and the self-contained ``replay.html`` it writes.

Recording is cheap per cycle: the observer looks at the run every ``sample_every``
cycles (doubling the interval whenever it holds twice the frames it needs), reading
the agent's snapshot without map content, and copies every level's running map
every ``map_every`` cycles or when another map takes over (a copy equal to the map's
last is not kept; every map is copied once at the start). Samples never hold a map;
the copies are kept apart, and a map's copies are halved (first and latest kept) when
it has ``2 * map_frames`` of them or all copies hold more than ``map_entries`` nodes
and edges, so what a run of any length keeps is bounded. ``state()`` and
``restore()`` carry all of it through a checkpoint, so a resumed run's replay is a
straight run's. At the end the samples are thinned to ``frames``, each shown with
the latest copy of its running maps and of every pinned map, and turned into a
meshcat animation in a page that plays from ``file://``; ``serve_replay`` serves it
on localhost.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.compose.rundir import write_atomic
from cogarch.core.errors import CheckpointError, ConfigError
from cogarch.core.fields import Fields
from cogarch.core.params import Params, param
from cogarch.run.observers import Observer, RunSetup
from cogarch.viz.firing_places import FiringPlaces
from cogarch.viz.frame import Frame, MapFrame
from cogarch.viz.recording_state import copy_from, copy_state, frame_from, frame_state, pairs
from cogarch.viz.recording_upgrade import is_old_recording, upgrade_recording
from cogarch.viz.replay_page import replay_html
from cogarch.viz.replay_server import check_replay_folder, serve_replay
from cogarch.viz.scene import Scene, scene_of

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, End, Moment, Start

__all__ = ["ReplayParams", "ReplayRecorder", "replay_html", "serve_replay", "check_replay_folder"]


@dataclass(frozen=True)
class ReplayParams(Params):
    """How densely a run is recorded and how long its replay is."""

    prefix = "replay"

    sample_every: int = param(20, lo=1, hi=1_000_000_000,
                              doc="cycles between samples (doubles as the run grows)")
    map_every: int = param(500, lo=1, hi=1_000_000_000,
                           doc="cycles between copies of the running maps")
    frames: int = param(3000, lo=2, hi=100_000,
                        doc="animation frames at most (sanity limit: about an hour at 30 fps)")
    map_frames: int = param(400, lo=2, hi=10_000, doc="copies kept per map at most")
    map_entries: int = param(
        60_000, lo=1, hi=10_000_000, doc="nodes + edges kept over all map copies (halved past "
        "it; each map keeps at least 2 copies; sanity limit: ten million)",
    )
    fps: int = param(30, lo=1, hi=240, doc="frames per second of the replay")
    trail_frames: int = param(300, lo=0, hi=100_000,
                              doc="frames a trail piece stays visible (0: no trail)")
    trail_pieces: int = param(150, lo=1, hi=10_000,
                              doc="trail pieces at most (each one polyline)")
    field_cells: int = param(40, lo=2, hi=400, doc="cells per side of the evaluation surface")


class ReplayRecorder(Observer):
    """Records a run for its replay; ``html()`` builds the page, ``on_end`` writes ``path``.

    Chosen by name (``--observer replay``) it writes ``replay.html`` into the run's
    ``--out`` folder, in place of the one ``--out`` writes with default parameters.
    """

    def __init__(self, path: Path | None = None, params: ReplayParams | None = None,
                 write: Callable[[Path, str], None] | None = None) -> None:
        self.path = path
        self.params = params or ReplayParams()
        self.write = write or write_atomic
        self.scene: Scene | None = None
        self.samples: list[Frame] = []
        self.maps: dict[str, list[tuple[int, MapFrame]]] = {}
        self.every = self.params.sample_every
        self._entries: dict[str, int] = {}
        self._left = 1
        self._next_map = 0
        self._copied: tuple[tuple[str, str], ...] = ()  # the running maps at the last copy
        self._restored: dict[tuple[str, int], np.ndarray] | None = None  # fields, until on_start
        self._restored_places: FiringPlaces | None = None  # likewise
        self._backfill = False  # restored from an older recording: copy the maps it lacks

    def setup(self, run: RunSetup) -> None:
        if run.folder is None:
            raise ConfigError("the replay is written into the run folder: give --out DIR")
        self.path = run.folder / "replay.html"

    def on_start(self, start: Start) -> None:
        self.scene = scene_of(start, self.params.field_cells)
        if self._restored is not None:  # a resumed run goes on with what was recorded
            self.scene.fields, self._restored = self._restored, None
            if self._restored_places is not None:
                self.scene.places, self._restored_places = self._restored_places, None
            if self._backfill:
                first = self.scene.frame(start, "all")
                for content in first.maps:
                    if content.name not in self.maps:
                        self._keep_map(first.cycle, content)
            return
        self.samples, self.maps = [], {}
        self.every, self._entries = self.params.sample_every, {}
        self._left, self._next_map, self._copied = 1, 0, ()
        first = self.scene.frame(start, "all")  # every map as it starts
        for content in first.maps:
            self._keep_map(first.cycle, content)
        self._sample(start)

    def on_cycle(self, cycle: Cycle) -> None:
        self._left -= 1
        if not self._left:
            self._left = self.every
            self._sample(cycle)

    def on_end(self, end: End) -> None:
        self._next_map = 0
        self._sample(end)
        if self.path is not None:
            self.write(self.path, self.html())

    def _sample(self, now: Moment) -> None:
        """Keep a frame without map content; copy the running maps when due or when they change."""
        scene = self.scene
        assert scene is not None
        scene.track(now)
        frame = scene.frame(now, "none")
        if frame.active and (frame.active != self._copied or now.cycle >= self._next_map):
            for content in scene.frame(now, "active").maps:
                self._keep_map(frame.cycle, content)
            self._copied, self._next_map = frame.active, now.cycle + self.params.map_every
        self.samples.append(frame)  # without content: the copies alone hold maps
        if len(self.samples) >= 2 * self.params.frames:
            self.samples = self.samples[::2]
            self.every *= 2

    def _keep_map(self, cycle: int, content: MapFrame) -> None:
        """Keep a copy of a map unless it is its last copy's; halve a map's copies past a bound."""
        name = content.name
        kept = self.maps.setdefault(name, [])
        if kept and kept[-1][1] == content:
            return
        kept.append((cycle, content))
        self._entries[name] = self._entries.get(name, 0) + content.size
        if len(kept) >= 2 * self.params.map_frames:
            self._halve(name)
        while sum(self._entries.values()) > self.params.map_entries:
            heavy = max(self.maps, key=lambda m: self._entries[m] if len(self.maps[m]) > 2 else -1)
            if len(self.maps[heavy]) <= 2:
                break
            self._halve(heavy)

    def _halve(self, name: str) -> None:
        """Drop every other copy of map ``name``, keeping its first and latest."""
        kept = self.maps[name]
        kept[:] = kept[::2] if len(kept) % 2 else [*kept[:-1:2], kept[-1]]
        self._entries[name] = sum(c.size for _, c in kept)

    def state(self) -> dict[str, Any]:
        """Everything recorded so far, for a checkpoint: samples, map copies, fields, where each
        prototype of a map of readings fired, counters."""
        assert self.scene is not None
        return {
            "every": self.every,
            "left": self._left,
            "next_map": self._next_map,
            "copied": dict(self._copied),
            "samples": [frame_state(s) for s in self.samples],
            "maps": {name: [copy_state(cycle, c) for cycle, c in kept]
                     for name, kept in self.maps.items()},
            "fields": [{"name": name, "version": version, "values": grid}
                       for (name, version), grid in self.scene.fields.items()],
            "places": self.scene.places.state(),
        }

    def restore(self, f: Fields) -> None:
        """Go on recording from a checkpoint's :meth:`state` (checked; applied at ``on_start``).

        A recording of the older form is read as this one's; the maps it lacks (the
        sensor maps) are copied when the resumed run starts.
        """
        self._backfill = is_old_recording(f.data)
        if self._backfill:
            f = Fields(upgrade_recording(f.data), f.where)
        every = f.integer("every", 1)
        left = f.integer("left", 1)
        if left > every:
            raise CheckpointError(f"checkpoint {f.where}.left: {left} is more than every {every}")
        side = self.params.field_cells + 1
        fields = {}
        for g in f.tables("fields"):
            fields[(g.text("name"), g.integer("version"))] = g.array("values", (side, side))
        samples = [frame_from(s) for s in f.tables("samples")]
        m = f.sub("maps")
        maps = {name: [copy_from(c, name) for c in m.tables(name)] for name in m.data}
        for where, cycles in (("samples", [s.cycle for s in samples]),
                              *((f"maps.{n}", [c for c, _ in k]) for n, k in maps.items())):
            if cycles != sorted(cycles):
                raise CheckpointError(f"checkpoint {f.where}.{where}: not in cycle order")
        self.every, self._left = every, left
        self._next_map, self._copied = f.integer("next_map", 0), pairs(f.sub("copied"), "text")
        self.samples, self.maps, self._restored = samples, maps, fields
        self._restored_places = FiringPlaces()
        if f.data.get("places") is not None:  # older recordings have none
            self._restored_places.restore(f.sub("places"))
        self._entries = {name: sum(c.size for _, c in kept) for name, kept in maps.items()}

    def html(self) -> str:
        """The replay page of what was recorded."""
        assert self.scene is not None
        return replay_html(self.scene, self.samples, self.maps, self.params)
