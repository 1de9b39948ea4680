"""The headline figures' windows and values, against hand-computed numbers."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from cogarch.bench.learning import figures
from cogarch.compose.config import load_config
from cogarch.compose.session import summarise
from cogarch.run import metrics
from cogarch.run.runner import IterationRecord, RunResult


@dataclass
class It:
    cycles: int
    optimal_cycles: float


def _result(cycles: list[int], asked: int, seed: int = 0) -> RunResult:
    records = [
        IterationRecord(i, c, c / 4, 0, 1.0, 0) for i, c in enumerate(cycles, start=1)
    ]
    return RunResult(seed, records, sum(cycles), len(cycles) == asked, 1.0)


@pytest.mark.parametrize(
    ("n", "first", "last", "late"),
    [
        (1, "1", "1", "1"),
        (5, "1-5", "1-5", "1-5"),
        (12, "1-10", "3-12", "1-12"),
        (30, "1-10", "21-30", "6-30"),
        (50, "1-10", "41-50", "26-50"),
        (60, "1-10", "41-50", "26-50"),
    ],
)
def test_windows_cover_the_iterations_that_exist(n, first, last, late):
    assert metrics.first10(n).span == first
    assert metrics.last10(n).span == last
    assert metrics.late(n).span == late


def test_no_iteration_has_no_window_and_labels_say_which_iterations():
    assert metrics.first10(0) is None and metrics.last10(0) is None
    assert metrics.Window(41, 50).label == "iterations 41-50"
    assert metrics.Window(1, 1).label == "iteration 1"


def test_sixty_iterations_hand_computed():
    cycles = [100 * i for i in range(1, 61)]
    curve = [It(c, c / 2) for c in cycles]
    last = metrics.last10(60)
    assert metrics.median(metrics.first10(60).of(cycles)) == 550.0  # 500 and 600
    assert metrics.median(last.of(cycles)) == 4550.0  # 4,500 and 4,600, not 5,550 (51-60)
    assert metrics.learning_ratio(550.0, 4550.0, 60) == (0.121, None)
    assert metrics.path_efficiency(curve, last) == 0.5


def test_learning_ratio_needs_twenty_iterations_and_both_medians():
    ratio, why = metrics.learning_ratio(300.0, 300.0, 19)
    assert ratio is None and "19 iterations, fewer than 20" in why
    assert metrics.learning_ratio(300.0, 150.0, 20) == (2.0, None)
    ratio, why = metrics.learning_ratio(300.0, None, 50)
    assert ratio is None and why


def test_path_efficiency_needs_the_whole_window():
    curve = [It(10, 5.0)] * 45
    assert metrics.path_efficiency(curve, metrics.last10(50)) is None
    assert metrics.path_efficiency(curve, metrics.last10(45)) == 0.5
    assert metrics.median([]) is None and metrics.median([3, 1, 2]) == 2.0


def test_total_efficiency_counts_every_cycle_spent():
    curve = [It(100, 40.0), It(50, 20.0)]
    assert metrics.total_efficiency(curve, 300) == 0.2  # 60 optimal over 300 spent, not 150
    assert metrics.total_efficiency([], 300) == 0.0
    assert metrics.total_efficiency([], 0) is None


def test_run_summary_and_benchmark_agree_on_sixty_iterations():
    cycles = [100 * i for i in range(1, 61)]
    summary = summarise(load_config(None), _result(cycles, 60), None, 0)
    bench = figures([_result(cycles, 60)], 60)
    assert summary.last10_median == bench["last10_median"] == 4550.0
    assert summary.first10_median == bench["first10_median"] == 550.0
    assert summary.learning_ratio == bench["learning_ratio"] == 0.121
    assert summary.path_efficiency_last10 == bench["path_efficiency_last10"] == 0.25
    assert (summary.first10_iterations, summary.last10_iterations) == ("1-10", "41-50")


def test_short_runs_have_no_learning_ratio_and_say_why():
    cycles = [400, 300, 200, 100, 50]
    summary = summarise(load_config(None), _result(cycles, 5), None, 0)
    assert summary.learning_ratio is None and "fewer than 20" in summary.notes["learning_ratio"]
    assert summary.first10_median == summary.last10_median == 200.0
    assert "iterations 1-5 200;" in summary.text() and "None" not in summary.text()
    bench = figures([_result(cycles, 5)], 5)
    assert bench["learning_ratio"] is None and "fewer than 20" in bench["notes"]["learning_ratio"]


def test_benchmark_figures_of_fifty_iterations_hand_computed():
    # seed 0: iteration i takes 10 * i cycles; seed 1 stops after 45 iterations
    full, short = [10 * i for i in range(1, 51)], [20] * 45
    report = figures([_result(full, 50), _result(short, 50, seed=1)], 50)
    assert report["first10_median"] == 20.0  # 10..100 and ten 20s pooled: 20s are the middle
    assert report["last10_median"] == 430.0  # 410..500 and seed 1's five 20s (41-45): 8th of 15
    assert report["learning_ratio"] == 0.047  # 20 / 430
    assert report["path_efficiency_last10"] == 0.125  # median of 0.25 and 0 (stalled seed)
    assert report["spike_ratio"] == 1.79  # 26-50 pooled: 20 twenties, 260..500; 500 / 280
