"""``cogarch replay`` serves one page and nothing else; replay.html is the same for one seed;
the recorder stays bounded and reads an older recording."""

from __future__ import annotations

import base64
import re
import socket
import subprocess
import sys
import tracemalloc
import uuid
from pathlib import Path
from types import SimpleNamespace
from typing import Any, BinaryIO
from urllib.error import HTTPError
from urllib.request import urlopen

import numpy as np
import pytest
import umsgpack

from cogarch.compose.config import load_config
from cogarch.core.errors import CogarchError
from cogarch.core.fields import Fields
from cogarch.levels.snapshot import AgentView, Detail, LevelView, MapView, wanted
from cogarch.viz.replay import ReplayParams, ReplayRecorder, serve_replay

CLI = [str(Path(sys.executable).with_name("cogarch"))]
PAGE = b"<!DOCTYPE html><title>the replay</title>"


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """A run folder with its page, another file, a subfolder and a link out of it."""
    run = tmp_path / "run"
    (run / "sub").mkdir(parents=True)
    (run / "replay.html").write_bytes(PAGE)
    (run / "summary.json").write_text("{}")
    (run / "sub" / "other.html").write_text("other")
    (tmp_path / "secret.txt").write_text("secret")
    (run / "link.txt").symlink_to(tmp_path / "secret.txt")
    (run / "sub" / "up").symlink_to(tmp_path)
    return run


def status(url: str) -> tuple[int, bytes]:
    try:
        with urlopen(url, timeout=10) as answer:
            return answer.status, answer.read()
    except HTTPError as exc:
        return exc.code, b""


def test_only_the_replay_page_is_served(folder: Path) -> None:
    with serve_replay(folder) as (url, _):
        base = url.rsplit("/", 1)[0]
        assert status(url) == (200, PAGE)
        assert status(base + "/") == (200, PAGE)
        assert status(url + "?frame=3") == (200, PAGE)
        for path in ("/summary.json", "/sub/", "/sub", "/sub/other.html", "/link.txt",
                     "/sub/up/secret.txt", "/../secret.txt", "/%2e%2e/secret.txt",
                     "/replay.html/", "//etc/hostname", "/favicon.ico"):
            code, body = status(base + path)
            assert code == 404 and b"secret" not in body and b"other" not in body, path


def test_a_replay_page_linking_out_of_its_folder_is_refused(folder: Path, tmp_path: Path) -> None:
    (folder / "replay.html").unlink()
    (folder / "replay.html").symlink_to(tmp_path / "secret.txt")
    with pytest.raises(CogarchError, match="outside the folder; not served"), serve_replay(folder):
        pass
    done = subprocess.run([*CLI, "replay", str(folder)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith("Error: ") and len(done.stderr.strip().splitlines()) == 1


def test_a_page_swapped_for_a_link_while_serving_is_not_served(folder: Path,
                                                                tmp_path: Path) -> None:
    with serve_replay(folder) as (url, _):
        (folder / "replay.html").unlink()
        (folder / "replay.html").symlink_to(tmp_path / "secret.txt")
        assert status(url)[0] == 404


def test_a_link_to_a_page_inside_the_folder_is_served(folder: Path) -> None:
    (folder / "sub" / "real.html").write_bytes(PAGE)
    (folder / "replay.html").unlink()
    (folder / "replay.html").symlink_to(folder / "sub" / "real.html")
    with serve_replay(folder) as (url, _):
        assert status(url) == (200, PAGE)


def test_a_large_page_is_sent_in_bounded_chunks(folder: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    size = 32 * 2**20 + 5  # sparse: 32 MiB of zeros and a tail that is no whole chunk
    with (folder / "replay.html").open("wb") as page:
        page.truncate(size)
    reads: list[int] = []
    opened = Path.open

    class Counted:
        """The page's file, recording the size of every read."""

        def __init__(self, inner: BinaryIO) -> None:
            self.inner = inner

        def read(self, n: int = -1) -> bytes:
            reads.append(n)
            return self.inner.read(n)

        def __getattr__(self, name: str) -> Any:
            return getattr(self.inner, name)

        def __enter__(self) -> Counted:
            return self

        def __exit__(self, *exc: object) -> None:
            self.inner.close()

    def counted(path: Path, *args: Any, **kwargs: Any) -> Any:
        inner = opened(path, *args, **kwargs)
        return Counted(inner) if path.name == "replay.html" else inner

    monkeypatch.setattr(Path, "open", counted)
    tracemalloc.start()
    try:
        with serve_replay(folder) as (url, _), urlopen(url, timeout=60) as answer:
            got = 0
            while chunk := answer.read(2**16):
                got += len(chunk)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert got == size
    assert peak < 4 * 2**20  # an eighth of the page: memory does not grow with it
    chunk = 2**16  # replay.CHUNK, the most one read asks for
    assert all(0 < n <= chunk for n in reads) and sum(reads) == size
    assert len(reads) == -(-size // chunk)


def test_a_busy_port_is_one_line_and_exit_1(folder: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        done = subprocess.run([*CLI, "replay", str(folder), "--port", str(port)],
                              capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert done.stderr == f"Error: port {port} on 127.0.0.1 is in use (--port 0 picks a free one)\n"


def test_a_folder_without_a_page_is_one_line(tmp_path: Path) -> None:
    done = subprocess.run([*CLI, "replay", str(tmp_path)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 1 and "no replay.html" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


UUID = re.compile(r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")


def page_strings(html: str) -> list[str]:
    """Every string inside the page's msgpack commands."""
    blobs = re.findall(r'^"([A-Za-z0-9+/=]+)",?$', html, flags=re.M)
    assert blobs, "no commands found in the page"
    found: list[str] = []

    def walk(value: object) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                walk(k)
                walk(v)
        elif isinstance(value, list):
            for v in value:
                walk(v)
        elif isinstance(value, str):
            found.append(value)

    for blob in blobs:
        walk(umsgpack.unpackb(base64.b64decode(blob)))
    return found


def test_replays_of_one_seed_are_byte_identical_and_carry_no_uuid1(tmp_path: Path) -> None:
    pages = []
    for name in ("a", "b"):
        done = subprocess.run(
            [*CLI, "run", "--body", "kinematic", "--quiet", "--iterations", "3", "--seed", "4",
             "--out", str(tmp_path / name)], capture_output=True, text=True, timeout=240,
        )
        assert done.returncode == 0, done.stderr
        pages.append((tmp_path / name / "replay.html").read_bytes())
    assert pages[0] == pages[1]
    ids = [s for s in page_strings(pages[0].decode()) if UUID.match(s)]
    assert len(ids) > 20, "the page's objects carry no ids at all?"
    assert {uuid.UUID(s).version for s in ids} == {5}


class _GrowingMap:
    """A motor map that grows one node and one edge every 100 cycles, as a long run's does."""

    def __init__(self, name: str) -> None:
        self.name, self.n = name, 1

    def view(self, with_content: bool) -> MapView:
        if not with_content:
            return MapView(self.name, "motor", 2, 0)
        nodes = tuple((i, (0.001 * i, -0.001 * i)) for i in range(self.n))
        edges = tuple((i, i + 1, 0.5) for i in range(self.n - 1))
        return MapView(self.name, "motor", 2, 0, nodes, edges)


class _GrowingAgent:
    """A controller whose snapshot has one motor level of three growing maps, one running."""

    def __init__(self, maps: list[_GrowingMap]) -> None:
        self.maps, self.running = maps, maps[0]

    def snapshot(self, detail: Detail = "all") -> AgentView:
        views = tuple(m.view(wanted(detail, m is self.running)) for m in self.maps)
        return AgentView((LevelView("motor", "motor", views, self.running.name),))


def _moment(agent: _GrowingAgent, cycle: int) -> SimpleNamespace:
    """Just what the recorder reads of an event: pose, cycle, sensor and the snapshot."""
    return SimpleNamespace(cycle=cycle, pose=(0.0, 0.0, 0.0), sensor=(), snapshot=agent.snapshot)


def _start(agent: Any, cycle: int = 0, pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
           ) -> SimpleNamespace:
    """A run's start as the recorder reads it: the moment, the world and the body."""
    return SimpleNamespace(cycle=cycle, pose=pose, sensor=(), snapshot=agent.snapshot,
                           world=load_config(None).world, body=SimpleNamespace(pose=pose))


def test_what_the_recorder_keeps_stays_bounded_however_long_the_run() -> None:
    params = ReplayParams(sample_every=1, map_every=1, frames=40, map_frames=8,
                          map_entries=4000, trail_frames=0)
    maps = [_GrowingMap(f"motor{k}") for k in range(3)]
    agent = _GrowingAgent(maps)
    pages: list[str] = []
    recorder = ReplayRecorder(Path("replay.html"), params, write=lambda _, text: pages.append(text))
    recorder.on_start(_start(agent))
    cycles = 60_000
    for cycle in range(1, cycles + 1):
        for m in maps:
            m.n = 1 + cycle // 100  # 601 nodes and 600 edges at the end
        agent.running = maps[(cycle // 50) % 3]  # another map every 50
        recorder.on_cycle(_moment(agent, cycle))
        if cycle % 5_000 == 0:
            assert len(recorder.samples) < 2 * params.frames
            assert not any(s.maps for s in recorder.samples)
            assert all(len(kept) < 2 * params.map_frames for kept in recorder.maps.values())
            held = sum(c.size for kept in recorder.maps.values() for _, c in kept)
            assert held <= params.map_entries, (cycle, held)
    recorder.on_end(_moment(agent, cycles))
    cycle, latest = recorder.maps[agent.running.name][-1]
    assert cycle == cycles and len(latest.nodes) == 601  # the end's map is kept
    assert all(len(kept) >= 2 for kept in recorder.maps.values())
    assert len(pages) == 1 and pages[0].startswith("<!DOCTYPE html>")


def test_a_recording_of_the_older_form_is_read_as_frames_of_the_thesis_levels() -> None:
    nodes, edges = np.array([[0.0, 0.1, 0.2], [3.0, 0.5, -0.5]]), np.array([[0.0, 3.0, 0.25]])
    old = {
        "every": 20, "left": 7, "next_map": 500, "map_motor": "explore.motor5",
        "samples": [
            {"cycle": 0, "pose": [0.0, 0.0, 0.0], "links": None, "context": None, "field": None,
             "sensor": None, "motor": None, "active": None},
            {"cycle": 20, "pose": [0.5, 0.0, 0.1], "links": None, "context": "explore",
             "field": {"context": "explore", "points": 3}, "sensor": 5,
             "motor": "explore.motor5", "active": 3},
        ],
        "maps": {"explore.motor5": [{"cycle": 20, "pose": [0.5, 0.0, 0.1], "links": None,
                                     "context": "explore", "field": None, "sensor": 5,
                                     "motor": "explore.motor5", "active": 3,
                                     "nodes": nodes, "edges": edges}]},
        "fields": [{"context": "explore", "points": 3, "values": np.zeros((41, 41))}],
    }
    recorder = ReplayRecorder()
    recorder.restore(Fields(old, "observers.ReplayRecorder"))
    first, second = recorder.samples
    assert (first.context, first.firing, first.active) == (None, (), ())
    assert second.field == ("explore", 3)
    assert second.firing == (("explore.sensor", 5), ("explore.motor5", 3))
    assert second.active == (("sensor", "explore.sensor"), ("motor", "explore.motor5"))
    ((cycle, copy),) = recorder.maps["explore.motor5"]
    assert (cycle, copy.level, copy.space) == (20, "motor", "motor")
    assert copy.nodes == ((0, 0.1, 0.2), (3, 0.5, -0.5)) and copy.edges == ((0, 3, 0.25),)
    # the sensor maps the older form lacked are copied when the run goes on
    sensor = MapView("explore.sensor", "body", 2, 5, ((5, (1.0, 0.0)),), ())
    controller = SimpleNamespace(snapshot=lambda detail="all": AgentView(
        (LevelView("sensor", "hand-made-sensor", (sensor,), "explore.sensor"),), "explore"))
    recorder.on_start(_start(controller, 40, (0.5, 0.0, 0.1)))
    assert [(c, m.name) for c, m in recorder.maps["explore.sensor"]] == [(40, "explore.sensor")]
    assert set(recorder.maps) == {"explore.motor5", "explore.sensor"}
