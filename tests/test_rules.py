"""Specialisation (successor search, new nodes) and generalisation (orphans, fragments, stale)."""

from __future__ import annotations

import pytest

from cogarch.maps import EdgeParams, PrototypeMap
from cogarch.rules import ThesisGeneralisation, ThesisSpecialisation
from cogarch.rules.generalisation import GeneralisationParams
from cogarch.rules.specialisation import SpecialisationParams

# -- specialisation ------------------------------------------------------------------


def test_single_node_map_grows_a_successor():
    m = PrototypeMap(2)
    a = m.add_node([0.3, -0.2], origin=[0.0, 0.0])
    node, created = ThesisSpecialisation().successor(m, a, [0.35, -0.1])
    assert created and node != a and len(m) == 2
    assert m.vector(node).tolist() == [0.0, 0.0]  # activation zero
    assert m.origin(node).tolist() == [0.3, -0.2]  # origin = the active node's activation
    assert m.state(a, node) == 10.0 and m.reliability(a, node) == 0.5  # active -> new with s0
    assert m.state(node, a) is None
    m.set_vector(a, [0.9, 0.9])
    assert m.origin(node).tolist() == [0.3, -0.2]  # a copy, not a view of the active row


def test_creation_applies_local_pressure_to_the_active_nodes_other_out_edges():
    m = PrototypeMap(2, EdgeParams())
    a = m.add_node([0.3, -0.2], origin=[0.3, -0.2])
    b = m.add_node([-0.5, -0.5], origin=[5.0, 5.0])  # origin far from any probe used here
    m.transition(a, b)
    node, created = ThesisSpecialisation().successor(m, a, [0.3, -0.2])
    assert created
    assert m.state(a, b) == pytest.approx(9.95)  # other out-edge of the active node: 10 - 0.05
    assert m.state(a, node) == 10.0


def _two_nodes() -> tuple[PrototypeMap, int, int]:
    m = PrototypeMap(2)
    a = m.add_node([0.3, -0.2], origin=[0.0, 0.0])
    b = m.add_node([-0.5, -0.5], origin=[0.9, 0.9])
    return m, a, b


def test_origin_query_finds_existing_node_and_updates_its_origin():
    m, a, b = _two_nodes()
    # probe (0.8, 0.8): origin distances: a -> 1.13, b -> 0.14; so b is the successor
    node, created = ThesisSpecialisation().successor(m, a, [0.8, 0.8])
    assert (node, created) == (b, False)
    assert len(m) == 2
    assert m.graph.number_of_edges() == 0  # an existing successor is returned unconnected
    assert m.origin(b).tolist() == [0.3, -0.2]  # origin_update: a's activation
    assert m.vector(b).tolist() == [-0.5, -0.5]


def test_origin_update_off_keeps_the_successors_origin():
    m, a, b = _two_nodes()
    rule = ThesisSpecialisation(SpecialisationParams(origin_update=False))
    assert rule.successor(m, a, [0.8, 0.8]) == (b, False)
    assert m.origin(b).tolist() == [0.9, 0.9]


def test_activation_query_reads_the_other_table():
    m, a, b = _two_nodes()
    rule = ThesisSpecialisation(SpecialisationParams(query="activation"))
    # probe (0.8, 0.8): activation distances: a -> 1.118, b -> 1.838; a is nearest: grow
    node, created = rule.successor(m, a, [0.8, 0.8])
    assert created and node not in (a, b)
    # probe (-0.4, -0.4): activation distances: a -> 0.76, b -> 0.14: b, though its origin is far
    m2, a2, b2 = _two_nodes()
    assert rule.successor(m2, a2, [-0.4, -0.4]) == (b2, False)
    assert ThesisSpecialisation().successor(_two_nodes()[0], a2, [-0.4, -0.4])[1] is True


# -- generalisation ------------------------------------------------------------------


def test_orphans_removed_but_never_the_active_node():
    m = PrototypeMap(2)
    a, b, c, d = (m.add_node([i, 0]) for i in range(4))
    m.transition(b, c)
    removed = ThesisGeneralisation(GeneralisationParams(drop_fragments=False)).prune(m, a, 0)
    assert removed == [d]  # a is an orphan too, but active
    assert set(m) == {a, b, c}


def test_fragments_detached_from_the_active_node_are_dropped():
    m = PrototypeMap(2)
    a, b, c, d, e = (m.add_node([i, 0]) for i in range(5))
    m.transition(a, b)
    m.transition(c, d)
    m.transition(d, e)
    assert ThesisGeneralisation().prune(m, a, 0) == [c, d, e]
    assert set(m) == {a, b}
    m2 = PrototypeMap(2)
    a, b, c, d, e = (m2.add_node([i, 0]) for i in range(5))
    m2.transition(a, b)
    m2.transition(c, d)
    assert ThesisGeneralisation().prune(m2, d, 0) == [a, b, e]  # the active part is kept


def test_drop_fragments_off_keeps_detached_parts():
    m = PrototypeMap(2)
    a, b, c, d = (m.add_node([i, 0]) for i in range(4))
    m.transition(a, b)
    m.transition(c, d)
    rule = ThesisGeneralisation(GeneralisationParams(drop_fragments=False))
    assert rule.prune(m, a, 0) == []
    assert len(m) == 4


def test_node_orphaned_by_local_pressure_is_removed():
    m = PrototypeMap(2, EdgeParams(weak=5.0))  # one weakening: 10 - 5 = 5 < 5.405 -> removed
    a, b, c = (m.add_node([i, 0]) for i in range(3))
    rule = ThesisGeneralisation()
    m.transition(a, c)
    m.transition(b, a)  # touches no other edge: b has no other out-edge, a no other in-edge
    assert rule.prune(m, c, 0) == []
    assert m.transition(a, b) == [(a, c)]
    assert rule.prune(m, b, 1) == [c]


def test_new_orphan_is_removed_by_a_later_prune():
    # regression: prune used to skip all work unless an edge had been cut since the last prune,
    # so a node added without edges (or an orphan spared while it was active) stayed for ever
    m = PrototypeMap(2)
    a, b = m.add_node([0, 0]), m.add_node([1, 0])
    m.transition(a, b)
    rule = ThesisGeneralisation()
    assert rule.prune(m, a, 0) == []
    c = m.add_node([2, 2])
    assert rule.prune(m, a, 1) == [c]

    m = PrototypeMap(2)
    a, b, c = (m.add_node([i, 0]) for i in range(3))
    m.transition(b, c)
    rule = ThesisGeneralisation(GeneralisationParams(drop_fragments=False))
    assert rule.prune(m, a, 0) == []  # a is an orphan, spared because it is active
    assert rule.prune(m, b, 1) == [a]  # once another node is active, a goes


def test_stale_nodes_pruned_after_prune_after_cycles_but_not_the_active_one():
    m = PrototypeMap(2)
    a, b, c = (m.add_node([i, 0]) for i in range(3))
    m.transition(a, b)
    m.transition(b, c)
    rule = ThesisGeneralisation(GeneralisationParams(prune_after=10))
    rule.touch(m, a, 0)
    rule.touch(m, b, 5)
    rule.touch(m, c, 12)
    # clock 14: horizon 4; a fired at 0 < 4 -> stale; b (5) and c (12) are recent
    assert rule.prune(m, b, 14) == [a]
    # clock 30: horizon 20; b and c are both stale, b is active; c goes, then nothing is orphaned
    # except the active b
    assert rule.prune(m, b, 30) == [c]
    assert list(m) == [b]
    assert m.graph.nodes[b]["fired"] == 5


def test_untouched_nodes_are_not_stale():
    m = PrototypeMap(2)
    a, b = m.add_node([0, 0]), m.add_node([1, 0])
    m.transition(a, b)
    rule = ThesisGeneralisation(GeneralisationParams(prune_after=1))
    assert rule.prune(m, a, 1000) == []  # never fired: counts as firing now
