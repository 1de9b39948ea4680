"""The bearing sensor level: spatial gradient of XI and the prototype that fires for a heading."""

import copy
import math

import pytest
from stack_helpers import stack, through

from cogarch.core.errors import ConfigError, ValidationError
from cogarch.core.fields import Fields
from cogarch.model.evaluation import evaluation_gradient, extrapolated_evaluation

POINTS = [(6.0, 6.0), (-6.0, 6.0), (0.0, 8.0)]
VALUES = [-1.0, 1.0, 1.0]


@pytest.mark.parametrize("vs", [(0.0, 0.0), (3.0, -2.0), (-5.5, 5.0), (10.0, 10.0)])
def test_gradient_matches_central_differences(vs):
    h = 1e-6
    expected = []
    for i in range(2):
        up = list(vs)
        down = list(vs)
        up[i] += h
        down[i] -= h
        diff = extrapolated_evaluation(up, POINTS, VALUES) - extrapolated_evaluation(
            down, POINTS, VALUES
        )
        expected.append(diff / (2 * h))
    assert evaluation_gradient(vs, POINTS, VALUES) == pytest.approx(expected, rel=1e-5)


def test_gradient_of_one_point_by_hand():
    # value 1 at the origin, vs = (3, 4): d = 5, d/dvs 1/(1+d) = -(vs/d)/(1+d)^2 = -(0.6, 0.8)/36
    assert evaluation_gradient((3.0, 4.0), [(0.0, 0.0)], [1.0]) == pytest.approx(
        [-0.6 / 36, -0.8 / 36]
    )


UP = {"explore": ([(0.0, 10.0)], [1.0])}  # the only point lies straight up (+y) from the origin


@pytest.mark.parametrize(
    ("heading", "sector"),
    [(math.pi / 2, 0), (0.0, 2), (math.pi, 6), (-math.pi / 2, 4)],
)
def test_the_sector_of_the_rising_direction_in_the_body_frame_fires(heading, sector):
    # sector k of 8 points at 2 pi k / 8 in the body's frame: facing +y the target is ahead (0),
    # facing +x it is at +90 degrees (2), facing -x at -90 degrees (6), facing -y behind (4)
    levels = stack(UP, prototypes="bearing", sectors=8)
    assert through(levels[:2], (0.0, 0.0), heading=heading).owner == f"explore.motor{sector}"


def test_each_sector_owns_a_motor_map_built_up_front():
    _, sense, maps = stack(UP, prototypes="bearing", sectors=8)
    assert sorted(maps.maps) == sorted(f"explore.motor{k}" for k in range(8))
    assert sense.owners() == [f"explore.motor{k}" for k in range(8)]


def test_bearing_mode_needs_the_heading_in_the_percept():
    levels = stack(UP, prototypes="bearing")
    with pytest.raises(ValidationError, match="heading"):
        through(levels[:2], (0.0, 0.0), heading=None)


def test_bearing_mode_refuses_a_world_whose_points_are_not_planar():
    points = {"episode": ([(0.0, 0.0, -0.3, 0.0)], [0.0])}  # a gym world: (x, y) + observation
    with pytest.raises(ConfigError, match=r"levels.sensor.prototypes: 'bearing' needs the world's "
                       "points in the plane .* context 'episode' has points of 4 values"):
        stack(points, prototypes="bearing")
    _, sense, _ = stack(points, prototypes="context")
    assert sense.owners() == ["episode.motor"]


def test_a_sensor_vector_that_does_not_fit_the_points_is_named():
    levels = stack(UP, prototypes="context")
    with pytest.raises(ValidationError, match=r"levels.context: the body senses 3 values and the "
                       "points of the world's context 'explore' have 2"):
        through(levels, (0.0, 0.0, 1.0))


def test_hysteresis_keeps_the_firing_prototype_on_a_border():
    levels = stack({"explore": ([(0.0, 0.0), (2.0, 0.0)], [1.0, 1.0])},
                   prototypes="points", hysteresis=0.5)[:2]
    assert through(levels, (0.9, 0.0)).owner == "explore.motor0"  # nearer (0, 0)
    assert through(levels, (1.1, 0.0)).owner == "explore.motor0"  # (2, 0) nearer by 0.2 only
    assert through(levels, (1.3, 0.0)).owner == "explore.motor1"  # nearer by 0.6 > 0.5: switch
    assert through(levels, (0.9, 0.0)).owner == "explore.motor1"  # and back only past the margin
    assert through(levels, (0.7, 0.0)).owner == "explore.motor0"


def test_dwell_keeps_a_newly_firing_prototype_for_its_cycles():
    levels = stack({"explore": ([(0.0, 0.0), (2.0, 0.0)], [1.0, 1.0])},
                   prototypes="points", hysteresis=0.0, dwell=2)[:2]
    assert through(levels, (1.5, 0.0)).owner == "explore.motor1"  # the first call fires
    assert through(levels, (0.0, 0.0)).owner == "explore.motor1"  # fired 1 cycle of 2
    assert through(levels, (0.0, 0.0)).owner == "explore.motor1"  # 2 of 2
    assert through(levels, (0.0, 0.0)).owner == "explore.motor0"  # now the nearest takes over
    assert through(levels, (2.0, 0.0)).owner == "explore.motor0"  # and holds in its turn


def test_dwell_survives_a_checkpoint_and_an_older_one_without_it_reads():
    world = {"explore": ([(0.0, 0.0), (2.0, 0.0)], [1.0, 1.0])}
    levels = stack(world, prototypes="points", hysteresis=0.0, dwell=2)[:2]
    through(levels, (1.5, 0.0))
    through(levels, (0.0, 0.0))  # motor1 has fired 1 cycle of its 2
    state = levels[1].state()
    back = stack(world, prototypes="points", hysteresis=0.0, dwell=2)[:2]
    back[1].restore(Fields(copy.deepcopy(state), "sensor"))
    assert through(back, (0.0, 0.0)).owner == "explore.motor1"  # still held: 2 of 2
    assert through(back, (0.0, 0.0)).owner == "explore.motor0"
    del state["cells"]["explore"]["held"]  # a checkpoint from before dwell
    old = stack(world, prototypes="points", hysteresis=0.0, dwell=2)[:2]
    old[1].restore(Fields(state, "sensor"))
    assert old[1].cells["explore"].held == 0


def test_the_context_level_hands_down_the_exact_gradient_of_xi():
    ctx = stack(UP, prototypes="bearing")[0]
    assert ctx._gradient is evaluation_gradient  # not the central differences of other kinds
    signal = through([ctx], (3.0, 4.0))
    assert signal.gradient() == evaluation_gradient((3.0, 4.0), *UP["explore"])
