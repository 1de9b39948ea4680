"""Decisions applied as the motor level applies them; old-form rules that change maps."""

from __future__ import annotations

import itertools
import json
import math
import warnings

import numpy as np
import pytest

from cogarch.checkpoint import files
from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.core.errors import ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.motor import MotorMap, MotorSettings
from cogarch.model.maps import PrototypeMap
from cogarch.rules import ThesisGeneralisation, ThesisSpecialisation
from cogarch.rules.decisions import Fire, Grow, Remove, apply_prune, apply_successor


def _chain(n: int) -> tuple[PrototypeMap, list[int]]:
    m = PrototypeMap(2, name="m")
    nodes = [m.add_node([i / 10, 0.0]) for i in range(n)]
    for u, v in itertools.pairwise(nodes):
        m.transition(u, v)
    return m, nodes


def test_decisions_hold_plain_numbers():
    assert Fire(np.int64(3), origin=np.array([0.5, 1.0])) == Fire(3, origin=(0.5, 1.0))
    assert Grow([0, 1], origin=np.zeros(2)) == Grow((0.0, 1.0), origin=(0.0, 0.0))
    assert Remove(np.array([2, 1])).nodes == (2, 1)


def test_fire_sets_the_origin_then_learns_the_transition():
    m, (a, b, c) = _chain(3)
    rule = ThesisSpecialisation()
    assert apply_successor(m, b, Fire(a, origin=[0.7, 0.7]), rule=rule) == (a, False)
    assert m.origin(a).tolist() == [0.7, 0.7]
    assert m.state(b, a) == 10.0  # a new edge starts at s0
    assert m.state(b, c) == pytest.approx(9.95)  # b's other out-edge: local pressure, 10 - 0.05
    assert m.state(a, b) == 10.0  # neither an out-edge of b nor an in-edge of a


def test_fire_without_an_origin_keeps_it():
    m, (a, b, _) = _chain(3)
    apply_successor(m, b, Fire(a), rule=ThesisSpecialisation())
    assert m.origin(a).tolist() == [0.0, 0.0]


def test_grow_adds_the_node_connected_from_the_active_one():
    m, (a, b) = _chain(2)
    node, created = apply_successor(m, b, Grow([0.2, 0.3], origin=[0.4, 0.5]), rule=None)
    assert (node, created) == (2, True)
    assert m.vector(node).tolist() == [0.2, 0.3] and m.origin(node).tolist() == [0.4, 0.5]
    assert m.state(b, node) == 10.0 and m.state(a, b) == pytest.approx(10.0)


@pytest.mark.parametrize(
    ("decision", "message"),
    [
        (Fire(1), r"\.successor\(\): Fire\(1\): node 1 is the active node"),
        (Fire(9), r"\.successor\(\): Fire\(9\): node 9 is not in map 'm'"),
        (None, r"\.successor\(\): must return Fire or Grow \(got None\)"),
        (Remove([0]), r"\.successor\(\): must return Fire or Grow \(got Remove\(nodes=\(0,\)\)\)"),
    ],
)
def test_a_bad_successor_decision_is_refused_by_name(decision, message: str):
    m, _ = _chain(2)
    with pytest.raises(ValidationError, match="cogarch.rules.specialisation.ThesisSpecialisation"
                       + message):
        apply_successor(m, 1, decision, rule=ThesisSpecialisation())
    assert len(m) == 2 and m.graph.number_of_edges() == 1


def test_grow_with_a_vector_of_the_wrong_size_names_the_map():
    m, _ = _chain(2)
    with pytest.raises(ValidationError, match=r"m.vector: must have shape \(2,\) \(got \(3,\)\)"):
        apply_successor(m, 1, Grow([0.0] * 3, origin=[0.0] * 2), rule=None)


def test_remove_keeps_the_active_node_and_goes_in_order():
    m, (a, b, c, d) = _chain(4)
    assert apply_prune(m, b, Remove([d, b, a, d]), rule=ThesisGeneralisation()) == [d, a]
    assert list(m) == [c, b]  # d's row went first, then a's was filled by the last row, c


def test_remove_of_a_node_not_in_the_map_changes_nothing():
    m, (a, b, c) = _chain(3)
    with pytest.raises(ValidationError, match=r"\.prune\(\): Remove\(\[0, 7\]\): node 7 is not in"):
        apply_prune(m, b, Remove([a, 7]), rule=ThesisGeneralisation())
    assert list(m) == [a, b, c]


def test_a_prune_that_is_no_decision_is_refused():
    m, _ = _chain(2)
    with pytest.raises(ValidationError, match=r"prune\(\): must return Remove \(got \{1\}\)"):
        apply_prune(m, 0, {1}, rule=ThesisGeneralisation())


# -- rules of the form before decisions, in a motor level ------------------------------


class OldThesisSpecialisation:
    """The thesis rule as written before decisions: it adds, connects and moves nodes itself."""

    def successor(self, pmap, active, probe):
        found = pmap.nearest(probe, key="origin")
        current = pmap.vector(active)
        if found == active:
            new = pmap.add_node([0.0] * pmap.dim, origin=current)
            pmap.transition(active, new)
            return new, True
        pmap.set_origin(found, current)
        return found, False


class OldOrphanPruning:
    """A generalisation as written before decisions: it removes orphans itself."""

    def touch(self, pmap, node, clock):
        pmap.graph.nodes[node]["fired"] = clock

    def prune(self, pmap, active, clock):
        gone = [n for n in pmap.orphans() if n != active]
        for n in gone:
            pmap.remove_node(n)
        return gone


def _drive(level: MotorMap, cycles: int) -> MotorMap:
    rng = RandomStream(4)
    for i in range(cycles):
        level.step(math.sin(i / 3.0) * 0.05, math.cos(i / 7.0), rng)
    return level


def _whole(level: MotorMap) -> tuple:
    m = level.map
    return (list(m), m.vectors()[1].tolist(), m.origins()[1].tolist(),
            sorted(m.graph.edges(data="s")), level.active, level.created, level.transitions)


def test_an_old_style_rule_runs_the_level_as_its_decision_form_does():
    new = _drive(MotorMap(MotorSettings()), 400)
    with pytest.warns(CogarchDeprecationWarning) as caught:
        old = _drive(MotorMap(MotorSettings(), specialisation=OldThesisSpecialisation()), 400)
    assert new.created > 3 and new.transitions > new.created  # both kinds of decision were made
    assert _whole(old) == _whole(new)
    assert len(caught) == 1  # one warning for the class, however many calls
    message = str(caught[0].message)
    assert message.startswith("test_decisions.OldThesisSpecialisation: successor() changed the map")
    assert "return cogarch.rules.decisions.Fire(node, origin=None) or Grow(" in message


def test_an_old_style_generalisation_still_prunes_with_one_warning():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        level = _drive(MotorMap(MotorSettings(), generalisation=OldOrphanPruning()), 400)
    assert [str(w.message).split(":")[0] for w in caught] == ["test_decisions.OldOrphanPruning"]
    assert "return cogarch.rules.decisions.Remove(ids) instead" in str(caught[0].message)
    assert set(level.map.orphans()) <= {level.active}
    assert level.map.graph.nodes[level.active]["fired"] == level.clock  # its touch still works


# -- rule state through a level's checkpoint -------------------------------------------


def _through_checkpoint(state: dict) -> Fields:
    """``state`` as a checkpoint writes it (JSON, arrays and maps apart) and reads it back."""
    maps: dict = {}
    arrays: dict = {}
    tree = json.loads(json.dumps(files.encode(state, "agent", maps, arrays)))
    back = {n: files.resolve(json.loads(json.dumps(m)), n, {}, arrays) for n, m in maps.items()}
    return Fields(files.resolve(tree, "agent", back, arrays), "agent")


@pytest.mark.parametrize("rule", ["thesis", "gwr"])
def test_a_level_restored_halfway_goes_on_as_the_straight_one(rule: str):
    settings = MotorSettings.from_mapping(
        {"specialisation": {"rule": rule}, "generalisation": {"prune_after": 25}}
    )
    straight, first = MotorMap(settings), MotorMap(settings)
    rng_a, rng_b = RandomStream(2), RandomStream(2)
    cycles = [(math.sin(i / 3.0) * (0.05 if i % 7 else -0.15), math.cos(i / 7.0))
              for i in range(600)]
    for delta, evaluation in cycles[:300]:
        straight.step(delta, evaluation, rng_a)
        first.step(delta, evaluation, rng_b)
    resumed = MotorMap(settings)
    resumed.restore(_through_checkpoint(first.state()))
    for delta, evaluation in cycles[300:]:
        straight.step(delta, evaluation, rng_a)
        resumed.step(delta, evaluation, rng_b)
    assert straight.map.added > len(straight.map) + 10  # grown and pruned
    assert _whole(resumed) == _whole(straight)
    assert resumed.state()["generalisation"] == straight.state()["generalisation"]
