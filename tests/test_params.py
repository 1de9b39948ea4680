"""Parameter objects: validation names the parameter and the value, before any run starts."""

from __future__ import annotations

import dataclasses
import math

import pytest

from cogarch.errors import ConfigError, ValidationError
from cogarch.evaluation import GradientParams
from cogarch.exploration import ExplorationParams
from cogarch.maps import EdgeParams
from cogarch.params import describe_params
from cogarch.rules.generalisation import GeneralisationParams


def test_defaults_are_the_documented_constants():
    e = EdgeParams()
    assert (e.s0, e.conf, e.weak, e.slope, e.centre, e.thresh) == (10.0, 1.0, 0.05, 0.5, 10.0, 0.01)
    x = ExplorationParams()
    assert (x.radius_max, x.steep, x.lo, x.hi) == (0.9, 2.0, -1.0, 1.0)  # thesis radius 0.6


@pytest.mark.parametrize(
    ("kwargs", "fragments"),
    [
        ({"weak": -0.05}, ["edges.weak", "-0.05", ">= 0.0"]),
        ({"weak": math.nan}, ["edges.weak", "nan", "finite"]),
        ({"conf": math.inf}, ["edges.conf", "inf"]),
        ({"slope": 0.0}, ["edges.slope", "> 0.0", "got 0.0"]),  # open lower bound
        ({"thresh": 0.6}, ["edges.thresh", "<= 0.5", "0.6"]),
        ({"weak": "0.05"}, ["edges.weak", "'0.05'", "number"]),
        ({"weak": True}, ["edges.weak", "True"]),  # a bool is not a number here
        ({"s0": None}, ["edges.s0", "None"]),
    ],
)
def test_invalid_value_names_parameter_and_value(kwargs, fragments):
    with pytest.raises(ValidationError) as info:
        EdgeParams(**kwargs)
    for fragment in fragments:
        assert fragment in str(info.value)


def test_int_parameter_accepts_integral_float_and_rejects_fraction():
    assert GeneralisationParams(prune_after=3.0).prune_after == 3
    assert type(GeneralisationParams(prune_after=3.0).prune_after) is int
    with pytest.raises(ValidationError, match=r"generalisation\.prune_after.*2\.5"):
        GeneralisationParams(prune_after=2.5)
    with pytest.raises(ValidationError, match=r"generalisation\.prune_after.*-1"):
        GeneralisationParams(prune_after=-1)


def test_float_parameter_converts_int():
    p = EdgeParams(s0=12)
    assert p.s0 == 12.0 and type(p.s0) is float


def test_bool_and_choice_parameters():
    with pytest.raises(ValidationError, match=r"generalisation\.drop_fragments.*1"):
        GeneralisationParams(drop_fragments=1)
    with pytest.raises(ValidationError, match=r"gradient\.smoothing.*average, leaky.*'sum'"):
        GradientParams(smoothing="sum")
    assert GradientParams(smoothing="leaky").smoothing == "leaky"


def test_params_are_frozen_and_replace_revalidates():
    p = EdgeParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.weak = 1.0  # type: ignore[misc]
    assert p.replace(weak=0.5).weak == 0.5
    assert p.weak == 0.05
    with pytest.raises(ValidationError, match=r"edges\.weak.*-1"):
        p.replace(weak=-1.0)


def test_from_mapping_unknown_key_names_path_and_key():
    with pytest.raises(ConfigError) as info:
        EdgeParams.from_mapping({"weakk": 0.1}, "levels.motor.edges")
    msg = str(info.value)
    assert "levels.motor.edges.weakk" in msg
    assert "unknown parameter" in msg
    assert "weak" in msg.split("known:")[1]  # the list of known names helps fix the typo


def test_from_mapping_bad_value_uses_the_given_path():
    pattern = r"levels\.motor\.gradient\.ssc: must be >= 1\.0 \(got 0\.5\)"
    with pytest.raises(ValidationError, match=pattern):
        GradientParams.from_mapping({"ssc": 0.5}, "levels.motor.gradient")


def test_from_mapping_non_table_is_a_config_error():
    # a scalar where a table belongs must be a ConfigError naming the path, not a TypeError
    with pytest.raises(ConfigError, match=r"levels\.motor\.gradient: .*table.*5"):
        GradientParams.from_mapping(5, "levels.motor.gradient")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=r"levels\.motor\.gradient"):
        GradientParams.from_mapping("x", "levels.motor.gradient")  # type: ignore[arg-type]


def test_from_mapping_none_and_empty_give_defaults():
    assert EdgeParams.from_mapping(None) == EdgeParams()
    assert EdgeParams.from_mapping({}) == EdgeParams()
    assert EdgeParams.from_mapping({"weak": 1}).weak == 1.0


def test_cross_field_check_of_exploration_bounds():
    with pytest.raises(ValidationError, match=r"exploration\.lo.*lo=1\.0, hi=0\.0"):
        ExplorationParams(lo=1.0, hi=0.0)
    # under its key path, once: not "levels.motor.exploration: exploration.lo: ..."
    message = r"^levels\.motor\.exploration\.lo: must be < hi \(got lo=0\.5, hi=0\.5\)$"
    with pytest.raises(ConfigError, match=message):
        ExplorationParams.from_mapping({"lo": 0.5, "hi": 0.5}, "levels.motor.exploration")


def test_to_dict_round_trips():
    p = EdgeParams(weak=0.2, slope=0.375)
    assert EdgeParams.from_mapping(p.to_dict()) == p


def test_describe_params_rows():
    rows = {r["name"]: r for r in describe_params(EdgeParams)}
    assert set(rows) == {"s0", "conf", "weak", "slope", "centre", "thresh"}
    assert rows["slope"]["type"] == "float"
    assert rows["slope"]["default"] == 0.5
    assert rows["thresh"]["lo"] == 0.0 and rows["thresh"]["hi"] == 0.5
    assert rows["weak"]["doc"]
    smoothing = {r["name"]: r for r in describe_params(GradientParams)}["smoothing"]
    assert smoothing["choices"] == ["average", "leaky"]
