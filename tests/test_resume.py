"""``cogarch resume``: a run continued from a checkpoint writes what a straight run writes."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from process_helpers import spawn, stop

from cogarch.checkpoint import files
from cogarch.checkpoint.resume import resume_session
from cogarch.cli import cli
from cogarch.observers import Observer
from cogarch.session import run_session
from cogarch.viz.outputs import run_outputs

OUTPUTS = ("curve.csv", "replay.html", "curve.png", "paths.png", "map.png")
"""The files of a run that a resume must write byte for byte as a straight run does."""


def _run(out: Path, iterations: int, body: str = "kinematic", seed: int = 0, **kw):
    return run_session(None, body=body, iterations=iterations, seed=seed, out=out,
                       progress=False, outputs=run_outputs, **kw)


def _resume(out: Path, **kw):
    return resume_session(out, progress=False, outputs=run_outputs, **kw)


def _differing(a: Path, b: Path) -> list[str]:
    return [n for n in OUTPUTS if (a / n).read_bytes() != (b / n).read_bytes()]


def _summary(out: Path) -> dict:
    data = json.loads((out / "summary.json").read_text())
    data.pop("wall_s")
    data.pop("out")
    return data


@pytest.fixture(scope="module")
def straight(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("straight") / "run"
    _run(out, 10)
    return out


def test_five_then_resumed_to_ten_equals_ten_straight(straight: Path, tmp_path: Path):
    out = tmp_path / "run"
    _run(out, 5)
    assert len((out / "curve.csv").read_text().splitlines()) == 6
    _resume(out, iterations=10)
    assert _differing(out, straight) == []  # the replay covers all 10 iterations, as straight
    assert _summary(out) == _summary(straight)
    assert files.read(out / "checkpoint").manifest["iteration"] == 10


class _StopAt(Observer):
    """Stops the run at the end of cycle ``cycle``, as a SIGTERM does."""

    def __init__(self, cycle: int) -> None:
        self.cycle = cycle

    def on_cycle(self, runner) -> None:
        if runner.cycle == self.cycle:
            runner.stop_reason = "interrupted (SIGTERM)"


def test_a_run_stopped_mid_iteration_resumes_to_the_straight_run(straight: Path, tmp_path: Path):
    out = tmp_path / "run"
    summary = _run(out, 10, checkpoint_every=250, observers=[_StopAt(1234)])
    assert not summary.completed
    manifest = files.read(out / "checkpoint").manifest
    assert manifest["cycle"] == 1234 and manifest["checkpoint_every"] == 250
    resumed = _resume(out)
    assert resumed.completed
    assert _differing(out, straight) == []


@pytest.mark.slow
def test_the_dart_body_resumes_bit_identically(tmp_path: Path):
    straight, out = tmp_path / "straight", tmp_path / "run"
    _run(straight, 10, body="dart")
    _run(out, 5, body="dart")
    _resume(out, iterations=10)
    assert _differing(out, straight) == []


@pytest.mark.slow
def test_a_run_killed_after_a_checkpoint_resumes_to_the_straight_run(tmp_path: Path):
    # 20 iterations (about 6,000 cycles): it is killed after its first checkpoint, at cycle
    # 300 or soon after, with most of the run still to go
    straight, out = tmp_path / "straight", tmp_path / "run"
    _run(straight, 20, seed=1)
    cmd = [sys.executable, "-c", "from cogarch.cli import main; main()", "run", "--body",
           "kinematic", "--iterations", "20", "--seed", "1", "--quiet", "--out", str(out),
           "--checkpoint-every", "300"]
    proc = spawn(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        while not list(tmp_path.glob(".run.partial-*/checkpoint/manifest.json")):
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.005)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        stop(proc)
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists()
    (partial,) = tmp_path.glob(".run.partial-*")
    cycle = files.read(files.find(partial)).manifest["cycle"]
    assert cycle % 300 == 0
    refused = CliRunner().invoke(cli, ["run", "--body", "kinematic", "--out", str(out)])
    assert refused.exit_code == 1 and "cogarch resume" in refused.output
    result = CliRunner().invoke(cli, ["resume", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    assert _differing(out, straight) == []
    assert not list(tmp_path.glob(".run.*"))  # the killed run's folder is gone once resumed


def test_resuming_a_run_that_has_done_its_iterations_is_refused(straight: Path):
    result = CliRunner().invoke(cli, ["resume", str(straight), "--iterations", "10"])
    assert result.exit_code == 1
    assert "done 10 iterations already; give --iterations more than 10" in result.output


def test_checkpoint_every_needs_an_out_folder():
    result = CliRunner().invoke(cli, ["run", "--checkpoint-every", "100"])
    assert result.exit_code == 2 and "--checkpoint-every needs --out" in result.output


def test_a_run_stopped_at_the_cap_leaves_its_checkpoint(tmp_path: Path):
    out = tmp_path / "run"
    summary = run_session(None, body="kinematic", iterations=10, out=out, progress=False,
                          overrides=["run.max_cycles=700"])
    assert not summary.completed and summary.cycles == 700
    assert files.read(out / "checkpoint").manifest["cycle"] == 700


def test_run_overwrite_starts_afresh_over_a_killed_run_s_checkpoint(tmp_path: Path):
    out = tmp_path / "run"
    _run(out, 2)
    killed = tmp_path / ".run.partial-999999"  # as a SIGKILLed run leaves it
    killed.mkdir()
    (out / "checkpoint").rename(killed / "checkpoint")
    shutil.rmtree(out)
    args = ["run", "--body", "kinematic", "--out", str(out), "--iterations", "2", "--quiet"]
    refused = CliRunner().invoke(cli, args)
    assert refused.exit_code == 1 and f"left a checkpoint in {killed}" in refused.output
    assert (killed / "checkpoint" / "manifest.json").exists()
    forced = CliRunner().invoke(cli, [*args, "--overwrite"])
    assert forced.exit_code == 0, forced.output
    assert not killed.exists()


def test_resuming_with_the_fcl_detector_says_it_may_drift(tmp_path: Path):
    out = tmp_path / "run"
    run_session(None, body="dart", iterations=1, out=out, progress=False,
                overrides=['body.dart.detector="fcl"'])
    result = CliRunner().invoke(cli, ["resume", str(out), "--iterations", "2", "--quiet"])
    assert result.exit_code == 0, result.output
    assert "note: the FCL collision detector keeps contact state" in result.output


FORMAT_2 = Path(__file__).parent / "data" / "format-2-run"
"""A run of 3 iterations (kinematic body, seed 5) with its checkpoint, as format 2 saved it."""

THEN = [
    "levels.motor.advantage.away=1", "levels.motor.follow_within=0", "levels.motor.edges.weak=0.05",
    "levels.sensor.progress=change", "levels.motor.score=change",
]
"""The default agent as it was when that run was saved (its checkpoint keeps its agent file)."""


def _old_run(tmp_path: Path) -> Path:
    out = tmp_path / "old"
    shutil.copytree(FORMAT_2, out)
    assert json.loads((out / "checkpoint" / "manifest.json").read_text())["format"] == 2
    return out


def test_a_format_2_checkpoint_resumes_to_the_straight_run(tmp_path: Path):
    out, straight = _old_run(tmp_path), tmp_path / "straight"
    _run(straight, 5, seed=5, overrides=THEN)
    result = CliRunner().invoke(cli, ["resume", str(out), "--iterations", "5", "--quiet"])
    assert result.exit_code == 0, result.output
    assert (out / "curve.csv").read_text() == (straight / "curve.csv").read_text()
    assert files.read(out / "checkpoint").manifest["format"] == files.FORMAT_VERSION


def test_a_format_1_checkpoint_still_resumes_its_replay_restarting(tmp_path: Path):
    out, straight = _old_run(tmp_path), tmp_path / "straight"
    _run(straight, 5, seed=5, overrides=THEN)
    ckpt = out / "checkpoint"
    (ckpt / "observers.json").unlink()  # as cogarch wrote checkpoints before format 2
    manifest = json.loads((ckpt / "manifest.json").read_text())
    manifest["format"] = 1
    del manifest["files"]["observers.json"]
    (ckpt / "manifest.json").write_text(json.dumps(manifest))
    result = CliRunner().invoke(cli, ["resume", str(out), "--iterations", "5", "--quiet"])
    assert result.exit_code == 0, result.output
    assert (out / "curve.csv").read_text() == (straight / "curve.csv").read_text()
    assert files.read(ckpt).manifest["format"] == files.FORMAT_VERSION
