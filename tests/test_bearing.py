"""The bearing sensor level: spatial gradient of XI and the prototype that fires for a heading."""

import math

import pytest

from cogarch.errors import ValidationError
from cogarch.evaluation import evaluation_gradient, extrapolated_evaluation
from cogarch.levels.context import Context, ContextParams
from cogarch.levels.motor import MotorLevel, MotorSettings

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


def _context(heading: float, sectors: int = 8) -> Context:
    params = ContextParams(prototypes="bearing", sectors=sectors)
    return Context(
        "explore",
        [(0.0, 10.0)],
        [1.0],
        params,
        lambda name: MotorLevel(MotorSettings(), name=name),
        lambda: heading,
    )


@pytest.mark.parametrize(
    ("heading", "expected"),
    [
        (math.pi / 2, (1.0, 0.0)),
        (0.0, (0.0, 1.0)),
        (math.pi, (0.0, -1.0)),
        (-math.pi / 2, (-1.0, 0.0)),
    ],
)
def test_bearing_is_the_rising_direction_in_the_body_frame(heading, expected):
    # the only point lies straight up (+y) from the origin
    assert _context(heading).bearing((0.0, 0.0)) == pytest.approx(expected, abs=1e-12)


def test_each_sector_owns_its_motor_map_and_the_nearest_fires():
    ahead = _context(math.pi / 2).motor((0.0, 0.0))
    left = _context(0.0)  # target at +90 degrees: the sector at angle 2*pi*2/8
    ids, _ = left.sensors.vectors()
    firing = left.motor((0.0, 0.0))
    node = next(n for n in ids if left.sensors.graph.nodes[n]["motor"] is firing)
    assert left.sensors.vector(node) == pytest.approx([0.0, 1.0], abs=1e-12)
    assert len({id(m) for m in left.motor_levels()}) == 8
    assert ahead is not firing


def test_bearing_mode_needs_a_heading():
    params = ContextParams(prototypes="bearing")
    with pytest.raises(ValidationError, match="bearing"):
        Context("explore", [(0.0, 10.0)], [1.0], params, lambda n: MotorLevel(MotorSettings()))


def test_hysteresis_keeps_the_firing_prototype_on_a_border():
    params = ContextParams(prototypes="points", hysteresis=0.5)
    ctx = Context(
        "explore",
        [(0.0, 0.0), (2.0, 0.0)],
        [1.0, 1.0],
        params,
        lambda name: MotorLevel(MotorSettings(), name=name),
    )
    first = ctx.motor((0.9, 0.0))  # nearer (0, 0)
    assert ctx.motor((1.1, 0.0)) is first  # (2, 0) nearer by 0.2 only: no switch
    second = ctx.motor((1.3, 0.0))  # nearer by 0.6 > 0.5: switch
    assert second is not first
    assert ctx.motor((0.9, 0.0)) is second  # and back only past the margin
    assert ctx.motor((0.7, 0.0)) is first
