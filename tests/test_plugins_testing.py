"""The conformance kit passes cogarch's own components and catches deliberately broken ones."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from world_helpers import Tour, Visit

from cogarch.bodies.dart import DartBody
from cogarch.bodies.kinematic import KinematicBody
from cogarch.compose.config import load_config
from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.rules import NearestActivation, ThesisGeneralisation, ThesisSpecialisation
from cogarch.rules.decisions import Fire, Grow, Remove
from cogarch.testing import check_body, check_rule, check_world
from cogarch.worlds.arena import Arena


@pytest.mark.parametrize("rule", [ThesisSpecialisation, ThesisGeneralisation, NearestActivation])
def test_builtin_rules_conform(rule: type) -> None:
    check_rule(rule, steps=100)


@pytest.mark.parametrize("body", [KinematicBody, DartBody])
def test_builtin_bodies_conform(body: type) -> None:
    check_body(body, cycles=100)


def test_thesis_world_conforms() -> None:
    check_world(load_config(None).world)


class _Stays:
    def successor(self, pmap, active, probe):
        return active, False


class _Tuple3:
    def successor(self, pmap, active, probe):
        return active, False, 0


class _Liar:
    def successor(self, pmap, active, probe):
        return pmap.add_node([0.0] * pmap.dim), False


class _Unlinked:
    def successor(self, pmap, active, probe):
        return pmap.add_node([0.0] * pmap.dim), True


class _Dice:
    def successor(self, pmap, active, probe):
        new = pmap.add_node([random.random()] * pmap.dim)
        pmap.transition(active, new)
        return new, True


class _NaN:
    def successor(self, pmap, active, probe):
        new = pmap.add_node([math.nan] * pmap.dim)
        pmap.transition(active, new)
        return new, True


class _PrunesActive:
    def touch(self, pmap, node, clock): ...

    def prune(self, pmap, active, clock):
        pmap.remove_node(active)
        return [active]


class _Misreports:
    def touch(self, pmap, node, clock): ...

    def prune(self, pmap, active, clock):
        return [n for n in pmap if n != active][:1]


class _FiresNothing:
    def fire(self, pmap, x):
        return -1


class _FiresActive:
    def successor(self, pmap, active, probe):
        return Fire(active)


class _FiresAGhost:
    def successor(self, pmap, active, probe):
        return Fire(pmap.added + 7)


class _GrowsTooShort:
    def successor(self, pmap, active, probe):
        return Grow([0.0] * (pmap.dim - 1), origin=[0.0] * pmap.dim)


class _GrowsNaN:
    def successor(self, pmap, active, probe):
        return Grow([0.0] * pmap.dim, origin=[math.nan] * pmap.dim)


class _DecidesAndMeddles:
    """Returns a decision but also moves the active node's origin itself."""

    def successor(self, pmap, active, probe):
        pmap.set_origin(active, probe)
        return Grow([0.0] * pmap.dim, origin=probe)


class _AnswersNone:
    def successor(self, pmap, active, probe):
        return None


class _RemovesActive:
    def touch(self, pmap, node, clock): ...

    def prune(self, pmap, active, clock):
        return Remove([active])


class _RemovesAGhost:
    def touch(self, pmap, node, clock): ...

    def prune(self, pmap, active, clock):
        return Remove([pmap.added + 3])


class _TouchesTheMap:
    def touch(self, pmap, node, clock):
        pmap.graph.nodes[node]["fired"] = clock

    def prune(self, pmap, active, clock):
        return Remove()


class _Forgetful:
    """Counts its calls but leaves the count out of its state: a resume would differ."""

    def __init__(self):
        self.calls = 0

    def successor(self, pmap, active, probe):
        self.calls += 1
        others = [n for n in pmap if n != active]
        if self.calls % 3 or not others:
            return Grow([0.0] * pmap.dim, origin=probe)
        return Fire(others[self.calls % len(others)])

    def state(self):
        return {}

    def restore(self, f): ...


class _NumpyState(_Forgetful):
    """Keeps its count as a numpy integer, which a checkpoint cannot hold."""

    def state(self):
        return {"calls": np.int64(self.calls)}


@pytest.mark.parametrize(
    ("rule", "message"),
    [
        (_Stays, "an existing successor must differ from the active node"),
        (_Tuple3, r"successor\(\) must return Fire or Grow \(got \(0, False, 0\)\)"),
        (_Liar, "created=False but node .* is new"),
        (_Unlinked, "a new node must be connected from the active node"),
        (_Dice, "two runs with seed 0 differ"),
        (_NaN, "raised NonFiniteError"),
        (_PrunesActive, "the active node was removed"),
        (_Misreports, r"prune\(\) returned \[\d+\] but removed \[\]"),
        (_FiresNothing, "which is not in the map"),
        (object, "implements none of the rule protocols"),
        (_FiresActive, r"Fire\(0\): an existing successor must differ from the active node"),
        (_FiresAGhost, r"Fire\(8\): node 8 is not in the map"),
        (_GrowsTooShort, "Grow's vector must have 2 values"),
        (_GrowsNaN, "Grow's origin must be finite"),
        (_DecidesAndMeddles, r"successor\(\) changed the map; return its decision"),
        (_AnswersNone, r"successor\(\) must return Fire or Grow \(got None\)"),
        (_RemovesActive, r"prune\(\) would remove the active node"),
        (_RemovesAGhost, r"Remove names nodes \[\d+\], which are not in the map"),
        (_TouchesTheMap, r"touch\(\) or prune\(\) changed the map"),
        (_Forgetful, r"a run handed over halfway to a copy restored from state\(\) differs"),
        (_NumpyState, r"state\(\) must give JSON data"),
    ],
)
@pytest.mark.filterwarnings("ignore::cogarch.core.deprecation.CogarchDeprecationWarning")
def test_broken_rules_are_caught(rule: type, message: str) -> None:
    with pytest.raises(AssertionError, match=message):
        check_rule(rule, steps=30)


class _OldGrower:
    """A rule written before decisions: it adds and connects its node itself."""

    def successor(self, pmap, active, probe):
        new = pmap.add_node([0.0] * pmap.dim, origin=pmap.vector(active))
        pmap.transition(active, new)
        return new, True


class _OldPruner:
    """A generalisation written before decisions: it removes orphans itself."""

    def touch(self, pmap, node, clock): ...

    def prune(self, pmap, active, clock):
        gone = [n for n in pmap.orphans() if n != active]
        for n in gone:
            pmap.remove_node(n)
        return gone


@pytest.mark.parametrize(
    ("rule", "method"), [(_OldGrower, "successor"), (_OldPruner, "prune")]
)
def test_old_style_rules_pass_with_one_warning_saying_what_to_change(rule: type, method: str):
    with pytest.warns(CogarchDeprecationWarning) as caught:
        check_rule(rule, steps=30)
        check_rule(rule, steps=30)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert message.startswith(f"test_plugins_testing.{rule.__name__}: {method}() ")
    assert "cogarch.rules.decisions." in message and "leave" in message


class _NaNBody(KinematicBody):
    def sense(self):
        return (math.nan, 0.0)


class _Teleports(KinematicBody):
    def apply(self, motor):
        self._x += 1.0


class _Noisy(KinematicBody):
    def apply(self, motor):
        super().apply([motor[0] + random.random() * 0.1, motor[1]])


class _Elsewhere(KinematicBody):
    def reset(self, seed, pose):
        super().reset(seed, pose)
        self._x += 5.0


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (_NaNBody, r"sense\(\) must be finite"),
        (_Teleports, "more than max_step"),
        (_Noisy, "two runs with seed 0 and the same commands differ"),
        (_Elsewhere, "after reset"),
    ],
)
def test_broken_bodies_are_caught(body: type, message: str) -> None:
    with pytest.raises(AssertionError, match=message):
        check_body(body, cycles=30)


class _NoRetreat(Arena):
    def contexts(self):
        return {"explore": super().contexts()["explore"]}


class _NaNCycles(Arena):
    def optimal_cycles(self, start, max_step):
        return math.nan


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        (_NoRetreat, "must include every task, explore, retreat"),
        (_NaNCycles, "must be finite and >= 0"),
    ],
)
def test_broken_worlds_are_caught(kind: type, message: str) -> None:
    world = kind.from_mapping(load_config(None).raw["world"])
    with pytest.raises(AssertionError, match=message):
        check_world(world)


def test_check_world_wants_a_built_world_not_its_class() -> None:
    with pytest.raises(AssertionError, match=r"^Arena \(world\): check_world takes a built world, "
                       r"not its class; pass Arena.from_mapping\(table\) with a \[world\] table$"):
        check_world(Arena)


_TOUR = {"targets": [{"at": [3.0, 0.0]}, {"at": [0.0, 3.0], "value": -1.0}]}


def test_a_world_with_its_own_tasks_conforms() -> None:
    check_world(Tour.from_mapping(_TOUR))


class _ExploreOnly(Tour):
    def contexts(self):
        return {"explore": super().contexts()["target0"]}


class _Forgets(Visit):
    def restore(self, fields):
        self.task = self.names[0]


class _Forgetful(Tour):
    def tasks(self):
        return _Forgets(self)


class _Wanders(Visit):
    def check(self, pose):
        end = super().check(pose)
        self.task = "lost" if end is not None else self.task
        return end


class _Wandering(Tour):
    def tasks(self):
        return _Wanders(self)


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        (_ExploreOnly,
         r"contexts\(\) must include every task, target0, target1 \(got \['explore'\]\)"),
        (_Forgetful, r"during 'target0': restore\(state\(\)\) put on 'target0', not 'target1'"),
        (_Wandering, r"during 'target0': put on 'lost', not one of its names"),
    ],
)
def test_worlds_whose_tasks_misbehave_are_caught(kind: type, message: str) -> None:
    with pytest.raises(AssertionError, match=message):
        check_world(kind.from_mapping(_TOUR))
