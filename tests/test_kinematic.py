"""The kinematic differential drive: unicycle integration by hand, closure of circles, walls."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cogarch.bodies import KinematicBody, KinematicParams, Pose
from cogarch.core.errors import NonFiniteError, ValidationError


def _body(x=0.0, y=0.0, h=0.0, **params) -> KinematicBody:
    b = KinematicBody(KinematicParams(**params))
    b.reset(0, Pose(x, y, h))
    return b


def test_default_step_and_cycle_length():
    # full forward command moves max_step = 0.1 per 0.05 s cycle: 2 units/s
    b = KinematicBody()
    assert b.max_step == 0.1 and KinematicBody.cycle_seconds == 0.05


def test_reset_places_the_body_and_sense_is_the_position():
    b = _body(1.5, -2.0, 0.3)
    assert b.sense() == (1.5, -2.0)
    assert b.pose == Pose(1.5, -2.0, 0.3)


def test_straight_ahead_moves_max_step_per_cycle():
    b = _body()
    for _ in range(10):
        b.apply([1.0, 1.0])
    # v = (1 + 1)/2 * 0.1 = 0.1 per cycle; w = 0: ten cycles -> (1, 0)
    assert b.sense() == pytest.approx((1.0, 0.0), abs=1e-12)
    assert b.pose.heading == 0.0
    b = _body(h=math.pi / 2)
    b.apply([0.5, 0.5])  # v = 0.05 along +y
    assert b.sense() == pytest.approx((0.0, 0.05), abs=1e-12)
    b = _body()
    b.apply([-1.0, -1.0])  # backwards
    assert b.sense() == pytest.approx((-0.1, 0.0), abs=1e-12)


def test_spin_in_place():
    b = _body()
    b.apply([-1.0, 1.0])
    # v = 0; w = (1 - -1) * 0.1 / 0.5 = 0.4 rad per cycle, counter-clockwise
    assert b.sense() == (0.0, 0.0)
    assert b.pose.heading == pytest.approx(0.4)
    b.apply([1.0, -1.0])
    assert b.pose.heading == pytest.approx(0.0, abs=1e-15)


def test_arc_by_hand():
    b = _body()
    b.apply([0.5, 1.0])
    # v = 0.75 * 0.1 = 0.075; w = 0.5 * 0.1 / 0.5 = 0.1; midpoint heading 0.05
    # x = 0.075 cos 0.05 = 0.0749063; y = 0.075 sin 0.05 = 0.00374844; heading 0.1
    x, y = b.sense()
    assert x == pytest.approx(0.0749063, abs=1e-7)
    assert y == pytest.approx(0.00374844, abs=1e-8)
    assert b.pose.heading == pytest.approx(0.1)


def test_constant_arc_closes_a_polygon():
    # motor (0, 1): v = 0.05, w = 0.1 / track; track = 0.4 / pi gives w = 2 pi / 40 exactly:
    # after 40 cycles the body is back where it started, heading unchanged
    b = _body(2.0, 3.0, 1.0, track=0.4 / math.pi)
    points = []
    for _ in range(40):
        b.apply([0.0, 1.0])
        points.append(b.sense())
    assert b.sense() == pytest.approx((2.0, 3.0), abs=1e-9)
    assert math.remainder(b.pose.heading - 1.0, math.tau) == pytest.approx(0.0, abs=1e-9)
    # every chord has length v = 0.05 (the midpoint rule moves straight by v each cycle)
    for p, q in itertools.pairwise(points):
        assert math.dist(p, q) == pytest.approx(0.05, abs=1e-12)


def test_heading_stays_in_minus_pi_pi():
    b = _body()
    for _ in range(100):
        b.apply([-1.0, 1.0])
        assert -math.pi <= b.pose.heading <= math.pi


def test_reflects_off_the_walls():
    b = _body(0.95, 0.0, 0.0, bound=1.0)
    b.apply([1.0, 1.0])  # x = 1.05 -> 2 - 1.05 = 0.95, heading pi - 0 = pi
    assert b.sense() == pytest.approx((0.95, 0.0), abs=1e-12)
    assert abs(b.pose.heading) == pytest.approx(math.pi)
    b.apply([1.0, 1.0])  # now moving back: x = 0.85
    assert b.sense() == pytest.approx((0.85, 0.0), abs=1e-12)

    b = _body(0.0, 0.95, math.pi / 2, bound=1.0)
    b.apply([1.0, 1.0])  # y = 1.05 -> 0.95, heading -pi/2
    assert b.sense() == pytest.approx((0.0, 0.95), abs=1e-12)
    assert b.pose.heading == pytest.approx(-math.pi / 2)

    b = _body(-0.95, 0.0, math.pi, bound=1.0)
    b.apply([1.0, 1.0])  # x = -1.05 -> -2 + 1.05 = -0.95, heading pi - pi = 0
    assert b.sense() == pytest.approx((-0.95, 0.0), abs=1e-12)
    assert b.pose.heading == pytest.approx(0.0, abs=1e-12)


def test_unbounded_by_default():
    b = _body(9.95, 0.0)
    b.apply([1.0, 1.0])
    assert b.sense()[0] == pytest.approx(10.05)


@settings(max_examples=100, deadline=None)
@given(
    motors=st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=1, max_size=200),
    heading=st.floats(-math.pi, math.pi),
)
def test_bounded_body_never_leaves_the_square_and_never_exceeds_max_step(motors, heading):
    b = _body(0.0, 0.0, heading, bound=0.5, max_step=0.1)
    prev = b.sense()
    for m in motors:
        b.apply(m)
        x, y = b.sense()
        assert abs(x) <= 0.5 + 1e-12 and abs(y) <= 0.5 + 1e-12
        assert math.dist(prev, (x, y)) <= 0.1 + 1e-12  # reflection only shortens the displacement
        prev = (x, y)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"max_step": 0.0}, "body.max_step"), ({"track": -1.0}, "body.track"),
     ({"bound": -1.0}, "body.bound"), ({"max_step": math.nan}, "body.max_step")],
)
def test_invalid_geometry_is_refused(kwargs, name):
    with pytest.raises(ValidationError, match=name):
        KinematicParams(**kwargs)


def test_a_blow_up_names_what_and_when():
    # max_step is bounded, so the blow-ups come from commands far outside [-1, 1]
    body = KinematicBody(KinematicParams(max_step=1e6))
    body.reset(0, Pose(1.7e308, 0.0, 0.0))
    body.apply([0.0, 0.0])  # standing still: still finite
    with pytest.raises(NonFiniteError, match=r"position became non-finite .* 0\.10 s"):
        body.apply([1e302, 1e302])  # v = 1e308: 1.7e308 + 1e308 overflows
    body.reset(0, Pose(0.0, 0.0, 0.0))
    with pytest.raises(NonFiniteError, match=r"wheel speeds .* 0\.00 s"):
        body.apply([-1e303, 1e303])  # w = 2e309 / 0.5 overflows before any cos
