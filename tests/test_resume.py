"""``cogarch resume``: a run continued from a checkpoint writes what a straight run writes."""

import csv
import hashlib
import importlib.metadata as metadata
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from process_helpers import spawn, stop

from cogarch import plugins
from cogarch.checkpoint import files
from cogarch.checkpoint.resume import resume_session
from cogarch.cli import cli
from cogarch.compose.session import run_session
from cogarch.run.observers import Observer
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
    """Stops the run at the end of cycle ``cycle`` with a SIGTERM."""

    def __init__(self, cycle: int) -> None:
        self.cycle = cycle

    def on_cycle(self, cycle) -> None:
        if cycle.cycle == self.cycle:
            signal.raise_signal(signal.SIGTERM)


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
    (ckpt / "observers.json").unlink()  # as cogarch wrote checkpoints before format 2,
    with np.load(ckpt / "arrays.npz") as npz:  # with no arrays of the observers either
        kept = {k: npz[k] for k in npz.files if not k.startswith("observers/")}
    np.savez(ckpt / "arrays.npz", **kept)
    manifest = json.loads((ckpt / "manifest.json").read_text())
    manifest["format"] = 1
    del manifest["files"]["observers.json"]
    manifest["files"]["arrays.npz"] = hashlib.sha256((ckpt / "arrays.npz").read_bytes()).hexdigest()
    (ckpt / "manifest.json").write_text(json.dumps(manifest))
    result = CliRunner().invoke(cli, ["resume", str(out), "--iterations", "5", "--quiet"])
    assert result.exit_code == 0, result.output
    assert (out / "curve.csv").read_text() == (straight / "curve.csv").read_text()
    assert files.read(ckpt).manifest["format"] == files.FORMAT_VERSION


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _refused(out: Path, *args: str) -> str:
    """Resume ``out`` with ``args``: exit 1, one line, nothing in or beside ``out`` changed."""
    before, beside = _snapshot(out), sorted(out.parent.iterdir())
    result = CliRunner().invoke(cli, ["resume", str(out), "--quiet", *args])
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    assert _snapshot(out) == before and sorted(out.parent.iterdir()) == beside
    return lines[0]


def test_a_checkpoint_of_another_run_is_refused_naming_both(tmp_path: Path):
    out, other = tmp_path / "run", tmp_path / "other"
    _run(out, 3)
    _run(other, 3, seed=1)
    shutil.rmtree(out / "checkpoint")
    shutil.copytree(other / "checkpoint", out / "checkpoint")
    cycles = [json.loads((d / "summary.json").read_text())["cycles"] for d in (other, out)]
    line = _refused(out, "--iterations", "4")
    assert line == (
        f"Error: resume {out}: the checkpoint is not the run in {out} (checkpoint: <embedded "
        f"thesis default>, body kinematic, seed 1, 3 iterations in {cycles[0]} cycles; "
        f"summary.json: <embedded thesis default>, body kinematic, seed 0, 3 iterations in "
        f"{cycles[1]} cycles): not resuming"
    )


@pytest.fixture(scope="module")
def capped(tmp_path_factory) -> Path:
    """The 10 iterations of ``straight``, stopped at a cycle cap of 700 (exit status 3)."""
    out = tmp_path_factory.mktemp("capped") / "run"
    summary = _run(out, 10, overrides=["run.max_cycles=700"])
    assert summary.exit_status == 3 and summary.cycles == 700
    return out


def test_resuming_a_run_stopped_at_its_cap_is_refused_unless_the_cap_is_raised(capped: Path):
    line = _refused(capped)
    assert line == (f"Error: resume {capped}: the run stopped at its cycle cap (700 cycles); "
                    "give --max-cycles more than 700 to go on")
    assert _refused(capped, "--max-cycles", "700") == (
        "Error: --max-cycles: must be more than the 700 cycles the run has done (got 700)")
    assert _refused(capped, "--max-cycles", "1000000001") == (
        "Error: --max-cycles: run.max_cycles: must be <= 1000000000 (got 1000000001)")
    assert _refused(capped, "--max-cycles", "0") == (
        "Error: --max-cycles: run.max_cycles: must be >= 1 (got 0)")


def test_a_capped_run_resumed_with_a_higher_cap_equals_the_straight_run(
    straight: Path, capped: Path, tmp_path: Path
):
    out = tmp_path / "run"
    shutil.copytree(capped, out)
    resumed = _resume(out, max_cycles=500_000)  # the straight run's cap: the default
    assert resumed.completed
    assert _differing(out, straight) == []
    assert _summary(out) == _summary(straight)
    manifest = files.read(out / "checkpoint").manifest
    assert manifest["agent"]["run"]["max_cycles"] == 500_000


LINER = '''
"""Appends a line per iteration to observers/lines.txt, as a log observer does."""
from cogarch.run.observers import Observer


class Liner(Observer):
    def setup(self, run):
        self.path = run.observer_dir / "lines.txt"

    def on_iteration(self, record):
        self.path.parent.mkdir(exist_ok=True)
        with open(self.path, "a") as fh:
            fh.write(f"iteration {record.iteration}: {record.cycles} cycles\\n")
'''


@pytest.fixture
def liner(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A plugin distribution ``fixture-liner`` 1.0 giving the observer ``liner``, installed
    (on the path and in the registry); returns the folder it is installed in."""
    root = tmp_path / "site"
    info = root / "fixture_liner-1.0.dist-info"
    info.mkdir(parents=True)
    (root / "fixture_liner.py").write_text(LINER)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fixture-liner\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[cogarch.observer]\nliner = fixture_liner:Liner\n")
    monkeypatch.syspath_prepend(str(root))
    monkeypatch.setattr(plugins, "_REGISTRY", plugins.Registry(metadata.distributions()))
    return root


def test_observer_files_are_carried_into_the_resumed_run(liner: Path, tmp_path: Path):
    straight, out = tmp_path / "straight", tmp_path / "run"
    _run(straight, 6, named=["liner"])
    _run(out, 3, named=["liner"])
    assert len((out / "observers" / "lines.txt").read_text().splitlines()) == 3
    _resume(out, iterations=6)
    lines = (out / "observers" / "lines.txt").read_text()
    assert lines == (straight / "observers" / "lines.txt").read_text()
    with open(out / "curve.csv", newline="") as fh:
        cycles = [row["cycles"] for row in csv.DictReader(fh)]
    assert lines.splitlines() == [f"iteration {i}: {c} cycles" for i, c in enumerate(cycles, 1)]


def test_an_observer_file_that_is_no_regular_file_is_refused(tmp_path: Path):
    out = tmp_path / "run"
    _run(out, 2)
    (out / "observers").mkdir()
    os.mkfifo(out / "observers" / "pipe")
    line = _refused(out, "--iterations", "3")
    assert line == (f"Error: resume {out}: {out}/observers/pipe is not a regular file, so it "
                    "cannot be carried into the continued run (remove it to resume)")


def _uninstall(root: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p != str(root)])
    monkeypatch.setattr(plugins, "_REGISTRY", plugins.Registry(metadata.distributions()))


def test_resuming_without_a_plugin_the_run_used_names_the_plugin(
    liner: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    out = tmp_path / "run"
    _run(out, 2, named=["liner"])
    _uninstall(liner, monkeypatch)
    line = _refused(out, "--iterations", "3")
    assert line.startswith(
        f"Error: resume {out}: the run uses observer 'liner' of plugin fixture-liner 1.0, not "
        "installed now: install it again to resume (observers[0]: unknown observer 'liner'"
    ), line


def test_an_older_checkpoint_names_the_plugin_from_its_versions(
    liner: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    out = tmp_path / "run"
    _run(out, 2, named=["liner"])
    path = out / "checkpoint" / "manifest.json"
    manifest = json.loads(path.read_text())
    del manifest["components"]  # as written before checkpoints recorded them
    path.write_text(json.dumps(manifest))
    _uninstall(liner, monkeypatch)
    line = _refused(out, "--iterations", "3")
    assert line.startswith(
        f"Error: resume {out}: the checkpoint was written with plugin fixture-liner 1.0, not "
        "installed now (observers[0]: unknown observer 'liner'"
    ), line
