"""``cogarch bench peers``: its metric, medians, recorder, errors, and a small PPO smoke run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import pytest
from click.testing import CliRunner
from cogarch_gym.peers import LEARNED, Iteration, _Recorder, figures, median_of

from cogarch.cli import cli

COGARCH = str(Path(sys.executable).with_name("cogarch"))


def _curve(cycles: list[int], optimal: list[float]) -> list[Iteration]:
    out, end = [], 0
    for c, o in zip(cycles, optimal, strict=True):
        end += c
        out.append(Iteration(c, o, end))
    return out


def test_figures_of_a_short_curve() -> None:
    fig = figures(_curve([100, 50, 50], [40.0, 30.0, 30.0]), 400)
    assert fig["iterations"] == 3 and fig["cycles"] == 400
    assert fig["cycles_to_50"] is None
    assert fig["path_efficiency_last10"] == 0.5  # (40 + 30 + 30) / 200: all three
    assert fig["path_efficiency_final10"] == 0.5
    assert fig["total_efficiency"] == 0.25  # 100 optimal / 400 cycles spent
    assert fig["iteration_ends"] == [100, 150, 200]


def test_figures_of_a_long_curve_use_iterations_41_to_50_and_the_last_ten() -> None:
    cycles = [10] * 40 + [20] * 10 + [40] * 10
    fig = figures(_curve(cycles, [10.0] * 60), 1000)
    assert fig["cycles_to_50"] == 400 + 200
    assert fig["path_efficiency_last10"] == 0.5  # 100 / 200 over 41-50
    assert fig["path_efficiency_final10"] == 0.25  # 100 / 400 over 51-60
    assert fig["total_efficiency"] == 0.6  # 600 / 1000


def test_no_iteration_has_no_efficiency() -> None:
    fig = figures([], 500)
    assert (fig["iterations"], fig["path_efficiency_last10"], fig["total_efficiency"]) == (0, None,
                                                                                          0.0)


@pytest.mark.parametrize(
    ("key", "values", "median"),
    [
        ("path_efficiency_last10", [None, None, 0.85], None),
        ("path_efficiency_last10", [None, 0.5, 0.85], 0.5),
        ("cycles_to_50", [100, None, 300], 300),
        ("cycles_to_50", [None, None, 100], None),
        ("iterations", [0, 4, 2], 2),
    ],
)
def test_none_ranks_worst_in_a_median(key: str, values: list[Any], median: Any) -> None:
    assert median_of(key, values) == median


class _Ticker(gymnasium.Env):  # type: ignore[type-arg]
    """Completes an iteration of 3 cycles (optimal 2) every third step; episodes of 5 steps."""

    observation_space = gymnasium.spaces.Box(-1.0, 1.0, (1,))
    action_space = gymnasium.spaces.Box(-1.0, 1.0, (1,))

    def reset(self, *, seed: int | None = None, options: Any = None) -> tuple[Any, dict]:
        self.t = 0
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        self.t += 1
        info = {"iteration_cycles": 3, "optimal_cycles": 2.0} if self.t % 3 == 0 else {}
        return np.zeros(1, dtype=np.float32), 0.0, False, self.t == 5, info


def test_the_recorder_counts_steps_across_episodes_and_stops_at_its_limit() -> None:
    env = _Recorder(_Ticker(), limit=12)
    for _ in range(3):  # episodes of 5 steps: iterations end at steps 3, 8, 13 (beyond 12)
        env.reset()
        for _ in range(5):
            env.step(np.zeros(1))
    assert [it.end for it in env.curve] == [3, 8]
    assert env.steps == 15


def test_an_unknown_learner_is_one_line() -> None:
    res = CliRunner().invoke(cli, ["bench", "peers", "--algos", "ppo,dqn"])
    assert res.exit_code == 1
    assert res.output == "Error: --algos: unknown learner 'dqn' (known: ppo, sac)\n"


def test_without_the_extra_the_command_says_how_to_install_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if absent
    res = CliRunner().invoke(cli, ["bench", "peers", "--steps", "100"])
    assert res.exit_code == 1
    assert "pip install cogarch-gym[peers]" in res.output and "stable_baselines3" in res.output
    assert "Traceback" not in res.output


LEARNED_ROW = {"learned"} if LEARNED.exists() else set()
"""The learned agent runs beside the default where its file is (a source checkout)."""


def test_controllers_alone_need_no_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    res = CliRunner().invoke(cli, ["bench", "peers", "--algos", "", "--steps", "3000",
                                   "--seeds", "2", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output[res.output.index("{"):])["rows"]
    assert set(rows) == {"cogarch", "oracle", "random"} | LEARNED_ROW
    # the oracle steers straight at the goals: iterations and near-optimal paths from the start
    assert all(s["iterations"] >= 10 for s in rows["oracle"]["seeds"])
    assert rows["oracle"]["median"]["path_efficiency_last10"] > 0.7


SMOKE_STEPS = 4096


@pytest.fixture(scope="module")
def smoke(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Path]:
    pytest.importorskip("stable_baselines3", reason="needs the extra: pip install "
                        "cogarch-gym[peers]")
    pytest.importorskip("torch", reason="needs the extra: pip install cogarch-gym[peers]")
    plot = tmp_path_factory.mktemp("peers") / "peers.png"
    res = subprocess.run(
        [COGARCH, "bench", "peers", "--algos", "ppo", "--steps", str(SMOKE_STEPS), "--seeds", "2",
         "--reward", "shaped", "--json", "--plot", str(plot)],
        capture_output=True, text=True, timeout=600,
    )
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout), plot


def test_smoke_run_has_every_row_and_a_plot(smoke: tuple[dict[str, Any], Path]) -> None:
    report, plot = smoke
    assert set(report["rows"]) == {"ppo", "cogarch", "oracle", "random"} | LEARNED_ROW
    assert report["skipped"] == (
        {} if LEARNED_ROW else {"learned": "skipped: learned.toml does not exist yet"}
    )
    assert (report["steps"], report["seeds"], report["reward"]) == (SMOKE_STEPS, 2, "shaped")
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_smoke_run_numbers_are_consistent(smoke: tuple[dict[str, Any], Path]) -> None:
    report, _ = smoke
    for name, row in report["rows"].items():
        assert [s["seed"] for s in row["seeds"]] == [0, 1], name
        for s in row["seeds"]:
            assert s["cycles"] == SMOKE_STEPS, name
            ends = s["iteration_ends"]
            assert s["iterations"] == len(ends) >= 0
            assert ends == sorted(set(ends)) and all(0 < e <= SMOKE_STEPS for e in ends), name
            assert s["cycles_to_50"] == (ends[49] if len(ends) >= 50 else None)
            for key in ("path_efficiency_last10", "path_efficiency_final10"):
                assert (s[key] is None) == (not ends), (name, key)
                assert s[key] is None or 0.0 < s[key] <= 1.0, (name, key, s[key])
            assert 0.0 <= s["total_efficiency"] <= 1.0
        assert row["median"]["iterations"] == median_of(
            "iterations", [s["iterations"] for s in row["seeds"]]
        )


WORLD_LOOKS = Path(__file__).resolve().parents[3] / "examples" / "world-looks.toml"


def test_the_egocentric_observation_needs_an_agent_files_sensors(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import cogarch_gym.peers

    monkeypatch.setattr(cogarch_gym.peers, "EGOCENTRIC", Path("/nonexistent/egocentric.toml"))
    res = CliRunner().invoke(cli, ["bench", "peers", "--algos", "", "--steps", "100",
                                   "--observation", "egocentric"])
    assert res.exit_code == 1
    assert res.output == ("Error: --observation egocentric: the learners sense through an agent "
                          "file's [[body.sensors]]; give --agent FILE\n")
    thesis = str(LEARNED.with_name("thesis.toml"))
    res = CliRunner().invoke(cli, ["bench", "peers", "--algos", "", "--steps", "100",
                                   "--observation", "egocentric", "--agent", thesis])
    assert res.exit_code == 1
    assert res.output == (f"Error: --agent: {thesis} declares no [[body.sensors]], which the "
                          "egocentric observation reads\n")


def test_an_unknown_observation_is_refused() -> None:
    from cogarch_gym.peers import peers_benchmark

    with pytest.raises(ValueError, match=r"^--observation: must be one of position, egocentric "
                       r"\(got 'lidar'\)$"):
        peers_benchmark(algos=[], steps=100, seeds=1, observation="lidar")
    res = CliRunner().invoke(cli, ["bench", "peers", "--observation", "lidar"])
    assert res.exit_code == 2 and "Invalid value for '--observation'" in res.output


@pytest.mark.skipif(not LEARNED.exists(), reason="needs examples/learned.toml (a source checkout)")
def test_ppo_on_the_agents_senses_smoke_run(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3", reason="needs the extra: pip install "
                        "cogarch-gym[peers]")
    agent = tmp_path / "senses.toml"
    agent.write_text(f'extends = "{LEARNED}"\n[[body.sensors]]\nkind = "range"\nrays = 8\n'
                     '[[body.sensors]]\nkind = "beacons"\nbins = 8\n')
    res = subprocess.run(
        [COGARCH, "bench", "peers", "--algos", "ppo", "--steps", "2048", "--seeds", "1",
         "--observation", "egocentric", "--agent", str(agent), "--world", str(WORLD_LOOKS),
         "--reward", "shaped", "--json"],
        capture_output=True, text=True, timeout=600,
    )
    assert res.returncode == 0, res.stderr
    report = json.loads(res.stdout)
    assert (report["observation"], report["agent"]) == ("egocentric", str(agent))
    assert {"ppo", "cogarch", "oracle", "random"} <= set(report["rows"])
    assert "agent" in set(report["rows"]) | set(report["skipped"])  # run, or why not
    assert report["rows"]["ppo"]["seeds"][0]["cycles"] == 2048
