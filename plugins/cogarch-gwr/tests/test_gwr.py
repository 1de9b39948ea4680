"""The GWR rule: conformance, its insertion criterion, and selection from an agent file."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest
from cogarch_gwr import GWRParams, GWRSpecialisation

from cogarch.compose.config import default_text, load_config
from cogarch.core.fields import Fields
from cogarch.model.maps import PrototypeMap
from cogarch.plugins import Registry
from cogarch.rules.decisions import Fire, Grow, apply_successor
from cogarch.testing import check_rule

EXAMPLE = Path(__file__).parents[3] / "examples" / "gwr.toml"


@pytest.mark.parametrize(
    "params",
    [GWRParams(), GWRParams(query="activation", init="best", blend=0.5, adapt=0.3)],
)
def test_conforms_to_the_specialisation_protocol(params: GWRParams) -> None:
    check_rule(GWRSpecialisation(params), kind="specialisation", dims=(1, 2, 6))


def test_a_lone_node_grows_a_successor() -> None:
    pmap = PrototypeMap(3)
    a = pmap.add_node([0.5, 0.0, 0.0])
    rule = GWRSpecialisation()
    decision = rule.successor(pmap, a, [0.5, 0.1, 0.0])
    assert decision == Grow((0.0, 0.0, 0.0), origin=(0.5, 0.0, 0.0))
    node, created = apply_successor(pmap, a, decision, rule=rule)
    assert created and pmap.state(a, node) is not None
    assert pmap.origin(node).tolist() == [0.5, 0.0, 0.0]


def test_grows_only_when_poorly_matched_and_habituated() -> None:
    rule = GWRSpecialisation(GWRParams(rate=0.5, habituation=0.3, activity=0.8, adapt=0.0))
    pmap = PrototypeMap(2)
    a = pmap.add_node([0.0, 0.0])
    far = pmap.add_node([0.0, 0.0], origin=[1.0, 1.0])  # activity exp(-1.41) = 0.24
    # a fresh active node switches to the poor match instead of growing
    assert rule.successor(pmap, a, [0.0, 0.0]) == Fire(far)
    # a: 1 * (1 - 0.5); far, the winner: 1 * (1 - winner_rate 0.1)
    assert rule.state() == {"nodes": [a, far], "habituation": [0.5, 0.9]}
    # after a second decline its habituation (0.25) is below 0.3: now it grows
    assert isinstance(rule.successor(pmap, a, [0.0, 0.0]), Grow)
    assert len(pmap) == 2  # the rule only decides; the level adds the node


def test_a_good_match_fires_however_habituated() -> None:
    rule = GWRSpecialisation(GWRParams(rate=0.9, adapt=0.0))
    pmap = PrototypeMap(2)
    a = pmap.add_node([0.3, 0.3])
    near = pmap.add_node([0.0, 0.0], origin=[0.1, 0.0])
    for _ in range(5):
        assert rule.successor(pmap, a, [0.1, 0.0]) == Fire(near)


def test_the_chosen_node_origin_moves_by_adapt_times_habituation() -> None:
    rule = GWRSpecialisation(GWRParams(adapt=0.5, winner_rate=0.5))
    pmap = PrototypeMap(1)
    a = pmap.add_node([1.0])
    b = pmap.add_node([0.0], origin=[0.0])
    assert rule.successor(pmap, a, [0.0]) == Fire(b, origin=(0.5,))  # 0 + 0.5 * 1.0 * (1 - 0)
    assert rule.state()["habituation"][1] == 0.5
    assert pmap.origin(b).tolist() == [0.0]  # until the level applies the decision


def test_habituation_survives_a_checkpoint_and_forgets_removed_nodes() -> None:
    params = GWRParams(rate=0.5, winner_rate=0.5, adapt=0.0)
    rule = GWRSpecialisation(params)
    pmap = PrototypeMap(2)
    a = pmap.add_node([0.0, 0.0])
    b = pmap.add_node([0.0, 0.0], origin=[0.1, 0.0])
    c = pmap.add_node([0.0, 0.0], origin=[0.9, 0.9])
    rule.successor(pmap, a, [0.1, 0.0])  # a: 0.5, b wins: 0.5
    rule.successor(pmap, b, [0.9, 0.9])  # b: 0.25, c wins: 0.5
    back = GWRSpecialisation(params)
    back.restore(Fields(json.loads(json.dumps(rule.state())), "rule"))
    assert back.state() == rule.state() == {"nodes": [a, b, c], "habituation": [0.5, 0.25, 0.5]}
    pmap.remove_node(b)
    assert back.successor(pmap, c, [0.0, 0.0]) == rule.successor(pmap, c, [0.0, 0.0]) == Fire(a)
    assert rule.state() == {"nodes": [a, c], "habituation": [0.25, 0.25]}  # b is forgotten


def test_registered_and_selected_from_the_example_agent_file() -> None:
    spec = Registry().spec("specialisation", "gwr")
    assert (spec.distribution, spec.entry_point) == ("cogarch-gwr", "cogarch_gwr:GWRSpecialisation")
    motor = load_config(EXAMPLE).level("motor").params
    assert motor.specialisation_rule == "gwr"
    assert isinstance(motor.specialisation, GWRParams)
    assert isinstance(motor.make_specialisation(), GWRSpecialisation)


def test_example_differs_from_the_default_only_in_the_rule() -> None:
    example = tomllib.loads(EXAMPLE.read_text(encoding="utf-8"))
    default = tomllib.loads(default_text())
    assert example["levels"]["motor"].pop("specialisation")["kind"] == "gwr"
    default["levels"]["motor"].pop("specialisation")
    assert example == default
