"""``cogarch bench learning``: progress on stderr, JSON alone on stdout, the baselines' cap."""

from __future__ import annotations

import importlib.metadata as metadata
import json
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from plugin_fixtures import write_fixtures

from cogarch import plugins
from cogarch.bench.baselines import OracleController, misfit
from cogarch.bodies.base import drive_of
from cogarch.cli import cli
from cogarch.core.errors import ConfigError, PluginError

ARGS = ["bench", "learning", "--body", "kinematic", "--seeds", "2", "--iterations", "3",
        "--max-cycles", "20000"]


def test_json_goes_to_stdout_and_one_plain_progress_line_per_seed_to_stderr():
    result = CliRunner().invoke(cli, [*ARGS, "--baselines", "oracle", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    lines = result.stderr.splitlines()
    assert [line.split(":")[0] for line in lines] == [
        "agent seed 0", "agent seed 1", "oracle seed 0", "oracle seed 1"
    ]
    cycles = report["runs"][0]["total_cycles"]
    assert lines[0].startswith(f"agent seed 0: 3 iterations, {cycles:,} cycles, ")
    assert lines[0].endswith(" s") and "\r" not in result.stderr


def test_baseline_cycles_caps_only_the_baselines():
    result = CliRunner().invoke(cli, [*ARGS, "--baselines", "random", "--baseline-cycles", "700",
                                      "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["baseline_max_cycles"] == 700 and report["max_cycles"] == 20000
    assert [r["total_cycles"] for r in report["baselines"]["random"]["runs"]] == [700, 700]
    assert all(r["completed"] for r in report["runs"])  # the agent kept its own cap
    assert "random seed 1: 0 iterations, 700 cycles, " in result.stderr
    assert "stopped at the cycle cap (700 cycles)" in result.stderr


def test_short_benchmark_has_no_learning_ratio_and_says_why():
    result = CliRunner().invoke(cli, [*ARGS, "--baselines", ""])
    assert result.exit_code == 0, result.output
    assert "agent learning_ratio: 3 iterations, fewer than 20" in result.stdout
    assert "first10 = iterations 1-3, last10 = iterations 1-3" in result.stdout


def test_seeds_and_iterations_beyond_their_caps_are_refused_before_running():
    for option, value, cap in (("--seeds", "100000000000", "10000"),
                               ("--iterations", "1000001", "1000000")):
        args = ["bench", "learning", option, value, "--body", "kinematic"]
        result = CliRunner().invoke(cli, args)
        assert result.exit_code == 2
        assert option in result.output and cap in result.output.replace(",", "")


@pytest.fixture
def slider(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The fixture plugins installed, serving as the global registry (body ``slider``)."""
    root = write_fixtures(tmp_path)
    monkeypatch.syspath_prepend(str(root))
    monkeypatch.delenv(plugins.PREFER_ENV, raising=False)
    registry = plugins.Registry(metadata.distributions(path=[str(root), *sys.path]))
    monkeypatch.setattr(plugins, "_REGISTRY", registry)


def test_a_controller_that_does_not_fit_the_body_is_skipped_with_a_note(slider: None):
    args = ["bench", "learning", "--body", "slider", "--seeds", "1", "--iterations", "1",
            "--max-cycles", "300", "--baselines", "random,oracle"]
    note = "skipped: it fits differential drives only, and the body's drive is 'holonomic'"
    result = CliRunner().invoke(cli, [*args, "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["skipped"] == {"oracle": note}
    assert list(report["baselines"]) == ["random"]  # random commands fit any body
    assert f"oracle: {note}" in result.stderr.splitlines()
    text = CliRunner().invoke(cli, args)
    assert f"oracle: {note}" in text.stdout.splitlines()


def test_the_oracle_fits_the_differential_drives():
    result = CliRunner().invoke(cli, [*ARGS, "--baselines", "oracle", "--iterations", "1",
                                      "--seeds", "1", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["skipped"] == {} and report["baselines"]["oracle"]["seeds_completed"] == 1


class _Undeclared:
    """A body written before bodies declared their drive."""


class _Misdeclared:
    drive = 3


def test_a_body_that_declares_no_drive_is_a_differential_drive_and_a_bad_one_is_refused():
    assert drive_of(_Undeclared()) == "differential"
    assert misfit(OracleController, _Undeclared()) is None
    with pytest.raises(PluginError, match=r"^body _Misdeclared: drive must be a name such as "
                       r"'differential' \(got 3\)$"):
        misfit(OracleController, _Misdeclared())


def test_purity_credits_each_context_with_its_majority_phase():
    from collections import Counter

    from cogarch.bench.level_watch import purity

    # context a: 6 explore + 2 retreat cycles (majority explore), b: 3 retreat + 1 explore
    pairs = Counter({("a", "explore"): 6, ("a", "retreat"): 2, ("b", "retreat"): 3,
                     ("b", "explore"): 1})
    assert purity(pairs) == pytest.approx((6 + 3) / 12)
    assert purity(Counter({(None, "explore"): 5, (None, "retreat"): 5})) == 0.5
    assert purity(Counter()) is None


def test_the_level_figures_say_which_levels_learn_and_how_contexts_track_phases():
    from cogarch.bench.learning import learning_benchmark

    report = learning_benchmark(None, body="kinematic", seeds=1, iterations=12, baselines=())
    assert report["levels"] == [
        {"name": "context", "kind": "hand-made-contexts", "learns": False},
        {"name": "sensor", "kind": "hand-made-sensor", "learns": False},
        {"name": "motor", "kind": "motor", "learns": True},
    ]
    assert report["task_visible"] is True and report["evaluation_supplied"] is True
    assert report["sensor_nodes_median"] == 16  # 8 bearing sectors in each of 2 contexts
    assert report["contexts_median"] == 2
    assert report["context_purity_last10"] == 1.0  # the contexts are the visible tasks
    # the flag comes from the agent file: a capped run says it as well as a finished one
    # (whose first iteration, learning its evaluated points, takes over 100,000 cycles)
    learned = learning_benchmark(None, body="kinematic", seeds=1, iterations=1, baselines=(),
                                 overrides=["levels.context.points=learned"], max_cycles=2000)
    assert learned["evaluation_supplied"] is False


def test_the_agent_files_observers_watch_each_run_of_the_agent_and_no_baseline(
    slider: None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    import fixture_observe  # the fixture plugin of the observer "counter"

    from cogarch.bench.learning import learning_benchmark
    from cogarch.compose.config import default_text

    seen: list[dict[str, int]] = []
    monkeypatch.setattr(fixture_observe.Counter, "on_end",
                        lambda self, end: seen.append({**self.counts,
                                                       "cycles": end.result.cycles}))
    agent = tmp_path / "agent.toml"
    agent.write_text(f'observers = ["counter"]\n{default_text()}')
    report = learning_benchmark(agent, body="kinematic", seeds=2, iterations=2,
                                baselines=["random"], max_cycles=20000)
    # one counter per run of the agent, each seeing all of its run and nothing else
    assert [s["cycles"] for s in seen] == [run["total_cycles"] for run in report["runs"]]
    assert [s["on_cycle"] for s in seen] == [run["total_cycles"] for run in report["runs"]]
    assert [s["on_iteration"] for s in seen] == [run["iterations"] for run in report["runs"]]


def test_an_observer_that_writes_into_a_run_folder_is_refused_before_any_run(tmp_path: Path):
    from cogarch.compose.config import default_text

    agent = tmp_path / "agent.toml"
    agent.write_text(f'observers = ["replay"]\n{default_text()}')
    result = CliRunner().invoke(cli, [*ARGS, "--agent", str(agent), "--baselines", ""])
    assert result.exit_code == 1
    assert result.output.strip().splitlines() == [
        "Error: observers[0]: the replay is written into the run folder: give --out DIR "
        "(bench learning writes no run folder; use cogarch run --out DIR)"]


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("run.iterations=5", "run.iterations: --iterations and --set 'run.iterations=5' disagree "
                             "(got 3 and 5); give it once"),
        ("run.seed=3", "run.seed: the benchmark runs seeds 0..N-1 (--seeds), so --set "
                       "run.seed=3 would be ignored; leave it out"),
        ("run={seed = 3}", "run.seed: the benchmark runs seeds 0..N-1 (--seeds), so --set "
                           "run={seed = 3} would be ignored; leave it out"),
    ],
)
def test_a_set_the_benchmark_would_override_is_refused_not_ignored(setting: str,
                                                                    message: str) -> None:
    # the benchmark's --iterations and seeds 0..N-1 used to replace these silently
    from cogarch.bench.learning import learning_benchmark

    with pytest.raises(ConfigError) as info:
        learning_benchmark(None, body="kinematic", seeds=1, iterations=3, baselines=(),
                           overrides=[setting])
    assert str(info.value) == message
