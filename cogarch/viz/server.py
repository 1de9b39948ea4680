"""The meshcat server process a run owns: started, checked and stopped by its pid.

The server (:mod:`cogarch.viz.meshcat_server`) is a subprocess in its own session,
so a Ctrl-C in the terminal reaches only the CLI; :class:`MeshcatServer` stops it by
its pid on every way out, and on Linux the kernel kills it if the CLI itself is killed.
"""

from __future__ import annotations

import contextlib
import ipaddress
import os
import selectors
import signal
import socket
import subprocess
import sys
import time

import meshcat

from cogarch.core.errors import CogarchError
from cogarch.viz.transport import PipelinedWindow

__all__ = ["LOOPBACK", "MeshcatServer", "exposure_warning"]

LOOPBACK = "127.0.0.1"
"""Where the viewer listens unless ``--host`` says otherwise."""


def _die_with_parent() -> None:
    """In the server's child process: ask Linux for SIGKILL when the CLI dies."""
    import ctypes

    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _check_host(host: str) -> None:
    """Refuse an address this machine cannot listen on, in one line, before starting the server.

    The probe binds as the server's web server (tornado) will: an IPv6 socket with
    ``IPV6_V6ONLY`` set, so an IPv4-mapped address (``::ffff:0.0.0.0``) fails here too.
    """
    if not host.strip():
        raise CogarchError(f"--host {host!r}: give an address (0.0.0.0 for every interface)")
    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
        family, kind, proto, _, address = infos[0]
        with socket.socket(family, kind, proto) as probe:
            if family == socket.AF_INET6:
                probe.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            probe.bind(address)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        if (mapped := _ipv4_mapped(host)) is not None:
            reason += (f": an IPv4-mapped address, which the viewer listens on as IPv6 only; "
                       f"give {mapped}")
        raise CogarchError(f"--host {host!r}: cannot listen there ({reason})") from None


def _ip(host: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    """``host`` as an IP address, or None for a name."""
    try:
        return ipaddress.ip_address(host)
    except ValueError:
        return None


def _ipv4_mapped(host: str) -> ipaddress.IPv4Address | None:
    """The IPv4 address an IPv4-mapped IPv6 ``host`` (``::ffff:a.b.c.d``) stands for."""
    address = _ip(host)
    return address.ipv4_mapped if isinstance(address, ipaddress.IPv6Address) else None


def exposure_warning(host: str | None) -> str | None:
    """The warning line for a viewer served beyond this machine (None on loopback).

    Loopback is ``localhost`` or a loopback address in any spelling (``127.0.0.2``,
    ``0:0:0:0:0:0:0:1``, the IPv4-mapped ``::ffff:127.0.0.1``); any other name or
    address, IPv4-mapped ones included, gets the warning.
    """
    if host is None or host == "localhost":
        return None
    address = _ipv4_mapped(host) or _ip(host)
    if address is not None and address.is_loopback:
        return None
    return (f"warning: --host {host}: the viewer is served beyond this machine; "
            "anyone who can reach this address can watch the run")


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
