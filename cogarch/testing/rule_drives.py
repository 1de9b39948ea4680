"""The runs of ``check_rule``: each rule role driven on seeded maps, its decisions checked."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from cogarch.model.maps import PrototypeMap
from cogarch.rules.decisions import (
    Fire,
    Grow,
    Merge,
    Remove,
    apply_prune,
    apply_release,
    apply_successor,
)
from cogarch.testing.common import finite

__all__ = ["Rules", "drive_activation", "drive_generalisation", "drive_specialisation"]

Rules = Callable[[], Any]
"""What a drive calls for the rule to use at each step: a fresh one, or the one handed over."""


def _snapshot(pmap: PrototypeMap) -> tuple[Any, ...]:
    ids, vectors = pmap.vectors()
    _, origins = pmap.origins()
    edges = sorted((u, v, round(s, 12)) for u, v, s in pmap.graph.edges(data="s"))
    return tuple(ids), vectors.round(12).tolist(), origins.round(12).tolist(), edges


def _whole(pmap: PrototypeMap) -> tuple[Any, ...]:
    """Everything a rule could change in ``pmap``: to check that it changed nothing."""
    ids, vectors = pmap.vectors()
    _, origins = pmap.origins()
    return (ids, vectors.tolist(), origins.tolist(), list(pmap.graph.edges(data=True)),
            repr(list(pmap.graph.nodes(data=True))), repr(pmap.graph.graph), pmap.added)


def drive_specialisation(rules: Rules, dim: int, steps: int, seed: int, name: str) -> list[Any]:
    """Drive a specialisation rule on a growing map; the trace of its decisions and the map."""
    rng = np.random.default_rng(seed)
    pmap = PrototypeMap(dim, name=f"check.{dim}d")
    active = pmap.add_node([0.0] * dim)
    trace: list[Any] = []
    where = f"{name} (specialisation, dim {dim})"
    for step in range(steps):
        before, whole = set(pmap), _whole(pmap)
        probe = tuple(rng.uniform(-1.0, 1.0, dim).tolist())
        rule = rules()
        out = rule.successor(pmap, active, probe)
        at = f"{where}, call {step}"
        if isinstance(out, Fire | Grow):
            _check_successor(out, pmap, active, dim, at)
            assert _whole(pmap) == whole, (
                f"{at}: successor() changed the map; return its decision and leave the map "
                "to the level"
            )
        else:
            _check_old_successor(out, pmap, active, before, at)
        node, created = apply_successor(pmap, active, out, rule=rule)
        for n in pmap:
            finite(pmap.vector(n), f"{at}: vector of node {n}")
            finite(pmap.origin(n), f"{at}: origin of node {n}")
        moved = (pmap.vector(node) + rng.uniform(-0.2, 0.2, dim)).clip(-1.0, 1.0)
        pmap.set_vector(node, moved)  # what optimisation does between switches
        active = int(node)
        trace.append((active, created))
    return [trace, _snapshot(pmap)]


def _check_successor(out: Fire | Grow, pmap: PrototypeMap, active: int, dim: int, at: str) -> None:
    """A decision names a node of the map other than ``active``, or gives finite vectors."""
    if isinstance(out, Fire):
        assert out.node in pmap, f"{at}: Fire({out.node}): node {out.node} is not in the map"
        assert out.node != active, (
            f"{at}: Fire({out.node}): an existing successor must differ from the active node"
        )
    vectors = {"origin": out.origin} if isinstance(out, Fire) else {
        "vector": out.vector, "origin": out.origin}
    for what, vector in vectors.items():
        if vector is not None:
            assert len(vector) == dim, (
                f"{at}: {type(out).__name__}'s {what} must have {dim} values (got {len(vector)})"
            )
            finite(vector, f"{at}: {type(out).__name__}'s {what}")


def _check_old_successor(
    out: Any, pmap: PrototypeMap, active: int, before: set[int], at: str
) -> None:
    """An old-style ``(node, created)``: a new node connected from ``active``, or an old one."""
    assert isinstance(out, tuple) and len(out) == 2, (
        f"{at}: successor() must return Fire or Grow (got {out!r})"
    )
    node, created = out
    assert isinstance(created, bool), f"{at}: 'created' must be a bool (got {created!r})"
    assert isinstance(node, (int, np.integer)) and not isinstance(node, bool), (
        f"{at}: 'node' must be an int node id (got {node!r})"
    )
    node = int(node)
    assert node in pmap, f"{at}: returned node {node} is not in the map"
    assert active in pmap, f"{at}: the active node {active} was removed"
    if created:
        assert node not in before, f"{at}: created=True but node {node} already existed"
        assert pmap.state(active, node) is not None, (
            f"{at}: a new node must be connected from the active node {active}"
        )
    else:
        assert node in before, f"{at}: created=False but node {node} is new"
        assert node != active, (
            f"{at}: an existing successor must differ from the active node {active}"
        )


def _seeded_map(dim: int, size: int, seed: int) -> tuple[np.random.Generator, PrototypeMap]:
    """A generator seeded with ``seed`` and a random map of ``size`` nodes drawn from it."""
    rng = np.random.default_rng(seed)
    pmap = PrototypeMap(dim, name=f"check.{dim}d")
    nodes = [pmap.add_node(rng.uniform(-1.0, 1.0, dim).tolist()) for _ in range(size)]
    for _ in range(size * 2):
        u, v = rng.choice(nodes, 2, replace=False).tolist()
        pmap.transition(u, v)
    return rng, pmap


def drive_generalisation(rules: Rules, dim: int, steps: int, seed: int, name: str) -> list[Any]:
    """Drive a generalisation rule on a random map; the trace of what it pruned and released."""
    rng, pmap = _seeded_map(dim, 12, seed)
    where = f"{name} (generalisation, dim {dim})"
    trace: list[Any] = []
    for clock in range(1, steps + 1):
        at = f"{where}, clock {clock}"
        if len(pmap) < 4 or rng.uniform() < 0.2:
            new = pmap.add_node(rng.uniform(-1.0, 1.0, dim).tolist())
            pmap.transition(next(iter(pmap)), new)
        nodes = list(pmap)
        active = nodes[int(rng.integers(len(nodes)))]
        if len(nodes) > 1 and rng.uniform() < 0.5:
            other = nodes[int(rng.integers(len(nodes)))]
            if other != active:
                pmap.transition(other, active)
        before, whole = set(pmap), _whole(pmap)
        rule = rules()
        rule.touch(pmap, active, clock)
        out = rule.prune(pmap, active, clock)
        if isinstance(out, Remove):
            assert _whole(pmap) == whole, (
                f"{at}: touch() or prune() changed the map; return Remove(ids) and leave "
                "removing them to the level"
            )
            assert active not in out.nodes, f"{at}: prune() would remove the active node {active}"
            unknown = sorted(set(out.nodes) - before)
            assert not unknown, f"{at}: Remove names nodes {unknown}, which are not in the map"
        else:
            _check_old_prune(out, pmap, active, before, at)
        removed = apply_prune(pmap, active, out, rule=rule)
        trace.append(sorted(int(n) for n in removed))
        if callable(getattr(rule, "release", None)) and rng.uniform() < 0.25:
            trace.append(_release(rule, pmap, active, clock, at))
    return [trace, _snapshot(pmap)]


def _release(rule: Any, pmap: PrototypeMap, active: int, clock: int, at: str) -> list[Any]:
    """Hand the map over: ``release`` must decide ``Merge`` or None and leave the map as it is."""
    before, whole = set(pmap), _whole(pmap)
    out = rule.release(pmap, active, clock)
    assert _whole(pmap) == whole, (
        f"{at}: release() changed the map; return Merge(into, vector, nodes) and leave "
        "folding to the level"
    )
    assert out is None or isinstance(out, Merge), (
        f"{at}: release() must return Merge or None (got {out!r})"
    )
    if out is not None:
        unknown = sorted({out.into, *out.nodes} - before)
        assert not unknown, f"{at}: Merge names nodes {unknown}, which are not in the map"
        assert out.into not in out.nodes, f"{at}: Merge would remove node {out.into}, its target"
        finite(out.vector, f"{at}: Merge's vector")
    into = apply_release(pmap, active, out, rule=rule)
    return ["release", into, sorted(pmap)]


def _check_old_prune(
    out: Any, pmap: PrototypeMap, active: int, before: set[int], at: str
) -> None:
    """An old-style prune: it removed nodes itself, never ``active``, and lists exactly those."""
    assert isinstance(out, list), f"{at}: prune() must return Remove(ids) (got {out!r})"
    assert all(isinstance(n, (int, np.integer)) for n in out), (
        f"{at}: prune() must return node ids (got {out!r})"
    )
    assert active not in out and active in pmap, f"{at}: the active node was removed"
    assert set(out) <= before, f"{at}: prune() reports nodes that were not in the map"
    gone = before - set(pmap)
    assert gone == set(out), f"{at}: prune() returned {sorted(out)} but removed {sorted(gone)}"


def drive_activation(rules: Rules, dim: int, steps: int, seed: int, name: str) -> list[Any]:
    """Drive an activation rule on a random map; the trace of the nodes it fired."""
    rng, pmap = _seeded_map(dim, 10, seed)
    where = f"{name} (activation, dim {dim})"
    trace = []
    for step in range(steps):
        x = tuple(rng.uniform(-1.0, 1.0, dim).tolist())
        node = rules().fire(pmap, x)
        at = f"{where}, call {step}"
        assert isinstance(node, (int, np.integer)) and not isinstance(node, bool), (
            f"{at}: fire() must return an int node id (got {node!r})"
        )
        assert node in pmap, f"{at}: fire() returned {node}, which is not in the map"
        trace.append(int(node))
    return [trace, _snapshot(pmap)]
