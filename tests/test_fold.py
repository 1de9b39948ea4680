"""The fold generalisation: a motor map folds its nodes into one as it hands over."""

from __future__ import annotations

import pytest

from cogarch.core.errors import ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.motor import MotorSettings
from cogarch.levels.motor_maps import MotorMaps
from cogarch.levels.signal import Feedback, Percept, Signal
from cogarch.model.maps import PrototypeMap
from cogarch.rules.decisions import Merge, Remove, apply_release
from cogarch.rules.fold import FoldGeneralisation, FoldParams
from cogarch.rules.generalisation import ThesisGeneralisation
from cogarch.testing import check_rule


def _map() -> tuple[PrototypeMap, list[int]]:
    pmap = PrototypeMap(2, name="m")
    nodes = [pmap.add_node(v) for v in ([1.0, 1.0], [0.0, -1.0], [-1.0, 0.0])]
    pmap.transition(nodes[0], nodes[1])
    pmap.transition(nodes[1], nodes[2])
    return pmap, nodes


def _touched(rule: FoldGeneralisation, pmap: PrototypeMap, fired: list[int]) -> None:
    for clock, node in enumerate(fired, start=1):
        rule.touch(pmap, node, clock)


def test_mean_fold_moves_the_most_used_node_to_the_usage_weighted_mean():
    pmap, (a, b, c) = _map()
    rule = FoldGeneralisation(FoldParams(fold_after=0))
    _touched(rule, pmap, [a, a, b, a])  # a fired 3 cycles, b 1, c none
    out = rule.release(pmap, b, 4)
    # (3 * (1, 1) + 1 * (0, -1) + 0 * (-1, 0)) / 4
    assert out == Merge(a, (0.75, 0.5), (b, c))


def test_most_used_fold_keeps_its_vector_and_equals_go_to_the_oldest():
    pmap, (a, b, c) = _map()
    rule = FoldGeneralisation(FoldParams(fold_after=0, fold="most-used"))
    _touched(rule, pmap, [c, b, b, c])
    assert rule.release(pmap, c, 4) == Merge(b, (0.0, -1.0), (a, c))


def test_no_fold_before_fold_after_cycles_and_the_count_restarts_after_one():
    pmap, (a, b, _) = _map()
    rule = FoldGeneralisation(FoldParams(fold_after=5))
    _touched(rule, pmap, [a, b, a, a])
    assert rule.release(pmap, a, 4) is None  # 4 cycles < 5: the counts carry on
    rule.touch(pmap, b, 5)
    assert rule.release(pmap, b, 5) == Merge(a, (0.6, 0.2), tuple(n for n in pmap if n != a))
    assert rule.release(pmap, b, 5) is None  # counted afresh from the fold


def test_a_map_of_one_node_never_folds():
    pmap = PrototypeMap(2, name="one")
    node = pmap.add_node([0.3, 0.4])
    rule = FoldGeneralisation(FoldParams(fold_after=0))
    _touched(rule, pmap, [node] * 3)
    assert rule.release(pmap, node, 3) is None


def test_pruned_nodes_leave_the_counts():
    pmap, (a, b, c) = _map()
    rule = FoldGeneralisation(FoldParams(fold_after=0))
    _touched(rule, pmap, [c, c, c, a])
    pmap.graph.remove_edge(b, c)  # c is cut off from the active node: a fragment
    out = rule.prune(pmap, a, 4)
    assert out == Remove([c])
    pmap.remove_node(c)
    assert rule.release(pmap, a, 4) == Merge(a, (1.0, 1.0), (b,))  # c's 3 cycles are gone


def test_the_rule_passes_check_rule_with_its_state_handed_over():
    check_rule(FoldGeneralisation)
    check_rule(lambda: FoldGeneralisation(FoldParams(fold_after=0)), kind="generalisation")


def test_a_restored_rule_decides_as_the_original():
    pmap, (a, b, _) = _map()
    rule = FoldGeneralisation(FoldParams(fold_after=3))
    _touched(rule, pmap, [b, b])
    copy = FoldGeneralisation(FoldParams(fold_after=3))
    copy.restore(Fields(rule.state(), "rule"))
    for r in (rule, copy):
        r.touch(pmap, a, 3)
    assert copy.release(pmap, a, 3) == rule.release(pmap, a, 3) is not None


@pytest.mark.parametrize(
    ("decision", "message"),
    [
        (Merge(99, (0.0, 0.0), ()), "node 99 is not in map 'm'"),
        (Merge(0, (0.0, 0.0), (0, 1)), "would remove the node it merges into"),
        (Remove([1]), "must return Merge or None"),
    ],
)
def test_apply_release_refuses_a_bad_decision_naming_the_rule(decision, message):
    pmap, _ = _map()
    before = (list(pmap), pmap.vectors()[1].tolist())
    with pytest.raises(ValidationError, match=message) as err:
        apply_release(pmap, 0, decision, rule=FoldGeneralisation())
    assert "FoldGeneralisation.release()" in str(err.value)
    assert (list(pmap), pmap.vectors()[1].tolist()) == before  # nothing half-done


def test_apply_release_folds_and_names_the_node_to_fire():
    pmap, (a, b, c) = _map()
    assert apply_release(pmap, b, None, rule=FoldGeneralisation()) == b
    assert apply_release(pmap, b, Merge(a, (0.5, 0.25), (b, c)), rule=FoldGeneralisation()) == a
    assert list(pmap) == [a] and pmap.vector(a).tolist() == [0.5, 0.25]


def _run(generalisation: dict, owners: list[str]) -> MotorMaps:
    """Motor maps run by a fixed schedule of owners, with a steady decline in evaluation."""
    settings = MotorSettings.from_mapping(
        {"gradient": {"need": 0.0, "ssc": 1.0}, "generalisation": generalisation}
    )
    maps, rng = MotorMaps(settings), RandomStream(1)
    for i, owner in enumerate(owners):
        signal = Signal(Percept((0.0, 0.0), {}), Feedback("explore"))
        signal.owner, signal.delta, signal.evaluation = owner, -0.01 * (i % 3), 0.0
        maps.step(signal, rng)
    return maps


def test_maps_left_behind_hold_one_node_and_the_thesis_rule_keeps_them_all():
    owners = ["a"] * 40 + ["b"] * 40 + ["a"] * 40 + ["b"] * 5
    folded = _run({"kind": "fold", "fold_after": 0}, owners)
    kept = _run({}, owners)
    assert isinstance(kept.maps["a"].generalisation, ThesisGeneralisation)
    assert len(kept.maps["a"].map) > 1  # the decline grew successors
    assert len(folded.maps["a"].map) == 1  # folded as "b" took over
    assert folded.maps["a"].active in folded.maps["a"].map


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"kind": "fold", "fold": "median"}, r"generalisation.fold: must be one of"),
        ({"kind": "fold", "fold_after": -1}, r"generalisation.fold_after: must be >= 0"),
    ],
)
def test_bad_fold_settings_are_refused_naming_the_key(table, message):
    with pytest.raises(ValidationError, match=message):
        MotorSettings.from_mapping({"generalisation": table}, "levels.motor")
