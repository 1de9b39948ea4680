"""Prototype maps: reliability (III), temporal Hebbian edges (I, II), local pressure, removal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.core.errors import NonFiniteError, ValidationError
from cogarch.model.maps import EdgeParams, PrototypeMap, reliability

THESIS = EdgeParams(slope=0.375)  # the slope that reproduces Table 5 exactly


# -- reliability (III) ---------------------------------------------------------------


def test_reliability_reproduces_table_5_with_slope_0375():
    # (11.2 - 10) * 0.375 = 0.45; tanh(0.45) = 0.421899; 0.5 * 0.421899 + 0.5 = 0.710950
    assert reliability(11.2, THESIS) == pytest.approx(0.71095, abs=5e-6)
    # (4.0 - 10) * 0.375 = -2.25; tanh(-2.25) = -0.978026; 0.5 * -0.978026 + 0.5 = 0.010987
    assert reliability(4.0, THESIS) == pytest.approx(0.010987, abs=5e-7)


def test_reliability_default_slope_by_hand():
    p = EdgeParams()
    assert reliability(10.0, p) == 0.5  # a new edge: tanh(0) = 0
    # (12 - 10) * 0.5 = 1; tanh(1) = 0.761594; 0.5 * 0.761594 + 0.5 = 0.880797
    assert reliability(12.0, p) == pytest.approx(0.880797, abs=1e-6)
    # symmetric about the centre: rel(8) = 1 - rel(12) = 0.119203
    assert reliability(8.0, p) == pytest.approx(0.119203, abs=1e-6)
    assert reliability(1e6, p) == 1.0 and reliability(-1e6, p) == 0.0


def test_map_reliability_of_missing_edge_is_zero():
    m = PrototypeMap(2)
    a, b = m.add_node([0, 0]), m.add_node([1, 1])
    assert m.state(a, b) is None
    assert m.reliability(a, b) == 0.0


# -- edges: create, confirm, local pressure ------------------------------------------


def test_new_edge_has_s0_and_confirmation_adds_conf():
    m = PrototypeMap(2)
    a, b = m.add_node([0, 0]), m.add_node([1, 1])
    assert m.transition(a, b) == []
    assert m.state(a, b) == 10.0
    assert m.reliability(a, b) == 0.5
    m.transition(a, b)
    m.transition(a, b)
    assert m.state(a, b) == 12.0  # 10 + 1 + 1 (II)
    assert m.state(b, a) is None  # edges are directed


def test_self_loop_is_refused():
    m = PrototypeMap(2)
    a = m.add_node([0, 0])
    with pytest.raises(ValidationError, match="self-loop"):
        m.transition(a, a)
    assert m.graph.number_of_edges() == 0


def test_transition_to_unknown_node_is_refused_and_map_unchanged():
    m = PrototypeMap(2)
    a = m.add_node([0, 0])
    with pytest.raises(ValidationError, match="99"):
        m.transition(a, 99)
    with pytest.raises(ValidationError, match="98"):
        m.transition(98, a)
    assert sorted(m.graph.nodes) == [a]  # no node without a vector was smuggled in
    assert m.graph.number_of_edges() == 0


def _pressure_map() -> tuple[PrototypeMap, dict[str, int]]:
    m = PrototypeMap(2, EdgeParams())
    ids = {name: m.add_node([float(i), 0.0]) for i, name in enumerate("ABCDEF")}
    for u, v in ["AC", "DB", "CD", "BE", "EA", "FC", "BA"]:
        m.graph.add_edge(ids[u], ids[v], s=10.0)
    return m, ids


def test_local_pressure_weakens_only_other_out_edges_of_source_and_in_edges_of_target():
    m, n = _pressure_map()
    m.transition(n["A"], n["B"])  # created: s0 = 10
    expected = {
        "AB": 10.0,
        "AC": 9.95,  # other out-edge of A: 10 - 0.05
        "DB": 9.95,  # other in-edge of B: 10 - 0.05
        "CD": 10.0,  # unrelated
        "BE": 10.0,  # out-edge of B: untouched
        "EA": 10.0,  # in-edge of A: untouched
        "FC": 10.0,  # unrelated
        "BA": 10.0,  # the reverse edge is an out-edge of B and an in-edge of A: untouched
    }
    for edge, s in expected.items():
        assert m.state(n[edge[0]], n[edge[1]]) == pytest.approx(s, abs=1e-12), edge
    m.transition(n["A"], n["B"])  # confirmed: 10 + 1 = 11; pressure again: 9.95 - 0.05 = 9.9
    assert m.state(n["A"], n["B"]) == pytest.approx(11.0)
    assert m.state(n["A"], n["C"]) == pytest.approx(9.9)
    assert m.state(n["D"], n["B"]) == pytest.approx(9.9)
    assert m.state(n["C"], n["D"]) == 10.0
    assert m.state(n["B"], n["E"]) == 10.0
    assert m.cuts == 0


def test_edge_removed_exactly_when_reliability_drops_below_thresh():
    # weak = 0.5, slope 0.5: removal state = 10 + atanh(2 * 0.01 - 1) / 0.5 = 10 - 4.59512 = 5.40488
    # after 9 weakenings s = 5.5: rel = 0.5 tanh(-2.25) + 0.5 = 0.010987 >= 0.01 -> kept
    # after 10 weakenings s = 5.0: rel = 0.5 tanh(-2.5) + 0.5 = 0.006693 < 0.01 -> removed
    m = PrototypeMap(2, EdgeParams(weak=0.5))
    a, b, c = m.add_node([0, 0]), m.add_node([1, 0]), m.add_node([0, 1])
    m.transition(a, c)
    for _ in range(9):
        assert m.transition(a, b) == []
    assert m.state(a, c) == pytest.approx(5.5)
    assert m.reliability(a, c) == pytest.approx(0.010987, abs=1e-6)
    assert m.transition(a, b) == [(a, c)]
    assert m.state(a, c) is None
    assert m.cuts == 1
    assert c in m  # removing an edge does not remove its nodes (generalisation does)


def test_thesis_constants_remove_an_edge_after_123_weakenings():
    # slope 0.375: removal state = 10 + atanh(-0.98) / 0.375 = 10 - 6.12683 = 3.87317
    # 122 weakenings: s = 10 - 6.10 = 3.90 (kept); 123: s = 3.85 (removed)
    m = PrototypeMap(2, THESIS)
    a, b, c = m.add_node([0, 0]), m.add_node([1, 0]), m.add_node([0, 1])
    m.transition(a, c)
    for _ in range(122):
        m.transition(a, b)
    assert m.state(a, c) == pytest.approx(3.9, abs=1e-9)
    assert m.transition(a, b) == [(a, c)]
    assert m.state(a, b) == pytest.approx(10.0 + 122.0)  # created once, confirmed 122 times


def test_edges_iterates_reliabilities():
    m = PrototypeMap(2)
    a, b, c = m.add_node([0, 0]), m.add_node([1, 0]), m.add_node([0, 1])
    m.transition(a, b)
    m.transition(a, b)
    m.transition(b, c)
    got = {(u, v): r for u, v, r in m.edges()}
    # a->b: s = 11, rel = 0.5 tanh(0.5) + 0.5 = 0.731059; b->c: s = 10, rel = 0.5
    assert got == {(a, b): pytest.approx(0.731059, abs=1e-6), (b, c): 0.5}


# -- nodes ------------------------------------------------------------------------


def test_add_node_origin_defaults_to_vector_and_reads_are_copies():
    m = PrototypeMap(2)
    a = m.add_node([0.5, -0.5])
    b = m.add_node([0.1, 0.2], origin=[0.9, 0.8], eval=1.0)
    assert m.origin(a).tolist() == [0.5, -0.5]
    assert m.origin(b).tolist() == [0.9, 0.8]
    assert m.graph.nodes[b]["eval"] == 1.0
    v = m.vector(a)
    v[0] = 99.0
    assert m.vector(a).tolist() == [0.5, -0.5]
    ids, vecs = m.vectors()
    vecs[:] = 7.0
    assert m.vector(ids[0]).tolist() == [0.5, -0.5]


def test_rows_stay_aligned_through_growth_and_removal():
    m = PrototypeMap(3)
    nodes = {m.add_node([i, -i, 2 * i], origin=[i, i, i]): i for i in range(20)}  # > 8 rows
    for gone in (0, 7, 19, 12, 3):
        m.remove_node(gone)
        del nodes[gone]
    assert len(m) == 15 and set(m) == set(nodes)
    for node, i in nodes.items():
        assert m.vector(node).tolist() == [i, -i, 2 * i]
        assert m.origin(node).tolist() == [i, i, i]
    ids, vecs = m.vectors()
    for node, row in zip(ids, vecs, strict=True):
        assert row[0] == nodes[node]
    new = m.add_node([100, 100, 100])
    assert new == 20  # ids are never reused
    assert m.vector(new).tolist() == [100, 100, 100]


def test_remove_node_removes_its_edges():
    m = PrototypeMap(2)
    a, b, c = m.add_node([0, 0]), m.add_node([1, 0]), m.add_node([0, 1])
    m.transition(a, b)
    m.transition(b, c)
    m.remove_node(b)
    assert m.graph.number_of_edges() == 0
    assert sorted(m.orphans()) == [a, c]


def test_nearest_on_vectors_and_on_origins():
    m = PrototypeMap(2)
    a = m.add_node([0.0, 0.0], origin=[1.0, 1.0])
    b = m.add_node([1.0, 1.0], origin=[0.0, 0.0])
    assert m.nearest([0.2, 0.1]) == a
    assert m.nearest([0.2, 0.1], key="origin") == b
    assert m.nearest([0.9, 0.7]) == b
    assert m.nearest([0.9, 0.7], key="origin") == a


def test_nearest_follows_every_change_of_the_map():
    pmap = PrototypeMap(2)
    a, b = pmap.add_node([0.0, 0.0]), pmap.add_node([5.0, 0.0], origin=[9.0, 9.0])
    assert pmap.nearest([4.0, 0.0]) == b  # (the vectors are now read as lists and kept)
    pmap.set_vector(b, [-5.0, 0.0])
    assert pmap.nearest([4.0, 0.0]) == a
    c = pmap.add_node([4.0, 0.1])
    assert pmap.nearest([4.0, 0.0]) == c
    pmap.remove_node(c)
    assert pmap.nearest([4.0, 0.0]) == a
    assert pmap.nearest([8.0, 8.0], key="origin") == b
    pmap.set_origin(b, [-9.0, -9.0])
    assert pmap.nearest([8.0, 8.0], key="origin") == a


def test_nearest_on_empty_map_is_an_error():
    with pytest.raises(ValidationError, match="empty"):
        PrototypeMap(2, name="m").nearest([0, 0])


def test_vectors_must_be_finite_and_of_the_map_dimension():
    m = PrototypeMap(2, name="motor")
    with pytest.raises(ValidationError, match=r"motor\.vector.*\(2,\)"):
        m.add_node([1.0, 2.0, 3.0])
    with pytest.raises(NonFiniteError, match=r"motor\.vector.*nan"):
        m.add_node([math.nan, 0.0])
    with pytest.raises(NonFiniteError, match=r"motor\.origin"):
        m.add_node([0.0, 0.0], origin=[0.0, math.inf])
    assert len(m) == 0
    a = m.add_node([0.1, 0.2])
    with pytest.raises(NonFiniteError):
        m.set_vector(a, [np.nan, 0.0])
    with pytest.raises(NonFiniteError):
        m.set_origin(a, [0.0, -np.inf])
    assert m.vector(a).tolist() == [0.1, 0.2]
    assert m.origin(a).tolist() == [0.1, 0.2]
    with pytest.raises(ValidationError, match="dim"):
        PrototypeMap(0)


def test_orphans_and_components():
    m = PrototypeMap(2)
    a, b, c, d, e = (m.add_node([i, 0]) for i in range(5))
    m.transition(a, b)
    m.transition(c, d)
    assert m.orphans() == [e]
    parts = sorted(m.components(), key=min)
    assert parts == [{a, b}, {c, d}, {e}]


def test_linked_counts_edges_created_and_survives_a_checkpoint():
    """A new edge counts once; confirming it, cutting it or removing a node does not count."""
    from cogarch.core.fields import Fields

    m = PrototypeMap(2, EdgeParams(weak=0.5))
    a, b, c = m.add_node([0, 0]), m.add_node([1, 0]), m.add_node([0, 1])
    m.transition(a, c)
    assert m.linked == 1
    for _ in range(10):  # a -> b created once, confirmed nine times; a -> c cut at the tenth
        m.transition(a, b)
    assert (m.linked, m.cuts, m.graph.number_of_edges()) == (2, 1, 1)
    m.transition(b, c)
    m.remove_node(c)
    assert (m.linked, m.graph.number_of_edges()) == (3, 1)
    saved = m.snapshot()
    back = PrototypeMap(2)
    back.restore(Fields(saved, "map"))
    assert back.linked == 3
    older = {k: v for k, v in saved.items() if k != "linked"}  # before the count was kept
    back.restore(Fields(older, "map"))
    assert back.linked == 1
