"""``cogarch bench blocks``: path efficiency per block of ten iterations from bench reports."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from cogarch.bench.blocks import Point, Series, block_efficiency, read_point, read_series, table
from cogarch.cli import cli
from cogarch.errors import ValidationError


def _run(seed: int, cycles: list[int], optimal: float = 100.0) -> dict:
    return {"seed": seed, "cycles": cycles, "optimal": [optimal] * len(cycles)}


def _report(tmp_path, runs, baselines=None, iterations=20):
    path = tmp_path / "report.json"
    body = {"iterations": iterations, "runs": runs}
    if baselines is not None:
        body["baselines"] = baselines
    path.write_text(json.dumps(body))
    return path


def test_block_figures_by_hand():
    runs = [
        _run(0, [200] * 10 + [100] * 10),  # blocks: 1000/2000 = 0.5, 1000/1000 = 1.0
        _run(1, [400] * 10 + [125] * 10),  # 0.25, 0.8
        _run(2, [250] * 15),  # 0.4, and the second block is unfinished: 0
    ]
    assert block_efficiency(runs, 2) == pytest.approx((0.4, 0.8))  # medians of three seeds


def test_a_report_series_and_a_baseline_series(tmp_path):
    agent = [_run(0, [200] * 20)]
    oracle = {"runs": [_run(0, [100] * 20)]}
    path = _report(tmp_path, agent, {"oracle": oracle, "random": {"runs": 2}})
    assert read_series(f"agent={path}") == Series("agent", (0.5, 0.5))
    assert read_series(f"oracle={path}:oracle") == Series("oracle", (1.0, 1.0))


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("no-label", r"--report 'no-label': expected LABEL=\.\.\."),
        ("a={missing}", r"cannot read .*missing\.json: No such file"),
        ("a={bad}", r"bad\.json is not JSON"),
        ("a={norun}", r"norun\.json is not a `cogarch bench learning --json` report"),
        ("a={report}:frozen", r"has no runs of baseline 'frozen' \(baselines with runs: oracle"),
    ],
)
def test_a_bad_report_is_named_in_one_line(tmp_path, spec, message):
    files = {
        "missing": tmp_path / "missing.json",
        "bad": tmp_path / "bad.json",
        "norun": tmp_path / "norun.json",
        "report": _report(tmp_path, [_run(0, [200] * 20)], {"oracle": {"runs": []}}),
    }
    files["bad"].write_text("{")
    files["norun"].write_text(json.dumps({"runs": None}))
    with pytest.raises(ValidationError, match=message):
        read_series(spec.format(**files))


def test_points_and_their_errors():
    assert read_point("PPO=5:0.546") == Point("PPO", 5, 0.546)
    for bad in ("PPO=0:0.5", "PPO=5", "PPO=x:0.5", "PPO=5:-1", "=5:0.5"):
        with pytest.raises(ValidationError, match="--point"):
            read_point(bad)


def test_table_puts_points_in_their_block():
    text = table([Series("agent", (0.5, 0.75))], [Point("PPO", 2, 0.9)])
    assert text.splitlines() == [
        "| iterations | 1-10 | 11-20 |",
        "|---|---|---|",
        "| agent | 0.500 | 0.750 |",
        "| PPO | - | 0.900 |",
    ]


def test_the_command_writes_the_png_and_prints_the_table(tmp_path):
    path = _report(tmp_path, [_run(0, [200] * 20)])
    out = tmp_path / "blocks.png"
    result = CliRunner().invoke(cli, ["bench", "blocks", str(out), "--report", f"a={path}",
                                      "--point", "PPO=2:0.9"])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| a | 0.500 | 0.500 |" in result.output


def test_the_command_refuses_a_bad_report_in_one_line(tmp_path):
    result = CliRunner().invoke(cli, ["bench", "blocks", str(tmp_path / "b.png"),
                                      "--report", f"a={tmp_path / 'none.json'}"])
    assert result.exit_code == 1
    assert result.output.count("\n") == 1 and result.output.startswith("Error: --report")
    assert not (tmp_path / "b.png").exists()
