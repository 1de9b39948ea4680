"""``cogarch run`` in process (click's CliRunner) and as the installed console script."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

import cogarch
import cogarch.session
from cogarch.bodies import KinematicBody
from cogarch.cli import cli

SHORT = ["--body", "kinematic", "--quiet", "--iterations", "1", "--seed", "1",
         "--set", "run.max_cycles=15000"]

BAD = [
    ("levels.motor.gradient.ssc=-1", ["levels.motor.gradient.ssc", "-1"]),
    ("levels.motor.fac=nan", ["levels.motor.fac", "nan"]),
    ("levels.motor.edges.weakk=0.1", ["levels.motor.edges.weakk", "unknown"]),
    ('levels.motor.fac="ten"', ["levels.motor.fac", "'ten'"]),
    ("levels.motor.gradient=5", ["levels.motor.gradient", "5"]),
    ("body.kinematic.max_step=-0.1", ["body.kinematic.max_step", "-0.1"]),
    ("run.max_cycles=0", ["run.max_cycles", "0"]),
]


def _script() -> str:
    found = Path(sys.executable).parent / "cogarch"
    return str(found) if found.exists() else (shutil.which("cogarch") or "cogarch")


def _empty(path: Path) -> bool:
    return not path.exists() or not any(path.iterdir())


# -- in process -----------------------------------------------------------------------


def test_run_writes_curve_and_summary(tmp_path: Path):
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["run", *SHORT, "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "completed" in result.output and "1/1 iterations" in result.output
    rows = (out / "curve.csv").read_text().splitlines()
    assert len(rows) == 2 and rows[0].startswith("iteration,cycles,")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is True and summary["iterations_done"] == 1
    assert summary["seed"] == 1 and summary["body"] == "kinematic"
    assert summary["cycles"] == int(rows[1].split(",")[1])


def test_run_stopped_at_the_cap_says_so(tmp_path: Path):
    args = ["run", "--body", "kinematic", "--quiet", "--iterations", "3"]
    result = CliRunner().invoke(cli, [*args, "--set", "run.max_cycles=50"])
    assert result.exit_code == 0, result.output
    assert "stopped at the cycle cap" in result.output
    assert "0/3 iterations in 50 cycles" in result.output


@pytest.mark.parametrize(("override", "fragments"), BAD)
def test_invalid_parameter_exits_non_zero_without_traceback(tmp_path: Path, override, fragments):
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["run", *SHORT, "--set", override, "--out", str(out)])
    assert result.exit_code == 1
    assert isinstance(result.exception, SystemExit)  # a clean exit, not an escaped exception
    assert "Traceback" not in result.output
    assert result.output.startswith("Error: ")
    for fragment in fragments:
        assert fragment in result.output
    assert _empty(out)


def test_iterations_option_is_validated_like_the_file():
    result = CliRunner().invoke(cli, ["run", "--body", "kinematic", "--quiet", "--iterations", "0"])
    assert result.exit_code == 1 and "run.iterations" in result.output
    assert "Traceback" not in result.output


def test_unknown_body_and_missing_file(tmp_path: Path):
    result = CliRunner().invoke(cli, ["run", "--body", "hovercraft", "--quiet"])
    assert result.exit_code == 1 and "body.kind" in result.output and "hovercraft" in result.output
    result = CliRunner().invoke(cli, ["run", str(tmp_path / "nope.toml"), "--quiet"])
    assert result.exit_code == 1 and "cannot read" in result.output
    assert "Traceback" not in result.output


class _NaNBody(KinematicBody):
    def __init__(self) -> None:
        super().__init__()
        self.applied = 0

    def apply(self, motor):
        super().apply(motor)
        self.applied += 1

    def sense(self):
        return (math.nan, 0.0) if self.applied >= 50 else super().sense()


def test_nan_sensor_exits_non_zero_and_writes_nothing(tmp_path: Path, monkeypatch):
    real = cogarch.session.build_runner
    monkeypatch.setattr(
        cogarch.session, "build_runner", lambda config, **kw: real(config, body=_NaNBody(), **kw)
    )
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["run", *SHORT, "--out", str(out)])
    assert result.exit_code == 1
    assert isinstance(result.exception, SystemExit)
    assert "cycle 50" in result.output and "nan" in result.output
    assert "Traceback" not in result.output
    assert _empty(out)


# -- the installed console script ------------------------------------------------------


def _cogarch(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([_script(), *args], capture_output=True, text=True, timeout=60)


def test_console_script_version():
    proc = _cogarch("--version")
    assert proc.returncode == 0
    assert cogarch.__version__ in proc.stdout


def test_console_script_run_is_deterministic_across_processes(tmp_path: Path):
    first, second = tmp_path / "a", tmp_path / "b"
    p1 = _cogarch("run", *SHORT, "--out", str(first))
    p2 = _cogarch("run", *SHORT, "--out", str(second))
    assert p1.returncode == 0 and p2.returncode == 0, p1.stderr + p2.stderr
    assert (first / "curve.csv").read_text() == (second / "curve.csv").read_text()
    # and it is the same run as in this process
    summary = cogarch.session.run_session(
        None, body="kinematic", iterations=1, seed=1, progress=False,
        overrides=["run.max_cycles=15000"],
    )
    assert json.loads((first / "summary.json").read_text())["cycles"] == summary.cycles


def test_console_script_invalid_parameter(tmp_path: Path):
    out = tmp_path / "run"
    proc = _cogarch("run", *SHORT, "--set", "levels.motor.edges.weak=-1", "--out", str(out))
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    assert "levels.motor.edges.weak" in proc.stderr and "-1" in proc.stderr
    assert _empty(out)
