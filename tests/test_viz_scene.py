"""The scene: walls only for a bounded world, and a view that keeps the robot near on the plane."""

from __future__ import annotations

import base64
import math
import re

import meshcat
import numpy as np
import umsgpack

from cogarch.viz.scene import COLORS, OfflineWindow, Scene, Snapshot
from cogarch.worlds.arena import Arena, Target


def arena(bounded: bool) -> Arena:
    return Arena((0.0, 0.0), (Target(6.0, 6.0, 1.0),), size=20.0, bounded=bounded)


def built(bounded: bool) -> tuple[Scene, str]:
    scene = Scene(arena(bounded))
    window = OfflineWindow()
    scene.build(meshcat.Visualizer(window=window))
    return scene, window.html()


def colours_of(page: str) -> set[int]:
    """The colour of every material the page's objects use."""
    found = set()
    for blob in re.findall(r'^"([A-Za-z0-9+/=]+)",?$', page, flags=re.M):
        command = umsgpack.unpackb(base64.b64decode(blob))
        if command.get("type") == "set_object":
            found |= {m["color"] for m in command["object"].get("materials", []) if "color" in m}
    return found


def test_only_a_bounded_world_is_drawn_with_a_rim() -> None:
    _, walled = built(bounded=True)
    _, plane = built(bounded=False)
    assert COLORS["rim"] in colours_of(walled)
    assert COLORS["rim"] not in colours_of(plane)
    assert COLORS["floor"] in colours_of(plane)


def robot_in_view(scene: Scene, x: float, y: float) -> tuple[float, float]:
    """Where the robot at (x, y) is drawn, relative to the view's centre."""
    places, _ = scene.state(Snapshot(cycle=0, pose=(x, y, 0.0)))
    wx, wy, _ = places["world"].position
    return x + wx, y + wy


def test_the_view_follows_the_robot_on_the_unbounded_plane() -> None:
    scene, _ = built(bounded=False)
    reach = 0.35 * 20.0
    assert robot_in_view(scene, 3.0, -2.0) == (3.0, -2.0)  # near home: the view is still
    rng = np.random.default_rng(5)
    x = y = 0.0
    for _ in range(500):  # a walk that ends far from home
        x, y = x + rng.normal(0.4, 1.0), y + rng.normal(-0.2, 1.0)
        dx, dy = robot_in_view(scene, x, y)
        assert abs(dx) <= reach + 0.01 and abs(dy) <= reach + 0.01, (x, y, dx, dy)
    assert math.hypot(x, y) > 100
    before = robot_in_view(scene, x, y)
    assert robot_in_view(scene, x - 1.0, y) == (before[0] - 1.0, before[1])  # back a bit: still


def test_a_bounded_world_stays_put() -> None:
    scene, _ = built(bounded=True)
    places, _ = scene.state(Snapshot(cycle=0, pose=(9.0, 9.0, 0.0)))
    assert "world" not in places and places["world/robot"].position[:2] == (9.0, 9.0)


def test_object_ids_are_the_same_for_the_same_scene_and_not_uuid1() -> None:
    ids = []
    for _ in range(2):
        _, page = built(bounded=False)
        ids.append(re.findall(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}",
                              " ".join(str(umsgpack.unpackb(base64.b64decode(b)))
                                       for b in re.findall(r'^"([A-Za-z0-9+/=]+)",?$', page,
                                                           flags=re.M))))
    assert ids[0] == ids[1] and len(ids[0]) > 10
    assert all(i[14] == "5" for i in ids[0])  # the version nibble: name-based, not time + MAC


class PlainWorld:
    """A world with only the required members: no size, no bounded (both optional)."""

    home = (0.0, 0.0)
    targets = (Target(3.0, -4.0, 1.0),)
    radius = 1.0


def test_a_world_without_size_or_bounded_is_drawn_on_the_open_plane() -> None:
    scene = Scene(PlainWorld())  # type: ignore[arg-type]
    assert scene.size == 16.0  # the target's reach, 4, plus four radii, on each side
    assert scene.half == 8.0 and not scene.bounded
    window = OfflineWindow()
    scene.build(meshcat.Visualizer(window=window))
    assert COLORS["rim"] not in colours_of(window.html())
