"""Learned contexts: the sensor map's fragments as contexts, their identity over time, the
readings of the sensor level that let its map fragment, checkpoints and bad values."""

import json
from pathlib import Path

import pytest
from stack_helpers import ContextsWorld, percept

from cogarch.core.errors import CogarchError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.learned_contexts import LearnedContexts, LearnedContextsParams
from cogarch.levels.learned_sensor import (
    LearnedSensor,
    LearnedSensorParams,
    LearnedSensorReadings,
)
from cogarch.levels.signal import HIDDEN, Feedback, Fragments, Signal
from cogarch.testing import check_level
from cogarch.testing.levels import _plain

WORLD = ContextsWorld({"explore": ([(5.0, 5.0)], [1.0]), "retreat": ([(0.0, 0.0)], [1.0])})
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "learned.toml"
AROUND = ['levels.sensor={kind = "learned-sensor", maps = "one", feedback_edge = "cut", '
          'recall_weight = 1.0}', "world.task_visible=false"]


def step(level: LearnedContexts, xy=(0.0, 0.0), feedback: Feedback | None = None) -> Signal:
    return level.step(Signal(percept(xy), feedback or Feedback(HIDDEN)), RandomStream(0))


def ascend(level: LearnedContexts, firing: int, parts: list[set[int]], version: int) -> None:
    """The way up, with the sensor map's fragments given by hand (``version``: its signature)."""
    signal = Signal(percept((0.0, 0.0)), Feedback(HIDDEN))
    signal.fragments = Fragments("all.sensor", firing, (version, 0, 0, 0), lambda: parts)
    level.ascend(signal)


def test_fragments_become_contexts_the_larger_part_keeps_its_own_a_merge_keeps_the_larger():
    lv = LearnedContexts(world=WORLD)
    assert step(lv).context == "c0"  # the first context, before the map has a prototype
    ascend(lv, 0, [{0}], 1)
    step(lv, (5.0, 5.0), Feedback(HIDDEN, 1.0, HIDDEN))  # c0 learns (5, 5) -> +1
    assert lv.memories[0].points == [(5.0, 5.0)]
    ascend(lv, 2, [{0, 1, 2, 3, 4}], 2)
    assert step(lv).context == "c0"
    ascend(lv, 3, [{0, 1, 2}, {3, 4}], 3)  # a split: {0, 1, 2} keeps c0; {3, 4} is new
    assert step(lv).context == "c1"
    assert lv.memories[1].points == [(5.0, 5.0)]  # a copy of the points of c0
    assert lv.label == {0: 0, 1: 0, 2: 0, 3: 1, 4: 1}
    assert lv.map.reliability(0, 1) == 0.5  # the transition c0 -> c1, a new edge
    ascend(lv, 4, [{0, 1, 2, 3, 4}], 4)  # a merge: c0 holds 3 of 5, c1 goes
    assert step(lv).context == "c0"
    assert list(lv.map) == [0]
    ascend(lv, 5, [{0, 1, 2, 3, 4}, {5}], 5)  # a prototype on its own: a context knowing none
    assert step(lv).context == "c2"
    assert lv.memories[2].points == []


def test_a_split_that_does_not_fire_waits_for_its_context_and_a_context_left_bare_goes():
    lv = LearnedContexts(world=WORLD)
    step(lv)
    ascend(lv, 0, [{0, 1, 2, 3}], 1)
    step(lv)
    ascend(lv, 0, [{0, 1, 2}, {3}], 2)  # {3} split off but does not fire: no context yet
    assert list(lv.map) == [0] and lv.heir == {3: 0}
    ascend(lv, 3, [{0, 1, 2}, {3}], 2)
    step(lv)
    ascend(lv, 0, [{0, 1, 2}], 3)  # prototype 3 pruned: its context c1 holds nothing and goes
    assert list(lv.map) == [0] and set(lv.memories) == {0}


def test_a_split_off_part_whose_parent_went_starts_afresh_and_the_state_restores():
    lv = LearnedContexts(world=WORLD)
    step(lv)
    ascend(lv, 0, [{0, 1, 2}], 1)
    step(lv, (5.0, 5.0), Feedback(HIDDEN, 1.0, HIDDEN))  # c0 knows (5, 5)
    ascend(lv, 0, [{0, 1}, {2, 3}], 2)  # {2, 3} splits off c0 and does not fire yet
    assert lv.heir == {2: 0, 3: 0}
    ascend(lv, 4, [{2, 3}, {4}], 3)  # 0 and 1 pruned: c0 holds nothing and goes
    assert lv.heir == {} and 0 not in lv.memories
    fresh = LearnedContexts(world=WORLD)
    fresh.restore(Fields(lv.state(), "context"))  # no heir names a context that went
    assert fresh.label == lv.label
    ascend(lv, 2, [{2, 3}, {4}], 3)
    assert step(lv).context == "c2" and lv.memories[2].points == []  # nothing to copy


def test_the_delta_is_taken_within_a_context_and_zero_when_it_changes():
    lv = LearnedContexts(world=WORLD)
    step(lv)
    ascend(lv, 0, [{0}], 1)
    step(lv, (5.0, 5.0), Feedback(HIDDEN, 1.0, HIDDEN))
    first = step(lv, (4.0, 4.0))
    second = step(lv, (4.5, 4.5))
    assert second.delta == pytest.approx(second.evaluation - first.evaluation)
    assert second.delta > 0.0
    ascend(lv, 1, [{0}, {1}], 2)
    assert step(lv, (4.6, 4.6)).delta == 0.0


def test_without_fragments_from_below_the_level_says_what_it_needs():
    lv = LearnedContexts(world=WORLD)
    step(lv)
    with pytest.raises(ValidationError, match=r'levels\.context: the level below reports no '
                                              r'fragments .* maps = "one"'):
        lv.ascend(Signal(percept((0.0, 0.0)), Feedback(HIDDEN)))


def sensor(**readings) -> LearnedSensor:
    return LearnedSensor(LearnedSensorParams(LearnedSensorReadings(**readings)), world=WORLD)


def sense(lv: LearnedSensor, xy, feedback: Feedback | None = None) -> Signal:
    signal = Signal(percept(xy), feedback or Feedback(HIDDEN))
    signal.context, signal.evaluation, signal.delta = "c0", 0.0, 0.0
    return lv.step(signal, RandomStream(0))


def test_the_sensor_senses_the_decaying_trace_and_the_place_of_the_last_feedback():
    lv = sensor(maps="one", trace_weight=2.0, trace_decay=0.5, recall_weight=3.0)
    start = Signal(percept((1.0, 2.0)), Feedback(HIDDEN))
    lv._remember(start)
    assert lv.sensed(start) == [1.0, 2.0, 1.0, 0.0, 0.0, 3.0, 6.0]  # recalled: the start
    fb = Signal(percept((4.0, 0.0)), Feedback(HIDDEN, -1.0, HIDDEN))
    lv._remember(fb)
    assert lv.sensed(fb) == [4.0, 0.0, 1.0, 0.0, -2.0, 12.0, 0.0]
    later = Signal(percept((5.0, 0.0)), Feedback(HIDDEN))
    lv._remember(later)
    assert lv.sensed(later) == [5.0, 0.0, 1.0, 0.0, -1.0, 12.0, 0.0]


def test_a_cut_feedback_edge_leaves_the_map_in_two_fragments_one_map_reports_them():
    lv = sensor(maps="one", feedback_edge="cut", recall_weight=1.0, reach=0.5)
    for x in range(4):
        sense(lv, (float(x), 0.0))
    # every step is beyond reach: prototypes 0-3 in a chain; then, recalled (4, 0), 4 on its
    # own (no edge across the feedback) and 5-8 chained from it
    s = sense(lv, (4.0, 0.0), Feedback(HIDDEN, 1.0, HIDDEN))
    for x in range(3, -1, -1):
        s = sense(lv, (float(x), 0.0))
    assert s.owner.startswith("all.s")
    report = s.fragments
    assert sorted(map(len, report.parts())) == [4, 5]
    assert report.firing == int(s.owner.removeprefix("all.s"))
    learned = sensor(maps="one", feedback_edge="learn", recall_weight=1.0, reach=0.5)
    for x in range(4):
        sense(learned, (float(x), 0.0))
    s = sense(learned, (4.0, 0.0), Feedback(HIDDEN, 1.0, HIDDEN))
    for x in range(3, -1, -1):
        s = sense(learned, (float(x), 0.0))
    assert len(s.fragments.parts()) == 1


def test_entering_after_feedback_fires_the_nearest_and_makes_no_surprise_prototype():
    lv = sensor(maps="one", feedback_edge="enter", reach=0.5)
    for x in range(4):
        sense(lv, (float(x), 0.0))
    s = sense(lv, (3.2, 0.0), Feedback(HIDDEN, 1.0, HIDDEN))  # unexpected, but 3 is in reach
    assert s.owner == "all.s3" and lv.surprises == 0 and len(lv.cells["all"].map) == 4
    cut = sensor(maps="one", feedback_edge="cut", reach=0.5)
    for x in range(4):
        sense(cut, (float(x), 0.0))
    s = sense(cut, (3.2, 0.0), Feedback(HIDDEN, 1.0, HIDDEN))
    assert s.owner == "all.s4" and cut.surprises == 1
    assert list(cut.cells["all"].map.graph.pred[4]) == []  # the surprise's edge is cut


def test_conforms():
    check_level(LearnedContexts, settings=AROUND)


def test_state_restores_to_the_same_level():
    lv = LearnedContexts(world=WORLD)
    step(lv)
    ascend(lv, 0, [{0, 1, 2}], 1)
    step(lv, (5.0, 5.0), Feedback(HIDDEN, 1.0, HIDDEN))
    ascend(lv, 2, [{0, 1}, {2}], 2)
    step(lv)
    fresh = LearnedContexts(world=WORLD)
    fresh.restore(Fields(lv.state(), "context"))
    assert json.dumps(_plain(fresh.state())) == json.dumps(_plain(lv.state()))
    assert step(fresh, (4.0, 4.0)).evaluation == step(lv, (4.0, 4.0)).evaluation


def test_a_checkpoint_naming_a_context_the_map_lacks_is_refused():
    lv = LearnedContexts(world=WORLD)
    step(lv)
    ascend(lv, 0, [{0}], 1)
    state = lv.state()
    state["label"]["contexts"] = [7]
    with pytest.raises(CogarchError, match=r"context\.label\.contexts: names a context"):
        LearnedContexts(world=WORLD).restore(Fields(state, "context"))


@pytest.mark.slow
def test_the_example_resumes_bit_identically(tmp_path: Path):
    from test_resume import _differing, _resume, _summary

    from cogarch.compose.session import run_session
    from cogarch.viz.outputs import run_outputs

    # seed 4: a first iteration of 2,758 cycles, after which the agent has 90 motor maps
    # (seed 1's took 17,816 cycles and grew 450 maps, whose replay made the test four
    # times as long for the same check)
    def run(out: Path, iterations: int) -> None:
        run_session(EXAMPLE, body="kinematic", iterations=iterations, seed=4, out=out,
                    progress=False, outputs=run_outputs)

    straight, part = tmp_path / "straight", tmp_path / "part"
    run(straight, 3)
    run(part, 2)
    _resume(part, iterations=3)
    assert _differing(part, straight) == []
    assert _summary(part) == _summary(straight)


@pytest.mark.parametrize(("table", "message"), [
    ({"learn_tolerance": -1.0}, "context.learn_tolerance"),
    ({"evaluation": {"kind": "nope"}}, "context.evaluation.kind"),
    ({"generalisation": {"kind": "thesis", "prune_after": -2}},
     "context.generalisation.prune_after"),
    ({"points": "supplied"}, "context.points"),
])
def test_bad_values_are_refused_naming_the_key(table, message):
    with pytest.raises(CogarchError, match=message):
        LearnedContextsParams.from_mapping(table, "context")


@pytest.mark.parametrize(("table", "message"), [
    ({"maps": "two"}, "sensor.maps"),
    ({"feedback_edge": "keep"}, "sensor.feedback_edge"),
    ({"trace_weight": -1.0}, "sensor.trace_weight"),
    ({"trace_decay": 1.5}, "sensor.trace_decay"),
    ({"recall_weight": 1000.0}, "sensor.recall_weight"),
])
def test_bad_sensor_readings_are_refused_naming_the_key(table, message):
    with pytest.raises(CogarchError, match=message):
        LearnedSensorParams.from_mapping(table, "sensor")


def test_map_png_draws_the_sensor_map_one_context_a_colour():
    from cogarch.levels.snapshot import MapView
    from cogarch.viz.outputs import by_context

    nodes = tuple((n, (float(n), 0.0)) for n in range(5))
    view = MapView("all.sensor", "world", 2, 3, nodes, ((0, 1, 0.5), (1, 2, 0.5), (3, 4, 0.9)))
    parts = [("all.sensor", "c0", (0, 1)), ("all.sensor", "c4", (3, 4)), ("other", "c9", (2,))]
    split = by_context(view, parts)
    assert [(m.name, [n for n, _ in m.nodes], m.edges, m.firing) for m in split] == [
        ("all.sensor c0", [0, 1], ((0, 1, 0.5),), None),
        ("all.sensor c4", [3, 4], ((3, 4, 0.9),), 3),
        ("all.sensor no context", [2], (), None),
    ]
    assert by_context(view, []) == [view]


def test_the_viewer_gets_the_context_map_as_an_abstract_map_with_the_firing_context():
    from cogarch.bench.learning import run_controller
    from cogarch.compose.session import prepare_config
    from cogarch.run.observers import Observer
    from cogarch.viz.frame import frame_of

    config = prepare_config(EXAMPLE, body="kinematic", max_cycles=400)
    holder = {}

    class Keep(Observer):
        def on_end(self, end):
            holder["view"] = end.snapshot("all")

    run_controller("agent", config, 0, 1, 400, [Keep()])
    view = holder["view"]
    frame = frame_of(400, (0.0, 0.0, 0.0), None, view)
    contexts = view.level("context")
    assert frame.context == contexts.context
    assert ("context.contexts", int(contexts.context.removeprefix("c"))) in frame.firing
    drawn = [m for m in frame.maps if m.name == "context.contexts"]
    assert drawn and drawn[0].space == "abstract"
    assert {c for _, c, _ in contexts.parts} <= {f"c{n}" for n, _, _ in drawn[0].nodes}


def test_the_benchmark_figures_of_the_learned_agent():
    from cogarch.bench.learning import learning_benchmark

    report = learning_benchmark(EXAMPLE, body="kinematic", seeds=1, iterations=2,
                                baselines=(), max_cycles=20000)
    assert report["levels"] == [
        {"name": "context", "kind": "learned-contexts", "learns": True},
        {"name": "sensor", "kind": "learned-sensor", "learns": True},
        {"name": "motor", "kind": "motor", "learns": True},
    ]
    assert report["task_visible"] is False and report["evaluation_supplied"] is False
    assert report["contexts_median"] >= 2  # explore, and the retreat from the first target
    assert 0.5 <= report["context_purity_last10"] <= 1.0


def test_the_agent_calls_ascend_bottom_first_with_the_cycle_s_final_signal():
    from cogarch.levels.agent import Agent

    heard = []

    class Top:
        name = "top"

        def step(self, signal, rng):
            signal.extra["path"] = ["top"]
            return signal

        def ascend(self, signal):
            heard.append(("top", list(signal.extra["path"])))

    class Middle:  # no ascend: skipped on the way up
        name = "middle"

        def step(self, signal, rng):
            signal.extra["path"].append("middle")
            return signal

    class Bottom:
        name = "bottom"

        def step(self, signal, rng):
            signal.extra["path"].append("bottom")
            signal.motor = (0.0, 0.0)
            return signal

        def ascend(self, signal):
            heard.append(("bottom", list(signal.extra["path"])))
            signal.extra["path"].append("up")

    Agent([Top(), Middle(), Bottom()], RandomStream(0)).step(percept((0.0, 0.0)),
                                                             Feedback(HIDDEN))
    assert heard == [("bottom", ["top", "middle", "bottom"]),
                     ("top", ["top", "middle", "bottom", "up"])]


def test_an_auto_search_of_the_learned_contexts_follows_the_world():
    from cogarch.levels.learned_contexts import LearnedContexts, LearnedContextsParams

    class Walled:
        bounded = True

        @staticmethod
        def contexts():
            return {}

    level = LearnedContexts(LearnedContextsParams.from_mapping({"search": "auto"}),
                            world=Walled())
    assert level._memory().params.search == "phase"
