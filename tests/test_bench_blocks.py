"""``cogarch bench blocks``: path efficiency per block of ten iterations from bench reports."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from cogarch.bench.blocks import Point, Series, block_efficiency, read_point, read_series, table
from cogarch.cli import cli
from cogarch.core.errors import ValidationError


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


def _edited(tmp_path, edit, baseline=False):
    """A 20-iteration report of two seeds (and an oracle's), then ``edit`` of one figure."""
    runs = [_run(0, [200] * 20), _run(1, [250] * 20)]
    oracle = {"runs": [_run(0, [100] * 20), _run(1, [100] * 20)]}
    body = {"iterations": 20, "runs": runs, "baselines": {"oracle": oracle}}
    edit(oracle["runs"] if baseline else runs, body)
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(body))  # NaN and Infinity as Python's json writes them
    return path


def _set(run, field, i, value):
    def edit(runs, body):
        runs[run][field][i] = value

    return edit


@pytest.mark.parametrize(
    ("edit", "baseline", "message"),
    [
        # L09: a NaN in cycles was drawn as 0.000
        (_set(0, "cycles", 4, float("nan")), False,
         r"edited\.json runs\[0\]\.cycles\[4\]: must be a whole number of cycles from 1 to "
         r"1,000,000,000 \(got nan\)$"),
        # L10: a negative cycle count gave 0.479
        (_set(1, "cycles", 0, -300), False, r"runs\[1\]\.cycles\[0\]: .* \(got -300\)$"),
        (_set(0, "cycles", 2, 0), False, r"runs\[0\]\.cycles\[2\]: .* \(got 0\)$"),
        (_set(0, "cycles", 2, 12.5), False, r"runs\[0\]\.cycles\[2\]: .* \(got 12\.5\)$"),
        (_set(0, "cycles", 2, True), False, r"runs\[0\]\.cycles\[2\]: .* \(got True\)$"),
        # L11: optimal 1e9 gave a path efficiency of 318066
        (_set(1, "optimal", 3, 1e9), True,
         r"edited\.json baselines\.oracle\.runs\[1\]\.optimal\[3\]: must give a path efficiency "
         r"optimal / cycles in \[0, 10\] \(got 1000000000\.0 for 100 cycles\)$"),
        (_set(0, "optimal", 0, -1.0), False, r"runs\[0\]\.optimal\[0\]: .* \(got -1\.0 for 200"),
        (_set(0, "optimal", 0, float("inf")), False, r"runs\[0\]\.optimal\[0\]: .* \(got inf "),
        (lambda runs, body: runs[0]["optimal"].pop(), False,
         r"runs\[0\]\.optimal: must give one value per iteration \(got 19 for 20 iterations\)$"),
        (lambda runs, body: body.update(iterations=float("nan")), False,
         r"edited\.json iterations: must be a whole number from 1 to 1,000,000 \(got nan\)$"),
        (lambda runs, body: body.update(iterations=1_000_001), False,
         r"iterations: must be a whole number from 1 to 1,000,000 \(got 1000001\)$"),
    ],
)
def test_a_report_whose_figures_cannot_be_is_refused_naming_run_and_field(tmp_path, edit,
                                                                          baseline, message):
    path = _edited(tmp_path, edit, baseline)
    spec = f"a={path}:oracle" if baseline else f"a={path}"
    with pytest.raises(ValidationError, match=rf"^--report '{spec}': .*{message}") as info:
        read_series(spec)
    assert len(str(info.value).splitlines()) == 1


def test_a_report_at_the_edges_of_what_can_be_is_drawn(tmp_path):
    # an optimal of ten times the cycles, or of none, is an efficiency of 10 or 0: allowed
    def edit(runs, body):
        runs[0]["optimal"][:10] = [2000.0] * 10
        runs[1]["optimal"][:10] = [0.0] * 10

    series = read_series(f"a={_edited(tmp_path, edit)}")
    assert series.figures == pytest.approx((5.0, 0.45))  # medians of (10, 0) and (0.5, 0.4)
