"""Observers chosen by name: ``cogarch run --observer NAME`` and an agent file's ``observers``."""

from __future__ import annotations

import csv
import importlib.metadata as metadata
import json
import re
import sys
import urllib.request
from pathlib import Path

import pytest
from click.testing import CliRunner
from plugin_fixtures import write_fixtures

import cogarch.compose.session
from cogarch import plugins
from cogarch.checkpoint import files
from cogarch.cli import cli
from cogarch.compose.config import default_text
from cogarch.compose.session import run_session
from cogarch.run.observers import Observer
from cogarch.run.progress import ProgressBar

RUN = ["run", "--body", "kinematic", "--quiet", "--seed", "1", "--set", "run.max_cycles=20000"]


@pytest.fixture(scope="module")
def fixture_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_fixtures(tmp_path_factory.mktemp("observe"))


@pytest.fixture(autouse=True)
def reg(fixture_dir: Path, monkeypatch: pytest.MonkeyPatch) -> plugins.Registry:
    """The fixtures and everything installed, as the global registry."""
    monkeypatch.syspath_prepend(str(fixture_dir))
    monkeypatch.delenv(plugins.PREFER_ENV, raising=False)
    registry = plugins.Registry(metadata.distributions(path=[str(fixture_dir), *sys.path]))
    monkeypatch.setattr(plugins, "_REGISTRY", registry)
    return registry


def _agent(tmp_path: Path, observers: str) -> Path:
    """The default agent file with an ``observers`` line on top (top-level keys come first)."""
    path = tmp_path / "agent.toml"
    path.write_text(f"observers = {observers}\n{default_text()}", encoding="utf-8")
    return path


def _invoke(*args: str):
    return CliRunner().invoke(cli, list(args))


def _counts_match_the_run(out: Path, name: str, iterations: int) -> None:
    counts = json.loads((out / "observers" / f"{name}.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "curve.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert summary["completed"] and summary["iterations_done"] == iterations == len(rows)
    assert counts["iterations"] == iterations  # told by setup before the run
    assert counts["on_start"] == counts["on_end"] == 1
    assert counts["on_iteration"] == iterations
    assert counts["on_phase"] == 2 * iterations  # each iteration: explore, then retreat
    assert counts["on_cycle"] == summary["cycles"] == sum(int(r["cycles"]) for r in rows)


def test_observer_named_on_the_command_line_sees_the_whole_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    res = _invoke(*RUN, "--iterations", "2", "--observer", "counter", "--out", str(out))
    assert res.exit_code == 0, res.output
    _counts_match_the_run(out, "counts", 2)


def test_observer_listed_in_the_agent_file_gets_its_table_as_parameters(tmp_path: Path) -> None:
    agent = _agent(tmp_path, '["counter", { kind = "counter", label = "second" }]')
    out = tmp_path / "run"
    res = _invoke(*RUN, str(agent), "--iterations", "2", "--out", str(out))
    assert res.exit_code == 0, res.output
    _counts_match_the_run(out, "counts", 2)
    _counts_match_the_run(out, "second", 2)


@pytest.mark.slow
def test_a_resumed_run_rebuilds_the_named_observers_and_their_state(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = _invoke(*RUN, "--iterations", "2", "--observer", "counter", "--out", str(out))
    assert first.exit_code == 0, first.output
    saved = files.read(out / "checkpoint")
    assert saved.manifest["agent"]["observers"] == ["counter"]
    assert saved.observers["Counter"]["on_iteration"] == 2
    more = _invoke("resume", str(out), "--iterations", "3", "--quiet")
    assert more.exit_code == 0, more.output
    counts = json.loads((out / "observers" / "counts.json").read_text())
    assert counts["on_iteration"] == 3 and counts["iterations"] == 3  # 2 restored + 1


def test_a_replay_chosen_by_name_replaces_the_default_one_of_out(tmp_path: Path) -> None:
    agent = _agent(tmp_path, '[{ kind = "replay", sample_every = 7 }]')
    out = tmp_path / "run"
    res = _invoke(*RUN, str(agent), "--iterations", "1", "--out", str(out))
    assert res.exit_code == 0, res.output
    saved = files.read(out / "checkpoint").observers
    assert sorted(saved) == ["IterationPaths", "ReplayRecorder"]  # one replay, not two
    assert saved["ReplayRecorder"]["every"] == 7  # the default samples every 20 cycles
    assert (out / "replay.html").stat().st_size > 0


def test_a_progress_bar_chosen_by_name_replaces_the_default_one(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    seen: list[list[type]] = []
    build = cogarch.compose.session.build_runner

    def spy(config, observers=()):
        seen.append([type(o) for o in observers])
        return build(config, observers=observers)

    monkeypatch.setattr(cogarch.compose.session, "build_runner", spy)
    run_session(None, body="kinematic", iterations=1, named=["progress"], progress=True)
    run_session(None, body="kinematic", iterations=1, progress=True)
    assert [types.count(ProgressBar) for types in seen] == [1, 1]


def _refusal(res) -> str:
    assert res.exit_code == 1, res.output
    assert "Traceback" not in res.output and res.output.count("\n") == 1, res.output
    return res.output.strip()


@pytest.mark.parametrize(
    ("observers", "message"),
    [
        ('["nope"]', "observers[0]: unknown observer 'nope' (known: counter, meshcat, progress, "
                     "recorder, replay)"),
        ('["counter", { kind = "replai" }]',
         "observers[1].kind: unknown observer 'replai'; did you mean 'replay'?"),
        ('[{ label = "x" }]', 'observers[0].kind: missing (the observer\'s name, e.g. kind = '
                              '"replay")'),
        ("[{ kind = 3 }]", "observers[0].kind: must be an observer's name (got 3)"),
        ("[3]", "observers[0]: must be an observer's name or a table with kind (got 3)"),
        ('"replay"', "observers: must be a list of observer names or tables (got 'replay')"),
        ('[{ kind = "counter", label = 3 }]', "observers[0].label: must be a string (got 3)"),
        ('[{ kind = "counter", lable = "x" }]',
         "observers[0].lable: unknown parameter (known: label)"),
        ('[{ kind = "replay", fps = 0 }]', "observers[0].fps: must be >= 1"),
        ('["replay"]', "observers[0]: the replay is written into the run folder: give --out DIR"),
    ],
)
def test_a_bad_observers_entry_is_one_line_naming_its_key(
    tmp_path: Path, observers: str, message: str
) -> None:
    res = _invoke(*RUN, str(_agent(tmp_path, observers)), "--iterations", "1")
    assert message in _refusal(res)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--observer", "nope"], "Error: --observer: unknown observer 'nope' (known: counter, "),
        (["--observer", "replay"],
         "Error: --observer replay: the replay is written into the run folder: give --out DIR"),
    ],
)
def test_a_bad_observer_option_is_one_line(args: list[str], message: str) -> None:
    assert _refusal(_invoke(*RUN, "--iterations", "1", *args)).startswith(message)


def test_the_registry_builds_an_observer_with_its_parameters_by_their_name() -> None:
    replay = plugins.registry().build("observer", "replay", {"fps": 7})
    assert replay.params.fps == 7 and replay.path is None  # path comes from --out (setup)


def _served(url: str) -> bool:
    try:
        with urllib.request.urlopen(url, timeout=5):
            return True
    except OSError:
        return False


class _PageCheck(Observer):
    """Fetches the viewer's page at the end of the run, while it is still served."""

    def __init__(self) -> None:
        self.served: list[bool] = []

    def on_end(self, end) -> None:
        sys.stdout.flush()  # click's runner: what the run printed so far
        printed = sys.stdout.buffer.getvalue().decode()
        url = re.search(r"(http://127\.0\.0\.1:\d+/static/)", printed)
        self.served.append(url is not None and _served(url.group(1)))


@pytest.mark.parametrize("how", ["file", "option"])
def test_meshcat_serves_its_page_while_the_run_lasts(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, how: str
) -> None:
    check = _PageCheck()
    build = cogarch.compose.session.build_runner
    monkeypatch.setattr(cogarch.compose.session, "build_runner",
                        lambda config, observers=(): build(config, observers=[*observers, check]))
    args = ([str(_agent(tmp_path, '[{ kind = "meshcat", period = 0.5 }]'))] if how == "file"
            else ["--observer", "meshcat"])
    res = _invoke(*RUN, *args, "--iterations", "1", "--set", "run.max_cycles=200")
    assert res.exit_code == 3, res.output  # stopped at the cap
    url = re.search(r"^viewer: (http://127\.0\.0\.1:\d+/static/)$", res.output, re.M)
    assert url is not None, res.output
    assert check.served == [True]
    assert not _served(url.group(1))  # the server stopped with the run
