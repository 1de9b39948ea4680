"""The motor level's lag and gain components, and the older motor keys they took over."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.levels.lag import THESIS, FollowLag, LagParams, ThesisLag

DATA = Path(__file__).parent / "data"
OLD_DEFAULT = DATA / "thesis-before-components.toml"
KINEMATIC = ['body.kind="kinematic"', "run.max_cycles=20000"]


@pytest.mark.parametrize("actuated", [None, (0.0, 0.0), (0.9, -0.9), (0.5, 0.5)])
def test_the_thesis_lag_is_a_body_that_does_each_command_at_once(actuated):
    lag, probe = ThesisLag(), (0.5, 0.5)
    assert lag.settle == 1
    assert lag.toward(probe, actuated) == probe
    assert not lag.settled(probe, actuated)  # one cycle of settling, whatever the wheels do
    assert not lag.holds(probe, actuated)
    assert lag.searches(probe, actuated)


def test_the_follow_lag_waits_for_the_wheels_each_point_within_its_own_tolerance():
    lag = FollowLag(LagParams(follow_within=0.2, hold_within=0.5, search_within=0.3))
    probe = (0.5, -0.5)
    near, mid, far = (0.4, -0.45), (0.25, -0.5), (-0.2, -0.5)  # 0.1, 0.25 and 0.7 off
    assert lag.toward(probe, near) == near and lag.toward(probe, None) == probe
    assert [lag.settled(probe, a) for a in (near, mid, far, None)] == [True, False, False, True]
    assert [lag.holds(probe, a) for a in (near, mid, far, None)] == [False, False, True, False]
    assert [lag.searches(probe, a) for a in (near, mid, far, None)] == [True, True, False, True]


def test_older_motor_keys_are_read_into_the_lag_with_a_warning_naming_the_new_form():
    with pytest.warns(CogarchDeprecationWarning, match=r"levels\.motor: settle are read as "
                      r"\[levels\.motor\.lag\] parameters: write \[levels\.motor\.lag\] "
                      r'kind = "follow", settle = 5'):
        config = load_config(None, [*KINEMATIC, "levels.motor.settle=5"])
    motor = config.levels[-1].params
    # onto the default agent's follow lag: only settle changes
    assert motor.lag_kind == "follow"
    assert motor.lag_params == LagParams(settle=5)


def test_an_older_key_alone_starts_from_the_thesis_reading_of_every_other_point():
    table = 'levels.motor={kind = "motor", settle = 3}'
    with pytest.warns(CogarchDeprecationWarning):
        config = load_config(None, [*KINEMATIC, table])
    motor = config.levels[-1].params
    assert motor.lag_kind == "follow"
    assert motor.lag_params == THESIS.replace(settle=3)


def test_the_older_gain_key_and_advantage_table_are_the_gain_component():
    table = ('levels.motor={kind = "motor", gain = "advantage", advantage = {scale = 0.5}}')
    with pytest.warns(CogarchDeprecationWarning, match=r"levels\.motor\.gain = 'advantage' is "
                      r"read as \[levels\.motor\.gain\] kind = 'advantage'"):
        config = load_config(None, [*KINEMATIC, table])
    motor = config.levels[-1].params
    assert motor.gain_kind == "advantage" and motor.gain_params.scale == 0.5
    assert motor.gain_params.rate == 0.01  # the rest from the advantage's own defaults


def test_the_default_agent_written_in_the_older_form_gives_the_same_run():
    def curve(config_path):
        config = load_config(config_path, KINEMATIC)
        runner = build_runner(config, seed=0)
        result = runner.run(6)
        return [(r.cycles, r.target) for r in result.iterations], list(runner.motor)

    with pytest.warns(CogarchDeprecationWarning):
        old = curve(OLD_DEFAULT)
    assert old == curve(None)
    assert len(old[0]) == 6
