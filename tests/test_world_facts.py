"""What a world declares beyond the World protocol, read once with every default in one place."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from cogarch.compose.config import _body_params, load_config
from cogarch.core.errors import ConfigError
from cogarch.worlds import Target
from cogarch.worlds.facts import DEFAULT_ROBOT_RADIUS, facts_of
from cogarch.worlds.geometry import Box
from cogarch.worlds.looks import things_of
from cogarch.worlds.obstacles import obstacles_of, robot_radius_of


@dataclass
class Plain:
    """A plugin world with only the World protocol's members."""

    home: tuple[float, float] = (0.0, 0.0)
    radius: float = 1.0
    targets: list[Target] = field(default_factory=lambda: [Target(3.0, 4.0, 1.0)])


def test_a_world_that_declares_nothing_gets_every_default():
    facts = facts_of(Plain())
    assert (facts.bounded, facts.task_visible, facts.obstacles, facts.home_look,
            facts.position_visible) == (False, True, (), None, True)
    assert facts.robot_radius == DEFAULT_ROBOT_RADIUS == 0.3
    # the square holding home and the targets, four radii of margin: 2 * (4 + 4 * 1)
    assert facts.size == 16.0
    assert obstacles_of(Plain()) == () and robot_radius_of(Plain()) == 0.3
    assert things_of(Plain()) == {}  # no looks: a beacon sensor sees nothing


@dataclass
class Declaring(Plain):
    obstacles: tuple[Box, ...] = (Box(0.0, 2.0, 4.0, 0.5, 0.0),)
    robot_radius: float = 0.25
    home_look: str | None = "nest"
    position_visible: bool = False


def test_what_a_world_declares_is_read():
    facts = facts_of(Declaring())
    assert facts.obstacles == (Box(0.0, 2.0, 4.0, 0.5, 0.0),)
    assert (facts.robot_radius, facts.home_look, facts.position_visible) == (0.25, "nest", False)
    assert list(things_of(Declaring())) == ["nest"]
    assert things_of(Declaring())["nest"].tolist() == [[0.0, 0.0]]


@pytest.mark.parametrize(("key", "value", "message"), [
    ("robot_radius", "wide", "world.robot_radius: must be a number >= 0 (got 'wide')"),
    ("robot_radius", -0.1, "world.robot_radius: must be a number >= 0 (got -0.1)"),
    ("robot_radius", float("nan"), "world.robot_radius: must be a number >= 0 (got nan)"),
    ("robot_radius", True, "world.robot_radius: must be a number >= 0 (got True)"),
    ("position_visible", 1, "world.position_visible: must be true or false (got 1)"),
    ("home_look", 3, "world.home_look: must be a look's name (got 3)"),
    ("obstacles", [(0, 0, 1, 1)], "world.obstacles: must be boxes"),
])
def test_a_declared_value_that_cannot_be_meant_is_refused_naming_the_key(key, value, message):
    world = Declaring()
    setattr(world, key, value)
    with pytest.raises(ConfigError) as e:
        facts_of(world)
    assert str(e.value).startswith(message)


class Fitting(Plain):
    """A world that sets its body's speed (as a gym world sets its bounds)."""

    def body_params(self) -> dict[str, float]:
        return {"max_step": 0.05, "no_such_parameter": 1.0}


def test_a_fitting_world_sets_the_body_parameters_it_names_and_the_file_wins():
    assert _body_params({}, "kinematic", Fitting())["max_step"] == 0.05
    given = _body_params({"kinematic": {"max_step": 0.08}}, "kinematic", Fitting())
    assert given["max_step"] == 0.08 and "no_such_parameter" not in given


def test_the_arena_declares_what_its_file_says():
    config = load_config(None, ["world.home_look='white'", "world.robot_radius=0.4"])
    facts = facts_of(config.world)
    assert (facts.home_look, facts.robot_radius, facts.position_visible) == ("white", 0.4, True)
