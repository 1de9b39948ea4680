"""The learned map on a robot's senses (examples/egocentric-learned-map.toml): all three
levels learned from range rays and beacons, no position anywhere in its input; the learned
levels sized by the declared sensors before the run."""

from __future__ import annotations

from pathlib import Path

import pytest
from moved_world import moved_world

from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.core.errors import CogarchError, ValidationError
from cogarch.core.rng import RandomStream
from cogarch.levels.learned_contexts import LearnedContexts
from cogarch.levels.learned_sensor import LearnedSensor
from cogarch.levels.signal import HIDDEN, Feedback, Percept, Signal

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EGOCENTRIC = EXAMPLES / "egocentric-learned-map.toml"
KINEMATIC = ["body.kind=kinematic", "run.max_cycles=30"]

SENSED = 16 + 3 * 16
"""16 range rays, then 16 beacon bins for each of the world's looks (blue, red, white)."""


def test_the_egocentric_agent_runs_sized_by_its_sensors_and_never_sees_the_position() -> None:
    config = load_config(EGOCENTRIC, KINEMATIC)
    assert [s.kind for s in config.sensors] == ["range", "beacons"]
    runner = build_runner(config)
    seen: list[Percept] = []
    step = runner.controller.step

    def watched(percept: Percept, feedback: Feedback) -> object:
        seen.append(percept)
        return step(percept, feedback)

    runner.controller.step = watched
    result = runner.run(1)
    assert result.cycles == 30 and len(seen) == 30  # the cycle cap, every cycle sensed
    assert all(p.pose is None and p.channel("position") is None for p in seen)
    assert {len(p.sensor) for p in seen} == {SENSED}
    context, sensor, _ = runner.controller.levels
    assert isinstance(context, LearnedContexts) and isinstance(sensor, LearnedSensor)
    assert context.dim == sensor.sensor_dim == SENSED
    # sensed: the sensor vector, the heading's (cos, sin), the recalled sensor vector
    assert sensor.cells["all"].map.dim == SENSED + 2 + SENSED


def test_without_declared_sensors_the_learned_levels_take_the_world_points_length() -> None:
    runner = build_runner(load_config(EXAMPLES / "learned.toml", KINEMATIC))
    context, sensor, _ = runner.controller.levels
    assert context.dim == sensor.sensor_dim == 2
    signal = Signal(Percept((1.0, 2.0, 3.0), {"heading": (0.0,)}), Feedback(HIDDEN))
    with pytest.raises(ValidationError) as info:
        context.step(signal, RandomStream(0))
    assert str(info.value) == ("levels.context: the body senses 3 values and the world's "
                               "evaluated points have 2")


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ('levels.context={kind = "hand-made-contexts"}',
         "levels.context: kind 'hand-made-contexts' needs the position (it evaluates the "
         "position among the world's points), and world.position_visible = false hides it"),
        ('body.sensors=[{kind = "range"}, {kind = "position"}]',
         "body.sensors[1].kind: 'position' senses the position, which world.position_visible = "
         "false hides"),
    ],
)
def test_a_stack_that_needs_the_position_is_refused_in_the_egocentric_file(
        setting: str, message: str) -> None:
    with pytest.raises(CogarchError) as info:
        load_config(EGOCENTRIC, [*KINEMATIC, setting])
    assert str(info.value) == message


def _stream(agent: Path, moved: tuple[float, float], cycles: int) -> list[tuple[float, ...]]:
    """The sensor vector of each cycle of a run of ``agent`` in the moved world."""
    config = load_config(agent, ["body.kind=kinematic", f"run.max_cycles={cycles}",
                                 *moved_world(*moved)])
    runner = build_runner(config)
    seen: list[tuple[float, ...]] = []
    step = runner.controller.step

    def watched(percept: Percept, feedback: Feedback) -> object:
        seen.append(percept.sensor)
        return step(percept, feedback)

    runner.controller.step = watched
    runner.run(1)
    return seen


def test_moving_the_whole_world_leaves_what_the_egocentric_agent_senses_and_does_unchanged(
        ) -> None:
    # The same seed in the world moved by (37.5, -12.25): every reading is a difference of
    # coordinates, so the two runs sense (and so do) the same, up to the rounding of the
    # larger coordinates (1e-11 near home at the start). The run is chaotic: that rounding
    # grows about a thousandfold in 50 cycles (past 1e-6 after about 150 cycles for moves of
    # (37.5, -12.25), (-64, 128) and (3, 5)), so 100 cycles are compared. A reading that
    # leaked the position would differ by the move from the first cycle on, as the
    # positional agent's does.
    here, there = (_stream(EGOCENTRIC, moved, 100) for moved in ((0.0, 0.0), (37.5, -12.25)))
    assert len(here) == len(there) == 100
    assert max(abs(a - b) for u, v in zip(here, there, strict=True)
               for a, b in zip(u, v, strict=True)) < 1e-6
    positional = [_stream(EXAMPLES / "learned.toml", moved, 1)[0]
                  for moved in ((0.0, 0.0), (37.5, -12.25))]
    assert positional == [(0.0, 0.0), (37.5, -12.25)]
