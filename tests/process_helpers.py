"""Processes a test starts (Chromium, a CLI run, a server), each in a process group of its own.

:func:`spawn` starts a child in a new session, so that its whole group (Chromium's
renderers, a CLI's workers) can be killed at once; :func:`stop` does that and waits until
no process of the group is left. ``conftest.py`` stops whatever a test left at the test's
end, and whatever is left at all when the test run ends (SIGTERM included); on Linux the
child also gets SIGKILL if the test process dies without either (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Collection, Sequence
from pathlib import Path
from typing import Any

__all__ = ["CHROMIUM", "chromium", "group_members", "spawn", "spawned", "stop", "stop_all"]

_live: dict[int, subprocess.Popen[Any]] = {}
"""Children started by :func:`spawn` whose groups are not known to be empty, by pid."""


def _pdeathsig() -> Callable[[], None]:
    """A preexec function giving the child SIGINT and SIGTERM at their defaults, whatever
    the test run inherited (a shell's background job has SIGINT ignored), and asking Linux
    for SIGKILL when the parent dies.

    ``prctl`` is looked up here, in the parent, so the child only calls it.
    """
    prctl = ctypes.CDLL(None, use_errno=True).prctl if sys.platform.startswith("linux") else None

    def start_child() -> None:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        if prctl is not None:
            prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG

    return start_child


_DIE_WITH_PARENT = _pdeathsig()


def spawn(args: Sequence[str], **kwargs: Any) -> subprocess.Popen[Any]:
    """``subprocess.Popen(args, **kwargs)`` in a session (and process group) of its own."""
    proc: subprocess.Popen[Any] = subprocess.Popen(
        args, start_new_session=True, preexec_fn=_DIE_WITH_PARENT, **kwargs)
    _live[proc.pid] = proc
    return proc


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
"""Debian's headless browser, or None where it is not installed."""


def chromium(profile: str, size: tuple[int, int], **kwargs: Any) -> subprocess.Popen[Any]:
    """Headless Chromium on about:blank with its profile in ``profile``, DevTools on a free port.

    Its crash handlers (chrome_crashpad_handler) start sessions of their own; they end
    when the browser does.
    """
    assert CHROMIUM is not None, "no chromium installed"
    return spawn(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
         f"--window-size={size[0]},{size[1]}", "--remote-debugging-port=0", "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **kwargs)


def spawned() -> set[int]:
    """Pids of the children whose groups may still have processes."""
    return set(_live)


def group_members(pgid: int) -> list[int]:
    """Pids of the live (not zombie) processes of process group ``pgid``, from /proc."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z" and int(fields[2]) == pgid:  # state, ppid, pgrp
            found.append(int(entry.name))
    return found


def stop(proc: subprocess.Popen[Any], timeout: float = 10.0) -> None:
    """Kill ``proc``'s whole process group, reap ``proc`` and wait until the group is empty."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=timeout)
    for stream in (proc.stdin, proc.stdout, proc.stderr):
        if stream is not None:
            stream.close()
    deadline = time.monotonic() + timeout
    while (left := group_members(proc.pid)) and time.monotonic() < deadline:
        for pid in left:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, signal.SIGKILL)
        time.sleep(0.05)
    if not left:
        _live.pop(proc.pid, None)


def stop_all(keep: Collection[int] = ()) -> None:
    """Stop every child's group but those of the pids in ``keep``."""
    for pid, proc in list(_live.items()):
        if pid not in keep:
            stop(proc)


atexit.register(stop_all)
