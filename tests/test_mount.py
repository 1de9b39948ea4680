"""The sensor mount: a body that senses the point ahead of its axle; tasks judged at the chassis."""

import math

import pytest

from cogarch.bodies import KinematicBody, Pose
from cogarch.bodies.mount import SensorMount
from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.core.errors import ConfigError, ValidationError


def test_senses_the_point_ahead_of_the_axle():
    body = SensorMount(KinematicBody(), 2.0)
    body.reset(0, Pose(1.0, -1.0, math.pi / 2))
    assert body.sense() == pytest.approx((1.0, 1.0))  # 2 units along +y
    assert body.pose == Pose(1.0, -1.0, math.pi / 2)
    body.apply([-1.0, 1.0])  # spin on the spot: 2 * 0.1 / 0.5 = 0.4 rad to the left
    x, y = body.sense()
    assert (x, y) == pytest.approx(
        (1.0 + 2 * math.cos(math.pi / 2 + 0.4), -1.0 + 2 * math.sin(math.pi / 2 + 0.4))
    )
    assert body.pose[:2] == pytest.approx((1.0, -1.0))


@pytest.mark.parametrize("bad", [-1.0, float("nan"), "far", True])
def test_bad_offset_names_the_key(bad):
    with pytest.raises(ConfigError, match=r"body\.sensor_offset"):
        load_config(
            None, ['body.kind="kinematic"', f"body.sensor_offset={bad!r}".replace("'", '"')]
        )
    with pytest.raises(ValidationError, match=r"body\.sensor_offset"):
        SensorMount(KinematicBody(), bad if isinstance(bad, float) else -1.0)


def test_runs_with_a_mount_and_counts_tasks_at_the_chassis():
    config = load_config(
        None, ['body.kind="kinematic"', "body.sensor_offset=0.5", "run.iterations=1"]
    )
    runner = build_runner(config)
    assert isinstance(runner.body, SensorMount)
    result = runner.run(1)
    assert result.completed
    hx, hy = config.world.home
    x, y, _ = runner.body.pose  # the last iteration ended with the chassis at home's edge
    assert math.hypot(x - hx, y - hy) <= config.world.radius
