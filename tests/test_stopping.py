"""A signal before the first cycle ends the process; later it asks the run to stop at a
cycle boundary. None is lost, whenever it comes, and none kills mid-cycle."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import types
from pathlib import Path

import pytest

from cogarch.compose.session import run_session
from cogarch.compose.stopping import Interrupted, StopSignals
from cogarch.run.observers import Observer
from cogarch.viz.signals import exit_on_signals


def test_a_signal_before_the_first_cycle_ends_with_its_status(capsys: pytest.CaptureFixture[str]):
    with pytest.raises(Interrupted) as exc, StopSignals():
        signal.raise_signal(signal.SIGINT)  # while the caller still reads inputs and builds
    assert exc.value.code == 130
    assert capsys.readouterr().err == (
        "interrupted (SIGINT): stopped before the first cycle, nothing written\n"
    )


class _Cycles(Observer):
    """Counts the cycles run."""

    def __init__(self) -> None:
        self.cycles = 0

    def on_cycle(self, cycle) -> None:
        self.cycles += 1


class _SignalsWhenCollected:
    """Raises SIGTERM from ``__del__``: its handler's exception is dropped, as in a finaliser."""

    def __del__(self) -> None:
        signal.raise_signal(signal.SIGTERM)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_a_signal_whose_exit_a_finaliser_dropped_still_ends_before_the_first_cycle():
    cycles = _Cycles()
    with StopSignals() as stop:
        obj = _SignalsWhenCollected()
        del obj  # Python prints "Exception ignored in ..." and goes on
        assert stop.signum == signal.SIGTERM
        with pytest.raises(Interrupted) as exc:
            run_session(None, body="kinematic", iterations=3, seed=0, progress=False,
                        observers=[cycles], stop=stop)
    assert exc.value.code == 143 and cycles.cycles == 0


class _SignalAt(Observer):
    """Sends ``signum`` to this process at cycle ``cycle``."""

    def __init__(self, signum: int, cycle: int) -> None:
        self.signum, self.cycle = signum, cycle

    def on_cycle(self, cycle) -> None:
        if cycle.cycle == self.cycle:
            signal.raise_signal(self.signum)


def test_a_signal_once_cycling_stops_the_run_at_that_cycle():
    summary = run_session(None, body="kinematic", iterations=3, seed=0, progress=False,
                          observers=[_SignalAt(signal.SIGTERM, 7)])
    assert summary.signal == signal.SIGTERM and summary.exit_status == 143
    assert summary.cycles == 7 and summary.stopped == "interrupted (SIGTERM)"


BLOCKED = textwrap.dedent("""
    import importlib, os, sys

    module, name = sys.argv[1].rsplit(".", 1)

    def blocked(*args, **kwargs):
        read, write = os.pipe()  # this process keeps the write end: the read never returns
        open(os.environ["BLOCKED_FLAG"], "w").close()
        os.read(read, 1)

    setattr(importlib.import_module(module), name, blocked)
    del sys.argv[1]
    from cogarch.cli import main
    main()
""")
"""A CLI whose step ``sys.argv[1]`` (module.function) blocks in a read, as a pipe or a
stalled mount would; the rest of the arguments are the command's."""


def _default_signals() -> None:
    for sig in (signal.SIGINT, signal.SIGTERM):  # whatever the test run inherited
        signal.signal(sig, signal.SIG_DFL)


@pytest.mark.parametrize(
    ("step", "command", "sig"),
    [
        ("cogarch.compose.session.load_config", "run", signal.SIGTERM),
        ("cogarch.compose.session.load_config", "run", signal.SIGINT),
        ("cogarch.compose.session.build_runner", "run", signal.SIGINT),
        ("cogarch.checkpoint.files.read", "resume", signal.SIGTERM),
    ],
)
def test_a_blocked_read_before_the_first_cycle_ends_on_a_signal(
    tmp_path: Path, step: str, command: str, sig: signal.Signals
):
    out = tmp_path / "run"
    run_session(None, body="kinematic", iterations=1, seed=0, out=out, progress=False)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    args = {"run": ["run", "--body", "kinematic", "--quiet", "--out", str(out), "--overwrite"],
            "resume": ["resume", str(out), "--iterations", "2", "--quiet"]}[command]
    flag = tmp_path / "blocked"
    proc = subprocess.Popen(
        [sys.executable, "-c", BLOCKED, step, *args], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, env={**os.environ, "BLOCKED_FLAG": str(flag)},
        preexec_fn=_default_signals,
    )
    try:
        while not flag.exists():
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=30)  # a guard: before, it never ended
    finally:
        proc.kill()
        proc.wait()
    name = signal.Signals(sig).name
    assert proc.returncode == 128 + sig
    assert stderr == f"interrupted ({name}): stopped before the first cycle, nothing written\n"
    assert stdout == ""
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocked", "run"]  # no partial, lock


def test_the_handlers_before_come_back_after():
    before = signal.getsignal(signal.SIGTERM)
    with StopSignals():
        assert signal.getsignal(signal.SIGTERM) is not before
    assert signal.getsignal(signal.SIGTERM) is before


def test_the_viewer_s_exit_leaves_an_installed_stop_alone():
    with StopSignals() as stop, exit_on_signals():
        stop.attach(types.SimpleNamespace(stop_reason=None))  # type: ignore[arg-type]
        signal.raise_signal(signal.SIGTERM)  # would be SystemExit mid-run if replaced
    assert stop.signum == signal.SIGTERM


def test_the_viewer_s_exit_replaces_only_the_default():
    if signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        pytest.skip("SIGTERM has a handler in this test process already")
    with pytest.raises(SystemExit) as exc, exit_on_signals():
        signal.raise_signal(signal.SIGTERM)
    assert exc.value.code == 128 + signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_wait_returns_when_a_signal_comes(capsys: pytest.CaptureFixture[str]):
    with StopSignals() as stop:
        timer = threading.Timer(0.2, signal.raise_signal, (signal.SIGINT,))
        timer.start()
        stop.wait("serving (Ctrl-C to stop)", poll=0.05)
        timer.join()
    out, err = capsys.readouterr()
    assert out == "serving (Ctrl-C to stop)\n"
    assert err == "\ninterrupted (SIGINT): closing\n"


def test_wait_returns_at_once_after_a_signal_that_stopped_the_run():
    runner = types.SimpleNamespace(stop_reason=None)
    with StopSignals() as stop:
        stop.attach(runner)  # type: ignore[arg-type]
        signal.raise_signal(signal.SIGHUP)
        stop.wait(poll=60.0)  # would block for a minute if it slept first
    assert stop.reason == runner.stop_reason == "interrupted (SIGHUP)"
