"""A signal asks the run to stop; none is lost, whenever it comes, and none kills mid-cycle."""

from __future__ import annotations

import signal
import threading

import pytest

from cogarch.session import run_session
from cogarch.stopping import StopSignals
from cogarch.viz.signals import exit_on_signals


def test_a_signal_before_the_run_is_built_stops_it_before_its_first_cycle():
    with StopSignals() as stop:
        signal.raise_signal(signal.SIGINT)  # while the caller still imports and builds
        summary = run_session(None, body="kinematic", iterations=3, seed=0, progress=False,
                              stop=stop)
    assert summary.signal == signal.SIGINT and summary.exit_status == 130
    assert summary.cycles == 0 and summary.iterations_done == 0
    assert summary.stopped == "interrupted (SIGINT)"


def test_the_handlers_before_come_back_after():
    before = signal.getsignal(signal.SIGTERM)
    with StopSignals():
        assert signal.getsignal(signal.SIGTERM) is not before
    assert signal.getsignal(signal.SIGTERM) is before


def test_the_viewer_s_exit_leaves_an_installed_stop_alone():
    with StopSignals() as stop, exit_on_signals():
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


def test_wait_returns_at_once_after_a_signal():
    with StopSignals() as stop:
        signal.raise_signal(signal.SIGHUP)
        stop.wait(poll=60.0)  # would block for a minute if it slept first
    assert stop.reason == "interrupted (SIGHUP)"
