"""``cogarch sweep``: its designs checked before anything runs, runs on Dask, results kept."""

from __future__ import annotations

import csv
import fcntl
import importlib.metadata as metadata
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from click.testing import CliRunner
from plugin_fixtures import write_fixtures
from process_helpers import spawn, stop

import cogarch.experiments.design as design_module
from cogarch import plugins
from cogarch.bench.learning import figures, run_controller
from cogarch.cli import cli
from cogarch.compose.config import default_text
from cogarch.compose.session import prepare_config
from cogarch.core.errors import ConfigError, NonFiniteError
from cogarch.experiments.design import load_sweep
from cogarch.experiments.results import ResultsFile
from cogarch.experiments.sweep import run_sweep

BIN = Path(sys.executable).parent
HEAD = """[sweep]
body = "kinematic"
iterations = 3
seeds = [0, 1]
set = ["run.max_cycles=20000"]
"""
SMALL = HEAD + '[sweep.grid]\n"levels.motor.exploration.radius_max" = [0.6, 1.2]\n'


def _file(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


DEFAULT_SIGINT = [sys.executable, "-c",
                  "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
                  "os.execv(sys.argv[1], sys.argv[1:])"]
"""Prefix of a command whose process gets SIGINT at its default, whatever this one inherited
(a shell's background job starts with SIGINT ignored, and exec keeps that)."""


@pytest.fixture
def fixture_plugins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The fixture plugins (observer ``counter``) and everything installed, as the registry."""
    root = tmp_path / "plugins"
    root.mkdir()
    write_fixtures(root)
    monkeypatch.syspath_prepend(str(root))
    monkeypatch.delenv(plugins.PREFER_ENV, raising=False)
    monkeypatch.setattr(plugins, "_REGISTRY",
                        plugins.Registry(metadata.distributions(path=[str(root), *sys.path])))


# --- the design, by hand ---------------------------------------------------------------------

def test_a_grid_is_every_combination(tmp_path):
    sweep = load_sweep(_file(tmp_path, HEAD + """[sweep.grid]
"levels.motor.fac" = [5.0, 10.0, 14.0]
"levels.sensor.sectors" = [4, 8]
"""))
    got = [(p.values["levels.motor.fac"], p.values["levels.sensor.sectors"]) for p in sweep.points]
    assert got == [(5.0, 4), (5.0, 8), (10.0, 4), (10.0, 8), (14.0, 4), (14.0, 8)]
    assert sweep.seeds == (0, 1) and sweep.iterations == 3
    config = sweep.configs[3]
    assert config.level("motor").params.motor.fac == 10.0
    assert config.level("sensor").params.readings.sectors == 8


def test_one_at_a_time_varies_each_key_alone(tmp_path):
    sweep = load_sweep(_file(tmp_path, HEAD + """[sweep.one_at_a_time]
"levels.motor.fac" = [5.0, 14.0]
"levels.sensor.hysteresis" = [0.1]
"""))
    assert [p.values for p in sweep.points] == [
        {"levels.motor.fac": 5.0}, {"levels.motor.fac": 14.0}, {"levels.sensor.hysteresis": 0.1}
    ]
    # the file's value where a point is silent
    assert sweep.configs[2].level("motor").params.motor.fac == 10.0


RANDOM = HEAD + """[sweep.random]
n = 400
seed = SEED
"levels.motor.gradient.need" = { lo = 1e-6, hi = 1e-2, log = true }
"levels.motor.exploration.radius_max" = { lo = 0.3, hi = 1.5 }
"levels.sensor.sectors" = { lo = 2, hi = 9 }
"""


def test_random_draws_are_seeded_within_bounds_and_log_uniform_where_asked(tmp_path):
    first = load_sweep(_file(tmp_path, RANDOM.replace("SEED", "3"), "a.toml")).points
    again = load_sweep(_file(tmp_path, RANDOM.replace("SEED", "3"), "b.toml")).points
    other = load_sweep(_file(tmp_path, RANDOM.replace("SEED", "4"), "c.toml")).points
    assert first == again and first != other and len(first) == 400
    need = sorted(p.values["levels.motor.gradient.need"] for p in first)
    radius = sorted(p.values["levels.motor.exploration.radius_max"] for p in first)
    sectors = {p.values["levels.sensor.sectors"] for p in first}
    assert need[0] >= 1e-6 and need[-1] <= 1e-2 and radius[0] >= 0.3 and radius[-1] <= 1.5
    assert sectors == set(range(2, 10))  # integer bounds draw integers, both ends included
    # log-uniform over 4 decades: each decade holds about a quarter (uniform: 90 % in the last)
    decades = [sum(10.0**d <= x < 10.0 ** (d + 1) for x in need) for d in range(-6, -2)]
    assert all(70 <= n <= 130 for n in decades), decades
    # uniform: the median near the middle of the range
    assert abs(radius[200] - 0.9) < 0.1


@pytest.mark.parametrize(("table", "named"), [
    ('[sweep.grid]\n"levels.motor.nope" = [1.0]\n', "levels.motor.nope: unknown parameter"),
    ('[sweep.grid]\n"levels.motor.edges.thresh" = [0.01, 0.9]\n',
     "levels.motor.edges.thresh: must be <= 0.5"),
    ('[sweep.one_at_a_time]\n"levels.sensor.sectors" = [8, 2.5]\n',
     "levels.sensor.sectors: must be an integer"),
    # the range's far end is out of bounds though the one point drawn may not be
    ('[sweep.random]\nn = 1\n"levels.motor.edges.thresh" = { lo = 0.01, hi = 0.7 }\n',
     "sweep.random.levels.motor.edges.thresh.hi: levels.motor.edges.thresh: must be <= 0.5"),
    ('[sweep.random]\nn = 2\n"levels.motor.fac" = { lo = 5.0, hi = 1.0 }\n',
     "sweep.random.levels.motor.fac: lo and hi must be finite numbers with lo < hi"),
    ('[sweep.random]\nn = 2\n"levels.motor.gradient.need" = { lo = 0.0, hi = 1.0, log = true }\n',
     "sweep.random.levels.motor.gradient.need: log = true needs lo > 0"),
    ('[sweep.random]\nn = 2\n"levels.motor.fac" = { lo = 1.0, hi = 5.0, step = 1 }\n',
     "sweep.random.levels.motor.fac: must be { lo = ..., hi = ... [, log = true] }"),
    ('[sweep.grid]\n"levels.motor.fac" = [5.0]\n[sweep.random]\nn = 1\n',
     "needs exactly one design table"),
])
def test_a_bad_point_is_refused_in_one_line_naming_the_key(tmp_path, table, named):
    with pytest.raises(ConfigError) as err:
        load_sweep(_file(tmp_path, HEAD + table))
    assert named in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize(("design", "values", "size"), [
    ("one_at_a_time", {"levels.motor.fac": 60_000, "levels.sensor.hysteresis": 40_001}, 100_001),
    ("grid", {"levels.motor.fac": 317, "levels.sensor.hysteresis": 316}, 100_172),
])
def test_every_listed_design_is_held_to_the_point_limit_before_a_point_is_checked(
    tmp_path, monkeypatch, design, values, size
):
    def checked(*args, **kwargs):
        raise AssertionError("a point was validated")

    monkeypatch.setattr(design_module, "_check", checked)
    table = "".join(f'"{key}" = [{", ".join(str(0.1 + i * 1e-6) for i in range(n))}]\n'
                    for key, n in values.items())
    with pytest.raises(ConfigError) as err:
        load_sweep(_file(tmp_path, HEAD + f"[sweep.{design}]\n" + table))
    assert str(err.value) == (
        f"{tmp_path / 'sweep.toml'}: sweep.{design}: {size} points, more than the limit 100000")


def _seeds(n: int) -> str:
    return HEAD.replace("seeds = [0, 1]", f"seeds = {list(range(n))}")


def test_points_times_seeds_is_held_to_a_limit_on_runs(tmp_path):
    grid = '[sweep.grid]\n"levels.motor.fac" = [5.0, 10.0]\n'
    with pytest.raises(ConfigError) as err:
        load_sweep(_file(tmp_path, _seeds(50_001) + grid))
    assert str(err.value) == (f"{tmp_path / 'sweep.toml'}: 2 points x 50001 seeds = 100002 runs, "
                              "more than the limit 100000")
    one = '[sweep.one_at_a_time]\n"levels.motor.fac" = [5.0]\n'
    with pytest.raises(ConfigError, match=r"1 points x 100001 seeds = 100001 runs, more than"):
        load_sweep(_file(tmp_path, _seeds(100_001) + one))
    assert len(load_sweep(_file(tmp_path, _seeds(100_000) + one)).seeds) == 100_000  # the limit


def test_the_cli_refuses_a_bad_sweep_before_anything_runs(tmp_path):
    out = tmp_path / "out"
    path = _file(tmp_path, HEAD + '[sweep.grid]\n"levels.motor.fac" = [5.0, -1.0]\n')
    result = CliRunner().invoke(cli, ["sweep", str(path), "--out", str(out)])
    assert result.exit_code == 1
    assert result.output.strip().splitlines() == [
        f"Error: {path}: sweep.grid: levels.motor.fac: must be >= 0.0 (got -1.0)"
    ]
    assert not out.exists()  # no cluster started, nothing written


def test_workers_with_a_scheduler_and_an_unreachable_scheduler_are_one_line_errors(tmp_path):
    path = _file(tmp_path, SMALL)
    out = str(tmp_path / "out")
    both = CliRunner().invoke(cli, ["sweep", str(path), "--out", out, "--scheduler",
                                    "tcp://127.0.0.1:1", "--workers", "2"])
    assert both.exit_code == 1 and "Error: --workers: only for the local cluster" in both.output
    bad = CliRunner().invoke(cli, ["sweep", str(path), "--out", out, "--scheduler", "nowhere://x"])
    assert bad.exit_code == 1
    assert bad.output.strip().splitlines()[-1].startswith(
        "Error: --scheduler nowhere://x: cannot connect (")
    assert not (tmp_path / "out" / "results.csv").exists()


def test_a_scheduler_port_that_accepts_and_never_answers_is_refused_within_the_limit(tmp_path):
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen()  # the kernel completes each connection; nothing ever reads or writes
    address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
    try:
        done = subprocess.run(
            [str(BIN / "cogarch"), "sweep", str(_file(tmp_path, SMALL)), "--out",
             str(tmp_path / "out"), "--scheduler", address],
            capture_output=True, text=True, timeout=90)  # without a bound: for ever
    finally:
        silent.close()
    assert done.returncode == 1, done.stderr
    assert done.stderr.strip().splitlines()[-1] == (
        f"Error: --scheduler {address}: cannot connect (no Dask scheduler answered within 10 s)")
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "out" / "results.csv").exists()


def test_a_second_sweep_into_a_folder_being_written_is_refused(tmp_path):
    tmp_path = Path(os.path.realpath(tmp_path))
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.csv").write_text("run,seed\nabc,0\n")  # the first sweep's rows so far
    with open(tmp_path / ".out.lock", "w") as held:  # the lock a live sweep (or run) holds
        fcntl.flock(held, fcntl.LOCK_EX)
        second = CliRunner().invoke(cli, ["sweep", str(_file(tmp_path, SMALL)), "--out", str(out),
                                          "--workers", "1"])
    (tmp_path / ".out.lock").unlink()  # as the first would on its way out
    assert second.exit_code == 1
    assert second.output.strip().splitlines() == [
        f"Error: --out {out}: another sweep is writing into it (lock {tmp_path / '.out.lock'})"]
    assert (out / "results.csv").read_text() == "run,seed\nabc,0\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "sweep.toml"]  # lock removed


def test_observers_a_sweep_cannot_run_are_named_in_one_warning_line_each(tmp_path):
    agent = tmp_path / "agent.toml"
    agent.write_text(f'observers = ["recorder", "meshcat", "progress"]\n{default_text()}')
    path = _file(tmp_path, SMALL.replace("[sweep]\n", f'[sweep]\nagent = "{agent}"\n'))
    result = CliRunner().invoke(cli, ["sweep", str(path), "--out", str(tmp_path / "out"),
                                      "--scheduler", "nowhere://x"])
    lines = result.output.strip().splitlines()
    assert lines[1:3] == [
        "warning: observers[1] (meshcat): shows a run to someone watching; a sweep's runs "
        "leave it out",
        "warning: observers[2] (progress): shows a run to someone watching; a sweep's runs "
        "leave it out",
    ]
    assert lines[3].startswith("Error: --scheduler nowhere://x: cannot connect (")


def test_a_results_file_that_is_not_a_sweeps_is_refused_before_a_cluster_starts(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "results.csv").write_text("iteration,cycles\n1,200\n")
    result = CliRunner().invoke(cli, ["sweep", str(_file(tmp_path, SMALL)), "--out",
                                      str(tmp_path / "out")])
    assert result.exit_code == 1
    assert result.output.strip().splitlines()[-1] == (
        f"Error: {tmp_path / 'out' / 'results.csv'}: not a sweep's results.csv (no 'run' column)")
    assert "scheduler:" not in result.output
    assert (tmp_path / "out" / "results.csv").read_text() == "iteration,cycles\n1,200\n"


# --- running -----------------------------------------------------------------------------------

@pytest.mark.slow
def test_a_local_sweep_writes_the_benchmarks_figures_then_skips_what_is_done(tmp_path):
    path, out = _file(tmp_path, SMALL), tmp_path / "out"
    result = CliRunner().invoke(cli, ["sweep", str(path), "--out", str(out), "--workers", "2",
                                      "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["scheduler"].startswith("tcp://127.0.0.1:")
    runs = report["runs"]
    assert [(r["levels.motor.exploration.radius_max"], r["seed"]) for r in runs] == [
        (0.6, 0), (0.6, 1), (1.2, 0), (1.2, 1)]
    assert {r["status"] for r in runs} == {"ok"} and all(r["worker"] for r in runs)
    # the figures are those of `bench learning` for the same point and seed, run here
    config = prepare_config(None, body="kinematic", overrides=[
        "run.max_cycles=20000", "levels.motor.exploration.radius_max=1.2"])
    expected = figures([run_controller("agent", config, 1, 3)], 3)
    for key in ("first10_median", "path_efficiency_last10", "total_efficiency",
                "motor_nodes_median", "spike_ratio", "green_fraction_last10"):
        assert runs[3][key] == expected[key], key
    rows = _rows(out / "results.csv")
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    assert {"path_efficiency_last10", "total_efficiency", "learning_ratio", "worker",
            "error", "levels.motor.exploration.radius_max"} <= set(rows[0])
    assert (out / "sensitivity.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = (out / "results.csv").read_text()

    again = CliRunner().invoke(cli, ["sweep", str(path), "--out", str(out), "--workers", "1"])
    assert again.exit_code == 0, again.output
    assert "4 runs (0 run now, 4 done before, 0 failed)" in again.output
    assert (out / "results.csv").read_text() == before

    path.write_text(SMALL.replace("seeds = [0, 1]", "seeds = [0, 1, 2]"))
    more = CliRunner().invoke(cli, ["sweep", str(path), "--out", str(out), "--workers", "1"])
    assert "6 runs (2 run now, 4 done before, 0 failed)" in more.output
    assert (out / "results.csv").read_text().startswith(before)  # the old rows kept as they were


def test_a_run_that_fails_is_recorded_and_the_sweep_goes_on(tmp_path, monkeypatch):
    from distributed import Client, LocalCluster

    import cogarch.experiments.observing as observing_module

    real = observing_module.run_controller

    def blow_up_seed_1(kind, config, seed, iterations, max_cycles=None, observers=()):
        if seed == 1:
            raise NonFiniteError("body state: x is nan (the physics blew up)")
        return real(kind, config, seed, iterations, max_cycles, observers)

    monkeypatch.setattr(observing_module, "run_controller", blow_up_seed_1)  # workers: threads
    sweep = load_sweep(_file(tmp_path, SMALL))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
        results = ResultsFile(tmp_path / "out" / "results.csv", sweep.keys)
        report = run_sweep(sweep, results, client, cluster.scheduler_address, None)
    by_seed = {(r["levels.motor.exploration.radius_max"], r["seed"]): r for r in report.runs}
    assert {k: r["status"] for k, r in by_seed.items()} == {
        (0.6, 0): "ok", (0.6, 1): "failed", (1.2, 0): "ok", (1.2, 1): "failed"}
    assert by_seed[0.6, 1]["error"] == "body state: x is nan (the physics blew up)"
    assert by_seed[0.6, 1]["path_efficiency_last10"] is None
    rows = _rows(tmp_path / "out" / "results.csv")
    assert sorted(r["status"] for r in rows) == ["failed", "failed", "ok", "ok"]


def test_a_local_cluster_listens_on_loopback_only_and_serves_no_pages():
    import psutil

    from cogarch.experiments.cluster import dask_client

    with dask_client(None, 1) as (client, address):
        client.wait_for_workers(1, timeout=60)
        here = psutil.Process()
        listening = [
            (proc.pid, conn.laddr)
            for proc in (here, *here.children(recursive=True))
            for conn in proc.net_connections(kind="inet")
            if conn.status == psutil.CONN_LISTEN
        ]
        # the scheduler, the nanny and the worker at least; every one on loopback
        assert len(listening) >= 3 and {pid for pid, _ in listening} != {here.pid}
        assert all(addr.ip in ("127.0.0.1", "::1") for _, addr in listening), listening
        workers = client.scheduler_info()["workers"]
        comms = {int(a.rsplit(":", 1)[1])
                 for worker, info in workers.items() for a in (worker, info["nanny"])}
        comms.add(int(address.rsplit(":", 1)[1]))
        http = [addr.port for _, addr in listening if addr.port not in comms]
        assert http  # the scheduler's and the worker's HTTP servers: they show no page
        for port in http:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/sitemap.json",
                                        timeout=10) as answer:
                assert json.load(answer)["paths"] == ["/sitemap.json"]  # itself, and nothing else
            for route in ("/json/identity.json", "/info/main/workers.html", "/", "/health"):
                with pytest.raises(urllib.error.HTTPError) as refused:
                    urllib.request.urlopen(f"http://127.0.0.1:{port}{route}", timeout=10)
                assert refused.value.code == 404
        assert address.startswith("tcp://127.0.0.1:")


def test_a_sweep_runs_the_agent_files_observers_and_keeps_each_runs_files(
    tmp_path, monkeypatch, fixture_plugins
):
    from distributed import Client, LocalCluster

    from cogarch.viz.live_observer import LiveViewer

    def no_viewer(self):
        raise AssertionError("a sweep's run started the live viewer")

    monkeypatch.setattr(LiveViewer, "__enter__", no_viewer)
    agent = tmp_path / "agent.toml"
    agent.write_text(f'observers = [{{ kind = "counter", label = "c" }}, "meshcat"]\n'
                     f"{default_text()}")
    sweep = load_sweep(_file(tmp_path, SMALL.replace("[sweep]\n", f'[sweep]\nagent = "{agent}"\n')))
    out = tmp_path / "out"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
        report = run_sweep(sweep, ResultsFile(out / "results.csv", sweep.keys), client,
                           cluster.scheduler_address, None)
    assert [r["status"] for r in report.runs] == ["ok"] * 4, report.runs
    for row in report.runs:
        assert row["files"] == f"runs/{row['run']}"
        counts = json.loads((out / row["files"] / "observers" / "c.json").read_text())
        # the counter saw this run and no other: its cycles and iterations are the row's
        assert counts["on_cycle"] == row["total_cycles"]
        assert counts["on_iteration"] == row["iterations_done"] == counts["iterations"] == 3
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(r["run"] for r in report.runs)
    assert [r["files"] for r in _rows(out / "results.csv")] == [r["files"] for r in report.runs]


# --- a real cluster: `dask scheduler` and one `dask worker` as processes -----------------------

@pytest.fixture
def dask_cluster():
    """A scheduler and one worker on 127.0.0.1; both are killed whatever the test does."""
    procs: list[subprocess.Popen[str]] = []
    try:
        scheduler = spawn(
            [str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard"], stderr=subprocess.PIPE, text=True)
        procs.append(scheduler)
        address = None
        assert scheduler.stderr is not None
        for line in scheduler.stderr:
            if m := re.search(r"Scheduler at:\s+(tcp://127\.0\.0\.1:\d+)", line):
                address = m.group(1)
                break
        assert address, "dask scheduler printed no address"
        worker = spawn(
            [str(BIN / "dask"), "worker", address, "--nworkers", "1", "--nthreads", "1",
             "--no-dashboard", "--name", "the-real-worker"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        procs.append(worker)
        yield address
    finally:
        for proc in reversed(procs):
            stop(proc)


@pytest.mark.slow
def test_a_sweep_runs_on_a_real_cluster_by_address(tmp_path, dask_cluster):
    from distributed import Client

    with Client(dask_cluster, timeout=30) as client:
        client.wait_for_workers(1, timeout=60)
        worker = next(iter(client.scheduler_info()["workers"]))
    path, out = _file(tmp_path, SMALL), tmp_path / "out"
    done = subprocess.run(
        [str(BIN / "cogarch"), "sweep", str(path), "--out", str(out), "--scheduler", dask_cluster,
         "--json"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["scheduler"] == dask_cluster
    assert [r["status"] for r in report["runs"]] == ["ok"] * 4
    assert {r["worker"] for r in report["runs"]} == {worker}  # the worker process, not a local one
    assert all(math.isfinite(r["path_efficiency_last10"]) for r in report["runs"])
    assert len(_rows(out / "results.csv")) == 4


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_stopped_sweep_keeps_its_rows_and_tears_the_local_cluster_down(tmp_path, signum):
    import psutil

    # 4000 runs of 20 iterations (about 0.15 s each): far more than can finish before the signal,
    # even when the first rows come late on a loaded machine
    path = _file(tmp_path, SMALL.replace("seeds = [0, 1]", f"seeds = {list(range(2000))}")
                 .replace("iterations = 3", "iterations = 20"))
    out = tmp_path / "out"
    proc = spawn([*DEFAULT_SIGINT, str(BIN / "cogarch"), "sweep", str(path), "--out",
                  str(out), "--workers", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                 text=True)
    try:
        children: list[psutil.Process] = []
        for _ in range(600):  # until the first rows are written (at most a minute)
            children = children or psutil.Process(proc.pid).children(recursive=True)
            written = (out / "results.csv").exists() and len(_rows(out / "results.csv")) >= 2
            if written or proc.poll() is not None:
                break
            time.sleep(0.1)
        assert children, "the local cluster started no worker process"
        assert proc.poll() is None, "the sweep ended before it could be stopped"
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()  # only the sweep: the check below is that it ended its own workers
    assert proc.returncode == 130, err
    # one line says so: no log line or traceback of the cluster's teardown around it
    said = [line for line in err.splitlines() if not line.startswith("sweep [")]
    assert said[0] == f"{path}: 2 points x 2000 seeds = 4000 runs (grid design)"
    assert re.fullmatch(r"scheduler: tcp://127\.0\.0\.1:\d+", said[1])
    assert said[2:] == [f"interrupted: the runs that finished are in {out / 'results.csv'}"], err
    rows = _rows(out / "results.csv")
    assert 2 <= len(rows) < 4000 and {r["status"] for r in rows} == {"ok"}
    psutil.wait_procs(children, timeout=30)
    assert not [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]


def test_the_sensitivity_axis_is_logarithmic_for_values_spread_over_decades():
    from cogarch.viz.sensitivity import _scale

    assert _scale([0.2, 0.6, 2.0], log=False) == ("linear", 0.0)
    assert _scale([0.2, 0.6, 2.0], log=True) == ("log", 0.2)
    assert _scale([1e-5, 1e-3, 1e-2], log=False) == ("log", 1e-5)
    assert _scale([0.0, 1e-6, 1e-2], log=False) == ("symlog", 1e-6)  # 0 has no place on a log axis
    assert _scale([-1.0, 1.0, 100.0], log=False) == ("linear", 0.0)
    assert _scale([1e-5, 1e-3, 1e-2], log=False, guess=False) == ("linear", 0.0)  # drawn linearly


@pytest.mark.parametrize("keys", [
    ["levels.motor.fac"],
    ["levels.motor.fac", "levels.sensor.hysteresis", "levels.motor.gradient.need",
     "levels.motor.exploration.radius_max", "levels.sensor.sectors"],
])
def test_the_sensitivity_plot_is_readable_with_title_legend_and_panels_apart(tmp_path, keys):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.image import imread

    from cogarch.viz.sensitivity import DPI, plot_sensitivity, sensitivity_figure

    rows = [{"status": "ok", "seed": seed, key: value, "path_efficiency_last10": 0.2 + 0.1 * seed,
             "total_efficiency": 0.05 * value}
            for key in keys for value in (1.0, 2.0, 4.0) for seed in range(3)]
    title = ("examples/sweeps/default-oat.toml: 3 points x 3 seeds, median and range over seeds"
             " (a long title, as a sweep file's path can make it)")
    plot_sensitivity(rows, keys, tmp_path / "s.png", None, title)
    height, width = imread(tmp_path / "s.png").shape[:2]
    assert width >= 600 and height >= 350  # one panel too: 3 x 2.6 inches of figure or more

    fig = sensitivity_figure(rows, keys, None, title)
    fig.set_dpi(DPI)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    assert (round(fig.bbox.width), round(fig.bbox.height)) == (width, height)
    [suptitle] = [t for t in fig.texts if t.get_text().replace("\n", " ") == title]
    [legend] = fig.legends
    boxes = {"title": suptitle.get_window_extent(renderer),
             "legend": legend.get_window_extent(renderer),
             **{f"panel {i}": ax.get_tightbbox(renderer) for i, ax in enumerate(fig.axes)}}
    assert len(fig.axes) == len(keys)
    for name, box in boxes.items():  # inside the picture: nothing clipped
        assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1, name
        assert fig.bbox.y0 <= box.y0 and box.y1 <= fig.bbox.y1, name
    names = list(boxes)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert not boxes[a].overlaps(boxes[b]), (a, b)
