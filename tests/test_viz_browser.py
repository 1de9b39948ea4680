"""Headless Chromium looks at the live viewer and at replay.html; no server outlives the CLI."""

from __future__ import annotations

import asyncio
import base64
import json
import math
import os
import re
import selectors
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any
from urllib.parse import urlparse
from urllib.request import urlopen

import numpy as np
import pytest
import umsgpack
from PIL import Image
from process_helpers import CHROMIUM, chromium, spawn, stop
from tornado.websocket import websocket_connect

from cogarch.viz.scene import COLORS

CLI = [str(Path(sys.executable).with_name("cogarch"))]
pytestmark = [pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium"),
              pytest.mark.slow]


class Page:
    """One headless Chromium tab driven over the DevTools protocol; every wait has a deadline.

    ``--virtual-time-budget`` never ends on a page that keeps a websocket open (the
    live viewer), and its timing gave different frames of one replay on a busy
    machine; so the tests wait on conditions the page reports instead.
    """

    def __init__(self, size: tuple[int, int] = (1024, 768)) -> None:
        self.profile = tempfile.TemporaryDirectory()
        self.browser = chromium(self.profile.name, size)
        self.loop = asyncio.new_event_loop()
        self.ident = 0
        try:
            active = Path(self.profile.name) / "DevToolsActivePort"
            deadline = time.monotonic() + 30
            while not (active.is_file() and active.read_text().strip()):
                assert time.monotonic() < deadline, "chromium did not start in 30 s"
                time.sleep(0.05)
            port = int(active.read_text().split()[0])
            pages = json.loads(urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10).read())
            ws = next(p["webSocketDebuggerUrl"] for p in pages if p["type"] == "page")

            async def connect() -> Any:
                return await websocket_connect(ws, max_message_size=64 * 2**20)

            self.conn = self._run(connect(), 20)
            self.call("Page.enable")
        except BaseException:
            self.close()
            raise

    def _run(self, coro: Any, timeout: float) -> Any:
        return self.loop.run_until_complete(asyncio.wait_for(coro, timeout))

    def call(self, method: str, timeout: float = 60, **params: object) -> dict:
        """One DevTools command's result (events arriving meanwhile are skipped)."""
        self.ident += 1
        ident = self.ident

        async def exchange() -> dict:
            self.conn.write_message(json.dumps({"id": ident, "method": method, "params": params}))
            while True:
                text = await self.conn.read_message()
                assert text is not None, "DevTools connection closed"
                msg = json.loads(text)
                if msg.get("id") == ident:
                    assert "error" not in msg, f"{method}: {msg['error']}"
                    return msg.get("result", {})

        return self._run(exchange(), timeout)

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page."""
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        assert "exceptionDetails" not in result, result["result"].get("description")
        return result["result"].get("value")

    def goto(self, url: str) -> None:
        self.call("Page.navigate", url=url)

    def wait_for(self, expression: str, what: str, timeout: float = 60.0) -> None:
        """Poll ``expression`` until it is true; fail naming ``what`` after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        while not self.evaluate(f"(() => {{ try {{ return !!({expression}); }} "
                                f"catch (e) {{ return false; }} }})()"):
            assert time.monotonic() < deadline, f"{what}: not within {timeout:.0f} s"
            time.sleep(0.1)

    def frame(self, page_url: str, frame: int) -> None:
        """Open a replay paused at ``frame`` and wait until the page says it drew it."""
        self.goto(f"{page_url}?frame={frame}")
        self.wait_for(f"document.documentElement.dataset.frame === '{frame}'",
                      f"replay frame {frame} drawn")

    def redraw(self) -> None:
        """Draw the scene again after a change made by ``evaluate``, and wait for it."""
        self.evaluate("window.redrawn = false; (() => { const render = viewer.render.bind(viewer);"
                      " viewer.render = () => { render(); viewer.render = render;"
                      " window.redrawn = true; }; viewer.set_dirty(); })()")
        self.wait_for("window.redrawn", "the page drew again")

    def screenshot(self, out: Path) -> Image.Image:
        data = self.call("Page.captureScreenshot", format="png")["data"]
        out.write_bytes(base64.b64decode(data))
        return Image.open(out).convert("RGB")

    def close(self) -> None:
        stop(self.browser)
        self.loop.close()
        self.profile.cleanup()

    def __enter__(self) -> Page:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


LIVE_READY = """(() => {
  const world = viewer.scene_tree.children.meshcat.children.cogarch.children.world.children;
  const mesh = node => node.children["<object>"].object.isMesh;
  return mesh(world.robot.children.body) && mesh(world.targets.children["0"])
    && mesh(world.targets.children["1"]);
})()"""
"""The live page holds the robot and two targets."""


def pixels_like(img: Image.Image, color: int, hue_tol: float = 14.0) -> int:
    """Pixels whose hue is within ``hue_tol`` degrees of ``color``'s, saturated and not dark."""
    target = Image.new("RGB", (1, 1), (color >> 16, (color >> 8) & 255, color & 255))
    th = target.convert("HSV").getpixel((0, 0))[0] * 360 / 255
    count = 0
    for h, s, v in img.convert("HSV").get_flattened_data():
        d = abs(h * 360 / 255 - th)
        if min(d, 360 - d) <= hue_tol and s > 110 and v > 50:
            count += 1
    return count


def check_picture(img: Image.Image) -> None:
    """Targets of both values and the robot are on screen, and the page is not blank."""
    assert len(set(img.get_flattened_data())) > 200, "blank page"
    assert pixels_like(img, COLORS["good"]) > 40, "no good (green) target"
    assert pixels_like(img, COLORS["bad"]) > 40, "no bad (red) target"
    assert pixels_like(img, COLORS["robot"]) > 15, "no robot"


class Cli:
    """``cogarch run --view`` (kinematic body) in a subprocess, tagged to find its server."""

    def __init__(self, *args: str) -> None:
        self.tag = uuid.uuid4().hex
        env = dict(os.environ, COGARCH_TEST_TAG=self.tag)
        self.proc = spawn([*CLI, "run", "--view", "--quiet", "--body", "kinematic", *args],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        self.out = b""
        self.url = ""

    def wait_for(self, marker: bytes, timeout: float = 30.0) -> None:
        """Read the CLI's stdout until ``marker`` and the end of its line have come."""
        assert self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as sel:
            sel.register(fd, selectors.EVENT_READ)
            while b"\n" not in self.out.partition(marker)[2]:
                left = deadline - time.monotonic()
                assert left > 0 and sel.select(left), f"no {marker!r} in {timeout} s: {self.out!r}"
                chunk = os.read(fd, 4096)
                assert chunk, f"CLI ended before printing {marker!r}: {self.out!r}"
                self.out += chunk

    def wait_url(self, timeout: float = 30.0) -> str:
        """The viewer URL the CLI prints (fails if it does not within ``timeout``)."""
        self.wait_for(b"viewer: ", timeout)
        self.url = self.out.partition(b"viewer: ")[2].split(b"\n")[0].decode().strip()
        return self.url

    def servers(self) -> list[int]:
        """Pids of live processes carrying this CLI's tag other than the CLI itself."""
        found = []
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit() or int(entry.name) == self.proc.pid:
                continue
            try:
                environ = (entry / "environ").read_bytes()
                state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
            except OSError:
                continue
            if f"COGARCH_TEST_TAG={self.tag}".encode() in environ and state != "Z":
                found.append(int(entry.name))
        return found

    def finish(self, timeout: float = 60.0) -> int:
        """Wait for the CLI to end; return its exit status."""
        try:
            out, err = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, err = self.proc.communicate()
            pytest.fail(f"CLI did not end in {timeout} s")
        self.out += out
        self.err = err.decode(errors="replace")
        return self.proc.returncode

    def assert_clean(self) -> None:
        """No process of this CLI is left, and the viewer's port no longer answers."""
        deadline = time.monotonic() + 5
        while self.servers() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert self.servers() == [], "meshcat server left behind"
        if self.url:
            port = urlparse(self.url).port
            with socket.socket() as s:
                s.settimeout(1)
                assert s.connect_ex(("127.0.0.1", port)) != 0, f"port {port} still open"

    def kill(self) -> None:
        """Stop whatever is left (after a failed test)."""
        stop(self.proc)
        for pid in self.servers():
            os.kill(pid, signal.SIGKILL)


def run_cli(*args: str, timeout: float = 240) -> None:
    done = subprocess.run([*CLI, "run", "--quiet", *args], capture_output=True, text=True,
                          timeout=timeout)
    assert done.returncode == 0, done.stderr


def test_live_viewer_and_replay_show_targets_and_robot(tmp_path: Path) -> None:
    out = tmp_path / "run"
    # at most 3,000 cycles/s: the page connects while the run is publishing; kept open
    # afterwards, so the page's end is the run's end, however busy the machine
    cli = Cli("--out", str(out), "--iterations", "1000", "--set", "run.max_cycles=60000",
              "--view-set", "max_cps=3000", "--keep-open")
    try:
        url = cli.wait_url()
        assert cli.servers(), "no meshcat server while the run goes on"
        with Page((800, 600)) as page:
            page.goto(url)
            page.wait_for(LIVE_READY, "live page holding the robot and the targets")
            page.redraw()
            check_picture(page.screenshot(tmp_path / "live.png"))
            cli.wait_for(b"still open", timeout=240)
            page.redraw()
            check_picture(page.screenshot(tmp_path / "live-end.png"))
        cli.proc.send_signal(signal.SIGINT)
        assert cli.finish() == 3, cli.err  # the run's status: stopped at the cycle cap
        cli.assert_clean()
    finally:
        cli.kill()
    for name in ("replay.html", "curve.png", "paths.png", "map.png", "curve.csv", "summary.json"):
        assert (out / name).is_file(), name
    text = (out / "replay.html").read_text()
    assert "<script src=" not in text and len(text) < 10_000_000  # self-contained, sensible size
    with Page() as page:
        page.frame((out / "replay.html").as_uri(), 15)
        check_picture(page.screenshot(tmp_path / "replay.png"))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_no_server_left_after_a_signal(sig: signal.Signals) -> None:
    # iterations the agent cannot finish before the signal, however slow the machine
    cli = Cli("--iterations", "1000000", "--set", "run.max_cycles=1000000",
              "--view-set", "max_cps=5000")
    try:
        cli.wait_url()
        deadline = time.monotonic() + 10
        while not cli.servers() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert cli.servers()
        cli.proc.send_signal(sig)
        assert cli.finish() != 0
        cli.assert_clean()
    finally:
        cli.kill()


def test_no_server_left_after_an_error() -> None:
    cli = Cli("--set", "body.kinematic.max_step=1e308")  # refused when the body is built
    try:
        cli.wait_url()
        assert cli.finish() == 1
        assert "body.kinematic.max_step: must be <= 1000000.0" in cli.err
        cli.assert_clean()
    finally:
        cli.kill()


def test_no_server_left_after_keep_open_and_ctrl_c() -> None:
    cli = Cli("--keep-open", "--set", "run.max_cycles=2000")
    try:
        cli.wait_url()
        cli.wait_for(b"still open", timeout=120)
        assert cli.servers(), f"viewer not kept open: {cli.out!r}"
        cli.proc.send_signal(signal.SIGINT)
        assert cli.finish() == 3  # the capped run's status, after the viewer was closed
        cli.assert_clean()
    finally:
        cli.kill()


def test_replay_of_a_dart_run_draws_its_links(tmp_path: Path) -> None:
    out = tmp_path / "dart"
    run_cli("--body", "dart", "--iterations", "2", "--out", str(out))
    page_url = (out / "replay.html").as_uri()
    with Page() as page:
        for frame in (15, frame_count(out / "replay.html") - 1):
            page.frame(page_url, frame)
            img = page.screenshot(tmp_path / f"dart{frame}.png")
            assert len(set(img.get_flattened_data())) > 200, f"frame {frame}: blank page"
            assert pixels_like(img, COLORS["good"]) > 40, f"frame {frame}: no good (green) target"
            assert pixels_like(img, COLORS["bad"]) > 40, f"frame {frame}: no bad (red) target"
            assert pixels_like(img, COLORS["robot"]) > 15, f"frame {frame}: no DART chassis"


def animation(page: Path) -> dict[str, dict[str, tuple[list[int], list[Any]]]]:
    """The replay's animation as the page holds it: path -> track name -> (frames, values)."""
    blobs = re.findall(r'^"([A-Za-z0-9+/=]+)",?$', page.read_text(), flags=re.M)
    commands = [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]
    (anim,) = [c for c in commands if c.get("type") == "set_animation"]
    return {
        a["path"].removeprefix("/meshcat/cogarch/"): {
            t["name"]: (t["times"], t["values"]) for t in a["clip"]["tracks"]
        } for a in anim["animations"]
    }


def frame_count(page: Path) -> int:
    return max(times[-1] for tracks in animation(page).values() for times, _ in tracks.values()) + 1


def test_replay_camera_keeps_the_robot_in_view_far_from_home(tmp_path: Path) -> None:
    out = tmp_path / "far"
    # one good target 30 units out on the unbounded plane: the robot must drive there
    run_cli("--body", "kinematic", "--iterations", "1", "--out", str(out), "--set",
            "world.targets=[{at=[30.0,0.0],value=1.0},{at=[-6.0,6.0],value=-1.0}]")
    times, values = animation(out / "replay.html")["world/robot"][".position"]
    far, frame = max((math.hypot(values[3 * i], values[3 * i + 1]), t) for i, t in enumerate(times))
    assert far > 25, f"the robot got only {far:.1f} from home"
    with Page() as page:
        page.frame((out / "replay.html").as_uri(), frame)
        img = page.screenshot(tmp_path / "far.png")
    assert pixels_like(img, COLORS["robot"]) > 40, f"robot out of view at frame {frame}"


RECOLOUR = """(() => {
  // Every motor map drawn in a flat colour of its own, every context label a flat block
  // of its own colour, the arena hidden: the inset's pixels then say which maps show.
  const root = viewer.scene_tree.find(["meshcat", "cogarch"]);
  root.children.world.object.visible = false;
  const flat = (node, hex) => node.object.traverse(o => {
    if (!o.material) return;
    o.material.map = null;
    o.material.transparent = false;
    o.material.opacity = 1;
    if (o.material.emissive) { o.material.color.setHex(0); o.material.emissive.setHex(hex); }
    else o.material.color.setHex(hex);
    o.material.needsUpdate = true;
  });
  const motor = root.children.insets.children.motor;
  const maps = Object.keys(motor.children.maps.children).sort();
  maps.forEach((name, i) => flat(motor.children.maps.children[name], PALETTE[i]));
  const labels = Object.keys(root.children.labels.children.context.children).sort();
  labels.forEach((name, i) => flat(root.children.labels.children.context.children[name],
                                   LABELS[i]));
  motor.children.firing.object.visible = false;
  return [maps, labels];
})()"""

PALETTE = [(255, x, 0) for x in (0, 120)] + [(x, 255, 0) for x in (0, 120)] + [
    (0, 255, x) for x in (120, 255)] + [(0, x, 255) for x in (0, 120)] + [
    (x, 0, 255) for x in (120, 255)] + [(255, 0, x) for x in (60, 180)] + [
    (255, x, 0) for x in (60, 180)] + [(x, 255, 0) for x in (60, 180)] + [(0, 60, 255)]
"""Flat colours, far from each other and from any blend with the grey background."""
LABELS = [(255, 255, 0), (128, 0, 0), (0, 128, 0), (0, 0, 128)]


def count_exact(img: Image.Image, colors: Sequence[tuple[int, int, int]]) -> list[int]:
    """Pixels of each colour (within 6 per channel)."""
    pixels = np.asarray(img, dtype=np.int16)
    return [int((np.abs(pixels - np.array(c)).max(axis=2) <= 6).sum()) for c in colors]


def test_replay_inset_shows_exactly_the_map_the_context_label_names(tmp_path: Path) -> None:
    out = tmp_path / "maps"
    run_cli("--body", "kinematic", "--iterations", "2", "--seed", "1", "--out", str(out))
    page_url = (out / "replay.html").as_uri()
    last = frame_count(out / "replay.html") - 1
    hexes = json.dumps([(r << 16) | (g << 8) | b for r, g, b in PALETTE])
    labels_hex = json.dumps([(r << 16) | (g << 8) | b for r, g, b in LABELS])
    script = RECOLOUR.replace("PALETTE", hexes).replace("LABELS", labels_hex)
    seen = set()
    with Page() as page:
        for frame in sorted({1 + (last - 1) * k // 9 for k in range(10)}):
            page.frame(page_url, frame)
            maps, contexts = page.evaluate(script)
            assert len(maps) <= len(PALETTE) and len(contexts) <= len(LABELS)
            page.redraw()
            img = page.screenshot(tmp_path / f"maps{frame}.png")
            map_pixels = count_exact(img, PALETTE[:len(maps)])
            label_pixels = count_exact(img, LABELS[:len(contexts)])
            drawn = [m for m, n in zip(maps, map_pixels, strict=True) if n > 30]
            named = [c for c, n in zip(contexts, label_pixels, strict=True) if n > 300]
            assert len(named) == 1, f"frame {frame}: context labels drawn: {named}"
            assert len(drawn) == 1, f"frame {frame}: motor maps drawn: {drawn}"
            assert drawn[0].split(".")[0] == named[0], f"frame {frame}: {drawn} under {named}"
            seen.add(named[0])
    assert seen == {"explore", "retreat"}, f"only {seen} seen: frames chosen badly"
