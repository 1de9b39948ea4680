"""Specialisation (successor search, new nodes) and generalisation (orphans, fragments, stale).

The rules return decisions; the map changes only when they are applied, as the level does.
"""

from __future__ import annotations

import json

import pytest

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.model.maps import EdgeParams, PrototypeMap
from cogarch.rules import ThesisGeneralisation, ThesisSpecialisation
from cogarch.rules.decisions import Fire, Grow, Remove, apply_prune, apply_successor
from cogarch.rules.generalisation import GeneralisationParams
from cogarch.rules.specialisation import SpecialisationParams

# -- specialisation ------------------------------------------------------------------


def _edges(m: PrototypeMap) -> list[tuple[int, int, float]]:
    return sorted((u, v, s) for u, v, s in m.graph.edges(data="s"))


def test_single_node_map_grows_a_successor():
    m = PrototypeMap(2)
    a = m.add_node([0.3, -0.2], origin=[0.0, 0.0])
    rule = ThesisSpecialisation()
    decision = rule.successor(m, a, [0.35, -0.1])
    # activation zero; origin = the active node's activation
    assert decision == Grow((0.0, 0.0), origin=(0.3, -0.2))
    assert len(m) == 1  # the rule only decides
    node, created = apply_successor(m, a, decision, rule=rule)
    assert created and node != a and len(m) == 2
    assert m.vector(node).tolist() == [0.0, 0.0]
    assert m.origin(node).tolist() == [0.3, -0.2]
    assert m.state(a, node) == 10.0 and m.reliability(a, node) == 0.5  # active -> new with s0
    assert m.state(node, a) is None
    m.set_vector(a, [0.9, 0.9])
    assert m.origin(node).tolist() == [0.3, -0.2]  # a copy, not a view of the active row


def test_creation_applies_local_pressure_to_the_active_nodes_other_out_edges():
    m = PrototypeMap(2, EdgeParams())
    a = m.add_node([0.3, -0.2], origin=[0.3, -0.2])
    b = m.add_node([-0.5, -0.5], origin=[5.0, 5.0])  # origin far from any probe used here
    m.transition(a, b)
    rule = ThesisSpecialisation()
    node, created = apply_successor(m, a, rule.successor(m, a, [0.3, -0.2]), rule=rule)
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
    rule = ThesisSpecialisation()
    # probe (0.8, 0.8): origin distances: a -> 1.13, b -> 0.14; so b is the successor
    decision = rule.successor(m, a, [0.8, 0.8])
    assert decision == Fire(b, origin=(0.3, -0.2))  # origin_update: a's activation
    assert m.origin(b).tolist() == [0.9, 0.9] and _edges(m) == []  # not yet applied
    assert apply_successor(m, a, decision, rule=rule) == (b, False)
    assert len(m) == 2
    assert m.origin(b).tolist() == [0.3, -0.2]
    assert m.vector(b).tolist() == [-0.5, -0.5]
    assert _edges(m) == [(a, b, 10.0)]  # the level learns the transition a -> b


def test_origin_update_off_keeps_the_successors_origin():
    m, a, b = _two_nodes()
    rule = ThesisSpecialisation(SpecialisationParams(origin_update=False))
    decision = rule.successor(m, a, [0.8, 0.8])
    assert decision == Fire(b)
    apply_successor(m, a, decision, rule=rule)
    assert m.origin(b).tolist() == [0.9, 0.9]


def test_activation_query_reads_the_other_table():
    m, a, b = _two_nodes()
    rule = ThesisSpecialisation(SpecialisationParams(query="activation"))
    # probe (0.8, 0.8): activation distances: a -> 1.118, b -> 1.838; a is nearest: grow
    assert isinstance(rule.successor(m, a, [0.8, 0.8]), Grow)
    # probe (-0.4, -0.4): activation distances: a -> 0.76, b -> 0.14: b, though its origin is far
    assert rule.successor(m, a, [-0.4, -0.4]) == Fire(b, origin=(0.3, -0.2))
    assert isinstance(ThesisSpecialisation().successor(m, a, [-0.4, -0.4]), Grow)


# -- generalisation ------------------------------------------------------------------


def _prune(rule: ThesisGeneralisation, m: PrototypeMap, active: int, clock: int) -> list[int]:
    """Prune as the level does: decide, then apply; the ids removed, sorted."""
    return sorted(apply_prune(m, active, rule.prune(m, active, clock), rule=rule))


def test_orphans_removed_but_never_the_active_node():
    m = PrototypeMap(2)
    a, b, c, d = (m.add_node([i, 0]) for i in range(4))
    m.transition(b, c)
    rule = ThesisGeneralisation(GeneralisationParams(drop_fragments=False))
    decision = rule.prune(m, a, 0)
    assert decision == Remove([d])  # a is an orphan too, but active
    assert set(m) == {a, b, c, d}  # the rule only decides
    assert apply_prune(m, a, decision, rule=rule) == [d]
    assert set(m) == {a, b, c}


def test_fragments_detached_from_the_active_node_are_dropped():
    m = PrototypeMap(2)
    a, b, c, d, e = (m.add_node([i, 0]) for i in range(5))
    m.transition(a, b)
    m.transition(c, d)
    m.transition(d, e)
    assert _prune(ThesisGeneralisation(), m, a, 0) == [c, d, e]
    assert set(m) == {a, b}
    m2 = PrototypeMap(2)
    a, b, c, d, e = (m2.add_node([i, 0]) for i in range(5))
    m2.transition(a, b)
    m2.transition(c, d)
    assert _prune(ThesisGeneralisation(), m2, d, 0) == [a, b, e]  # the active part is kept


def test_drop_fragments_off_keeps_detached_parts():
    m = PrototypeMap(2)
    a, b, c, d = (m.add_node([i, 0]) for i in range(4))
    m.transition(a, b)
    m.transition(c, d)
    rule = ThesisGeneralisation(GeneralisationParams(drop_fragments=False))
    assert _prune(rule, m, a, 0) == []
    assert len(m) == 4


def test_node_orphaned_by_local_pressure_is_removed():
    m = PrototypeMap(2, EdgeParams(weak=5.0))  # one weakening: 10 - 5 = 5 < 5.405 -> removed
    a, b, c = (m.add_node([i, 0]) for i in range(3))
    rule = ThesisGeneralisation()
    m.transition(a, c)
    m.transition(b, a)  # touches no other edge: b has no other out-edge, a no other in-edge
    assert _prune(rule, m, c, 0) == []
    assert m.transition(a, b) == [(a, c)]
    assert _prune(rule, m, b, 1) == [c]


def test_new_orphan_is_removed_by_a_later_prune():
    # regression: prune used to skip all work unless an edge had been cut since the last prune,
    # so a node added without edges (or an orphan spared while it was active) stayed for ever
    m = PrototypeMap(2)
    a, b = m.add_node([0, 0]), m.add_node([1, 0])
    m.transition(a, b)
    rule = ThesisGeneralisation()
    assert _prune(rule, m, a, 0) == []
    c = m.add_node([2, 2])
    assert _prune(rule, m, a, 1) == [c]

    m = PrototypeMap(2)
    a, b, c = (m.add_node([i, 0]) for i in range(3))
    m.transition(b, c)
    rule = ThesisGeneralisation(GeneralisationParams(drop_fragments=False))
    assert _prune(rule, m, a, 0) == []  # a is an orphan, spared because it is active
    assert _prune(rule, m, b, 1) == [a]  # once another node is active, a goes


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
    assert _prune(rule, m, b, 14) == [a]
    # clock 30: horizon 20; b and c are both stale, b is active; c goes, then nothing is orphaned
    # except the active b
    assert _prune(rule, m, b, 30) == [c]
    assert list(m) == [b]
    # the clocks of removed nodes are gone with them
    assert rule.state()["fired_nodes"] == [b] and rule.state()["fired_clocks"] == [5]


def test_a_stale_node_goes_first_then_what_its_removal_orphans():
    m = PrototypeMap(2)
    a, b, c, d = (m.add_node([i, 0]) for i in range(4))
    m.transition(a, b)
    m.transition(b, c)
    m.transition(a, d)
    rule = ThesisGeneralisation(GeneralisationParams(prune_after=10, drop_fragments=False))
    for node, clock in ((a, 20), (b, 1), (c, 20), (d, 20)):
        rule.touch(m, node, clock)
    # clock 20: horizon 10; b (1) is stale; without b, c has no edge left: an orphan
    assert rule.prune(m, a, 20) == Remove([b, c])
    assert m.state(b, c) is not None  # decided on the map as it will be; the map is untouched


def test_untouched_nodes_are_not_stale():
    m = PrototypeMap(2)
    a, b = m.add_node([0, 0]), m.add_node([1, 0])
    m.transition(a, b)
    rule = ThesisGeneralisation(GeneralisationParams(prune_after=1))
    assert _prune(rule, m, a, 1000) == []  # never fired: counts as firing now


def test_its_state_survives_a_checkpoint_and_prunes_the_same():
    m = PrototypeMap(2)
    a, b, c = (m.add_node([i, 0]) for i in range(3))
    m.transition(a, b)
    m.transition(b, c)
    rule = ThesisGeneralisation(GeneralisationParams(prune_after=10))
    rule.touch(m, a, 3)
    rule.touch(m, c, 12)
    assert _prune(rule, m, b, 12) == []
    # nothing to remove: the map's shape is cached: 0 cuts, 3 nodes added, 3 nodes
    assert rule.state() == {"fired_nodes": [a, c], "fired_clocks": [3, 12], "pruned_at": [0, 3, 3]}
    back = ThesisGeneralisation(GeneralisationParams(prune_after=10))
    back.restore(Fields(json.loads(json.dumps(rule.state())), "rule"))
    assert back.state() == rule.state()
    assert back.prune(m, b, 14) == rule.prune(m, b, 14) == Remove([a])  # a: 3 < horizon 4


@pytest.mark.parametrize(
    ("state", "message"),
    [
        ({"fired_nodes": [1, 2], "fired_clocks": [5], "pruned_at": None},
         "rule.fired_clocks: expected a list of 2 integers"),
        ({"fired_nodes": [-1], "fired_clocks": [5], "pruned_at": None},
         "rule.fired_nodes: expected a list of integers >= 0"),
        ({"fired_nodes": [], "fired_clocks": [], "pruned_at": [1, 2]},
         "rule.pruned_at: expected a list of 3 integers >= 0"),
        ({"fired_nodes": [], "fired_clocks": []}, "checkpoint rule: missing 'pruned_at'"),
    ],
)
def test_a_damaged_state_is_refused_by_name(state: dict, message: str):
    with pytest.raises(CheckpointError, match=message):
        ThesisGeneralisation().restore(Fields(state, "rule"))
