"""Invariants of prototype maps after random sequences of operations (hypothesis).

A small reference model of the edge states (a plain dict updated by rules I, II and
local pressure, written independently of ``PrototypeMap.transition``) is kept in step
with the map and compared after every operation.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cogarch.model.maps import EdgeParams, PrototypeMap, reliability
from cogarch.rules.decisions import Remove, apply_prune
from cogarch.rules.generalisation import GeneralisationParams, ThesisGeneralisation

coords = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vectors = st.tuples(coords, coords)
index = st.integers(0, 10_000)

ops = st.lists(
    st.one_of(
        st.tuples(st.just("add"), vectors, st.booleans(), index),  # connected from a node or not
        st.tuples(st.just("trans"), index, index),
        st.tuples(st.just("touch"), index),
        st.tuples(st.just("prune"), index),
        st.tuples(st.just("remove"), index),
    ),
    max_size=80,
)


def _reference_transition(ref: dict[tuple[int, int], float], u: int, v: int, p: EdgeParams) -> None:
    """Rules I, II, III and local pressure, straight from the spec."""
    if (u, v) in ref:
        ref[(u, v)] += p.conf
    else:
        ref[(u, v)] = p.s0
    for a, b in list(ref):
        if (a, b) != (u, v) and (a == u or b == v):
            ref[(a, b)] -= p.weak
            if reliability(ref[(a, b)], p) < p.thresh:
                del ref[(a, b)]


def _check_invariants(m: PrototypeMap, ref: dict[tuple[int, int], float], p: EdgeParams) -> None:
    ids, vecs = m.vectors()
    assert sorted(ids) == sorted(m.graph.nodes)  # every graph node has a vector and vice versa
    assert np.isfinite(vecs).all()
    assert np.isfinite(m.origins()[1]).all()
    for u, v, rel in m.edges():
        assert u != v  # no self-loops
        assert 0.0 <= rel <= 1.0
        assert rel >= p.thresh - 1e-12  # nothing below the removal threshold survives
    states = {(u, v): s for u, v, s in m.graph.edges(data="s")}
    assert states.keys() == ref.keys()
    for edge, s in states.items():
        assert math.isclose(s, ref[edge], abs_tol=1e-9)


@settings(max_examples=300, deadline=None)
@given(
    steps=ops,
    weak=st.sampled_from([0.05, 0.5, 2.0]),
    slope=st.sampled_from([0.375, 0.5]),
    drop=st.booleans(),
    prune_after=st.sampled_from([0, 3]),
)
def test_map_invariants_under_random_operations(steps, weak, slope, drop, prune_after):
    p = EdgeParams(weak=weak, slope=slope)
    m = PrototypeMap(2, p)
    rule = ThesisGeneralisation(GeneralisationParams(drop_fragments=drop, prune_after=prune_after))
    ref: dict[tuple[int, int], float] = {}
    m.add_node([0.0, 0.0])
    for clock, op in enumerate(steps, start=1):
        nodes = sorted(m)
        kind = op[0]
        if kind == "add":
            _, vec, connect, i = op
            new = m.add_node(vec)
            if connect and nodes:
                src = nodes[i % len(nodes)]
                m.transition(src, new)
                _reference_transition(ref, src, new, p)
        elif kind == "trans" and len(nodes) > 1:
            u, v = nodes[op[1] % len(nodes)], nodes[op[2] % len(nodes)]
            if u != v:
                m.transition(u, v)
                _reference_transition(ref, u, v, p)
        elif kind == "touch" and nodes:
            rule.touch(m, nodes[op[1] % len(nodes)], clock)
        elif kind == "remove" and len(nodes) > 1:
            gone = nodes[op[1] % len(nodes)]
            m.remove_node(gone)
            ref = {e: s for e, s in ref.items() if gone not in e}
        elif kind == "prune" and nodes:
            active = nodes[op[1] % len(nodes)]
            before = set(m)
            removed = apply_prune(m, active, rule.prune(m, active, clock), rule=rule)
            ref = {e: s for e, s in ref.items() if e[0] in m and e[1] in m}
            assert active in m  # the active node is never removed
            assert set(removed) == before - set(m)
            assert set(m.orphans()) <= {active}  # no orphan is left but the active one
            if drop and len(m) > 1:
                parts = m.components()
                assert len(parts) == 1 and active in parts[0]  # detached fragments are dropped
        _check_invariants(m, ref, p)


@settings(max_examples=60, deadline=None)
@given(
    pairs=st.lists(st.tuples(index, index), min_size=1, max_size=200),
    weak=st.sampled_from([0.05, 1.0]),
)
def test_prune_is_idempotent_and_history_free(pairs, weak):
    """A second prune removes nothing; a fresh rule object prunes a copy the same way."""
    p = EdgeParams(weak=weak)
    m = PrototypeMap(2, p)
    nodes = [m.add_node([i / 10, 0.0]) for i in range(6)]
    for i, j in pairs:
        u, v = nodes[i % 6], nodes[j % 6]
        if u != v:
            m.transition(u, v)
    active = nodes[pairs[0][0] % 6]
    rule = ThesisGeneralisation()
    first = apply_prune(m, active, rule.prune(m, active, 0), rule=rule)
    assert rule.prune(m, active, 1) == Remove()
    assert ThesisGeneralisation().prune(m, active, 2) == Remove()
    assert set(first).isdisjoint(set(m))


@settings(max_examples=100, deadline=None)
@given(x=vectors, pts=st.lists(vectors, min_size=1, max_size=12))
def test_nearest_is_the_euclidean_argmin(x, pts):
    m = PrototypeMap(2)
    ids = [m.add_node(v, origin=(-v[0], -v[1])) for v in pts]
    d_vec = [math.dist(x, v) for v in pts]
    d_org = [math.dist(x, (-v[0], -v[1])) for v in pts]
    assert math.isclose(d_vec[ids.index(m.nearest(x))], min(d_vec), abs_tol=1e-12)
    assert math.isclose(d_org[ids.index(m.nearest(x, key="origin"))], min(d_org), abs_tol=1e-12)
