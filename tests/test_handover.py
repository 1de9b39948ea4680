"""Handover credit by mean progress, against values worked out by hand."""

from __future__ import annotations

import networkx as nx
import pytest

from cogarch.levels.handover import NodeMeans, progress_handover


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
