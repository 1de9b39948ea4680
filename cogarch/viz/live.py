"""The live viewer: a meshcat server the run owns, and an observer that publishes to it.

The server is a subprocess in its own session (so a Ctrl-C in the terminal reaches
only the CLI); :class:`MeshcatServer` stops it by its pid on every way out, and on
Linux the kernel kills it if the CLI itself is killed. The observer looks at the
run every ``check_every`` cycles and publishes at most once per ``period`` seconds,
sending only the transforms and visibilities that changed.
"""

from __future__ import annotations

import contextlib
import os
import selectors
import signal
import socket
import statistics
import subprocess
import sys
import time
import tomllib
from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from types import FrameType
from typing import Any

import meshcat
import umsgpack
import zmq

from cogarch.errors import CogarchError, ConfigError
from cogarch.observers import Observer
from cogarch.params import Params, param
from cogarch.viz.scene import ROOT, Placement, Scene, anonymise_ids, placement_matrix

__all__ = [
    "ViewerParams",
    "MeshcatServer",
    "MeshcatViewer",
    "live_viewer",
    "exposure_warning",
    "viewer_params",
    "serve_until_interrupted",
    "viewer_speed",
]


LOOPBACK = "127.0.0.1"
"""Where the viewer listens unless ``--host`` says otherwise (cogarch.viz.meshcat_server)."""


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


def _die_with_parent() -> None:
    """In the server's child process: ask Linux for SIGKILL when the CLI dies."""
    import ctypes

    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


class PipelinedWindow:
    """A meshcat window that does not wait for each reply: commands go out back to back.

    meshcat's own window waits for the server's answer to every command (about
    0.4 ms each); a DEALER socket lets a whole publish go out at once, and the
    answers are collected later. Past ``max_pending`` unanswered commands it
    waits (at most ``timeout`` seconds), so a slow server cannot pile up memory.
    """

    def __init__(self, zmq_url: str, timeout: float, max_pending: int = 2000) -> None:
        self.socket: zmq.Socket[bytes] = zmq.Context.instance().socket(zmq.DEALER)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.connect(zmq_url)
        self.timeout_ms = int(timeout * 1000)
        self.max_pending = max_pending
        self.pending = 0

    def send(self, command: Any) -> None:
        """Send one meshcat command without waiting for its answer (object ids anonymised)."""
        data = command.lower()
        if data["type"] == "set_object":
            anonymise_ids(data)
        frames = [b"", data["type"].encode(), data["path"].encode(), umsgpack.packb(data)]
        self.socket.send_multipart(frames)
        self.pending += 1
        if self.pending >= self.max_pending:
            self.drain(self.max_pending // 2)

    def drain(self, down_to: int = 0, wait: bool = True) -> None:
        """Collect answers until ``down_to`` are pending; without ``wait`` only those arrived."""
        while self.pending > down_to:
            if not self.socket.poll(self.timeout_ms if wait else 0):
                if wait:
                    late = f"no answer from the meshcat server in {self.timeout_ms} ms"
                    raise zmq.ZMQError(msg=late)
                return
            self.socket.recv_multipart()
            self.pending -= 1

    def close(self) -> None:
        """Close the socket (pending answers are dropped)."""
        self.socket.close(linger=0)


def _check_host(host: str) -> None:
    """Refuse an address this machine cannot listen on, in one line, before starting the server."""
    if not host.strip():
        raise CogarchError(f"--host {host!r}: give an address (0.0.0.0 for every interface)")
    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
        family, kind, proto, _, address = infos[0]
        with socket.socket(family, kind, proto) as probe:
            probe.bind(address)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise CogarchError(f"--host {host!r}: cannot listen there ({reason})") from None


class MeshcatServer:
    """A meshcat ZeroMQ + web server subprocess, started by ``start`` and stopped by pid.

    Its web server listens on ``host`` only (127.0.0.1 unless asked otherwise).
    """

    def __init__(self, timeout: float = 10.0, host: str = LOOPBACK) -> None:
        self.timeout = timeout
        self.host = host
        self.proc: subprocess.Popen[bytes] | None = None
        self.url = ""
        self.zmq_url = ""
        self.window: PipelinedWindow | None = None

    @property
    def pid(self) -> int | None:
        """The server's process id while it runs."""
        return self.proc.pid if self.proc is not None else None

    def start(self) -> meshcat.Visualizer:
        """Start the server and return a visualizer connected to it."""
        _check_host(self.host)
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "cogarch.viz.meshcat_server", "--host", self.host],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None,
        )
        lines = self._read_lines(2)
        values = dict(line.split("=", 1) for line in lines if "=" in line)
        self.zmq_url, self.url = values.get("zmq_url", ""), values.get("web_url", "")
        if not self.zmq_url or not self.url:
            self.stop()
            raise CogarchError(f"meshcat server did not start (it said {lines!r})")
        self.window = PipelinedWindow(self.zmq_url, self.timeout)
        return meshcat.Visualizer(window=self.window)

    def _read_lines(self, count: int) -> list[str]:
        """The server's first ``count`` stdout lines, or fewer if it dies or times out."""
        assert self.proc is not None and self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        data = b""
        deadline = time.monotonic() + self.timeout
        with selectors.DefaultSelector() as sel:
            sel.register(fd, selectors.EVENT_READ)
            while data.count(b"\n") < count and time.monotonic() < deadline:
                if not sel.select(timeout=max(0.0, deadline - time.monotonic())):
                    break
                chunk = os.read(fd, 4096)
                if not chunk:
                    break
                data += chunk
        return [line.strip() for line in data.decode("utf-8", "replace").splitlines()[:count]]

    def stop(self) -> None:
        """Stop the server (its whole process group) and wait for it; safe to call twice."""
        if self.window is not None:
            self.window.close()
            self.window = None
        proc, self.proc = self.proc, None
        if proc is None:
            return
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=3)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=3)
        if proc.stdout is not None:
            proc.stdout.close()

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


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

    def on_start(self, runner: Any) -> None:
        contexts = getattr(getattr(runner.controller, "contexts", None), "contexts", None)
        shapes_of = getattr(runner.body, "visual_shapes", None)
        shapes = shapes_of() if shapes_of is not None else None
        self.scene = Scene(runner.arena, contexts, shapes, self.params.field_cells)
        self._sent_places, self._sent_visible = {}, {}
        self._pieces.clear()
        self._piece_points = 0
        x, y, _ = runner.body.pose
        self._trail = [(float(x), float(y))]
        self._left = self.params.check_every
        self._t0, self._c0 = time.perf_counter(), runner.cycle
        self._next = self._next_map = 0.0
        self._guard(self.scene.build, self.vis)

    def on_cycle(self, runner: Any) -> None:
        self._left -= 1
        if self._left:
            return
        p = self.params
        self._left = p.check_every
        x, y, _ = runner.body.pose
        self._trail.append((x, y))
        now = time.perf_counter()
        if p.max_cps:
            ahead = (runner.cycle - self._c0) / p.max_cps - (now - self._t0)
            if ahead > 0:
                time.sleep(ahead)
                now = time.perf_counter()
        if now >= self._next:
            self._next = now + p.period
            self.publish(runner)

    def on_end(self, runner: Any, result: Any) -> None:
        self._next_map = 0.0
        self.publish(runner)
        if self.enabled:
            self._guard(self.vis.window.drain)

    def publish(self, runner: Any) -> None:
        """Send what changed since the last publish."""
        if self.enabled and self.scene is not None:
            self._guard(self._publish, runner)

    def _publish(self, runner: Any) -> None:
        scene, root = self.scene, self.vis[ROOT]
        assert scene is not None
        self.vis.window.drain(wait=False)
        now = time.perf_counter()
        with_map = now >= self._next_map
        if with_map:
            self._next_map = now + self.params.map_period
        snap = scene.snapshot(runner, with_map)
        scene.require(self.vis, snap)
        places, visible = scene.state(snap)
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


def exposure_warning(host: str | None) -> str | None:
    """The warning line for a viewer served beyond this machine (None on loopback)."""
    if host is None or host in ("localhost", "::1") or host.startswith("127."):
        return None
    return (f"warning: --host {host}: the viewer is served beyond this machine; "
            "anyone who can reach this address can watch the run")


def _exit_on_signal(signum: int, frame: FrameType | None) -> None:
    """Turn SIGTERM/SIGHUP into SystemExit so that ``finally`` blocks stop the server."""
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def live_viewer(params: ViewerParams | None = None, host: str | None = None
                ) -> Iterator[MeshcatViewer]:
    """A running meshcat server (web page on ``host``, default 127.0.0.1) and its viewer observer.

    The server stops however the block ends.
    """
    params = params or ViewerParams()
    server = MeshcatServer(params.timeout, LOOPBACK if host is None else host)
    handlers: dict[int, Any] = {}
    for sig in (signal.SIGTERM, signal.SIGHUP):
        with contextlib.suppress(ValueError):  # not the main thread: leave signals alone
            handlers[sig] = signal.signal(sig, _exit_on_signal)
    try:
        vis = server.start()
        yield MeshcatViewer(vis, params, url=server.url)
    finally:
        server.stop()
        for signum, handler in handlers.items():
            signal.signal(signum, handler)


def serve_until_interrupted(message: str = "", poll: float = 0.5) -> None:
    """Print ``message``, then block until Ctrl-C (or SIGTERM under ``live_viewer``)."""
    with contextlib.suppress(KeyboardInterrupt):
        if message:
            print(message, flush=True)
        while True:
            time.sleep(poll)


def viewer_speed(cycles: int = 20_000, repeats: int = 3, body: str = "kinematic") -> dict[str, Any]:
    """Cycles/s of the full agent with and without the live viewer attached (no browser)."""
    from cogarch.build import build_runner
    from cogarch.config import load_config

    config = load_config(None, [f'body.kind="{body}"', f"run.max_cycles={cycles}"])

    def measure(observers: list[Observer]) -> float:
        result = build_runner(config, observers=observers).run(config.run.max_cycles)
        return result.cycles / result.wall_s

    plain: list[float] = []
    viewed: list[float] = []
    publishes = 0
    with live_viewer() as viewer:
        for r in range(repeats):
            for kind in (("plain", "viewed") if r % 2 == 0 else ("viewed", "plain")):
                if kind == "plain":
                    plain.append(measure([]))
                else:
                    viewed.append(measure([viewer]))
                    publishes += viewer.publishes
                    viewer.publishes = 0
    agent, with_viewer = statistics.median(plain), statistics.median(viewed)
    return {
        "viewer_agent_cps": round(with_viewer),
        "viewer_plain_agent_cps": round(agent),
        "viewer_ratio": round(with_viewer / agent, 3),
        "viewer_publishes_per_run": round(publishes / repeats, 1),
        "viewer_cycles": cycles,
        "viewer_body": body,
    }
