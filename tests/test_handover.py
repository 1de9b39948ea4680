"""Handover credit by mean progress, against values worked out by hand."""

from __future__ import annotations

import math
from types import SimpleNamespace

import networkx as nx
import pytest

from cogarch.core.errors import ValidationError
from cogarch.levels.handover import NodeMeans, handover_credit, progress_handover
from cogarch.levels.signal import Feedback, Percept, Signal
from cogarch.levels.slope import rises, slope_unit


def test_a_handover_earns_horizon_times_the_change_of_mean_progress_as_it_stood():
    means: dict[int, float] = {}
    # no handover: no credit; the mean moves halfway to 0.1
    assert progress_handover(means, 0, 0, 0.1, horizon=10.0, rate=0.5) is None
    assert means == {0: pytest.approx(0.05)}
    # 0 hands over to 1 (mean 0): 10 x (0 - 0.05) = -0.5; then 0's mean: 0.05 + 0.5 x 0.15
    credit = progress_handover(means, 0, 1, 0.2, horizon=10.0, rate=0.5)
    assert credit == pytest.approx(-0.5)
    assert means == {0: pytest.approx(0.125)}
    # a handover in a cycle where the evaluation did not move earns nothing, but still counts
    means[1] = 0.3
    assert progress_handover(means, 1, 0, 0.0, horizon=10.0, rate=0.5) is None
    assert means[1] == pytest.approx(0.15)


def test_node_means_keep_the_progress_on_the_map_nodes():
    graph = nx.DiGraph()
    graph.add_nodes_from([0, 1])
    means = NodeMeans(graph.nodes)
    assert means.get(1, 0.0) == 0.0
    graph.nodes[1]["progress"] = 0.004
    credit = progress_handover(means, 0, 1, 0.002, horizon=10.0, rate=0.01)
    assert credit == pytest.approx(10.0 * 0.004)
    assert graph.nodes[0]["progress"] == pytest.approx(0.01 * 0.002)
    assert graph.nodes[1]["progress"] == 0.004


def _signal(gradient=None, delta=0.0) -> Signal:
    signal = Signal(Percept((0.0, 0.0), {}), Feedback("explore"))
    signal.delta = delta
    if gradient is not None:
        rises(signal, lambda: gradient)
    return signal


def _unit(reading, signal, slope_min=1e-6):
    return slope_unit(reading, signal, slope_min, "sensor", "progress")


def test_progress_is_counted_in_evaluation_or_in_distance_up_the_slope():
    assert _unit("change", _signal((3.0, 4.0))) == 1.0
    assert _unit("change", _signal()) == 1.0  # no gradient needed
    assert _unit("slope", _signal((3.0, 4.0))) == pytest.approx(5.0)
    assert _unit("slope", _signal((1e-7, 0.0))) is None  # too flat to go up
    assert _unit("slope", _signal((1e-6, 0.0))) == pytest.approx(1e-6)
    assert _unit("slope", _signal((math.nan, 0.0))) is None
    assert _unit("slope", _signal((math.inf, 0.0))) is None


def test_the_slope_reading_without_a_slope_names_the_setting():
    with pytest.raises(ValidationError, match=r"^levels\.sensor\.progress: 'slope' needs the "
                       r"evaluation's slope from a level above.*choose 'change'"):
        _unit("slope", _signal())


def test_in_units_of_slope_the_means_hold_distances_and_the_credit_is_evaluation():
    means = {0: 0.1, 1: 0.3}
    # slope 0.5: the change 0.02 is 0.04 up the slope; 0's mean 0.1 + 0.5 (0.04 - 0.1) = 0.07;
    # the credit 10 x (0.3 - 0.1) distance, at 0.5 evaluation per distance: 1.0
    credit = progress_handover(means, 0, 1, 0.02, horizon=10.0, rate=0.5, unit=0.5)
    assert credit == pytest.approx(1.0)
    assert means == {0: pytest.approx(0.07), 1: 0.3}


def test_the_same_heading_is_worth_the_same_wherever_the_slope_is():
    # one cycle of 0.1 straight up a slope of 1, and one up a slope of 10
    readings = SimpleNamespace(horizon=10.0, progress_rate=1.0, progress="slope", slope_min=1e-6)
    gentle: dict[int, float] = {}
    steep: dict[int, float] = {}
    handover_credit(gentle, 0, 0, _signal((1.0, 0.0), delta=0.1), readings, "sensor")
    handover_credit(steep, 0, 0, _signal((0.0, 10.0), delta=1.0), readings, "sensor")
    assert gentle == steep == {0: pytest.approx(0.1)}
    readings.progress = "change"
    handover_credit(gentle, 0, 0, _signal((1.0, 0.0), delta=0.1), readings, "sensor")
    handover_credit(steep, 0, 0, _signal((0.0, 10.0), delta=1.0), readings, "sensor")
    assert steep[0] == pytest.approx(10 * gentle[0])


def test_a_cycle_without_a_slope_counts_nothing_and_pays_nothing():
    readings = SimpleNamespace(horizon=10.0, progress_rate=0.5, progress="slope", slope_min=1e-6)
    means = {0: 0.2, 1: 0.4}
    assert handover_credit(means, 0, 1, _signal((0.0, 0.0), delta=0.3), readings, "sensor") is None
    assert means == {0: 0.2, 1: 0.4}
