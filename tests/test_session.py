"""Atomic writes of run outputs: whole files only, with the mode an ordinary open() gives;
an interrupted run that has nothing new keeps the run it would replace."""

import json
import os
import signal
import stat
from pathlib import Path

import pytest

from cogarch.compose.rundir import write_atomic
from cogarch.compose.session import run_session
from cogarch.run.observers import Observer


def test_write_atomic_replaces_whole_and_respects_umask(tmp_path):
    target = tmp_path / "out" / "curve.csv"
    old = os.umask(0o022)
    try:
        write_atomic(target, "a,b\n1,2\n")
        write_atomic(target, b"a,b\n3,4\n")
    finally:
        os.umask(old)
    assert target.read_text() == "a,b\n3,4\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o644
    assert [p.name for p in target.parent.iterdir()] == ["curve.csv"]  # no temp file left


def test_a_failed_write_leaves_the_old_file(tmp_path):
    target = tmp_path / "summary.json"
    write_atomic(target, "{}\n")
    with pytest.raises(TypeError):
        write_atomic(target, 42)  # type: ignore[arg-type]
    assert target.read_text() == "{}\n"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


class _SignalAt(Observer):
    """Sends SIGINT to this process at cycle ``cycle`` (a Ctrl-C once the run cycles)."""

    def __init__(self, cycle: int) -> None:
        self.cycle = cycle

    def on_cycle(self, cycle) -> None:
        if cycle.cycle == self.cycle:
            signal.raise_signal(signal.SIGINT)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


def test_an_overwrite_interrupted_before_its_first_iteration_leaves_the_old_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    out = tmp_path / "run"
    run_session(None, body="kinematic", iterations=1, seed=0, out=out, progress=False)
    before = _files(out)
    summary = run_session(None, body="kinematic", iterations=100, seed=3, out=out,
                          overwrite=True, progress=False, observers=[_SignalAt(5)])
    assert summary.signal == signal.SIGINT and summary.exit_status == 130
    assert summary.iterations_done == 0 and summary.out is None  # no "written:" line
    assert _files(out) == before and sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert capsys.readouterr().err.endswith(
        f"--out {out}: left as it was (interrupted before a first iteration: nothing new "
        "to keep)\n"
    )


def test_an_overwrite_interrupted_after_an_iteration_replaces_the_old_run(tmp_path: Path):
    out = tmp_path / "run"
    run_session(None, body="kinematic", iterations=1, seed=0, out=out, progress=False)
    first = run_session(None, body="kinematic", iterations=1, seed=3, progress=False)
    summary = run_session(None, body="kinematic", iterations=100, seed=3, out=out,
                          overwrite=True, progress=False, observers=[_SignalAt(first.cycles)])
    assert summary.iterations_done == 1 and summary.out == str(out)
    assert json.loads((out / "summary.json").read_text())["seed"] == 3
