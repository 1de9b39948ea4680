"""``cogarch run`` in process (click's CliRunner) and as the installed console script."""

from __future__ import annotations

import json
import math
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest
from click.testing import CliRunner
from process_helpers import spawn

import cogarch
import cogarch.compose.session
from cogarch.bodies import KinematicBody
from cogarch.checkpoint import files
from cogarch.cli import cli
from cogarch.core.errors import CogarchError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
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


def test_run_stopped_at_the_cap_says_so_and_exits_3(tmp_path: Path):
    out = tmp_path / "run"
    literal = str(EXAMPLES / "thesis-literal.toml")
    args = ["run", literal, "--body", "kinematic", "--iterations", "2"]
    result = CliRunner().invoke(cli, [*args, "--set", "run.max_cycles=2000", "--out", str(out)],
                                catch_exceptions=False)
    assert result.exit_code == 3, result.output
    assert "stopped at the cycle cap (2,000 cycles)" in result.output
    assert "0/2 iterations in 2000 cycles" in result.output
    assert "no iteration completed" in result.output and "None" not in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is False and summary["stopped"].startswith("stopped at the cycle")
    assert summary["learning_ratio"] is None and summary["notes"]["learning_ratio"]


def test_run_takes_a_world_file_and_a_cycle_cap_as_bench_learning_does(tmp_path: Path):
    out = tmp_path / "run"
    world = EXAMPLES / "world-shuffled.toml"
    result = CliRunner().invoke(cli, ["run", "--body", "kinematic", "--iterations", "2",
                                      "--world", str(world), "--max-cycles", "150",
                                      "--out", str(out)], catch_exceptions=False)
    assert result.exit_code == 3, result.output  # stopped at the cap
    assert "stopped at the cycle cap (150 cycles)" in result.output
    kept = json.loads((out / "checkpoint" / "manifest.json").read_text())["agent"]
    assert kept["world"]["targets"] == tomllib.loads(world.read_text())["world"]["targets"]
    assert kept["run"]["max_cycles"] == 150
    both = CliRunner().invoke(cli, ["run", "--quiet", "--max-cycles", "150",
                                    "--set", "run.max_cycles=300"])
    assert both.exit_code == 1 and "disagree" in both.output, both.output


def test_short_run_labels_say_which_iterations(tmp_path: Path):
    result = CliRunner().invoke(cli, ["run", "--body", "kinematic", "--quiet", "--iterations", "5"])
    assert result.exit_code == 0, result.output
    assert "iterations 1-5 " in result.output and "10" not in result.output.split("\n")[1]
    assert "learning ratio none (5 iterations, fewer than 20" in result.output
    assert "None" not in result.output


def test_run_help_names_the_files_and_the_exit_statuses():
    text = CliRunner().invoke(cli, ["run", "--help"]).output
    flat = " ".join(text.split())
    assert "curve.csv, summary.json, curve.png, paths.png, map.png and replay.html" in flat
    assert "3 the run stopped at its cycle cap" in flat and "130 stopped by SIGINT" in flat


@pytest.mark.parametrize(
    ("out", "fragment"),
    [("", "--out: empty folder name"),
     ("/dev/null", "--out /dev/null: exists and is not a folder")],
)
def test_out_that_cannot_be_a_folder_is_refused_before_the_run(out, fragment):
    result = CliRunner().invoke(cli, ["run", *SHORT, "--out", out])
    assert result.exit_code == 1
    assert result.output == f"Error: {fragment}" + result.output.split(fragment, 1)[1]
    assert result.output.count("\n") == 1 and "cycles" not in result.output


def test_out_under_a_file_is_refused_before_the_run(tmp_path: Path):
    (tmp_path / "file").write_text("x")
    result = CliRunner().invoke(cli, ["run", *SHORT, "--out", str(tmp_path / "file" / "run")])
    assert result.exit_code == 1
    assert result.output == f"Error: --out {tmp_path}/file/run: {tmp_path}/file is a file, " \
        "not a folder\n"


@pytest.mark.slow
def test_second_run_into_a_folder_is_refused_unless_overwrite(tmp_path: Path):
    out = tmp_path / "run"
    assert CliRunner().invoke(cli, ["run", *SHORT, "--out", str(out)]).exit_code == 0
    first = (out / "summary.json").read_text()
    again = CliRunner().invoke(cli, ["run", *SHORT, "--seed", "2", "--out", str(out)])
    assert again.exit_code == 1
    assert again.output == f"Error: --out {out}: holds a run already (use --overwrite to " \
        "replace it)\n"
    assert (out / "summary.json").read_text() == first
    forced = CliRunner().invoke(cli, ["run", *SHORT, "--seed", "2", "--out", str(out),
                                      "--overwrite"])
    assert forced.exit_code == 0, forced.output
    assert json.loads((out / "summary.json").read_text())["seed"] == 2
    assert sorted(p.name for p in out.iterdir()) == [
        "checkpoint", "curve.csv", "curve.png", "map.png", "paths.png", "replay.html",
        "summary.json"
    ]
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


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


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["--body", "kinematic", "--set", "body.kind=dart"],
         "Error: body.kind: --body and --set 'body.kind=dart' disagree (got 'kinematic' and "
         "'dart'); give it once"),
        (["--body", "kinematic", "--iterations", "1", "--set", "run.iterations=-5"],
         "Error: run.iterations: --iterations and --set 'run.iterations=-5' disagree (got 1 and "
         "-5); give it once"),
        (["--body", 'dart" #'],
         "Error: body.kind: unknown body 'dart\" #'; did you mean 'dart'? (known: "),
        (["--body", "kinematic", "--set", "run.seed=3\nrun.bogus = 1"],
         "Error: --set 'run.seed=3\\nrun.bogus = 1': the value is not one TOML value (it also "
         "assigns run); give each key its own --set"),
    ],
)
def test_options_and_set_values_are_data_and_agree_or_are_refused(args, line):
    result = CliRunner().invoke(cli, ["run", "--quiet", "--set", "run.max_cycles=300", *args])
    assert result.exit_code == 1, result.output
    assert result.output.startswith(line) and len(result.output.splitlines()) == 1, result.output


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
    real = cogarch.compose.session.build_runner
    monkeypatch.setattr(
        cogarch.compose.session, "build_runner",
        lambda config, **kw: real(config, body=_NaNBody(), **kw)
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
    return subprocess.run([_script(), *args], capture_output=True, text=True, timeout=180)


def test_console_script_version():
    proc = _cogarch("--version")
    assert proc.returncode == 0
    assert cogarch.__version__ in proc.stdout


@pytest.mark.slow
def test_console_script_run_is_deterministic_across_processes(tmp_path: Path):
    first, second = tmp_path / "a", tmp_path / "b"
    p1 = _cogarch("run", *SHORT, "--out", str(first))
    p2 = _cogarch("run", *SHORT, "--out", str(second))
    assert p1.returncode == 0 and p2.returncode == 0, p1.stderr + p2.stderr
    assert (first / "curve.csv").read_text() == (second / "curve.csv").read_text()
    # and it is the same run as in this process
    summary = cogarch.compose.session.run_session(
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


def _start_long_run(out: Path, *extra: str) -> subprocess.Popen[str]:
    """A run far too long to finish, once it cycles (its first checkpoint exists): a signal
    before its first cycle would end it with nothing written."""
    proc = spawn(
        [_script(), "run", "--body", "kinematic", "--quiet", "--iterations", "1000000",
         "--out", str(out), "--checkpoint-every", "2000", *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    checkpoint = out.parent / f".{out.name}.partial-{proc.pid}" / "checkpoint"
    while not checkpoint.exists():
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    return proc


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_writes_what_exists_and_leaves_no_temp_files(tmp_path: Path, sig, status):
    out = tmp_path / "run"
    proc = _start_long_run(out)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == status, stderr
    assert "Traceback" not in stderr
    name = signal.Signals(sig).name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is False and summary["stopped"] == f"interrupted ({name})"
    rows = (out / "curve.csv").read_text().splitlines()
    assert len(rows) == summary["iterations_done"] + 1
    assert f"interrupted ({name})" in stdout
    assert sorted(p.name for p in out.iterdir()) == [
        "checkpoint", "curve.csv", "curve.png", "map.png", "paths.png", "replay.html",
        "summary.json"
    ]
    assert files.read(out / "checkpoint").manifest["cycle"] == summary["cycles"]
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no partial folder, lock or .tmp


@pytest.mark.slow
def test_a_second_live_run_into_the_same_folder_is_refused(tmp_path: Path):
    out = tmp_path / "run"
    first = _start_long_run(out)
    try:
        second = _cogarch("run", *SHORT, "--out", str(out), "--overwrite")
        assert second.returncode == 1
        assert second.stderr == f"Error: --out {out}: another run is writing into it " \
            f"(lock {tmp_path}/.run.lock)\n"
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=120)
    assert first.returncode == 143
    assert json.loads((out / "summary.json").read_text())["seed"] == 0  # the first run's


@pytest.mark.slow
def test_a_signal_under_the_live_viewer_writes_the_run(tmp_path: Path):
    out = tmp_path / "run"
    proc = _start_long_run(out, "--view")
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 143, stderr
    assert json.loads((out / "summary.json").read_text())["stopped"] == "interrupted (SIGTERM)"
    assert "viewer: http://" in stdout and "Traceback" not in stderr
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


@pytest.fixture
def unwritable(tmp_path: Path):
    """A folder no one can create files in: mode 0555, or immutable (chattr +i) for root."""
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o555)
    immutable = False
    try:
        (folder / "probe").touch()
    except PermissionError:
        pass
    else:  # root writes through modes
        (folder / "probe").unlink()
        chattr = subprocess.run(["chattr", "+i", str(folder)], capture_output=True)
        immutable = chattr.returncode == 0
        if not immutable:
            pytest.skip("cannot make a folder unwritable here (root without chattr)")
    yield folder
    if immutable:
        subprocess.run(["chattr", "-i", str(folder)], check=True)
    folder.chmod(0o755)


def test_an_unwritable_folder_is_refused_before_the_first_cycle(unwritable: Path):
    out = unwritable / "run"
    result = CliRunner().invoke(cli, ["run", *SHORT, "--out", str(out)])
    assert result.exit_code == 1
    assert result.output.startswith(f"Error: --out {out}: cannot write: ")
    assert result.output.count("\n") == 1 and "iterations" not in result.output
    assert list(unwritable.iterdir()) == []


# -- the live viewer's options ---------------------------------------------------------


@pytest.mark.parametrize("host", ["::ffff:0.0.0.0", "::ffff:127.0.0.1"])
def test_an_ipv4_mapped_host_is_refused_before_the_server_starts(host):
    from cogarch.viz.server import MeshcatServer

    # D14, D15: the probe bound it, then the server failed on every port: "it said []"
    server = MeshcatServer(host=host)
    mapped = host.removeprefix("::ffff:")
    with pytest.raises(CogarchError) as info:
        server.start()
    assert str(info.value) == (
        f"--host '{host}': cannot listen there (Invalid argument: an IPv4-mapped address, which "
        f"the viewer listens on as IPv6 only; give {mapped})"
    )
    assert server.pid is None


def test_the_wider_host_warning_reads_the_address_not_its_spelling():
    from cogarch.viz.server import exposure_warning

    for loopback in ("localhost", "127.0.0.2", "::1", "0:0:0:0:0:0:0:1", "::ffff:127.0.0.1"):
        assert exposure_warning(loopback) is None, loopback
    for wider in ("0.0.0.0", "::", "::ffff:10.1.2.3", "::ffff:0.0.0.0", "10.1.2.3", "example.org"):
        assert f"--host {wider}: the viewer is served beyond" in (exposure_warning(wider) or "")


@pytest.mark.parametrize(
    ("args", "flag"),
    [(["--view-set", "max_cps=10"], "--view-set"), (["--keep-open"], "--keep-open")],
)
def test_a_viewer_option_without_view_is_a_usage_error(args, flag):
    # D19: --view-set max_cps=10 without --view ran at full speed, unsaid
    result = CliRunner().invoke(cli, ["run", *SHORT, *args])
    assert result.exit_code == 2, result.output
    assert f"Error: {flag} needs --view (or --observer meshcat)" in result.output
    assert "cycles/s" not in result.output


# -- bench options -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "message"),
    [
        # L07: 10^21 was taken, and the random baseline ran without a usable cap
        (["learning", "--baseline-cycles", "1000000000000000000000"],
         "Invalid value for '--baseline-cycles': 1000000000000000000000 is not in the range "
         "1<=x<=1000000000"),
        (["learning", "--baseline-cycles", "1000000001"], "1<=x<=1000000000"),
        # L01: one cycle, one round: timings of one sample each, noise 0.0
        (["speed", "--cycles", "99"], "Invalid value for '--cycles': 99 is not in the range "
                                      "100<=x<=1000000000"),
        (["speed", "--repeats", "2"], "Invalid value for '--repeats': 2 is not in the range x>=3"),
    ],
)
def test_bench_counts_are_bounded_before_anything_runs(args, message, monkeypatch):
    import cogarch.bench.learning
    import cogarch.bench.speed

    def never(*args, **kwargs):
        raise AssertionError("the benchmark ran")

    monkeypatch.setattr(cogarch.bench.learning, "learning_benchmark", never)
    monkeypatch.setattr(cogarch.bench.speed, "speed_benchmark", never)
    result = CliRunner().invoke(cli, ["bench", *args])
    assert result.exit_code == 2, result.output
    assert message in result.output


def test_bench_speed_takes_its_least_counts(monkeypatch):
    import cogarch.bench.speed

    asked = []
    monkeypatch.setattr(cogarch.bench.speed, "speed_benchmark",
                        lambda cycles, repeats: asked.append((cycles, repeats)) or {})
    monkeypatch.setattr(cogarch.bench.speed, "text_report", lambda report: "done")
    result = CliRunner().invoke(cli, ["bench", "speed", "--cycles", "100", "--repeats", "3"])
    assert result.exit_code == 0, result.output
    assert asked == [(100, 3)]
