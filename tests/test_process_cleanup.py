"""A test run stopped by SIGTERM leaves none of the processes its tests started.

The outer test runs a pytest session of one inner test in a subprocess; the inner test
starts a child the way the suite's tests do (:func:`process_helpers.spawn`, Chromium by
:func:`process_helpers.chromium`) and waits; the outer one sends that pytest SIGTERM and
looks for any process left of the child's group (or carrying the child's tag).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest
from process_helpers import CHROMIUM, chromium, group_members, spawn, stop

ROOT = Path(__file__).resolve().parent.parent
CHILD = "COGARCH_CLEANUP_CHILD"
"""Set (to the kind of child) only in the inner session: elsewhere the inner test skips."""
READY = "COGARCH_CLEANUP_READY"
"""The file the inner test writes the child's pid into once the child is up."""

FAMILY = """
import subprocess, sys, time
subprocess.Popen(["sleep", "600"])
print("up", flush=True)
time.sleep(600)
"""
"""A child with a child of its own in its process group (as Chromium's renderers are)."""


def tagged(tag: str) -> list[int]:
    """Pids of live processes whose environment carries ``COGARCH_TEST_TAG=tag``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / "environ").read_bytes()
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if f"COGARCH_TEST_TAG={tag}".encode() in environ.split(b"\0") and state != "Z":
            found.append(int(entry.name))
    return found


@pytest.mark.skipif(CHILD not in os.environ, reason="run inside the SIGTERM test's session only")
def test_inner_start_a_child_and_wait(tmp_path: Path) -> None:
    if os.environ[CHILD] == "chromium":
        proc = chromium(str(tmp_path), (400, 300))
        active = tmp_path / "DevToolsActivePort"
        while not (active.is_file() and active.read_text().strip()):
            assert proc.poll() is None, "chromium ended"
            time.sleep(0.05)
    else:
        proc = spawn([sys.executable, "-c", FAMILY], stdout=subprocess.PIPE, text=True)
        assert proc.stdout is not None and proc.stdout.readline() == "up\n"
    Path(os.environ[READY]).write_text(str(proc.pid))
    time.sleep(600)  # until the outer test's SIGTERM


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("kind", [
    "family", pytest.param("chromium", marks=[
        pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium"), pytest.mark.slow]),
])
def test_a_sigterm_to_the_test_run_ends_every_process_its_tests_started(tmp_path: Path,
                                                                         kind: str) -> None:
    ready, tag = tmp_path / "ready", uuid.uuid4().hex
    env = dict(os.environ, **{CHILD: kind, READY: str(ready), "COGARCH_TEST_TAG": tag})
    env.pop("PYTEST_ADDOPTS", None)
    session = spawn(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
         f"{Path(__file__).relative_to(ROOT)}::test_inner_start_a_child_and_wait"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 120
        while not (ready.is_file() and ready.read_text()):
            assert session.poll() is None, f"the inner session ended: {session.communicate()[0]}"
            assert time.monotonic() < deadline, "the inner child did not start in 120 s"
            time.sleep(0.05)
        pgid = int(ready.read_text())
        assert group_members(pgid), "the child's group is empty before the SIGTERM"
        os.kill(session.pid, signal.SIGTERM)  # the pytest process only, as a CI runner does
        out, _ = session.communicate(timeout=60)
        assert session.returncode == pytest.ExitCode.INTERRUPTED, out
        assert group_members(pgid) == [], f"left of the child's group:\n{out}"
        deadline = time.monotonic() + 10  # what left the group (crash handlers) follows soon
        while tagged(tag) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert tagged(tag) == [], "processes of the child left behind"
    finally:
        stop(session)
        for pid in tagged(tag):
            os.kill(pid, signal.SIGKILL)
