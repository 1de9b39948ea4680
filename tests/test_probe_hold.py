"""hold_within: a probe is kept, without new noise, while the body's actuators have not done it."""

from __future__ import annotations

import copy

import pytest

from cogarch.bench.learning import learning_benchmark
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.lag import THESIS
from cogarch.levels.motor import MotorMap, MotorSettings
from cogarch.levels.older_motor_keys import LAG_KEYS


def _level(**motor) -> MotorMap:
    lag = {k: motor.pop(k) for k in LAG_KEYS if k in motor}  # the follow lag's, if any
    if lag:
        motor["lag"] = {**THESIS.to_dict(), "kind": "follow", **lag}
    settings = MotorSettings.from_mapping(
        {"fac": 0.1, "gradient": {"need": 0.0, "ssc": 1.0}, **motor}
    )
    return MotorMap(settings)


def _probes(level: MotorMap, lags: list[float | None], delta: float = 0.2) -> list[list[float]]:
    """The probe of each cycle; before cycle i the body reports the last probe + lags[i]."""
    rng, out = RandomStream(3), []
    for lag in lags:
        level.actuated = None if lag is None else [x + lag for x in level.executed]
        out.append(list(level.step(delta, 0.0, rng)))
    return out


def test_a_probe_is_kept_while_the_wheels_lag_it_for_at_most_hold_for_cycles():
    level = _level(hold_within=0.1, hold_for=3)
    # the first probe is drawn, then the wheels lag it by 0.5 for five cycles, then follow
    p = _probes(level, [0.5] * 6 + [0.05, 0.05])
    assert p[1] == p[0] and p[2] == p[0] and p[3] == p[0]  # kept three cycles: hold_for
    assert p[4] != p[0]  # a new probe after hold_for, though the wheels still lag
    assert p[5] == p[4]  # that one is kept in its turn
    assert p[7] != p[6] != p[5]  # the wheels 0.05 off: within 0.1, a new probe every cycle


def test_a_kept_probe_still_optimises_the_prototype():
    level = _level(hold_within=0.1, hold_for=3)
    _probes(level, [0.5, 0.5])
    before = level.map.vector(level.active).tolist()
    _probes(level, [0.5])  # a kept probe, credited with the change 0.2 all the same
    assert level.map.vector(level.active).tolist() != before


@pytest.mark.parametrize(("hold", "lags"), [(0.0, [0.5] * 6), (0.1, [None] * 6)])
def test_no_hold_without_hold_within_or_when_the_body_reports_nothing(hold, lags):
    p = _probes(_level(hold_within=hold), lags)
    assert p == _probes(_level(), [0.5] * 6)  # the thesis: a new probe every cycle
    assert len({tuple(x) for x in p}) == 6


def test_a_switch_to_another_node_draws_a_new_probe():
    level = _level(hold_within=0.1, hold_for=100)
    rng = RandomStream(5)
    level.actuated = [1.0, 1.0]  # far from any probe near rest: the wheels never follow
    level.step(0.2, 0.0, rng)
    kept, first = list(level.step(0.2, 0.0, rng)), level.active
    assert level.step(-1.0, 0.0, rng) != kept and level.active != first  # a decline: grown


def test_a_level_that_takes_over_draws_its_own_probe():
    level = _level(hold_within=0.1, hold_for=100)
    p = _probes(level, [0.5, 0.5])
    assert p[1] == p[0]
    level.resume()  # another level ran; its last probe is this level's no more
    assert _probes(level, [0.5]) != [p[0]]


def test_the_hold_survives_a_checkpoint_and_an_older_one_without_it_reads():
    level = _level(hold_within=0.1, hold_for=3)
    _probes(level, [0.5, 0.5])  # kept once
    state = copy.deepcopy(level.state())
    assert state["held"] == 1
    back = _level(hold_within=0.1, hold_for=3)
    back.restore(Fields(copy.deepcopy(state), "motor"))
    assert back._held == 1 and back.executed == level.executed
    del state["held"]  # a checkpoint of format 2: a new probe next
    old = _level(hold_within=0.1, hold_for=3)
    old.restore(Fields(state, "motor"))
    assert old._held == 3


def test_the_kinematic_body_follows_at_once_so_holding_changes_nothing():
    runs = [learning_benchmark(None, body="kinematic", seeds=1, iterations=3, baselines=[],
                               overrides=list(extra))["runs"][0]["cycles"]
            for extra in ((), ("levels.motor.hold_within=0.3",))]
    assert runs[0] == runs[1]
