"""The arena (validation, contexts), the explore/retreat tasks and the optimal cycles."""

from __future__ import annotations

import math

import pytest
from world_helpers import Tour

from cogarch.bodies.base import Pose
from cogarch.compose.config import load_config
from cogarch.core.errors import CheckpointError, ConfigError, PluginError
from cogarch.core.fields import Fields
from cogarch.worlds import Arena, ExploreRetreat, PhaseEnd, Target, tasks_of


def _arena(**extra) -> Arena:
    data = {
        "home": [0.0, 0.0],
        "targets": [
            {"at": [3.0, 4.0], "value": 1.0},
            {"at": [1.5, 0.0], "value": -1.0},
            {"at": [0.0, -2.0], "value": 1.0},
        ],
    }
    data.update(extra)
    return Arena.from_mapping(data)


# -- arena ----------------------------------------------------------------------------


def test_from_mapping_and_defaults():
    a = _arena()
    assert a.home == (0.0, 0.0)
    assert a.targets[0] == Target(3.0, 4.0, 1.0)
    assert (a.radius, a.size, a.bounded) == (1.0, 20.0, False)
    assert Arena.from_mapping(a.to_dict()) == a


def test_the_thesis_default_world():
    world = load_config(overrides=['body.kind="kinematic"']).world
    assert world.home == (0.0, 0.0)
    assert [t.value for t in world.targets] == [-1.0, 1.0, 1.0, -1.0, 1.0]  # points 1..5
    assert world.radius == 1.0


def test_contexts():
    ctx = _arena().contexts()
    assert ctx["explore"] == ([(3.0, 4.0), (1.5, 0.0), (0.0, -2.0)], [1.0, -1.0, 1.0])
    assert ctx["retreat"] == ([(0.0, 0.0)], [1.0])


@pytest.mark.parametrize(
    ("data", "fragments"),
    [
        ({"targets": [{"at": [1, 1], "value": 1}], "colour": 1}, ["world.colour", "unknown"]),
        ({"targets": []}, ["world.targets", "non-empty"]),
        ({}, ["world.targets"]),
        ({"targets": [{"value": 1}]}, ["world.targets[0]", "'at'"]),
        ({"targets": [{"at": [1, 1], "value": 1, "x": 0}]}, ["world.targets[0]"]),
        ({"targets": [{"at": [1, 1, 1], "value": 1}]}, ["world.targets[0].at", "pair"]),
        ({"targets": [{"at": [1, math.nan], "value": 1}]}, ["world.targets[0].at[1]", "nan"]),
        ({"targets": [{"at": [1, 1], "value": "good"}]}, ["world.targets[0].value", "'good'"]),
        ({"targets": [{"at": [1, 1], "value": -1}]}, ["world.targets", "positive"]),
        ({"targets": [{"at": [1, 1]}], "radius": 0}, ["world.radius", "> 0", "0"]),
        ({"targets": [{"at": [1, 1]}], "size": -20}, ["world.size", "-20"]),
        ({"targets": [{"at": [1, 1]}], "bounded": "yes"}, ["world.bounded", "'yes'"]),
        ({"targets": [{"at": [1, 1]}], "home": [0, True]}, ["world.home[1]", "True"]),
    ],
)
def test_invalid_world_names_the_key(data, fragments):
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping(data)
    for fragment in fragments:
        assert fragment in str(info.value)


_ONE = [{"at": [1, 1], "value": 1}]


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"targets": _ONE, "size": 1e300}, "world.size: must be <= 2000000.0 (got 1e+300)"),
        ({"targets": _ONE, "radius": 2e6}, "world.radius: must be <= 1000000.0 (got 2000000.0)"),
        ({"targets": _ONE, "home": [0, -1e7]},
         "world.home[1]: must be >= -1000000.0 (got -10000000.0)"),
        ({"targets": [{"at": [10**400, 0]}]},
         "world.targets[0].at[0]: must be <= 1000000.0 (got an integer of about 401 digits)"),
        ({"targets": [{"at": [1, 1], "value": -1e300}]},
         "world.targets[0].value: must be >= -1000000.0 (got -1e+300)"),
        ({"targets": _ONE * 1001},
         "world.targets: must be a non-empty list of at most 1000 tables "
         "(got a list of 1001 items)"),
        ({}, "world.targets: missing (a list of tables like { at = [x, y], value = 1.0 })"),
    ],
)
def test_sizes_and_coordinates_stay_within_what_floats_and_the_viewer_handle(data, message):
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping(data)
    assert str(info.value) == message


def test_a_bounded_world_refuses_a_point_outside_its_walls():
    targets = [{"at": [3, 4], "value": 1}, {"at": [-6, 6], "value": 1}, {"at": [15.0, 0.0]}]
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping({"targets": targets, "bounded": True})
    assert str(info.value) == (
        "world.targets[2].at: (15, 0) lies outside the bounded 20 x 20 arena "
        "(walls at +-10; move it or set a larger size)"
    )
    with pytest.raises(ConfigError, match=r"^world\.home: \(0, -10\.5\) lies outside the bounded"):
        Arena.from_mapping({"targets": targets[:2], "home": [0, -10.5], "bounded": True})
    # on the wall is inside; the same points on the unbounded plane are anyone's
    edge = Arena.from_mapping({"targets": [{"at": [10, -10]}], "home": [-10, 0], "bounded": True})
    assert edge.targets[0] == Target(10.0, -10.0, 1.0)
    assert Arena.from_mapping({"targets": targets, "home": [0, -10.5]}).home == (0.0, -10.5)


@pytest.mark.parametrize(
    ("targets", "message"),
    [
        ([{"at": [-6, 6], "value": 1}, {"at": [-6, 6], "value": -1}],
         "world.targets[1].at: (-6, 6) is also where targets[0] lies: a harmful (value -1) "
         "and a good (value 1) target at one place contradict each other (whatever reaches one "
         "reaches both); move one of them"),
        ([{"at": [6, -6], "value": 1}, {"at": [-6, 6], "value": -1}, {"at": [-6, 6], "value": 2}],
         "world.targets[2].at: (-6, 6) is also where targets[1] lies: a good (value 2) and "
         "a harmful (value -1) target at one place contradict each other (whatever reaches one "
         "reaches both); move one of them"),
        ([{"at": [-6, 6], "value": 0}, {"at": [-6, 6], "value": 1}],
         "world.targets[1].at: (-6, 6) is also where targets[0] lies: a good (value 1) and "
         "a neutral (value 0) target at one place contradict each other (whatever reaches one "
         "reaches both); move one of them"),
    ],
)
def test_a_good_target_at_the_place_of_another_kind_is_refused_naming_both(targets, message):
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping({"targets": targets})
    assert str(info.value) == message


def test_overlapping_targets_whose_good_one_can_be_reached_alone_are_accepted():
    # radius 1: the harmful disc round (6.5, 6), listed first, covers most of the good one round
    # (6, 6), but not its rim's far side: (5.2, 6) is 0.8 from the good one and 1.3 from the other
    a = Arena.from_mapping(
        {"targets": [{"at": [6.5, 6.0], "value": -1.0}, {"at": [6.0, 6.0], "value": 1.0}]}
    )
    assert ExploreRetreat(a).check((5.2, 6.0)) == PhaseEnd("explore", 1, 1.0)
    # one place, one kind: two good or two harmful targets together contradict nothing
    same = [{"at": [-6, 6], "value": 1}, {"at": [-6, 6], "value": 3}, {"at": [6, 6], "value": -1},
            {"at": [6, 6], "value": -1}]
    assert len(Arena.from_mapping({"targets": same}).targets) == 4


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"targets": [{"at": [0, 0]}, {"at": [6, -6], "value": -1}]},
         "world.targets[0].at: (0, 0) lies within radius 1 of home (0, 0)"),
        ({"targets": [{"at": [0.5, 0]}]}, "world.targets[0].at: (0.5, 0) lies within radius 1 of "
         "home (0, 0)"),
        ({"targets": [{"at": [-6, 6]}], "radius": 100000},
         "world.targets[0].at: (-6, 6) lies within radius 100000 of home (0, 0)"),
        ({"targets": [{"at": [6, 6]}, {"at": [3, 4], "value": -1}], "home": [3, 3]},
         "world.targets[1].at: (3, 4) lies within radius 1 of home (3, 3)"),  # exactly 1: inclusive
    ],
)
def test_a_target_within_reach_of_home_is_refused(data, message):
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping(data)
    assert str(info.value) == (
        f"{message}: explore would end where the run starts; move it further than the radius "
        "or set a smaller one"
    )


def test_a_target_just_beyond_reach_of_home_is_accepted_and_explore_starts_unfinished():
    a = Arena.from_mapping({"targets": [{"at": [1.0001, 0.0]}], "radius": 1.0})
    assert ExploreRetreat(a).check(a.home) is None  # the run's first pose does not end explore
    assert a.optimal_cycles(a.home, 0.1) > 0


def test_an_agent_file_override_gets_the_same_refusal():
    with pytest.raises(ConfigError, match=r"^world\.targets\[1\]\.at: \(-6, 6\) is also where "
                       r"targets\[0\] lies"):
        load_config(overrides=['world.targets=[{at=[-6.0,6.0],value=1.0},'
                               '{at=[-6.0,6.0],value=-1.0}]'])


def test_target_value_defaults_to_plus_one():
    assert Arena.from_mapping({"targets": [{"at": [2, 2]}]}).targets[0].value == 1.0


# -- optimal cycles -------------------------------------------------------------------


def test_optimal_cycles_by_hand():
    a = Arena.from_mapping({"targets": [{"at": [3.0, 4.0], "value": 1.0}]})
    # out: |(3,4)| - 1 = 4; the explore phase ends at (3,4) - (3,4)/5 = (2.4, 3.2);
    # back: |(2.4, 3.2)| - 1 = 4 - 1 = 3; 7 units at 0.1 per cycle = 70 cycles
    assert a.optimal_cycles((0.0, 0.0), 0.1) == pytest.approx(70.0)
    assert a.optimal_cycles((0.0, 0.0), 1.0) == pytest.approx(7.0)


def test_optimal_cycles_takes_the_best_good_target_and_ignores_harmful_ones():
    # targets (3, 4) +1: 7 units; (1.5, 0) -1: ignored though nearest;
    # (0, -2) +1: out 2 - 1 = 1, ends at (0, -1), back |(0, -1)| - 1 = 0: 1 unit -> 10 cycles
    assert _arena().optimal_cycles((0.0, 0.0), 0.1) == pytest.approx(10.0)


def test_optimal_cycles_when_starting_inside_a_target():
    a = Arena.from_mapping({"targets": [{"at": [3.0, 4.0], "value": 1.0}]})
    # start (3, 4.5) is within the radius: out 0; back |(3, 4.5)| - 1 = 5.408327 - 1 = 4.408327
    assert a.optimal_cycles((3.0, 4.5), 1.0) == pytest.approx(math.hypot(3, 4.5) - 1)


@pytest.mark.parametrize("start", [(0.0, 0.0), (1.0, 0.0), (0.7, -0.7), (-1.0, 0.0)])
def test_optimal_cycles_is_close_to_the_brute_force_optimum(start):
    a = Arena.from_mapping({"targets": [{"at": [6.0, 6.0], "value": 1.0}]})
    n = 20_000
    best = math.inf
    for i in range(n):  # any touching point on the target's circle, then straight home
        t = i * math.tau / n
        p = (6 + math.cos(t), 6 + math.sin(t))
        best = min(best, math.dist(start, p) + max(0.0, math.hypot(*p) - 1))
    got = a.optimal_cycles(start, 1.0)
    assert got >= best - 1e-6  # never below what is physically possible
    assert got == pytest.approx(best, rel=1e-3)  # the nearest touching point is near-optimal


# -- tasks ----------------------------------------------------------------------------


def test_explore_ends_at_any_target_and_retreat_at_home():
    tasks = ExploreRetreat(_arena(radius=0.5))
    assert tasks.task == "explore"
    assert tasks.check((2.0, 2.0)) is None
    assert tasks.check((0.0, 0.0)) is None  # home does not end explore
    assert tasks.check((1.9, 0.4)) is None  # sqrt(0.16 + 0.16) = 0.566 from (1.5, 0): outside
    end = tasks.check((1.8, 0.3))  # sqrt(0.09 + 0.09) = 0.424 from the harmful (1.5, 0): inside
    assert end == PhaseEnd("explore", 1, -1.0)
    assert tasks.task == "retreat"
    assert tasks.check((3.0, 4.0)) is None  # a target does not end retreat
    # 0.5 from home: inside, and retreat completes the iteration
    assert tasks.check((0.3, -0.4)) == PhaseEnd("retreat", -1, 1.0, ends_iteration=True)
    assert tasks.task == "explore"


def test_reach_radius_is_inclusive_and_first_listed_target_wins():
    a = Arena.from_mapping(
        {"targets": [{"at": [2.0, 0.0], "value": 1.0}, {"at": [2.5, 0.0], "value": -1.0}]}
    )
    tasks = ExploreRetreat(a)
    assert tasks.check((1.0, 0.0)) == PhaseEnd("explore", 0, 1.0)  # exactly at distance 1
    tasks.reset()
    assert tasks.task == "explore"
    assert tasks.check((2.25, 0.0)).target == 0  # inside both discs
    assert ExploreRetreat(a).check((0.99, 0.0)) is None


class _Plain:
    """A world written to the World protocol alone: no size, no bounded, no tasks()."""

    home = (0.0, 0.0)
    radius = 0.5
    targets = (Target(2.0, 0.0, 1.0),)


def test_explore_retreat_runs_on_any_world_and_is_the_default_tasks():
    tasks = tasks_of(_Plain())
    assert tasks.names == ("explore", "retreat") and tasks.task == "explore"
    assert tasks.check(Pose(1.6, 0.0, 0.0)) == PhaseEnd("explore", 0, 1.0)  # 0.4 from (2, 0)
    assert tasks.check(Pose(0.0, 0.6, 0.0)) is None  # 0.6 from home: outside
    assert tasks.check(Pose(0.0, 0.5, 0.0)) == PhaseEnd("retreat", -1, 1.0, ends_iteration=True)


def test_the_arena_says_its_tasks():
    tasks = tasks_of(_arena())
    assert tasks.names == ("explore", "retreat")
    assert tasks.check((3.0, 4.0)) == PhaseEnd("explore", 0, 1.0)


def test_a_world_with_its_own_tasks_supplies_them():
    tour = Tour.from_mapping({"targets": [{"at": [3.0, 0.0]}, {"at": [0.0, 3.0]}]})
    tasks = tasks_of(tour)
    assert tasks.names == ("target0", "target1")
    assert tasks.check((0.0, 3.0)) is None  # not the target of the task on
    assert tasks.check((3.0, 0.0)) == PhaseEnd("target0", 0, 1.0)
    assert tasks.check((0.0, 3.0)) == PhaseEnd("target1", 1, 1.0, ends_iteration=True)


class _NoTasks(Arena):
    def tasks(self):
        return "explore"


class _NoNames(Arena):
    def tasks(self):
        tasks = ExploreRetreat(self)
        tasks.names = ()
        return tasks


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        (_NoTasks, r"^world _NoTasks: tasks\(\) gave a str, which lacks names, task, reset, check, "
                   r"state, restore of the Tasks protocol"),
        (_NoNames, r"^world _NoNames: tasks\(\) must name its tasks \(strings\) and have one of "
                   r"them on \(got names \(\), task 'explore'\)"),
    ],
)
def test_tasks_that_are_not_tasks_are_refused_naming_the_world(kind: type, message: str):
    with pytest.raises(PluginError, match=message):
        tasks_of(kind.from_mapping({"targets": [{"at": [3.0, 0.0]}]}))


def test_restoring_an_unknown_task_is_refused():
    tasks = ExploreRetreat(_arena())
    with pytest.raises(CheckpointError, match=r"checkpoint manifest.task: .rest. is not explore"):
        tasks.restore(Fields({"task": "rest"}, "manifest"))
