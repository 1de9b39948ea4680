"""The conformance kit passes cogarch's own components and catches deliberately broken ones."""

from __future__ import annotations

import math
import random

import pytest

from cogarch.bodies.dart import DartBody
from cogarch.bodies.kinematic import KinematicBody
from cogarch.config import load_config
from cogarch.rules import NearestActivation, ThesisGeneralisation, ThesisSpecialisation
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


@pytest.mark.parametrize(
    ("rule", "message"),
    [
        (_Stays, "an existing successor must differ from the active node"),
        (_Tuple3, r"successor\(\) must return \(node, created\)"),
        (_Liar, "created=False but node .* is new"),
        (_Unlinked, "a new node must be connected from the active node"),
        (_Dice, "two runs with seed 0 differ"),
        (_NaN, "raised NonFiniteError"),
        (_PrunesActive, "the active node was removed"),
        (_Misreports, r"prune\(\) returned \[\d+\] but removed \[\]"),
        (_FiresNothing, "which is not in the map"),
        (object, "implements none of the rule protocols"),
    ],
)
def test_broken_rules_are_caught(rule: type, message: str) -> None:
    with pytest.raises(AssertionError, match=message):
        check_rule(rule, steps=30)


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
        (_NoRetreat, "must include explore and retreat"),
        (_NaNCycles, "must be finite and >= 0"),
    ],
)
def test_broken_worlds_are_caught(kind: type, message: str) -> None:
    world = kind.from_mapping(load_config(None).raw["world"])
    with pytest.raises(AssertionError, match=message):
        check_world(world)
