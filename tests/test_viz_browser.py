"""Headless Chromium looks at the live viewer and at replay.html; no server outlives the CLI."""

from __future__ import annotations

import asyncio
import base64
import contextlib
import json
import os
import selectors
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path
from urllib.parse import urlparse
from urllib.request import urlopen

import pytest
from PIL import Image
from tornado.websocket import websocket_connect

from cogarch.viz.scene import COLORS

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CLI = [str(Path(sys.executable).with_name("cogarch"))]
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium")


def screenshot(url: str, out: Path, wait_s: float = 3.0) -> Image.Image:
    """An 800x600 headless Chromium screenshot of ``url`` taken ``wait_s`` after it loads.

    Driven over the DevTools protocol: ``--virtual-time-budget`` never ends on a page
    that keeps a websocket open, such as the live viewer.
    """
    with tempfile.TemporaryDirectory() as profile:
        browser = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
             "--disable-quic", "--no-first-run", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
             "--window-size=800,600", "--remote-debugging-port=0", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )
        try:
            active = Path(profile) / "DevToolsActivePort"
            deadline = time.monotonic() + 20
            while not (active.is_file() and active.read_text().strip()):
                assert time.monotonic() < deadline, "chromium did not start"
                time.sleep(0.05)
            port = int(active.read_text().split()[0])
            pages = json.loads(urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10).read())
            ws = next(p["webSocketDebuggerUrl"] for p in pages if p["type"] == "page")
            png = asyncio.run(asyncio.wait_for(_capture(ws, url, wait_s), timeout=40))
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(browser.pid, signal.SIGKILL)
            browser.wait(timeout=10)
    out.write_bytes(png)
    return Image.open(out).convert("RGB")


async def _capture(ws_url: str, url: str, wait_s: float) -> bytes:
    """Navigate the page to ``url``, wait, and return a PNG screenshot (DevTools protocol)."""
    conn = await websocket_connect(ws_url, max_message_size=64 * 2**20)

    async def call(ident: int, method: str, **params: object) -> dict:
        conn.write_message(json.dumps({"id": ident, "method": method, "params": params}))
        while True:
            msg = json.loads(await conn.read_message())
            if msg.get("id") == ident:
                return msg.get("result", {})

    await call(1, "Page.enable")
    await call(2, "Page.navigate", url=url)
    await asyncio.sleep(wait_s)
    result = await call(3, "Page.captureScreenshot", format="png")
    conn.close()
    return base64.b64decode(result["data"])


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
        self.proc = subprocess.Popen(
            [*CLI, "run", "--view", "--quiet", "--body", "kinematic", *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
        )
        self.out = b""
        self.url = ""

    def wait_url(self, timeout: float = 20.0) -> str:
        """The viewer URL the CLI prints (fails if it does not within ``timeout``)."""
        assert self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as sel:
            sel.register(fd, selectors.EVENT_READ)
            while b"\n" not in self.out.partition(b"viewer: ")[2]:
                left = deadline - time.monotonic()
                assert left > 0 and sel.select(left), f"no viewer URL; got {self.out!r}"
                chunk = os.read(fd, 4096)
                assert chunk, f"CLI ended before printing a URL: {self.out!r}"
                self.out += chunk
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

    def finish(self, timeout: float = 30.0) -> int:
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
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        for pid in self.servers():
            os.kill(pid, signal.SIGKILL)


def test_live_viewer_and_replay_show_targets_and_robot(tmp_path: Path) -> None:
    out = tmp_path / "run"
    # capped, not finished: about 7 s at 12,000 cycles/s, longer than the screenshot takes
    cli = Cli("--out", str(out), "--iterations", "1000", "--set", "run.max_cycles=80000",
              "--view-set", "max_cps=12000")
    try:
        url = cli.wait_url()
        assert cli.servers(), "no meshcat server while the run goes on"
        live = screenshot(url, tmp_path / "live.png")
        assert cli.proc.poll() is None, "the run ended before the live screenshot"
        check_picture(live)
        assert cli.finish() == 3, cli.err  # the run's status: stopped at the cycle cap
        cli.assert_clean()
    finally:
        cli.kill()
    for name in ("replay.html", "curve.png", "map.png", "curve.csv", "summary.json"):
        assert (out / name).is_file(), name
    page = (out / "replay.html").read_text()
    assert "<script src=" not in page and len(page) < 10_000_000  # self-contained, sensible size
    check_picture(virtual_time_screenshot((out / "replay.html").as_uri(), tmp_path / "replay.png"))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_no_server_left_after_a_signal(sig: signal.Signals) -> None:
    cli = Cli("--set", "run.max_cycles=1000000", "--view-set", "max_cps=5000")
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
        deadline = time.monotonic() + 20
        while b"still open" not in cli.out and time.monotonic() < deadline:
            cli.out += os.read(cli.proc.stdout.fileno(), 4096)  # type: ignore[union-attr]
        assert cli.servers(), f"viewer not kept open: {cli.out!r}"
        cli.proc.send_signal(signal.SIGINT)
        assert cli.finish() == 3  # the capped run's status, after the viewer was closed
        cli.assert_clean()
    finally:
        cli.kill()


def test_replay_of_a_dart_run_draws_its_links(tmp_path: Path) -> None:
    out = tmp_path / "dart"
    done = subprocess.run(
        [*CLI, "run", "--body", "dart", "--quiet", "--iterations", "2", "--out", str(out)],
        capture_output=True, text=True, timeout=240,
    )
    assert done.returncode == 0, done.stderr
    img = virtual_time_screenshot((out / "replay.html").as_uri(), tmp_path / "dart.png")
    assert len(set(img.get_flattened_data())) > 200, "blank page (the ground box hides all?)"
    assert pixels_like(img, COLORS["good"]) > 40, "no good (green) target"
    assert pixels_like(img, COLORS["bad"]) > 40, "no bad (red) target"
    assert pixels_like(img, COLORS["robot"]) > 15, "no DART chassis"


def virtual_time_screenshot(url: str, out: Path, budget_ms: int = 500) -> Image.Image:
    """A screenshot after ``budget_ms`` of virtual time: the same animation frame every run."""
    subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", f"--user-data-dir={out.parent / 'ud'}",
         "--window-size=1024,768", f"--virtual-time-budget={budget_ms}", f"--screenshot={out}",
         url],
        capture_output=True, timeout=120, check=True,
    )
    return Image.open(out).convert("RGB")
