"""Reading an input file: a regular file only, and no more of it than its kind may hold.

Every file cogarch reads as input (agent, world and sweep files, a sweep's earlier
results, a benchmark report, the files of a checkpoint and the summary of the run it
continues) goes through :func:`read_input`. Anything but a regular file (after links
are followed) is refused before it is opened, so a named pipe cannot block in
``open()`` and ``/dev/zero`` cannot be read forever; a file beyond its kind's limit is
refused from its size, and reading stops at the limit if the file grows meanwhile.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Callable
from pathlib import Path

__all__ = [
    "AGENT_FILE_LIMIT", "CHECKPOINT_FILE_LIMIT", "MIB", "REPORT_LIMIT", "RESULTS_LIMIT",
    "SUMMARY_LIMIT", "SWEEP_FILE_LIMIT", "read_input", "size_text",
]

MIB = 1024 * 1024
"""A mebibyte, the unit of the limits."""

AGENT_FILE_LIMIT = 4 * MIB
"""An agent or world file (the examples are 0.4 to 6.4 KB)."""

SWEEP_FILE_LIMIT = 16 * MIB
"""A sweep file (its 100,000-point limit written out at about 20 bytes a value is 2 MB)."""

RESULTS_LIMIT = 256 * MIB
"""A sweep's ``results.csv`` read back (one row a run)."""

REPORT_LIMIT = 256 * MIB
"""A ``cogarch bench learning --json`` report read by ``bench blocks``."""

CHECKPOINT_FILE_LIMIT = 256 * MIB
"""Each file of a checkpoint (a 200-iteration run's are 2.1 MB in all; the largest
grows about 130 bytes an iteration, so a million iterations fit)."""

SUMMARY_LIMIT = 1 * MIB
"""A run folder's ``summary.json`` (about 550 bytes)."""


def size_text(n: int) -> str:
    """``n`` bytes as the limits are stated: whole MiB when it is one, else bytes."""
    return f"{n // MIB} MiB" if n % MIB == 0 else f"{n:,} bytes"


_KINDS = (
    (stat.S_ISFIFO, "a named pipe"), (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
)


def _not_regular(path: Path, mode: int) -> str:
    """Why a file of ``mode`` is refused: what it is, and where its links lead."""
    if stat.S_ISDIR(mode):
        return os.strerror(errno.EISDIR)
    what = next((name for test, name in _KINDS if test(mode)), "not a file")
    real = os.path.realpath(path)
    via = f" ({real})" if real != os.path.abspath(path) else ""
    return f"not a regular file: {what}{via}"


def read_input(path: str | Path, limit: int, error: Callable[[str], Exception]) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    A fault raises ``error(reason)``, ``reason`` a short phrase ("No such file or
    directory", "not a regular file: a named pipe", "larger than its limit of 4 MiB
    (got 5,000,000 bytes)") for the caller to put after the file's name.
    """
    p = Path(path)
    try:
        before = os.stat(p)  # follows links: a link to a device is the device
        if not stat.S_ISREG(before.st_mode):
            raise error(_not_regular(p, before.st_mode))
        if before.st_size > limit:
            raise error(f"larger than its limit of {size_text(limit)} (got {before.st_size:,} "
                        "bytes)")
        # O_NONBLOCK: were it swapped for a named pipe since the stat, open() still returns
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise error(exc.strerror or str(exc)) from None
    try:
        now = os.fstat(fd)
        if not stat.S_ISREG(now.st_mode) or (now.st_dev, now.st_ino) != (
            before.st_dev, before.st_ino
        ):
            raise error("replaced while being opened")
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, min(limit + 1 - size, MIB))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > limit:
            raise error(f"larger than its limit of {size_text(limit)} (it grew while read)")
        return b"".join(chunks)
    except OSError as exc:
        raise error(exc.strerror or str(exc)) from None
    finally:
        os.close(fd)
