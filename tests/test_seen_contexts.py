"""Contexts over what is seen: the beacons placed back around the robot, each look's value
learned from the feedback that came with it, XI over the things seen (docs/model.md)."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from moved_world import moved_world

from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.core.errors import ConfigError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.seen_contexts import SeenContexts, SeenContextsParams, SeenReadings
from cogarch.levels.signal import HIDDEN, Feedback, Percept, Signal
from cogarch.run.observers import Observer
from cogarch.sensors.beacons import BeaconsParams, BeaconsSensor
from cogarch.sensors.seen import Locating, Seen
from cogarch.testing import check_level
from cogarch.worlds.arena import Arena

TARGETS = [{"at": [6.0, 0.0], "value": 1.0, "look": "blue"},
           {"at": [0.0, -5.0], "value": -1.0, "look": "red"}]


NONE = Feedback(HIDDEN)
"""A cycle without feedback."""


def _world(targets: list[dict] = TARGETS) -> Arena:
    return Arena.from_mapping({"home": [0.0, 0.0], "home_look": "white", "size": 40.0,
                               "targets": targets})


def _pose(x: float, y: float, degrees: float) -> SimpleNamespace:
    return SimpleNamespace(pose=(x, y, math.radians(degrees)))


def _one_blue(at: tuple[float, float]) -> Arena:
    return _world([{"at": list(at), "value": 1.0, "look": "blue"}])


@pytest.mark.parametrize("frame", ["robot", "compass"])
def test_a_thing_in_a_sector_is_placed_at_its_distance_on_the_sector_centre(frame: str) -> None:
    # The robot at (1, 2) heading 30 degrees; the thing 3 away at 75 degrees (world), which
    # is 45 degrees from straight ahead: bin 2 of 16 in the robot's frame, centred on 45
    # (so placed exactly), and in the compass frame 75 degrees, in bin 3 (centre 67.5).
    thing = (1.0 + 3.0 * math.cos(math.radians(75.0)), 2.0 + 3.0 * math.sin(math.radians(75.0)))
    sensor = BeaconsSensor(BeaconsParams(max_range=30.0, looks=("blue",), frame=frame),
                           world=_one_blue(thing))
    readings = sensor.read(_pose(1.0, 2.0, 30.0))
    seen = sensor.locate(readings, math.radians(30.0))
    centre = 75.0 if frame == "robot" else 67.5
    assert len(seen) == 1 and seen[0].look == "blue"
    assert seen[0].dx == pytest.approx(3.0 * math.cos(math.radians(centre)))
    assert seen[0].dy == pytest.approx(3.0 * math.sin(math.radians(centre)))


def test_linear_bins_give_a_lone_thing_back_exactly_in_either_frame() -> None:
    # 50 degrees from straight ahead lies between the centres 45 and 67.5: 7/9 of the
    # nearness in bin 2, 2/9 in bin 3; together they give back the distance and bearing.
    for frame in ("robot", "compass"):
        thing = (-2.0 + 7.0 * math.cos(math.radians(-70.0)),
                 4.0 + 7.0 * math.sin(math.radians(-70.0)))
        sensor = BeaconsSensor(BeaconsParams(max_range=20.0, spread="linear", frame=frame),
                               world=_one_blue(thing))
        readings = sensor.read(_pose(-2.0, 4.0, -120.0))
        blue = readings[sensor.looks.index("blue") * 16:][:16]
        if frame == "robot":
            assert blue[2] == pytest.approx(0.65 * 7.0 / 9.0)
            assert blue[3] == pytest.approx(0.65 * 2.0 / 9.0)
        (seen,) = [s for s in sensor.locate(readings, math.radians(-120.0)) if s.look == "blue"]
        assert (seen.dx, seen.dy) == pytest.approx(
            (7.0 * math.cos(math.radians(-70.0)), 7.0 * math.sin(math.radians(-70.0))))


def test_the_beacons_sensor_declares_that_it_locates() -> None:
    assert isinstance(BeaconsSensor(world=_world()), Locating)


def _level(**readings: float) -> tuple[SeenContexts, BeaconsSensor]:
    world = _world()
    sensor = BeaconsSensor(BeaconsParams(max_range=30.0), world=world)
    level = SeenContexts(SeenContextsParams(SeenReadings(**readings)), world=world,
                         sensors=(("beacons", sensor),))
    return level, sensor


def _step(level: SeenContexts, sensor: BeaconsSensor, pose: tuple[float, float, float],
          feedback: Feedback = NONE) -> Signal:
    readings = tuple(sensor.read(_pose(*pose)))
    percept = Percept(readings, {"sensor": readings, "sensors.beacons": readings,
                                 "heading": (math.radians(pose[2]),)}, None)
    return level.step(Signal(percept, feedback), RandomStream(0))


def test_contexts_are_named_for_the_looks_and_the_first_is_start() -> None:
    level, _ = _level()
    assert level.owners() == ["start", "after-blue", "after-red", "after-white"]


def test_the_evaluation_is_xi_over_the_things_seen_with_the_contexts_values() -> None:
    # From (2, 0), heading 0: blue 4 ahead and white (home) 2 behind, each on a bin centre;
    # red at distance sqrt(29) (on its bin's centre, not its bearing). In the start context
    # every look is worth curiosity 0.5 (none learned): XI = 0.5/5 + 0.5/(1+sqrt 29) + 0.5/3.
    level, sensor = _level(curiosity=0.5, novelty=0.0)
    signal = _step(level, sensor, (2.0, 0.0, 0.0))
    seen = {s.look: math.hypot(s.dx, s.dy) for s in level.seen(signal.percept)}
    assert seen["blue"] == pytest.approx(4.0) and seen["white"] == pytest.approx(2.0)
    red = seen["red"]  # on the centre of its bin, at the true distance
    assert red == pytest.approx(math.sqrt(29.0))
    assert signal.context == "start"
    assert signal.evaluation == pytest.approx(0.5 / 5.0 + 0.5 / (1.0 + red) + 0.5 / 3.0)
    # The gradient: d/dp of value / (1 + |t - p|) is value (t - p) / (|t - p| (1 + |t - p|)^2).
    gx = 0.5 * 4.0 / (4.0 * 25.0) + 0.5 * -2.0 / (2.0 * 9.0)
    assert signal.gradient()[0] == pytest.approx(gx + sum(
        0.5 * s.dx / (red * (1.0 + red) ** 2) for s in level.seen(signal.percept)
        if s.look == "red"))


def test_feedback_teaches_the_nearest_look_and_recalls_the_context_after_it() -> None:
    level, sensor = _level(novelty=0.0)
    _step(level, sensor, (5.5, 0.0, 0.0))
    signal = _step(level, sensor, (5.5, 0.0, 0.0), Feedback(HIDDEN, 1.0, HIDDEN))
    assert level.contexts["start"].learned == {"blue": 1.0}
    assert signal.context == "after-blue" and signal.delta == 0.0  # a new context: no change
    # The start context knows a good look: the others are worth nothing there now.
    assert [level.contexts["start"].value(look) for look in ("blue", "red", "white")] == [
        1.0, 0.0, 0.0]
    # Feedback a learned look explains (within learn_tolerance) changes nothing; further off,
    # the look takes the new value.
    level._active = "start"
    _step(level, sensor, (5.5, 0.0, 0.0), Feedback(HIDDEN, 0.8, HIDDEN))
    assert level.contexts["start"].learned == {"blue": 1.0}
    level._active = "start"
    _step(level, sensor, (5.5, 0.0, 0.0), Feedback(HIDDEN, -0.2, HIDDEN))
    assert level.contexts["start"].learned == {"blue": -0.2}


def test_an_unlearned_look_tires_near_its_thing_and_the_search_starts_again() -> None:
    # At home (white within near = 1), white loses 0.1 a cycle; blue and red, far, keep
    # 0.3. Standing still while the values change gives no change of evaluation: the
    # change is the robot's doing only.
    level, sensor = _level(curiosity=0.3, novelty=0.1, near=1.0)
    deltas = [_step(level, sensor, (0.5, 0.0, 0.0)).delta for _ in range(3)]
    start = level.contexts["start"]
    assert start.pull == pytest.approx({"blue": 0.3, "red": 0.3, "white": 0.0})
    assert deltas == [0.0, 0.0, 0.0]
    # Now sit by blue and red too: once every unlearned look is spent, all come back.
    start.pull.update(blue=0.1, red=0.0, white=0.0)
    _step(level, sensor, (5.5, 0.0, 0.0))
    assert start.pull == {"blue": 0.3, "red": 0.3, "white": 0.3}


def test_the_change_of_evaluation_is_the_motion_of_the_robot() -> None:
    level, sensor = _level(novelty=0.0)
    first = _step(level, sensor, (2.0, 0.0, 0.0))
    second = _step(level, sensor, (2.1, 0.0, 0.0))
    # Every look worth 0.5: blue 4 -> 3.9, white 2 -> 2.1, red sqrt(29) -> sqrt(2.1^2 + 25).
    by_hand = 0.5 * (1 / 4.9 - 1 / 5 + 1 / 3.1 - 1 / 3
                     + 1 / (1 + math.hypot(2.1, 5.0)) - 1 / (1 + math.sqrt(29.0)))
    assert second.delta == pytest.approx(by_hand)
    assert second.delta == pytest.approx(second.evaluation - first.evaluation)
    assert first.delta == 0.0  # the first cycle has nothing to change from


def test_a_percept_without_a_heading_is_refused_naming_the_level() -> None:
    level, sensor = _level()
    readings = tuple(sensor.read(_pose(1.0, 0.0, 0.0)))
    percept = Percept(readings, {"sensor": readings, "sensors.beacons": readings}, None)
    with pytest.raises(ValidationError) as info:
        level.step(Signal(percept, NONE), RandomStream(0))
    assert str(info.value) == (
        "levels.context: kind 'seen-contexts' turns what the sensors see into the compass "
        "frame by the body's heading, and the percept has no heading channel")


def test_a_body_without_a_locating_sensor_is_refused_naming_the_level() -> None:
    with pytest.raises(ConfigError) as info:
        SeenContexts(world=_world(), sensors=())
    assert str(info.value) == (
        "levels.context: kind 'seen-contexts' evaluates the things a sensor sees, and "
        'body.sensors declares no sensor that places them (add { kind = "beacons" })')


def test_seen_contexts_pass_the_level_conformance_kit() -> None:
    check_level(SeenContexts, settings=('levels.context={kind = "seen-contexts"}',
                                        *SeenContexts.select_with[1::2]))


def test_seen_contexts_resume_from_their_state() -> None:
    level, sensor = _level(novelty=0.05)
    for x in (5.5, 5.6, 5.5):
        _step(level, sensor, (x, 0.0, 0.0))
    _step(level, sensor, (5.5, 0.0, 0.0), Feedback(HIDDEN, 1.0, HIDDEN))
    again, _ = _level(novelty=0.05)
    again.restore(Fields(level.state(), "level"))
    assert again.state() == level.state()
    a, b = (_step(lv, sensor, (5.0, 1.0, 10.0)) for lv in (level, again))
    assert (a.context, a.evaluation, a.delta) == (b.context, b.evaluation, b.delta)


def test_seen_things_are_plain_named_tuples() -> None:
    assert Seen("blue", 1.0, 2.0) == ("blue", 1.0, 2.0)


def test_the_egocentric_file_senses_no_position_and_runs() -> None:
    config = load_config("examples/egocentric.toml", ["body.kind=kinematic", "run.max_cycles=50"])
    assert [s.kind for s in config.sensors] == ["beacons"]
    assert config.world.position_visible is False and config.world.task_visible is False


class _Motors(Observer):
    """Every cycle's motor command and every phase end of a run."""

    def __init__(self) -> None:
        self.motors: list[tuple[float, ...]] = []
        self.phases = 0

    def on_cycle(self, cycle: Any) -> None:
        self.motors.append(tuple(cycle.motor))

    def on_phase(self, end: Any) -> None:
        self.phases += 1


def _motors(moved: tuple[float, float], seed: int, cycles: int) -> _Motors:
    config = load_config("examples/egocentric.toml", ["body.kind=kinematic",
                                                      f"run.max_cycles={cycles}",
                                                      *moved_world(*moved)])
    seen = _Motors()
    build_runner(config, seed=seed, observers=[seen]).run(50)
    return seen


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_moving_the_whole_world_leaves_what_the_egocentric_agent_does_unchanged(seed: int
                                                                               ) -> None:
    # Every reading is a difference of coordinates: in the box-walled arena moved by
    # (37.5, -12.25) or (-64, 128) the agent drives the same, phase ends and learning
    # included, up to the rounding of the larger coordinates. The run is chaotic: that
    # rounding passes 1e-6 in the motor commands after 522-1,171 cycles on seeds 0-2, and
    # from there the runs are as different as two seeds (docs/results.md), so 500 cycles
    # are compared. A position leaking into any level would differ from the first cycles.
    here = _motors((0.0, 0.0), seed, 500)
    assert here.phases >= 1 and len(here.motors) == 500
    for moved in ((37.5, -12.25), (-64.0, 128.0)):
        there = _motors(moved, seed, 500)
        assert there.phases == here.phases
        assert max(abs(a - b) for u, v in zip(here.motors, there.motors, strict=True)
                   for a, b in zip(u, v, strict=True)) < 1e-6


@pytest.mark.slow
def test_the_egocentric_agent_resumes_bit_identically(tmp_path: Path) -> None:
    from test_resume import _differing, _resume, _summary

    from cogarch.compose.session import run_session
    from cogarch.viz.outputs import run_outputs

    def run(out: Path, iterations: int) -> None:
        run_session(Path("examples/egocentric.toml"), body="kinematic", iterations=iterations,
                    seed=1, out=out, progress=False, outputs=run_outputs)

    straight, part = tmp_path / "straight", tmp_path / "part"
    run(straight, 4)
    run(part, 2)
    _resume(part, iterations=4)
    assert _differing(part, straight) == []
    assert _summary(part) == _summary(straight)


def test_readings_within_the_noise_of_nothing_place_no_thing() -> None:
    # Gaussian noise of 0.01: a reading up to 0.03 may be noise on an empty bin, so it
    # places nothing; the thing's own bin (nearness 0.9) is placed.
    sensor = BeaconsSensor(BeaconsParams(max_range=30.0, looks=("blue",), noise="gaussian",
                                         noise_scale=0.01), world=_one_blue((3.0, 0.0)))
    readings = [0.9] + [0.03, 0.02, 0.031] + [0.0] * 12
    seen = sensor.locate(readings, 0.0)
    first, other = seen  # the 0.031 bin too, just above three standard deviations
    assert (first.look, round(first.dx, 9), round(first.dy, 9)) == ("blue", 3.0, 0.0)
    assert other.look == "blue" and math.hypot(other.dx, other.dy) == pytest.approx(30 * 0.969)


def test_steady_counts_the_change_only_over_things_seen_in_both_cycles() -> None:
    # Last cycle a blue thing 3 ahead; now it is 2.9 ahead and a second blue thing has come
    # into its own bin, 5 behind. Blue is learned +1. By hand, XI's 1 / (1 + d):
    #   steady 1.5: only the pair (3 -> 2.9) counts: 1/3.9 - 1/4 = 0.0064103
    #   steady 0 (every thing of both cycles): 1/3.9 + 1/6 - 1/4 = 0.1730769
    def change(steady: float) -> float:
        level, _ = _level(steady=steady)
        level.contexts[level._active].learned["blue"] = 1.0
        level._last = [Seen("blue", 3.0, 0.0)]
        level.seen = lambda percept, heading=None: [  # type: ignore[method-assign]
            Seen("blue", 2.9, 0.0), Seen("blue", -5.0, 0.0)]
        percept = Percept((), {"heading": (0.0,)}, None)
        return level.step(Signal(percept, NONE), RandomStream(0)).delta

    assert change(1.5) == pytest.approx(1 / 3.9 - 1 / 4)
    assert change(0.0) == pytest.approx(1 / 3.9 + 1 / 6 - 1 / 4)
    # a thing that jumped farther than steady (a bin's turn) is left out of the change
    assert change(0.05) == 0.0
