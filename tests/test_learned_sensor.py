"""The learned sensor level: prototypes grown by surprise or force, activation, copies, pruning."""

import math
from pathlib import Path

import pytest
from stack_helpers import ContextsWorld, percept

from cogarch.core.errors import CogarchError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.learned_sensor import LearnedSensor, LearnedSensorParams, LearnedSensorReadings
from cogarch.levels.motor_maps import MotorMaps
from cogarch.levels.signal import Feedback, Signal
from cogarch.rules.decisions import Remove
from cogarch.testing import check_level

WORLD = ContextsWorld({"explore": ([(5.0, 5.0)], [1.0]), "retreat": ([(0.0, 0.0)], [1.0])})
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "learned-sensor.toml"


def level(**readings) -> LearnedSensor:
    params = LearnedSensorParams(LearnedSensorReadings(**readings))
    return LearnedSensor(params, world=WORLD)


def cycle(levels, xy, *, heading=0.0, context="explore", evaluation=0.0, delta=0.0,
          feedback=None, rng=None) -> Signal:
    """One cycle's signal through ``levels``, with the context level's fields set by hand."""
    signal = Signal(percept(xy, heading), feedback or Feedback(context))
    signal.context, signal.evaluation, signal.delta = context, evaluation, delta
    for lv in levels if isinstance(levels, list) else [levels]:
        signal = lv.step(signal, rng or RandomStream(0))
    return signal


def nodes(lv: LearnedSensor, context: str = "explore") -> list[int]:
    return list(lv.cells[context].map)


def test_it_senses_the_position_and_the_weighted_heading():
    lv = level(heading_weight=2.0)
    cycle(lv, (1.0, -3.0), heading=math.pi / 2)
    ids, vectors = lv.cells["explore"].map.vectors()
    assert ids == [0]
    assert vectors[0].tolist() == pytest.approx([1.0, -3.0, 0.0, 2.0])


def test_a_new_prototype_exactly_when_the_gap_of_evaluation_passes_the_threshold():
    lv = level(factual="context", threshold=0.5, reach=100.0, heading_weight=0.0)
    assert cycle(lv, (0.0, 0.0), evaluation=0.0).owner == "explore.s0"  # holds value 0
    assert cycle(lv, (0.1, 0.0), evaluation=0.5).owner == "explore.s0"  # gap 0.5: not more
    assert cycle(lv, (0.2, 0.0), evaluation=-0.5).owner == "explore.s0"  # |gap| 0.5 again
    assert cycle(lv, (0.3, 0.0), evaluation=0.5001).owner == "explore.s1"
    pmap = lv.cells["explore"].map
    assert pmap.vector_list(1) == pytest.approx([0.3, 0.0, 0.0, 0.0])
    assert pmap.graph.nodes[1]["value"] == 0.5001
    assert pmap.state(0, 1) == pmap.edge_params.s0  # the transition 0 -> 1, new
    assert lv.surprises == 1


def test_feedback_that_the_evaluation_did_not_expect_makes_a_prototype_holding_its_value():
    lv = level(factual="feedback", threshold=0.5, reach=100.0, heading_weight=0.0)
    cycle(lv, (0.0, 0.0), evaluation=0.6)
    ended = Feedback("retreat", 1.0, "explore")  # the explore phase earned 1: expected 0.6
    cycle(lv, (0.5, 0.0), context="retreat", feedback=ended)
    assert nodes(lv) == [0]
    cycle(lv, (0.0, 0.0), evaluation=0.4)  # explore again, now expecting 0.4 where it ends
    cycle(lv, (0.5, 0.5), context="retreat", feedback=ended)  # gap 0.6: a new prototype
    pmap = lv.cells["explore"].map
    assert nodes(lv) == [0, 1]
    assert pmap.vector_list(1) == [0.5, 0.5, 0.0, 0.0]
    assert pmap.graph.nodes[1]["value"] == 1.0
    assert pmap.state(0, 1) is not None


def test_an_input_beyond_reach_with_only_the_active_prototype_forces_a_new_one():
    lv = level(reach=1.0, heading_weight=0.0, factual="context", threshold=10.0)
    assert cycle(lv, (0.0, 0.0)).owner == "explore.s0"
    assert cycle(lv, (1.0, 0.0)).owner == "explore.s0"  # at reach: not beyond it
    assert cycle(lv, (1.1, 0.0)).owner == "explore.s1"
    assert cycle(lv, (0.2, 0.0)).owner == "explore.s0"  # back: the nearest fires again
    pmap = lv.cells["explore"].map
    assert sorted((u, v) for u, v, _ in pmap.edges()) == [(0, 1), (1, 0)]


def test_the_heading_part_can_force_a_prototype_on_the_spot():
    lv = level(reach=1.0, heading_weight=1.0, factual="context", threshold=10.0)
    cycle(lv, (0.0, 0.0), heading=0.0)
    # turned by 90 degrees: (cos, sin) moves by sqrt(2) > reach
    assert cycle(lv, (0.0, 0.0), heading=math.pi / 2).owner == "explore.s1"


def test_constrained_activation_sees_only_the_active_prototype_and_its_successors():
    readings = {"reach": 2.5, "heading_weight": 0.0, "factual": "context", "threshold": 10.0}
    free, held = level(**readings), level(scope="successors", **readings)
    for lv in (free, held):
        cycle(lv, (0.0, 0.0))
        assert cycle(lv, (3.0, 0.0)).owner == "explore.s1"  # forced, from 0
    assert cycle(free, (0.5, 0.0)).owner == "explore.s0"  # nearest of all
    assert cycle(held, (0.5, 0.0)).owner == "explore.s1"  # 1 has no successor; 0 is not one
    assert cycle(held, (0.4, 0.0)).owner == "explore.s2"  # 2.6 from 1, beyond reach: forced
    cycle(held, (0.1, 0.0), context="retreat")  # leave the context and come back: the
    assert cycle(held, (0.0, 0.1)).owner == "explore.s0"  # nearest of all fires on entering
    assert cycle(held, (2.9, 0.0)).owner == "explore.s1"  # 0's successor 1 is the nearest


def test_hysteresis_keeps_the_firing_prototype_until_another_is_nearer_by_the_margin():
    lv = level(reach=2.5, heading_weight=0.0, factual="context", threshold=10.0,
               hysteresis=0.5)
    cycle(lv, (0.0, 0.0))
    cycle(lv, (3.0, 0.0))  # forced: 1 fires
    assert cycle(lv, (1.4, 0.0)).owner == "explore.s1"  # 0 nearer by 0.2 only
    assert cycle(lv, (1.2, 0.0)).owner == "explore.s0"  # nearer by 0.6


def test_a_prototype_held_beyond_reach_hands_over_to_the_nearest_within_reach():
    lv = level(reach=2.0, heading_weight=0.0, factual="context", threshold=10.0,
               hysteresis=0.6)
    cycle(lv, (0.0, 0.0))
    assert cycle(lv, (2.5, 0.0)).owner == "explore.s1"  # forced
    # 1.972 from 0, 2.267 from 1: 0 is nearer by 0.295 only, but 1 is beyond reach
    assert cycle(lv, (1.0, 1.7)).owner == "explore.s0"
    assert nodes(lv) == [0, 1]


class _RemoveAll:
    """A generalisation that asks to remove every node of the map."""

    def touch(self, pmap, node, clock):
        pass

    def prune(self, pmap, active, clock):
        return Remove(list(pmap))


def test_pruning_never_removes_the_active_prototype_and_drops_the_pruned_motor_maps():
    lv = level(reach=1.0, heading_weight=0.0, factual="context", threshold=10.0)
    maps = MotorMaps(world=WORLD, owners=lv.owners())
    for x in (0.0, 1.5, 3.0):
        cycle([lv, maps], (x, 0.0))
    assert nodes(lv) == [0, 1, 2] and {"explore.s0", "explore.s1", "explore.s2"} <= set(maps.maps)
    lv.cells["explore"].rule = _RemoveAll()
    signal = cycle([lv, maps], (4.5, 0.0))  # forced: 3 grows and fires, then the prune
    assert signal.owner == "explore.s3"
    assert nodes(lv) == [3]
    assert not {"explore.s0", "explore.s1", "explore.s2"} & set(maps.maps)
    assert maps.running is maps.maps["explore.s3"]


def _trained_maps(motor_start: str) -> MotorMaps:
    lv = level(reach=1.0, heading_weight=0.0, factual="context", threshold=10.0,
               motor_start=motor_start)
    maps = MotorMaps(world=WORLD, owners=lv.owners())
    rng = RandomStream(3)
    for k in range(400):  # one prototype, whose motor map learns from a rough evaluation
        change = 0.01 * ((k * 7919) % 13 - 6)
        cycle([lv, maps], (0.0, 0.0), evaluation=change, delta=change, rng=rng)
    assert len(maps.maps["explore.s0"].map) > 1
    cycle([lv, maps], (2.0, 0.0), rng=rng)  # forced: prototype 1, nearest neighbour 0
    return maps


def test_a_new_prototype_s_motor_map_starts_as_a_copy_of_its_nearest_neighbour_s():
    maps = _trained_maps("copy")
    source, copied = maps.maps["explore.s0"], maps.maps["explore.s1"]
    assert copied is not source and copied.map.name == "explore.s1"
    assert copied.map.vectors()[0] == source.map.vectors()[0]
    assert (copied.map.vectors()[1] == source.map.vectors()[1]).all()  # it only settled in
    assert sorted(copied.map.graph.edges) == sorted(source.map.graph.edges)


def test_a_new_prototype_s_motor_map_starts_empty_by_default():
    maps = _trained_maps("empty")
    assert len(maps.maps["explore.s1"].map) == 1


def test_contexts_keep_maps_of_their_own_and_a_context_the_world_lacks_gets_one():
    lv = level(reach=1.0)
    cycle(lv, (0.0, 0.0))
    assert cycle(lv, (0.0, 0.0), context="retreat").owner == "retreat.s0"
    assert cycle(lv, (0.0, 0.0), context="split").owner == "split.s0"
    assert lv.owners() == ["explore.s0", "retreat.s0", "split.s0"]


def test_state_restores_to_the_same_level():
    lv = level(reach=1.0, factual="context", threshold=0.1)
    for k in range(30):
        cycle(lv, (0.3 * k, 0.1 * k), heading=0.2 * k, evaluation=0.05 * k)
    fresh = level(reach=1.0, factual="context", threshold=0.1)
    fresh.restore(Fields(lv.state(), "sensor"))
    a, b = cycle(lv, (2.0, 1.0), evaluation=0.9), cycle(fresh, (2.0, 1.0), evaluation=0.9)
    assert a.owner == b.owner
    assert lv.cells["explore"].map.vectors()[0] == fresh.cells["explore"].map.vectors()[0]


@pytest.mark.parametrize("readings", [
    {},
    {"scope": "successors"},
    {"motor_start": "copy", "reach": 1.0},
    {"factual": "context", "threshold": 0.05},
])
def test_conforms(readings):
    check_level(LearnedSensor, LearnedSensorParams(LearnedSensorReadings(**readings)))


def test_a_missing_heading_channel_is_named():
    with pytest.raises(ValidationError, match=r"heading_weight = 1\.0 needs the body's heading"):
        cycle(level(), (0.0, 0.0), heading=None)
    assert cycle(level(heading_weight=0.0), (0.0, 0.0), heading=None).owner == "explore.s0"


@pytest.mark.parametrize(("table", "message"), [
    ({"heading_weight": -1.0}, "sensor.heading_weight"),
    ({"heading_weight": 1000.0}, "sensor.heading_weight"),
    ({"reach": 0.0}, "sensor.reach"),
    ({"scope": "neighbours"}, "sensor.scope"),
    ({"factual": "oracle"}, "sensor.factual"),
    ({"motor_start": "random"}, "sensor.motor_start"),
    ({"generalisation": {"kind": "thesis", "drop_fragments": 3}},
     "sensor.generalisation.drop_fragments"),
])
def test_bad_values_are_refused_naming_the_key(table, message):
    with pytest.raises(CogarchError, match=message):
        LearnedSensorParams.from_mapping(table, "sensor")


def test_the_default_generalisation_keeps_fragments():
    params = LearnedSensorParams.from_mapping({}, "sensor").to_dict()
    assert params["generalisation"] == {"kind": "thesis", "drop_fragments": False,
                                        "prune_after": 0}


@pytest.mark.slow
def test_the_example_resumes_bit_identically(tmp_path: Path):
    from test_resume import _differing, _resume, _summary

    from cogarch.compose.session import run_session
    from cogarch.viz.outputs import run_outputs

    def run(out: Path, iterations: int) -> None:
        run_session(EXAMPLE, body="kinematic", iterations=iterations, seed=1, out=out,
                    progress=False, outputs=run_outputs,
                    overrides=["levels.context.points=supplied", "levels.sensor.motor_start=copy"])

    straight, part = tmp_path / "straight", tmp_path / "part"
    run(straight, 4)
    run(part, 2)
    _resume(part, iterations=4)
    assert _differing(part, straight) == []
    assert _summary(part) == _summary(straight)


def test_the_grid_index_finds_the_nearest_prototype_of_the_whole_map():
    import numpy as np

    from cogarch.levels.prototype_grid import ContextCells
    from cogarch.model.maps import PrototypeMap

    gen = np.random.default_rng(5)
    cells = ContextCells(PrototypeMap(4), _RemoveAll(), 0.7)
    for _ in range(300):
        cells.add(gen.uniform(-10, 10, 4).tolist())
    for k in range(0, 300, 3):  # removed prototypes are forgotten by the index
        cells.map.remove_node(k)
        cells.grid.remove(k)
    x = gen.uniform(-12, 12, 4)
    for _ in range(500):  # a walk, so that answers also come from the last search
        x = x + gen.normal(0, 0.05, 4)
        assert cells.grid.nearest(x.tolist()) == cells.map.nearest(x)


def test_the_grid_search_keeps_every_prototype_within_its_radius():
    """A kept answer is only right if the search kept every prototype within ``rho``."""
    import numpy as np

    from cogarch.levels.prototype_grid import ContextCells
    from cogarch.model.maps import PrototypeMap

    gen = np.random.default_rng(11)
    cells = ContextCells(PrototypeMap(4), _RemoveAll(), 1.0)
    points = gen.uniform(-8, 8, (200, 4))
    for row in points:
        cells.add(row.tolist())
    for _ in range(300):
        x = gen.uniform(-10, 10, 4)
        dists = np.linalg.norm(points - x, axis=1)
        best, near, rho = cells.grid._search(x.tolist())
        assert best == int(np.argmin(dists)) and rho == pytest.approx(dists.min() + 0.5)
        assert sorted(node for node, _ in near) == [int(k) for k in np.flatnonzero(dists <= rho)]


def test_the_cost_benchmark_keeps_each_map_at_its_size():
    from cogarch.bench.level_cost import _agent, _filled, level_cost

    report = level_cost((10, 50), cycles=50, repeats=1)
    assert [row["prototypes"] for row in report["sizes"]] == [10, 50]
    first = report["sizes"][0]
    assert first["ratio"] == first["agent_ratio"] == first["learned_agent_ratio"] == 1.0
    for row in report["sizes"]:
        for name in ("agent", "learned_agent"):
            assert row[f"{name}_cycles_per_s"] == pytest.approx(
                1e6 / row[f"{name}_us_per_cycle"], rel=1e-3)
    level = _filled(50, LearnedSensorReadings())
    assert len(level.cells["explore"].map) == 50
    agent = _agent(50, LearnedSensorReadings(), RandomStream(0))
    sensor = agent.levels[1]
    for k in range(200):  # the whole agent drives on, and its sensor map stays at its size
        xy = (2.0 * math.cos(k / 20), 2.0 * math.sin(k / 20))
        agent.step(percept(xy, k / 20 + math.pi / 2), Feedback("explore"))
    assert len(sensor.cells["explore"].map) == 50
    learned = _agent(50, LearnedSensorReadings(), RandomStream(0), learned=True)
    context, sensor = learned.levels[0], learned.levels[1]
    for k in range(200):  # the learned contexts above see one fragment of the same size
        xy = (2.0 * math.cos(k / 20), 2.0 * math.sin(k / 20))
        learned.step(percept(xy, k / 20 + math.pi / 2), Feedback("explore"))
    assert [len(c.map) for c in sensor.cells.values()] == [50]
    assert [len(part) for part in context.parts] == [50]
    with pytest.raises(ValidationError, match="prototypes must be sizes >= 1"):
        level_cost((0,))


def _rising(signal: Signal, gx: float, gy: float) -> Signal:
    signal.gradient = lambda: [gx, gy]
    return signal


def test_placed_by_bearing_it_senses_where_the_evaluation_rises_in_the_body_frame():
    # The evaluation rises towards world angle 120 degrees; the body heads 30 degrees, so
    # the bearing is 90 degrees to the left: bearing_weight x (cos 90, sin 90) = (0, 3),
    # then the recalled position at recall_weight 1 (where the agent started: (2, -1)).
    lv = level(place="bearing", bearing_weight=3.0, recall_weight=1.0)
    assert lv.dim == 2 + 2
    signal = Signal(percept((2.0, -1.0), math.radians(30.0)), Feedback("explore"))
    signal.context, signal.evaluation, signal.delta = "explore", 0.0, 0.0
    _rising(signal, math.cos(math.radians(120.0)), math.sin(math.radians(120.0)))
    lv._remember(signal)
    assert lv.sensed(signal) == pytest.approx([0.0, 3.0, 2.0, -1.0])
    assert lv.space == "body"
    # No gradient to read (a flat evaluation): straight ahead.
    assert lv.sensed(_rising(signal, 0.0, 0.0)) == [3.0, 0.0, 2.0, -1.0]


def test_placed_by_bearing_it_needs_the_gradient_and_refuses_a_gradient_off_the_plane():
    wiring = LearnedSensor.wiring(LearnedSensorParams(LearnedSensorReadings(place="bearing")))
    assert "gradient" in wiring.needs
    assert "gradient" not in LearnedSensor.wiring(LearnedSensorParams()).needs
    lv = level(place="bearing")
    signal = _rising(Signal(percept((0.0, 0.0), 0.0), Feedback("explore")), 1.0, 2.0)
    signal.gradient = lambda: [1.0, 2.0, 3.0]
    with pytest.raises(ValidationError) as info:
        lv.sensed(signal)
    assert str(info.value) == (
        "levels.sensor: place = 'bearing' reads the evaluation's gradient as a direction in "
        "the plane, and the level above gives one of 3 values")
