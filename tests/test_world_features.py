"""The arena's obstacles, looks, robot radius and hidden position: read, refused, measured."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from cogarch.compose.config import build_world, load_world
from cogarch.core.errors import ConfigError
from cogarch.worlds.arena import Arena
from cogarch.worlds.geometry import Box
from cogarch.worlds.looks import looks_of, things_of

EXAMPLES = Path(__file__).parents[1] / "examples"
T = math.tan(math.pi / 8)


def _world(**extra: Any) -> dict[str, Any]:
    table: dict[str, Any] = {
        "home": [0.0, 0.0],
        "targets": [{"at": [6.0, 0.0], "value": 1.0}, {"at": [-6.0, 0.0], "value": -1.0}],
    }
    table.update(extra)
    return table


def test_obstacles_and_looks_are_read_and_written_back() -> None:
    table = _world(obstacles=[{"at": [3.0, 2.0], "size": [1.0, 2.0], "angle": 30.0}],
                   home_look="nest", robot_radius=0.25, position_visible=False)
    table["targets"][0]["look"] = "good"
    world = Arena.from_mapping(table)
    assert world.obstacles == (Box(3.0, 2.0, 1.0, 2.0, 30.0),)
    assert world.targets[0].look == "good" and world.targets[1].look is None
    assert (world.home_look, world.robot_radius, world.position_visible) == ("nest", 0.25, False)
    assert Arena.from_mapping(world.to_dict()) == world
    assert looks_of(world) == ("good", "nest")
    assert things_of(world)["nest"].tolist() == [[0.0, 0.0]]


def test_a_world_without_the_new_keys_writes_none_of_them() -> None:
    assert set(Arena.from_mapping(_world()).to_dict()) == {
        "home", "targets", "radius", "size", "bounded", "task_visible"}


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ({"obstacles": {"at": [1, 1]}},
         "world.obstacles: must be a list of at most 50 tables like { at = [x, y], size = [w, h], "
         "angle = 0.0 } (got {'at': [1, 1]})"),
        ({"obstacles": [{"at": [1.0, 1.0]}]},
         "world.obstacles[0]: must be a table with 'at' and 'size' (got {'at': [1.0, 1.0]})"),
        ({"obstacles": [{"at": [1.0, 1.0], "size": [0.0, 1.0]}]},
         "world.obstacles[0].size[0]: must be > 0.0 (got 0.0)"),
        ({"obstacles": [{"at": [1.0, 1.0], "size": [1.0, 1.0], "angel": 3}]},
         "world.obstacles[0].angel: unknown key (known: angle, at, size)"),
        ({"obstacles": [{"at": [1.0, 1.0], "size": [1.0, 1.0], "angle": 400}]},
         "world.obstacles[0].angle: must be <= 360.0 (got 400)"),
        ({"obstacles": [{"at": [0.0, float("nan")], "size": [1.0, 1.0]}]},
         "world.obstacles[0].at[1]: must be a finite number (got nan)"),
        ({"home_look": "a look"},
         "world.home_look: must be a look's name of 1 to 64 letters, digits, '_' or '-' "
         "(got 'a look')"),
        ({"robot_radius": 0},
         "world.robot_radius: must be a finite number > 0 and <= 1000000.0 (got 0)"),
        ({"position_visible": "no"}, "world.position_visible: must be true or false (got 'no')"),
    ],
)
def test_a_bad_key_is_refused_in_one_line_naming_it(extra: dict[str, Any], message: str) -> None:
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping(_world(**extra))
    assert str(info.value) == message


def test_a_bad_target_look_names_the_target() -> None:
    table = _world()
    table["targets"][1]["look"] = ""
    with pytest.raises(ConfigError, match=r"^world\.targets\[1\]\.look: must be a look's name"):
        Arena.from_mapping(table)


def test_a_target_or_home_inside_an_obstacle_is_refused() -> None:
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping(_world(obstacles=[{"at": [6.0, 0.5], "size": [2.0, 2.0]}]))
    assert str(info.value) == "world.targets[0].at: (6, 0) lies inside world.obstacles[0]"
    with pytest.raises(ConfigError) as info:  # the box spans y from -0.2 to 1.8
        Arena.from_mapping(_world(obstacles=[{"at": [0.0, 0.8], "size": [4.0, 2.0]}]))
    assert str(info.value) == "world.home: (0, 0) lies inside world.obstacles[0]"


def test_home_nearer_an_obstacle_than_the_robot_radius_is_refused() -> None:
    with pytest.raises(ConfigError) as info:  # the box's face at y = 0.2, home 0.25 below it
        Arena.from_mapping(_world(obstacles=[{"at": [0.0, 1.2], "size": [4.0, 2.0]}],
                                  home=[0.0, -0.05]))
    assert str(info.value) == (
        "world.home: (0, -0.05) is 0.25 from world.obstacles[0], nearer than world.robot_radius "
        "= 0.3: the robot would start inside it"
    )
    Arena.from_mapping(_world(obstacles=[{"at": [0.0, 1.2], "size": [4.0, 2.0]}],
                              home=[0.0, -0.05], robot_radius=0.2))


def _rooms(door: float) -> dict[str, Any]:
    """A wall at x = 0 across a bounded 20 x 20 world with a door ``door`` wide at y = 0."""
    half_wall = (20.0 - door) / 2.0
    return {
        "home": [-5.0, 0.0], "size": 20.0, "bounded": True,
        "targets": [{"at": [5.0, 0.0], "value": 1.0}],
        "obstacles": [{"at": [0.0, 10.0 - half_wall / 2.0], "size": [0.4, half_wall]},
                      {"at": [0.0, -10.0 + half_wall / 2.0], "size": [0.4, half_wall]}],
    }


def test_a_target_that_cannot_be_reached_from_home_is_refused() -> None:
    Arena.from_mapping(_rooms(0.8))  # 0.8 > twice the robot's radius of 0.3
    with pytest.raises(ConfigError) as info:
        Arena.from_mapping(_rooms(0.5))
    assert str(info.value) == (
        "world.targets[0].at: (5, 0) cannot be reached from home: the obstacles leave no way "
        "0.6 wide (twice world.robot_radius) to within its radius"
    )


def test_four_boxes_enclose_an_unbounded_world_as_walls_do() -> None:
    walls = [{"at": [0.0, 10.5], "size": [22.0, 1.0]}, {"at": [0.0, -10.5], "size": [22.0, 1.0]},
             {"at": [10.5, 0.0], "size": [1.0, 20.0]}, {"at": [-10.5, 0.0], "size": [1.0, 20.0]}]
    Arena.from_mapping(_world(obstacles=walls))
    outside = _world(obstacles=walls)
    outside["targets"][0]["at"] = [14.0, 0.0]
    with pytest.raises(ConfigError, match=r"^world\.targets\[0\]\.at: \(14, 0\) cannot be reached"):
        Arena.from_mapping(outside)


def test_optimal_cycles_without_obstacles_are_the_straight_figure() -> None:
    # home (0, 0); the good target (0, 8): out 8 - 1, then from its edge (0, 7) home 7 - 1
    looks = build_world(load_world(EXAMPLES / "world-looks.toml"))
    assert looks.optimal_cycles((0.0, 0.0), 0.1) == pytest.approx(130.0)
    plain = Arena.from_mapping({**looks.to_dict(), "home_look": "white"})
    assert plain.optimal_cycles((1.0, -2.0), 0.1) == looks.optimal_cycles((1.0, -2.0), 0.1)


def test_optimal_cycles_in_the_wall_world_go_round_the_wall_as_worked_out_by_hand() -> None:
    world = build_world(load_world(EXAMPLES / "world-wall.toml"))
    # home (0, -6); the wall 12 x 0.4 at the origin grown by 0.3 into an octagon whose west
    # corners are A = (-(6 + 0.3 T), -0.5), B = (-6.3, -c), C = (-6.3, c), c = 0.2 + 0.3 T;
    # out home -> A -> B -> C -> into the disc of (-4, 6) ((4, 6) is as far), back the same way
    c = 0.2 + 0.3 * T
    a, b, top, target = (-(6.0 + 0.3 * T), -0.5), (-6.3, -c), (-6.3, c), (-4.0, 6.0)
    last = math.dist(top, target)
    low = math.dist((0.0, -6.0), a) + math.dist(a, b) + 2 * c
    entry = (target[0] + (top[0] - target[0]) / last, target[1] + (top[1] - target[1]) / last)
    out = low + last - 1.0
    back = math.dist(entry, top) + low - 1.0
    assert world.optimal_cycles((0.0, -6.0), 0.1) == pytest.approx((out + back) / 0.1, abs=1e-9)


@pytest.mark.parametrize("name", ["world-looks", "world-wall", "world-rooms"])
def test_the_example_worlds_are_bounded_and_give_every_target_a_look(name: str) -> None:
    world = build_world(load_world(EXAMPLES / f"{name}.toml"))
    assert world.bounded and world.home_look is not None
    assert all(t.look is not None for t in world.targets)
    good = {t.look for t in world.targets if t.value > 0}
    bad = {t.look for t in world.targets if t.value < 0}
    assert len(good) == len(bad) == 1 and good != bad != {world.home_look}


def test_the_rooms_world_puts_home_and_the_good_targets_in_different_rooms() -> None:
    world = build_world(load_world(EXAMPLES / "world-rooms.toml"))
    assert world.home[0] < 0 and all(t.x > 0 for t in world.targets if t.value > 0)
    straight = math.dist(world.home, (6.0, -2.0)) - 1.0
    assert world.optimal_cycles(world.home, 0.1) > 2 * straight / 0.1  # out through the door
