"""``cogarch bench memory``: a short run reports its figures; --cycles out of bounds is refused."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from cogarch.cli import cli

FIELDS = ("cycles", "iterations_done", "motor_nodes", "run_s", "outputs_s", "wall_s",
          "rss_kind", "early_cycle", "rss_mb_100k", "rss_mb_1m", "rss_growth_mb",
          "current_rss_mb_100k", "current_rss_mb_1m", "peak_rss_mb", "replay_bytes",
          "output_bytes", "rss_by_cycle", "targets", "meets_targets")


@pytest.mark.slow
def test_a_short_run_reports_every_figure() -> None:
    result = CliRunner().invoke(cli, ["bench", "memory", "--cycles", "2000", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert set(FIELDS) <= set(report)
    assert report["cycles"] == 2000
    assert [r["cycle"] for r in report["rss_by_cycle"]] == list(range(200, 2001, 200))
    assert report["early_cycle"] == 200
    assert report["rss_mb_1m"] >= report["rss_mb_100k"] > 0  # a maximum never falls
    assert report["rss_growth_mb"] == round(report["rss_mb_1m"] - report["rss_mb_100k"], 1)
    assert report["peak_rss_mb"] >= report["rss_mb_1m"]
    files = report["output_bytes"]
    assert set(files) == {"curve.csv", "summary.json", "curve.png", "paths.png", "map.png",
                          "replay.html"}
    assert report["replay_bytes"] == files["replay.html"] > 0
    assert report["wall_s"] >= report["outputs_s"] >= 0


def test_cycles_out_of_bounds_are_refused_in_one_line() -> None:
    for cycles in ("99", "10000001", "many"):
        result = CliRunner().invoke(cli, ["bench", "memory", "--cycles", cycles])
        assert result.exit_code == 2, cycles
        assert "--cycles" in result.output and "Traceback" not in result.output
