"""search_within: a decline searches for a successor only once the body has done the probe."""

from __future__ import annotations

import pytest

from cogarch.bench.learning import learning_benchmark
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


def _run(level: MotorMap, cycles: list[tuple[float, float | None]]) -> list[tuple[int, int]]:
    """(nodes, transitions) after each cycle; before it the body reports the last probe + lag."""
    rng, out = RandomStream(5), []
    for delta, lag in cycles:
        level.actuated = None if lag is None else [x + lag for x in level.executed]
        level.step(delta, 0.0, rng)
        out.append((len(level.map), level.transitions))
    return out


def test_a_decline_while_the_body_lags_the_probe_searches_no_successor():
    level = _level(search_within=0.3)
    seen = _run(level, [(0.2, 0.0), (0.2, 0.0), (-1.0, 0.5), (-1.0, 0.05)])
    assert seen[2] == (1, 0)  # a decline with the wheels 0.5 off the probe: no search
    assert seen[3] == (2, 1)  # the next, with the wheels 0.05 off: a successor grown


@pytest.mark.parametrize(("within", "lag"), [(0.0, 0.5), (0.3, None)])
def test_every_decline_searches_without_search_within_or_when_the_body_reports_nothing(
        within, lag):
    seen = _run(_level(search_within=within), [(0.2, lag), (0.2, lag), (-1.0, lag)])
    assert seen[2] == (2, 1)  # the thesis: the decline grows a successor at once


def test_a_decline_held_back_still_optimises_the_prototype():
    level = _level(search_within=0.3)
    _run(level, [(0.2, 0.0), (0.2, 0.0)])
    before = level.map.vector(level.active).tolist()
    _run(level, [(-1.0, 0.5)])
    assert len(level.map) == 1 and level.map.vector(level.active).tolist() != before


def test_the_kinematic_body_follows_at_once_so_the_gate_changes_nothing():
    runs = [learning_benchmark(None, body="kinematic", seeds=1, iterations=3, baselines=[],
                               overrides=list(extra))["runs"][0]["cycles"]
            for extra in ((), ("levels.motor.search_within=0.4",))]
    assert runs[0] == runs[1]
