"""What `cogarch bench speed` times with the senses: the thesis agent in the thesis arena with
looks, its body reading the position, 16 range rays and 16 beacon bins for each look."""

from __future__ import annotations

from pathlib import Path

from cogarch.bench.speed import SENSES, _config
from cogarch.compose.build import build_runner
from cogarch.compose.config import load_world

WORLD_LOOKS = Path(__file__).resolve().parents[1] / "examples" / "world-looks.toml"


def test_the_senses_timed_are_the_position_16_rays_and_16_bins_of_each_of_three_looks() -> None:
    config = _config("kinematic", 100, 0, SENSES)
    runner = build_runner(config)
    runner.run(1)  # stops at the 100-cycle cap
    assert [s.kind for s in config.sensors] == ["position", "range", "beacons"]
    assert len(runner.sensor) == 2 + 16 + 3 * 16  # (x, y), the rays, blue red white x 16
    assert runner.sensor[:2] == tuple(runner.body.pose[:2])


def test_the_senses_are_timed_in_the_thesis_arena_with_looks_of_the_examples() -> None:
    world = load_world(WORLD_LOOKS)
    config = _config("kinematic", 100, 0, SENSES)
    looks = [((t.x, t.y), t.value, t.look) for t in config.world.targets]
    assert looks == [(tuple(t["at"]), t["value"], t["look"]) for t in world["targets"]]
    assert config.world.home_look == world["home_look"] and config.world.bounded
