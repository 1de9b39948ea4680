"""``serve_replay``: a run folder's replay page, and nothing else, served on localhost."""

from __future__ import annotations

import contextlib
import errno
import http.server
import io
import os
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any, BinaryIO

from cogarch.core.errors import CogarchError

__all__ = ["CHUNK", "check_replay_folder", "serve_replay"]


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
