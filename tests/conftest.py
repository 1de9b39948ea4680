"""What a test starts ends with it, however the test run ends.

A SIGTERM (``timeout``, a cancelled CI job) ends the run as Ctrl-C does, so every
``finally`` and fixture finalizer runs; the process groups of children started with
:func:`process_helpers.spawn` are killed at the end of the test that started them, and
at the end of the run. A second SIGTERM kills them at once and ends the run.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator
from types import FrameType

import pytest
from process_helpers import spawned, stop_all


def _terminate(signum: int, frame: FrameType | None) -> None:
    """The first SIGTERM: stop the run as a KeyboardInterrupt would (finalizers run)."""
    signal.signal(signal.SIGTERM, _terminate_now)
    raise KeyboardInterrupt("SIGTERM")


def _terminate_now(signum: int, frame: FrameType | None) -> None:
    """A second SIGTERM: kill every child's group, then die of the signal."""
    stop_all()
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.kill(os.getpid(), signal.SIGTERM)


def pytest_configure(config: pytest.Config) -> None:
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminate)


def pytest_unconfigure(config: pytest.Config) -> None:
    stop_all()


@pytest.fixture(autouse=True)
def _end_what_the_test_started() -> Iterator[None]:
    """Kill the groups of the children this test spawned and left running."""
    before = spawned()
    yield
    stop_all(keep=before)
