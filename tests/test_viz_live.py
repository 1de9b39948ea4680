"""The live viewer's server: where it listens, read from the kernel's socket tables."""

from __future__ import annotations

import ipaddress
import os
import subprocess
import sys
from pathlib import Path
from urllib.request import urlopen

import pytest

from cogarch.core.errors import CogarchError
from cogarch.viz.server import MeshcatServer, exposure_warning

CLI = [str(Path(sys.executable).with_name("cogarch"))]
pytestmark = pytest.mark.skipif(not Path("/proc/self/net/tcp").exists(), reason="needs Linux /proc")


def listening(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every TCP socket that process ``pid`` has listening."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        target = os.readlink(fd)
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table, width in (("tcp", 4), ("tcp6", 16)):
        lines = Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]
        for line in lines:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state != "0A" or inode not in inodes:  # 0A: LISTEN
                continue
            hex_addr, hex_port = local.split(":")
            raw = bytes.fromhex(hex_addr)
            # the kernel prints each 32-bit word in host (little-endian) order
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, width, 4))
            found.add((str(ipaddress.ip_address(raw)), int(hex_port, 16)))
    return found


def test_the_viewer_listens_on_loopback_only_by_default() -> None:
    with MeshcatServer() as server:
        server.start()
        assert server.pid is not None
        sockets = listening(server.pid)
        web_port = int(server.url.rsplit(":", 1)[1].split("/")[0])
        assert {port for _, port in sockets} >= {web_port}, sockets
        assert {address for address, _ in sockets} == {"127.0.0.1"}, sockets
        assert server.url.startswith("http://127.0.0.1:")
        with urlopen(server.url, timeout=10) as page:
            assert b"MeshCat" in page.read()


def test_host_opens_the_page_only_wider_and_keeps_zmq_on_loopback() -> None:
    with MeshcatServer(host="0.0.0.0") as server:
        server.start()
        assert server.pid is not None
        sockets = listening(server.pid)
    web_port = int(server.url.rsplit(":", 1)[1].split("/")[0])
    zmq_port = int(server.zmq_url.rsplit(":", 1)[1])
    assert ("0.0.0.0", web_port) in sockets and ("127.0.0.1", zmq_port) in sockets, sockets
    assert len(sockets) == 2, sockets


def test_a_host_that_cannot_be_listened_on_is_refused_before_the_server_starts() -> None:
    server = MeshcatServer(host="192.0.2.1")  # TEST-NET-1: not an address of this machine
    with pytest.raises(CogarchError, match=r"--host '192\.0\.2\.1': cannot listen there"):
        server.start()
    assert server.pid is None


def test_only_a_wider_host_gets_a_warning() -> None:
    assert exposure_warning(None) is None
    assert exposure_warning("127.0.0.1") is None
    assert exposure_warning("::1") is None
    assert "0.0.0.0" in (exposure_warning("0.0.0.0") or "")


def test_run_with_host_warns_on_stderr_and_host_without_view_is_refused() -> None:
    done = subprocess.run(
        [*CLI, "run", "--view", "--host", "0.0.0.0", "--quiet", "--body", "kinematic",
         "--iterations", "1"], capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr
    warnings = [line for line in done.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and "--host 0.0.0.0" in warnings[0], done.stderr
    assert "viewer: http://0.0.0.0:" in done.stdout
    refused = subprocess.run([*CLI, "run", "--host", "0.0.0.0", "--iterations", "1"],
                             capture_output=True, text=True, timeout=60)
    assert refused.returncode == 2 and "--host needs --view" in refused.stderr
    assert "Traceback" not in refused.stderr
