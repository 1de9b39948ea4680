"""Plane geometry and shortest paths, against distances worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.worlds.geometry import (
    Box,
    Scene,
    distance_to_boxes,
    grown,
    points_in_boxes,
    points_in_polygons,
    ray_boxes,
    ray_walls,
    segments_hit_boxes,
)
from cogarch.worlds.paths import Planner

T = math.tan(math.pi / 8)  # where an octagon grown by r turns: r * tan(22.5 deg) from a corner


def test_a_ray_meets_a_box_face_at_its_distance() -> None:
    box = [Box(5.0, 0.0, 2.0, 2.0)]  # faces at x = 4 and 6, y = -1 and 1
    got = ray_boxes((0.0, 0.0), np.array([0.0, math.pi / 2, math.pi]), box)
    assert got[0] == pytest.approx(4.0, abs=1e-12)
    assert got[1] == math.inf and got[2] == math.inf
    # from (0, 0.5) at atan(0.5 / 4) below the axis: the face x = 4 at y = 0
    assert ray_boxes((0.0, 0.5), np.array([-math.atan2(0.5, 4.0)]), box)[0] == pytest.approx(
        math.hypot(4.0, 0.5), abs=1e-12)


def test_a_turned_box_is_met_at_its_corner_or_its_turned_face() -> None:
    diamond = [Box(5.0, 0.0, 2.0, 2.0, 45.0)]  # a corner points at the origin, sqrt 2 from centre
    assert ray_boxes((0.0, 0.0), np.array([0.0]), diamond)[0] == pytest.approx(
        5.0 - math.sqrt(2.0), abs=1e-12)
    upright = [Box(0.0, 3.0, 4.0, 2.0, 90.0)]  # 4 long along y once turned: faces y = 1 and 5
    assert ray_boxes((0.0, 0.0), np.array([math.pi / 2]), upright)[0] == pytest.approx(
        1.0, abs=1e-12)
    assert ray_boxes((1.5, 0.0), np.array([math.pi / 2]), upright)[0] == math.inf  # x = 1.5 > 1
    # through a corner exactly: the corner (4, 1) of the box at (5, 0) from (0, -3)
    corner = ray_boxes((0.0, -3.0), np.array([math.atan2(4.0, 4.0)]), [Box(5.0, 0.0, 2.0, 2.0)])
    assert corner[0] == pytest.approx(math.hypot(4.0, 4.0))


def test_a_ray_from_inside_a_box_meets_the_side_it_leaves_by_and_the_nearest_box_wins() -> None:
    boxes = [Box(0.0, 0.0, 2.0, 2.0), Box(3.0, 0.0, 1.0, 1.0), Box(7.0, 0.0, 1.0, 1.0)]
    assert ray_boxes((0.0, 0.5), np.array([0.0]), boxes)[0] == pytest.approx(1.0)
    assert ray_boxes((1.5, 0.0), np.array([0.0]), boxes)[0] == pytest.approx(1.0)  # x = 2.5
    assert ray_boxes((1.5, 0.0), np.array([math.pi]), boxes)[0] == pytest.approx(0.5)  # x = 1


def test_rays_meet_the_walls_of_a_square() -> None:
    got = ray_walls((2.0, 1.0), np.array([0.0, math.pi / 2, math.pi / 4, math.pi]), 10.0)
    assert got == pytest.approx([8.0, 9.0, 8.0 * math.sqrt(2.0), 12.0], abs=1e-9)
    assert ray_walls((11.0, 0.0), np.array([0.0, math.pi]), 10.0).tolist() == [math.inf, 1.0]


def test_points_in_boxes_and_their_distance() -> None:
    box = [Box(0.0, 0.0, 2.0, 2.0, 30.0)]
    inside = points_in_boxes(np.array([[0.0, 0.0], [0.9, 0.0], [1.3, 0.0]]), box)
    assert inside[:, 0].tolist() == [True, True, False]  # 1.3 > 1/cos 30 = 1.155: out
    dist, near = distance_to_boxes(np.array([[3.0, 4.0]]), [Box(0.0, 0.0, 2.0, 2.0)])
    assert dist[0, 0] == pytest.approx(math.hypot(2.0, 3.0))
    assert near[0, 0] == pytest.approx([1.0, 1.0])


def test_a_segment_through_a_box_hits_it_one_along_its_side_does_not() -> None:
    box = [Box(0.0, 0.0, 2.0, 2.0)]
    a = np.array([[-3.0, 0.0], [-3.0, 1.0], [-3.0, 2.0], [-3.0, -3.0]])
    b = np.array([[3.0, 0.0], [3.0, 1.0], [3.0, 2.0], [-0.5, 0.0]])
    assert segments_hit_boxes(a, b, box, eps=1e-9).tolist() == [True, False, False, True]


def test_the_grown_octagon_holds_the_box_swept_by_the_disc() -> None:
    box = Box(1.0, -2.0, 3.0, 1.0, 20.0)
    r = 0.4
    octagon = grown([box], r)
    corners = box.corners()
    angles = np.linspace(0.0, 2.0 * math.pi, 90, endpoint=False)
    ring = (corners[:, None, :] + r * np.stack([np.cos(angles), np.sin(angles)], 1)[None])
    dist, _ = distance_to_boxes(ring.reshape(-1, 2), [box])
    swept = ring.reshape(-1, 2)[dist[:, 0] >= r - 1e-12]  # the rounded corners' outer arcs
    assert points_in_polygons(swept, octagon, eps=-1e-9).all()
    assert not points_in_polygons(np.array([[1.0 + 10.0, -2.0]]), octagon).any()


def test_the_shortest_path_round_one_box_as_worked_out_by_hand() -> None:
    # box 2 x 2 at the origin, from (-5, 0) to (5, 0): over the top corners (+-1, 1)
    point = Planner([Box(0.0, 0.0, 2.0, 2.0)], 0.0).path((-5.0, 0.0), (5.0, 0.0), 0.0)
    assert point is not None
    assert point.length == pytest.approx(2.0 * math.hypot(4.0, 1.0) + 2.0, abs=1e-9)
    # a disc of radius 0.5: the octagon's top side at y = 1.5 from x = -(1 + 0.5 T) to 1 + 0.5 T;
    # the goal a disc of radius 1 around (5, 0): the path stops 1 short of its centre
    disc = Planner([Box(0.0, 0.0, 2.0, 2.0)], 0.5).path((-5.0, 0.0), (5.0, 0.0), 1.0)
    assert disc is not None
    c = 1.0 + 0.5 * T
    assert disc.length == pytest.approx(2.0 * math.hypot(5.0 - c, 1.5) + 2.0 * c - 1.0, abs=1e-9)
    assert math.dist(disc.end, (5.0, 0.0)) == pytest.approx(1.0)
    assert disc.points[1] == pytest.approx((-c, 1.5))


def test_a_path_in_the_open_is_straight_and_a_closed_room_has_none() -> None:
    planner = Planner([Box(0.0, 5.0, 2.0, 2.0)], 0.3)
    straight = planner.path((-4.0, 0.0), (4.0, 0.0), 1.0)
    assert straight is not None and straight.length == pytest.approx(7.0)
    walls = [Box(0.0, 3.0, 8.0, 0.5), Box(0.0, -3.0, 8.0, 0.5), Box(3.0, 0.0, 0.5, 8.0),
             Box(-3.0, 0.0, 0.5, 8.0)]
    assert Planner(walls, 0.3).path((0.0, 0.0), (6.0, 0.0), 1.0) is None
    assert Planner(walls, 0.3).path((0.0, 0.0), (1.0, 1.0), 0.5) is not None


def test_a_door_narrower_than_the_robot_closes_the_way() -> None:
    # a wall at x = 0 with a door from y = -1 to y = 1 (2 wide), in a square of half 5
    wall = [Box(0.0, 3.0, 0.4, 4.0), Box(0.0, -3.0, 0.4, 4.0)]
    assert Planner(wall, 0.9, half=5.0).path((-3.0, 0.0), (3.0, 4.0), 0.5) is not None
    assert Planner(wall, 1.1, half=5.0).path((-3.0, 0.0), (3.0, 4.0), 0.5) is None


def test_a_start_touching_an_obstacle_leaves_it_first() -> None:
    planner = Planner([Box(0.0, 0.0, 2.0, 2.0)], 0.5)
    path = planner.path((-1.2, 0.0), (-5.0, 0.0), 0.0)  # 0.2 from the face, inside the octagon
    assert path is not None and path.length == pytest.approx(3.8, abs=1e-6)


def test_the_scene_gives_each_obstacle_and_wall_its_nearest_point() -> None:
    scene = Scene((Box(0.0, 0.0, 2.0, 2.0),), 10.0)
    rows = scene.nearest(3.0, 0.0)
    assert rows[0] == pytest.approx((2.0, 1.0, 0.0))
    assert rows[1:] == [(7.0, 10.0, 0.0), (10.0, 3.0, 10.0), (13.0, -10.0, 0.0),
                        (10.0, 3.0, -10.0)]
    got = scene.ray((3.0, 0.0), np.array([0.0, math.pi]))
    assert got.tolist() == pytest.approx([7.0, 2.0])
