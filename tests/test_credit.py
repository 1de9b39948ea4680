"""Credit readings beyond the thesis: advantage gain, actuated probes, settling in, handovers."""

from __future__ import annotations

import math

import pytest
from stack_helpers import percept, stack, through

from cogarch.bodies.base import Pose
from cogarch.bodies.dart import DartBody
from cogarch.bodies.kinematic import KinematicBody
from cogarch.core.errors import ValidationError
from cogarch.core.rng import RandomStream
from cogarch.levels.agent import Agent
from cogarch.levels.lag import THESIS
from cogarch.levels.motor import MotorMap, MotorParams, MotorSettings
from cogarch.levels.motor_maps import MotorMaps
from cogarch.levels.older_motor_keys import LAG_KEYS
from cogarch.levels.signal import Feedback, Signal
from cogarch.model.advantage import Advantage, AdvantageParams


def test_advantage_by_hand():
    adv = Advantage(AdvantageParams(scale=1.0, rate=0.5))
    # change 1: mean 0.5, var 0.5 * 0.5^2 = 0.125; (1 - 0.5) / 0.35355 = 1.414 -> limited to 1
    assert adv.gain(1.0) == 1.0
    # change 0: mean 0.25, var 0.125 + 0.5 (0.0625 - 0.125) = 0.09375; -0.25 / 0.30619 = -0.8165
    assert adv.gain(0.0) == pytest.approx(-0.81650, abs=1e-5)
    assert (adv.mean, adv.var) == pytest.approx((0.25, 0.09375))


def test_advantage_scale_multiplies_the_score():
    adv = Advantage(AdvantageParams(scale=0.3, rate=0.5))
    adv.gain(1.0)
    assert adv.gain(0.0) == pytest.approx(0.3 * -0.81650, abs=1e-5)


def test_away_limits_only_a_step_away_from_a_probe():
    adv = Advantage(AdvantageParams(scale=1.0, rate=0.5, away=0.25))
    assert adv.gain(1.0) == 1.0  # towards a good probe: limited to 1 as before
    assert adv.gain(0.0) == -0.25  # -0.8165 (by hand above) limited to -away


def _level(**motor) -> MotorMap:
    lag = {k: motor.pop(k) for k in LAG_KEYS if k in motor}  # the follow lag's, if any
    if lag:
        motor["lag"] = {**THESIS.to_dict(), "kind": "follow", **lag}
    settings = MotorSettings.from_mapping(
        {"fac": 0.1, "gradient": {"need": 0.0, "ssc": 1.0}, **motor}
    )
    level = MotorMap(settings)
    level.actuated = [1.0, 1.0]  # what the body reports its actuators did
    return level


def test_actuated_probe_pulls_towards_what_the_body_did():
    level = _level(toward="actuated")
    rng = RandomStream(0)
    level.step(0.0, 0.0, rng)  # first cycle: the command was not the level's own
    level.step(0.2, 0.0, rng)  # smoothed gradient 0.2 / 2 = 0.1, gain 0.1 * fac 0.1 = 0.01
    assert level.map.vector(level.active).tolist() == pytest.approx([0.01, 0.01])


def test_executed_probe_ignores_the_body():
    level = _level(toward="executed")
    rng = RandomStream(0)
    level.step(0.0, 0.0, rng)
    probe = list(level.executed)
    level.step(0.2, 0.0, rng)
    assert level.map.vector(level.active).tolist() == pytest.approx([0.01 * p for p in probe])


@pytest.mark.parametrize("settle", [1, 3])
def test_a_level_credits_its_probes_only_once_it_has_settled_in(settle):
    level = _level(settle=settle)
    rng = RandomStream(1)
    level.resume()
    for _ in range(settle):
        level.step(0.2, 0.0, rng)
        assert level.map.vector(level.active).tolist() == [0.0, 0.0]
    level.step(0.2, 0.0, rng)
    assert level.map.vector(level.active).tolist() != [0.0, 0.0]


@pytest.mark.parametrize(("off", "settling"), [(0.05, 1), (0.5, 3)])
def test_a_level_settles_until_its_body_follows_its_probe(off, settling):
    # follow_within 0.1: wheels 0.05 off the probe follow it, 0.5 off lag it (settle = 3)
    level = _level(settle=3, follow_within=0.1)
    rng = RandomStream(1)
    level.resume()
    level.actuated = [0.0, 0.0]  # the takeover cycle: the wheels did the previous level's command
    for _ in range(settling):
        level.step(0.2, 0.0, rng)
        assert level.map.vector(level.active).tolist() == [0.0, 0.0]
        level.actuated = [x + off for x in level.executed]
    level.step(0.2, 0.0, rng)
    assert level.map.vector(level.active).tolist() != [0.0, 0.0]


def test_a_settling_level_earns_nothing_from_a_handover():
    level = _level(settle=3)
    level.resume()
    level.settle(5.0)
    assert level.map.vector(level.active).tolist() == [0.0, 0.0]


def test_progress_is_a_running_mean_per_sensor_prototype():
    _, sense, _ = stack({"explore": ([(0.0, 0.0), (10.0, 0.0)], [1.0, 1.0])},
                        prototypes="points", handover="progress", progress_rate=0.5)
    cells = sense.cells["explore"]
    for _ in range(3):  # near point 0; the first cycle enters the context and counts nothing
        signal = Signal(percept((1.0, 0.0)), Feedback("explore"))
        signal.context, signal.delta = "explore", 0.2
        sense.step(signal, RandomStream(0))
        assert signal.handover is None  # point 0 kept firing
    assert cells.progress == {0: pytest.approx(0.15)}  # 0.1, then 0.1 + 0.5 (0.2 - 0.1)


PATH = [(1.0, 0.0), (2.0, 0.0), (8.5, 0.0)]
"""A walk past two evaluated points at (0, 0) and (10, 0): nearest point 0, 0, then 1."""


def _walk(record, motor: MotorSettings | None = None, **sensor):
    """Walk PATH with ``record(maps)`` patching the motor maps; the evaluations and slopes."""
    levels = stack({"explore": ([(0.0, 0.0), (10.0, 0.0)], [1.0, 1.0])}, motor,
                   prototypes="points", hysteresis=0.0, handover="progress", horizon=10.0,
                   progress_rate=1.0, **sensor)
    ctx, _, maps = levels
    record(maps)
    agent = Agent(levels, RandomStream(0))
    for xy in PATH:
        agent.step(percept(xy), Feedback("explore"))
    e = [ctx.evaluate("explore", xy) for xy in PATH]
    return e, [math.hypot(*through([ctx], xy).gradient()) for xy in PATH]


def test_a_handover_credits_the_old_map_with_the_progress_it_leads_to(monkeypatch):
    credited: list[float] = []
    e, _ = _walk(lambda maps: monkeypatch.setattr(maps.maps["explore.motor0"], "settle",
                                                  credited.append))
    # progress of point 0 after cycle 2: its last change e1 - e0 (rate 1); point 1 never fired
    assert credited == [pytest.approx((e[2] - e[1]) + 10.0 * (0.0 - (e[1] - e[0])))]


def test_with_progress_up_the_slope_a_handover_is_worth_distance_times_the_slope(monkeypatch):
    credited: list[float] = []
    e, slope = _walk(lambda maps: monkeypatch.setattr(maps.maps["explore.motor0"], "settle",
                                                      credited.append), progress="slope")
    # point 0's progress after cycle 2: (e1 - e0) / slope there; the credit at cycle 3's slope
    worth = 10.0 * (0.0 - (e[1] - e[0]) / slope[1]) * slope[2]
    assert credited == [pytest.approx((e[2] - e[1]) + worth)]
    assert worth != pytest.approx(10.0 * (0.0 - (e[1] - e[0])))  # not the change reading's


def test_motor_maps_scored_up_the_slope_get_the_change_and_the_worth_over_the_slope(
        monkeypatch):
    seen: list[tuple[str, str, float]] = []

    def record(maps):
        for name, level in maps.maps.items():
            monkeypatch.setattr(level, "settle", lambda c, n=name: seen.append(("settle", n, c)))
            monkeypatch.setattr(level, "step",
                                lambda d, e, rng, n=name: seen.append(("step", n, d)) or [0, 0])

    e, slope = _walk(record, MotorSettings(motor=MotorParams(score="slope")))
    worth = 10.0 * (0.0 - (e[1] - e[0]))  # the sensor level's change reading
    assert seen == [
        ("step", "explore.motor0", 0.0),  # entering the context: no change
        ("step", "explore.motor0", pytest.approx((e[1] - e[0]) / slope[1])),
        ("settle", "explore.motor0", pytest.approx((e[2] - e[1] + worth) / slope[2])),
        ("step", "explore.motor1", pytest.approx((e[2] - e[1]) / slope[2])),
    ]


def test_motor_maps_scored_up_the_slope_need_the_slope_from_above():
    maps = MotorMaps(MotorSettings(motor=MotorParams(score="slope")))
    signal = Signal(percept((1.0, 0.0)), Feedback("explore"))
    signal.delta = 0.1
    with pytest.raises(ValidationError, match=r"^levels\.motor\.score: 'slope' needs"):
        maps.step(signal, RandomStream(0))
    signal.delta = 0.0  # nothing changed: nothing to score, and no slope needed
    assert maps.step(signal, RandomStream(0)).motor is not None


def test_kinematic_body_actuates_exactly_its_command():
    body = KinematicBody()
    body.reset(0, Pose(0.0, 0.0, 0.0))
    assert body.actuated == [0.0, 0.0]
    body.apply([0.3, -0.7])
    assert body.actuated == [0.3, -0.7]


def test_dart_wheels_ramp_up_and_report_their_mean_speed():
    body = DartBody()
    body.reset(0, Pose(0.0, 0.0, 0.0))
    body.apply([1.0, 1.0])
    # max_accel 8 m/s^2 * 0.01 s / radius 0.1 = 0.8 rad/s per substep, of 20 rad/s at full
    # command: 0.04, 0.08, 0.12, 0.16, 0.20 over the five substeps, mean 0.12
    assert body.actuated == pytest.approx([0.12, 0.12])
    assert math.isclose(body.actuated[0], body.actuated[1])
