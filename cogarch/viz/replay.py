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

import bisect
import contextlib
import dataclasses
import errno
import http.server
import io
import os
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import meshcat
import numpy as np

from cogarch.checkpoint.fields import Fields
from cogarch.errors import CheckpointError, CogarchError, ConfigError
from cogarch.levels.snapshot import SPACES
from cogarch.observers import Observer, RunSetup
from cogarch.params import Params, param
from cogarch.rundir import write_atomic
from cogarch.viz.frame import PINNED, Frame, MapFrame, Placement, placement_matrix
from cogarch.viz.offline import OfflineWindow
from cogarch.viz.recording_upgrade import is_old_recording, upgrade_recording
from cogarch.viz.scene import ROOT, Scene

if TYPE_CHECKING:
    from cogarch.runner import Runner, RunResult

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
        self._backfill = False  # restored from an older recording: copy the maps it lacks

    def setup(self, run: RunSetup) -> None:
        if run.folder is None:
            raise ConfigError("the replay is written into the run folder: give --out DIR")
        self.path = run.folder / "replay.html"

    def on_start(self, runner: Runner) -> None:
        shapes_of = getattr(runner.body, "visual_shapes", None)
        shapes = shapes_of() if shapes_of is not None else None
        self.scene = Scene(runner.arena, shapes, self.params.field_cells)
        if self._restored is not None:  # a resumed run goes on with what was recorded
            self.scene.fields, self._restored = self._restored, None
            if self._backfill:
                start = self.scene.frame(runner, "all")
                for content in start.maps:
                    if content.name not in self.maps:
                        self._keep_map(start.cycle, content)
            return
        self.samples, self.maps = [], {}
        self.every, self._entries = self.params.sample_every, {}
        self._left, self._next_map, self._copied = 1, 0, ()
        start = self.scene.frame(runner, "all")  # every map as it starts
        for content in start.maps:
            self._keep_map(start.cycle, content)
        self._sample(runner)

    def on_cycle(self, runner: Runner) -> None:
        self._left -= 1
        if not self._left:
            self._left = self.every
            self._sample(runner)

    def on_end(self, runner: Runner, result: RunResult) -> None:
        self._next_map = 0
        self._sample(runner)
        if self.path is not None:
            self.write(self.path, self.html())

    def _sample(self, runner: Runner) -> None:
        """Keep a frame without map content; copy the running maps when due or when they change."""
        scene = self.scene
        assert scene is not None
        frame = scene.frame(runner, "none")
        if frame.active and (frame.active != self._copied or runner.cycle >= self._next_map):
            for content in scene.frame(runner, "active").maps:
                self._keep_map(frame.cycle, content)
            self._copied, self._next_map = frame.active, runner.cycle + self.params.map_every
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
        """Everything recorded so far, for a checkpoint: samples, map copies, fields, counters."""
        assert self.scene is not None
        return {
            "every": self.every,
            "left": self._left,
            "next_map": self._next_map,
            "copied": dict(self._copied),
            "samples": [_frame_state(s) for s in self.samples],
            "maps": {name: [_copy_state(cycle, c) for cycle, c in kept]
                     for name, kept in self.maps.items()},
            "fields": [{"name": name, "version": version, "values": grid}
                       for (name, version), grid in self.scene.fields.items()],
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
        samples = [_frame_of(s) for s in f.tables("samples")]
        m = f.sub("maps")
        maps = {name: [_copy_of(c, name) for c in m.tables(name)] for name in m.data}
        for where, cycles in (("samples", [s.cycle for s in samples]),
                              *((f"maps.{n}", [c for c, _ in k]) for n, k in maps.items())):
            if cycles != sorted(cycles):
                raise CheckpointError(f"checkpoint {f.where}.{where}: not in cycle order")
        self.every, self._left = every, left
        self._next_map, self._copied = f.integer("next_map", 0), _pairs(f.sub("copied"), "text")
        self.samples, self.maps, self._restored = samples, maps, fields
        self._entries = {name: sum(c.size for _, c in kept) for name, kept in maps.items()}

    def html(self) -> str:
        """The replay page of what was recorded."""
        assert self.scene is not None
        return replay_html(self.scene, self.samples, self.maps, self.params)


def _frame_state(frame: Frame) -> dict[str, Any]:
    """A frame without map content as JSON-able data."""
    return {
        "cycle": frame.cycle,
        "pose": list(frame.pose),
        "links": None if frame.links is None else {
            name: {"position": list(p.position), "quaternion": list(p.quaternion),
                   "scale": list(p.scale)}
            for name, p in frame.links.items()
        },
        "context": frame.context,
        "field": None if frame.field is None else {"name": frame.field[0],
                                                  "version": frame.field[1]},
        "firing": dict(frame.firing),
        "active": dict(frame.active),
    }


def _pairs(f: Fields, kind: str) -> tuple[tuple[str, Any], ...]:
    """A table of names to integers (``kind`` "integer") or to texts, in its order, checked."""
    read = f.integer if kind == "integer" else f.text
    return tuple((str(key), read(key)) for key in f.data)


def _frame_of(f: Fields) -> Frame:
    """The frame :func:`_frame_state` gave, every field checked."""
    links = None
    if f.given("links"):
        lf = f.sub("links")
        links = {}
        for name in lf.data:
            p = lf.sub(name)
            links[name] = Placement(tuple(p.numbers("position", 3)),
                                    tuple(p.numbers("quaternion", 4)), tuple(p.numbers("scale", 3)))
    field = None
    if f.given("field"):
        ff = f.sub("field")
        field = (ff.text("name"), ff.integer("version"))
    return Frame(
        cycle=f.integer("cycle", 0), pose=tuple(f.numbers("pose", 3)),  # type: ignore[arg-type]
        links=links, context=f.optional_text("context"), field=field,
        firing=_pairs(f.sub("firing"), "integer"), active=_pairs(f.sub("active"), "text"),
    )


def _copy_state(cycle: int, content: MapFrame) -> dict[str, Any]:
    """A map copy as JSON-able data: nodes (id, x, y) and edges (u, v, reliability) as arrays."""
    return {
        "cycle": cycle,
        "level": content.level,
        "space": content.space,
        "nodes": np.array(content.nodes, dtype=float).reshape(-1, 3),
        "edges": np.array(content.edges, dtype=float).reshape(-1, 3),
    }


def _copy_of(f: Fields, name: str) -> tuple[int, MapFrame]:
    """The map copy :func:`_copy_state` gave, every field checked."""
    n, e = f.array("nodes", (-1, 3)), f.array("edges", (-1, 3))
    for key, ids in (("nodes", n[:, :1]), ("edges", e[:, :2])):
        if not np.array_equal(ids, ids.round()):
            raise CheckpointError(f"checkpoint {f.where}.{key}: node ids are not integers")
    space = f.text("space")
    if space not in SPACES:
        raise CheckpointError(f"checkpoint {f.where}.space: {space!r} is none of {SPACES}")
    nodes = tuple((int(i), float(x), float(y)) for i, x, y in n)
    edges = tuple((int(u), int(v), float(w)) for u, v, w in e)
    return f.integer("cycle", 0), MapFrame(f.text("level"), name, space, nodes, edges)


class _Track:
    """One animated property, keyed only where its value changes (three.js interpolates between)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.times: list[int] = []
        self.values: list[Any] = []

    def add(self, frame: int, value: Any) -> None:
        """Key ``value`` at ``frame`` if it differs from the last key."""
        if self.values and self.values[-1] == value:
            return
        self.times.append(frame)
        self.values.append(value)

    def lower(self, name: str, last: int) -> dict[str, Any]:
        """The track as three.js parses it, held to frame ``last``."""
        times, values = list(self.times), list(self.values)
        if times[-1] < last:
            times.append(last)
            values.append(values[-1])
        flat = values if self.kind == "bool" else [v for value in values for v in value]
        return {"name": name, "type": self.kind, "times": times, "values": flat}


class _SetAnimation:
    """meshcat's set_animation command with compact typed-array tracks."""

    def __init__(self, clips: dict[str, list[dict[str, Any]]], fps: int) -> None:
        self.clips = clips
        self.fps = fps

    def lower(self) -> dict[str, Any]:
        """The command as meshcat's viewer reads it (tracks as flat times and values)."""
        return {
            "type": "set_animation",
            "path": "",
            "options": {"play": True, "repetitions": 1},
            "animations": [
                {"path": f"/meshcat/{ROOT}/{path}",
                 "clip": {"fps": self.fps, "name": "default", "tracks": tracks}}
                for path, tracks in self.clips.items()
            ],
        }


def _thin(items: Sequence[Any], most: int) -> list[Any]:
    """At most ``most`` items, evenly spread, first and last kept."""
    if len(items) <= most:
        return list(items)
    idx = np.unique(np.linspace(0, len(items) - 1, most).round().astype(int))
    return [items[i] for i in idx]


def _with_maps(frame: Frame, maps: dict[str, list[tuple[int, MapFrame]]],
               cycles: dict[str, list[int]]) -> Frame:
    """``frame`` with the latest copy, at or before it, of every pinned map and running map."""
    running = {name for _, name in frame.active}
    attached = []
    for name, kept in maps.items():
        if kept[0][1].space not in PINNED and name not in running:
            continue
        i = bisect.bisect_right(cycles[name], frame.cycle) - 1
        if i >= 0:
            attached.append(kept[i][1])
    return dataclasses.replace(frame, maps=tuple(attached))


def replay_html(scene: Scene, samples: Sequence[Frame],
                maps: dict[str, list[tuple[int, MapFrame]]], params: ReplayParams) -> str:
    """Build the scene and its animation from recorded samples; return the page."""
    window = OfflineWindow()
    vis = meshcat.Visualizer(window=window)
    scene.build(vis)
    cycles = {name: [c for c, _ in kept] for name, kept in maps.items()}
    frames = [_with_maps(s, maps, cycles) for s in _thin(samples, params.frames)]
    tracks: dict[str, dict[str, _Track]] = {}

    def track(path: str, prop: str, kind: str) -> _Track:
        props = tracks.setdefault(path, {})
        if prop not in props:
            props[prop] = _Track(kind)
        return props[prop]

    for f, frame in enumerate(frames):
        scene.require(vis, frame)  # slots follow the maps frame by frame, as live
        places, visible = scene.state(frame)
        for path, p in places.items():
            track(path, ".position", "vector3").add(f, p.position)
            track(path, ".quaternion", "quaternion").add(f, p.quaternion)
            track(path, ".scale", "vector3").add(f, p.scale)
        for path, on in visible.items():
            shown = track(path, ".visible", "bool")
            if not shown.times and f > 0:  # built after the first frame: hidden until then
                shown.add(0, False)
            shown.add(f, on)
    root = vis[ROOT]
    for path, props in tracks.items():  # the scene as at the first frame, animated or not
        if ".position" in props:
            first = Placement(*(props[k].values[0] for k in (".position", ".quaternion", ".scale")))
            root[path].set_transform(placement_matrix(first))
        if ".visible" in props:
            root[path].set_property("visible", props[".visible"].values[0])
    if params.trail_frames:
        _trail(scene, vis, samples, frames, params, track)
    last = len(frames) - 1
    if last > 0:
        clips = {
            path: [t.lower(name, last) for name, t in props.items()]
            for path, props in tracks.items()
            if any(len(t.times) > 1 for t in props.values())
        }
        window.send(_SetAnimation(clips, params.fps))
    return window.html(params.fps)


def _trail(scene: Scene, vis: meshcat.Visualizer, samples: Sequence[Frame],
           frames: Sequence[Frame], params: ReplayParams,
           track: Callable[[str, str, str], _Track]) -> None:
    """Trail pieces drawn from every sample, each shown from its last frame for a while."""
    cycles = [s.cycle for s in samples]
    step = max(1, -(-len(frames) // params.trail_pieces))
    for k, start in enumerate(range(0, len(frames) - 1, step)):
        end = min(start + step, len(frames) - 1)
        lo = bisect.bisect_left(cycles, frames[start].cycle)
        hi = bisect.bisect_right(cycles, frames[end].cycle)
        points = [(s.pose[0], s.pose[1]) for s in samples[lo:hi]]
        if len(points) < 2:
            continue
        scene.trail_piece(vis, k, points)
        path = f"world/trail/{k}"
        vis[ROOT][path].set_property("visible", False)
        t = track(path, ".visible", "bool")
        t.add(0, False)
        t.add(end, True)
        if end + params.trail_frames < len(frames) - 1:
            t.add(end + params.trail_frames, False)


class _Handler(http.server.BaseHTTPRequestHandler):
    """Serves one page, ``replay.html`` of ``folder``, at ``/`` and ``/replay.html``; nothing else.

    The page is self-contained, so every other path is 404: no listing, no other
    file. The page is read only if its real path (symlinks resolved) is in the folder,
    and it is sent in chunks of :data:`CHUNK` bytes, so that a request holds no more of
    it in memory whatever its size.
    """

    folder: Path

    def do_GET(self) -> None:
        self._answer(body=True)

    def do_HEAD(self) -> None:
        self._answer(body=False)

    def _answer(self, body: bool) -> None:
        page = _page_of(self.folder) if self.path.split("?", 1)[0] in _PAGE_PATHS else None
        source = _open(page) if page is not None else None
        if source is None:
            self.send_error(404, "only the replay page is served here")
            return
        with source:
            size = os.fstat(source.fileno()).st_size  # of the file opened, if it is replaced
            self.send_response(200)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(size))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            if body:
                _send(source, self.wfile, size)

    def log_message(self, format: str, *args: Any) -> None:
        """No request log on stderr."""


_PAGE_PATHS = ("/", "/replay.html")

CHUNK = 1 << 16
"""Bytes of the page read and sent at a time (64 KiB)."""


def _open(page: Path) -> BinaryIO | None:
    """``page`` opened for reading, or None if it cannot be (it went away meanwhile)."""
    try:
        return page.open("rb")
    except OSError:
        return None


def _send(source: BinaryIO, out: io.BufferedIOBase, size: int) -> None:
    """Copy ``size`` bytes of ``source`` to ``out``, :data:`CHUNK` at a time (fewer if it ends)."""
    left = size
    while left > 0:
        chunk = source.read(min(CHUNK, left))
        if not chunk:
            return
        out.write(chunk)
        left -= len(chunk)


def _page_of(folder: Path) -> Path | None:
    """``folder/replay.html``'s real path if it is a file that lies inside ``folder``."""
    root = folder.resolve()
    page = (folder / "replay.html").resolve()
    if not page.is_relative_to(root) or not page.is_file():
        return None
    return page


def check_replay_folder(folder: Path) -> None:
    """Refuse, in one line, a folder without a servable replay page."""
    page = folder / "replay.html"
    if not page.is_file():
        raise CogarchError(f"{folder}: no replay.html (cogarch run --out {folder} writes one)")
    if _page_of(folder) is None:
        raise CogarchError(f"{page}: links to {page.resolve()}, outside the folder; not served")


@contextlib.contextmanager
def serve_replay(folder: Path, port: int = 0, host: str = "127.0.0.1"
                 ) -> Iterator[tuple[str, http.server.ThreadingHTTPServer]]:
    """Serve ``folder``'s replay page on ``host``; yield the URL, then shut down."""
    check_replay_folder(folder)
    handler = type("Handler", (_Handler,), {"folder": Path(folder)})
    try:
        server = http.server.ThreadingHTTPServer((host, port), handler)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise CogarchError(f"port {port} on {host} is in use (--port 0 picks a free one)"
                               ) from None
        raise CogarchError(f"cannot listen on {host} port {port}: {exc.strerror or exc}") from None
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://{host}:{server.server_address[1]}/replay.html", server
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)
