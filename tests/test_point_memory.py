"""A context's learned points and its novelty search, against values worked out by hand."""

from __future__ import annotations

import math

import pytest
from stack_helpers import ContextsWorld, percept

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.hand_made_contexts import HandMadeContexts, HandMadeContextsParams
from cogarch.levels.point_memory import MemoryParams, PointMemory
from cogarch.levels.signal import Feedback, Signal

LEARNED = MemoryParams(points="learned", search="first", novelty=0.01, spacing=1.0)


def test_feedback_a_known_point_explains_is_not_learned_again():
    memory = PointMemory(LEARNED)
    assert memory.learn((6.0, 6.0), -1.0)
    assert not memory.learn((6.3, 6.3), -1.0)  # 0.42 from the known point: within 0.5
    assert not memory.learn((1.0, 1.0), 0.0)  # no feedback, nothing to memorise
    assert memory.learn((6.4, 6.4), -1.0)  # 0.57 away: a point of its own
    assert memory.points == [(6.0, 6.0), (6.4, 6.4)] and memory.values == [-1.0, -1.0]


def test_supplied_points_are_never_learned_and_never_searched():
    memory = PointMemory(MemoryParams(), [(0.0, 0.0)], [1.0])
    assert not memory.learn((5.0, 5.0), 1.0)
    memory.visit((3.0, 3.0))
    assert memory.novelty((3.0, 3.0)) == 0.0 and memory.points == [(0.0, 0.0)]


def test_each_cycle_in_a_cell_lowers_the_evaluation_by_a_gaussian_of_its_count():
    memory = PointMemory(LEARNED)
    for _ in range(3):
        memory.visit((0.2, 0.3))  # cell (0, 0), centre (0.5, 0.5)
    memory.visit((-0.5, 0.5))  # cell (-1, 0), centre (-0.5, 0.5)
    # at (1.5, 0.5): 3 cycles 1 away and 1 cycle 2 away, each -0.01 x count x exp(-d^2 / 2)
    expected = -0.01 * (3 * math.exp(-0.5) + math.exp(-2.0))
    assert memory.novelty((1.5, 0.5)) == pytest.approx(expected)
    # the gradient points away from the cells: +x, with 0.01 x sum(count x w x dx) / 1
    gx, gy = memory.novelty_gradient((1.5, 0.5))
    assert gx == pytest.approx(0.01 * (3 * math.exp(-0.5) * 1.0 + math.exp(-2.0) * 2.0))
    assert gy == pytest.approx(0.0)
    h = 1e-6
    numeric = (memory.novelty((1.5 + h, 0.5)) - memory.novelty((1.5 - h, 0.5))) / (2 * h)
    assert gx == pytest.approx(numeric, rel=1e-6)


def test_the_search_ends_at_the_first_positive_point_and_not_at_a_harmful_one():
    memory = PointMemory(LEARNED)
    memory.visit((0.0, 0.0))
    memory.learn((6.0, 6.0), -1.0)
    assert memory.searching and memory.novelty((0.5, 0.5)) == pytest.approx(-0.01)
    memory.learn((-6.0, 6.0), 1.0)
    memory.visit((0.0, 0.0))
    assert not memory.searching and memory.novelty((0.5, 0.5)) == 0.0 and not memory.cells
    flat = PointMemory(MemoryParams(points="learned", search="none"))
    flat.visit((0.0, 0.0))
    assert flat.novelty((0.5, 0.5)) == 0.0


def test_state_round_trips_and_a_damaged_one_is_refused():
    memory = PointMemory(LEARNED)
    memory.learn((6.0, 6.0), -1.0)
    for xy in [(0.2, 0.3), (0.2, 0.3), (-3.5, 2.0)]:
        memory.visit(xy)
    back = PointMemory(LEARNED)
    back.restore(Fields(memory.state(), "c"), 2)
    assert back.state() == memory.state()
    assert back.novelty((0.1, 0.1)) == memory.novelty((0.1, 0.1))
    old = PointMemory(LEARNED)  # a checkpoint from before the search: no cells
    old.restore(Fields({"points": [[6.0, 6.0]], "values": [-1.0]}, "c"), 2)
    assert old.points == [(6.0, 6.0)] and not old.cells
    for cells, why in [([[0, 0, 0]], "a count of at least 1"), ([[0, 0, 2], [0, 0, 1]], "once"),
                       ([[0, 2]], "integers"), ("x", "a list of cells")]:
        with pytest.raises(CheckpointError, match=why):
            PointMemory(LEARNED).restore(
                Fields({"points": [], "values": [], "cells": cells}, "c"), 2
            )


def test_the_context_level_hands_the_search_down_in_its_evaluation_and_gradient():
    world = ContextsWorld({"explore": ([(6.0, 6.0)], [1.0]), "retreat": ([(0.0, 0.0)], [1.0])})
    params = HandMadeContextsParams.from_mapping(
        {"points": "learned", "search": "first", "novelty": 0.01}
    )
    level = HandMadeContexts(params, world=world)
    rng = RandomStream(0)
    evaluations = []
    for _ in range(3):  # three cycles at the centre of cell (0, 0)
        signal = level.step(Signal(percept((0.5, 0.5)), Feedback("explore")), rng)
        evaluations.append(signal.evaluation)
    assert evaluations == pytest.approx([-0.01, -0.02, -0.03])
    assert signal.delta == pytest.approx(-0.01)
    off = level.step(Signal(percept((1.5, 0.5)), Feedback("explore")), rng)  # cell (1, 0)
    gx, _ = off.gradient()
    assert gx > 0.0  # away from the well-visited cell
    # the retreat context searches on its own: nothing visited there yet
    assert level.evaluate("retreat", (0.5, 0.5)) == 0.0


def test_a_phase_search_forgets_its_cells_at_each_feedback_of_the_context():
    memory = PointMemory(MemoryParams(points="learned", search="phase", novelty=0.01))
    memory.learn((-6.0, 6.0), 1.0)  # a positive point: the search goes on, in each phase
    memory.visit((0.0, 0.0))
    assert memory.searching and memory.novelty((0.5, 0.5)) == pytest.approx(-0.01)
    assert not memory.learn((-6.2, 6.0), 1.0)  # expected feedback: no new point ...
    assert not memory.cells  # ... but the phase ended, and its cells are forgotten


def test_a_context_level_restored_mid_search_goes_on_as_the_original():
    world = ContextsWorld({"explore": ([(6.0, 6.0)], [1.0]), "retreat": ([(0.0, 0.0)], [1.0])})
    params = HandMadeContextsParams.from_mapping({"points": "learned", "search": "phase"})
    level, rng = HandMadeContexts(params, world=world), RandomStream(0)
    path = [(0.3 * i, 0.1 * i * i % 3.0) for i in range(40)]
    for xy in path[:20]:
        level.step(Signal(percept(xy), Feedback("explore")), rng)
    twin = HandMadeContexts(params, world=world)
    twin.restore(Fields(level.state(), "agent.levels.context"))
    assert twin.state() == level.state() and level.contexts["explore"].cells
    for xy in path[20:]:
        a = level.step(Signal(percept(xy), Feedback("explore")), rng)
        b = twin.step(Signal(percept(xy), Feedback("explore")), rng)
        assert (a.evaluation, a.delta, a.gradient()) == (b.evaluation, b.delta, b.gradient())


class _Plane:
    def __init__(self, bounded: bool) -> None:
        self.bounded = bounded


def test_auto_searches_in_a_bounded_world_and_not_on_the_open_plane():
    auto = MemoryParams(points="learned")
    assert auto.search == "auto"
    assert auto.for_world(_Plane(True)).search == "phase"
    assert auto.for_world(_Plane(False)).search == "none"
    assert auto.for_world(object()).search == "none"  # a world that says nothing is open
    assert MemoryParams(points="learned", search="first").for_world(_Plane(False)).search == "first"
    unresolved = PointMemory(auto)  # a level that does not resolve auto gets no search
    unresolved.visit((0.0, 0.0))
    assert unresolved.novelty((0.5, 0.5)) == 0.0


def test_refine_moves_the_nearest_explaining_point_part_of_the_way():
    memory = PointMemory(MemoryParams(points="learned", refine=0.25, learn_tolerance=2.0))
    memory.learn((6.0, 6.0), 1.0)
    memory.learn((9.0, 6.0), 1.0)  # 3 away: a point of its own
    version = memory.version
    assert not memory.learn((7.0, 6.0), 1.0)  # explained by (6, 6), 1 away
    assert memory.points == [(6.25, 6.0), (9.0, 6.0)] and memory.version != version
    fixed = PointMemory(MemoryParams(points="learned", learn_tolerance=2.0))
    fixed.learn((6.0, 6.0), 1.0)
    fixed.learn((7.0, 6.0), 1.0)
    assert fixed.points == [(6.0, 6.0)]
