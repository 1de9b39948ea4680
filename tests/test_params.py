"""Parameter objects: validation names the parameter and the value, before any run starts."""

from __future__ import annotations

import dataclasses
import importlib
import math
import pkgutil

import pytest
from cogarch_gwr.rule import GWRParams

import cogarch
from cogarch.bodies.dart import DartParams
from cogarch.bodies.kinematic import KinematicParams
from cogarch.compose.build import build_body
from cogarch.compose.config import RunParams, load_config
from cogarch.core.errors import ConfigError, ValidationError
from cogarch.core.params import Params, describe_params
from cogarch.levels.hand_made_contexts import ContextReadings
from cogarch.levels.hand_made_sensor import SensorReadings
from cogarch.levels.lag import LagParams
from cogarch.levels.learned_sensor import LearnedSensorReadings
from cogarch.levels.motor import MotorParams
from cogarch.levels.route import AroundParams
from cogarch.levels.seen_contexts import SeenReadings
from cogarch.model.advantage import AdvantageParams
from cogarch.model.evaluation import GradientParams
from cogarch.model.exploration import ExplorationParams
from cogarch.model.maps import EdgeParams
from cogarch.rules.fold import FoldParams
from cogarch.rules.generalisation import GeneralisationParams
from cogarch.sensors.base import SensorParams
from cogarch.sensors.beacons import BeaconsParams
from cogarch.sensors.bumper import BumperParams
from cogarch.sensors.range import RangeParams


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


# -- every parameter is bounded -------------------------------------------------------

_NOT_IN_AGENT_FILES = {"ViewerParams", "ReplayParams"}
"""Classes set by --view-set or by code, not by an agent file: the viewer's tests check them."""


def _params_classes() -> list[type[Params]]:
    """Every Params class of cogarch and of the bundled GWR plugin (their modules imported)."""
    import cogarch_gwr

    for package in (cogarch, cogarch_gwr):
        for info in pkgutil.walk_packages(package.__path__, f"{package.__name__}."):
            importlib.import_module(info.name)
    found, todo = [], list(Params.__subclasses__())
    while todo:
        cls = todo.pop()
        todo += cls.__subclasses__()
        if cls.__module__.split(".")[0] in {"cogarch", "cogarch_gwr"}:
            found.append(cls)
    return sorted(found, key=lambda c: f"{c.__module__}.{c.__qualname__}")


def test_the_walk_finds_the_known_parameter_classes():
    names = {c.__name__ for c in _params_classes()}
    assert {"RunParams", "MotorParams", "EdgeParams", "DartParams", "GWRParams"} <= names
    assert len(names) >= 15


@pytest.mark.parametrize("cls", _params_classes(), ids=lambda c: c.__name__)
def test_every_parameter_declares_bounds_or_choices(cls: type[Params]):
    for row in describe_params(cls):
        where = f"{cls.__name__}.{row['name']}"
        if row["type"] == "bool":
            continue  # true or false: its own choices
        if row["type"] == "list[str]":
            if row["choices"]:
                assert set(row["default"]) <= set(row["choices"]), where
            continue  # free names: its component checks each against what it names
        if row["type"] == "str":
            assert row["choices"], f"{where}: a string parameter needs its choices"
            assert row["default"] in row["choices"], where
            continue
        assert row["type"] in {"int", "float"}, where
        lo, hi = row["lo"], row["hi"]
        assert lo is not None and hi is not None, f"{where}: needs both bounds (got {lo}, {hi})"
        assert math.isfinite(lo) and math.isfinite(hi) and lo < hi, where
        assert lo <= row["default"] <= hi, f"{where}: default {row['default']} out of bounds"
        if row["lo_open"]:
            assert row["default"] > lo, where


# (class, field, --set overrides, the whole one-line message), by hand from each bound's meaning
def _seen(setting: str) -> str:
    """``levels.context`` as seen contexts with one ``key=value``."""
    return f'levels.context={{kind = "seen-contexts", {setting}}}'


def _around(setting: str) -> list[str]:
    """``levels.context`` as seen contexts routed round walls, with one ``key=value``."""
    return [f'levels.context={{kind = "seen-contexts", route = {{kind = "around", {setting}}}}}']


def _learned(key: str) -> str:
    """An override selecting the learned sensor level with one key set."""
    return f'levels.sensor={{kind="learned-sensor", {key}}}'


_BOUNDS = [
    (RunParams, "iterations", ["run.iterations=1000001"],
     "run.iterations: must be <= 1000000 (got 1000001)"),
    (RunParams, "seed", ["run.seed=4294967296"],
     "run.seed: must be <= 4294967295 (got 4294967296)"),
    (RunParams, "max_cycles", ["run.max_cycles=1e12"],
     "run.max_cycles: must be <= 1000000000 (got 1000000000000)"),
    (MotorParams, "dim", ["levels.motor.dim=1"], "levels.motor.dim: must be >= 2 (got 1)"),
    (MotorParams, "fac", ["levels.motor.fac=-1e6"],
     "levels.motor.fac: must be >= 0.0 (got -1000000.0)"),
    (MotorParams, "fac", ["levels.motor.fac=1001"],
     "levels.motor.fac: must be <= 1000.0 (got 1001.0)"),
    (GradientParams, "need", ["levels.motor.gradient.need=-0.1"],
     "levels.motor.gradient.need: must be >= 0.0 (got -0.1)"),
    (GradientParams, "ssc", ["levels.motor.gradient.ssc=2e6"],
     "levels.motor.gradient.ssc: must be <= 1000000.0 (got 2000000.0)"),
    (GradientParams, "reset", ["levels.motor.gradient.reset=-1e3"],
     "levels.motor.gradient.reset: must be >= -100.0 (got -1000.0)"),
    (ExplorationParams, "radius_max", ["levels.motor.exploration.radius_max=11"],
     "levels.motor.exploration.radius_max: must be <= 10.0 (got 11.0)"),
    (ExplorationParams, "steep", ["levels.motor.exploration.steep=1e4"],
     "levels.motor.exploration.steep: must be <= 1000.0 (got 10000.0)"),
    (ExplorationParams, "lo", ["levels.motor.exploration.lo=-2"],
     "levels.motor.exploration.lo: must be >= -1.0 (got -2.0)"),
    (ExplorationParams, "hi", ["levels.motor.exploration.hi=1.5"],
     "levels.motor.exploration.hi: must be <= 1.0 (got 1.5)"),
    (EdgeParams, "s0", ["levels.motor.edges.s0=-1e308"],
     "levels.motor.edges.s0: must be >= -1000.0 (got -1e+308)"),
    (EdgeParams, "conf", ["levels.motor.edges.conf=1e4"],
     "levels.motor.edges.conf: must be <= 1000.0 (got 10000.0)"),
    (EdgeParams, "weak", ["levels.motor.edges.weak=1e4"],
     "levels.motor.edges.weak: must be <= 1000.0 (got 10000.0)"),
    (EdgeParams, "slope", ["levels.motor.edges.slope=101"],
     "levels.motor.edges.slope: must be <= 100.0 (got 101.0)"),
    (EdgeParams, "centre", ["levels.motor.edges.centre=1e300"],
     "levels.motor.edges.centre: must be <= 1000.0 (got 1e+300)"),
    (EdgeParams, "thresh", ["levels.motor.edges.thresh=0.6"],
     "levels.motor.edges.thresh: must be <= 0.5 (got 0.6)"),
    (SensorReadings, "sectors", ["levels.sensor.sectors=100000000"],
     "levels.sensor.sectors: must be <= 360 (got 100000000)"),
    (SensorReadings, "hysteresis", ['levels.sensor.prototypes="points"',
                                   "levels.sensor.hysteresis=2e6"],
     "levels.sensor.hysteresis: must be <= 1000000.0 (got 2000000.0)"),
    (ContextReadings, "learn_tolerance", ["levels.context.learn_tolerance=-1"],
     "levels.context.learn_tolerance: must be >= 0.0 (got -1.0)"),
    (ContextReadings, "novelty", ["levels.context.novelty=0"],
     "levels.context.novelty: must be > 0.0 (got 0.0)"),
    (ContextReadings, "refine", ["levels.context.refine=1.5"],
     "levels.context.refine: must be <= 1.0 (got 1.5)"),
    (ContextReadings, "spacing", ["levels.context.spacing=-2"],
     "levels.context.spacing: must be > 0.0 (got -2.0)"),
    (GeneralisationParams, "prune_after", ["levels.motor.generalisation.prune_after=1e10"],
     "levels.motor.generalisation.prune_after: must be <= 1000000000 (got 10000000000)"),
    (KinematicParams, "max_step", ["body.kinematic.max_step=1e308"],
     "body.kinematic.max_step: must be <= 1000000.0 (got 1e+308)"),
    (KinematicParams, "track", ["body.kinematic.track=0"],
     "body.kinematic.track: must be > 0.0 (got 0.0)"),
    (KinematicParams, "bound", ["body.kinematic.bound=2e6"],
     "body.kinematic.bound: must be <= 1000000.0 (got 2000000.0)"),
    (DartParams, "max_step", ["body.dart.max_step=11"],
     "body.dart.max_step: must be <= 10.0 (got 11.0)"),
    (DartParams, "track", ["body.dart.track=101"], "body.dart.track: must be <= 100.0 (got 101.0)"),
    (DartParams, "wheel_radius", ["body.dart.wheel_radius=11"],
     "body.dart.wheel_radius: must be <= 10.0 (got 11.0)"),
    (DartParams, "chassis_mass", ["body.dart.chassis_mass=0"],
     "body.dart.chassis_mass: must be > 0.0 (got 0.0)"),
    (DartParams, "wheel_mass", ["body.dart.wheel_mass=1e5"],
     "body.dart.wheel_mass: must be <= 10000.0 (got 100000.0)"),
    (DartParams, "caster_mass", ["body.dart.caster_mass=1e5"],
     "body.dart.caster_mass: must be <= 10000.0 (got 100000.0)"),
    (DartParams, "friction", ["body.dart.friction=101"],
     "body.dart.friction: must be <= 100.0 (got 101.0)"),
    (DartParams, "caster_friction", ["body.dart.caster_friction=-1"],
     "body.dart.caster_friction: must be >= 0.0 (got -1.0)"),
    (DartParams, "max_accel", ["body.dart.max_accel=1e5"],
     "body.dart.max_accel: must be <= 10000.0 (got 100000.0)"),
    (DartParams, "substeps", ["body.dart.substeps=1001"],
     "body.dart.substeps: must be <= 1000 (got 1001)"),
    (DartParams, "time_step", ["body.dart.time_step=0.06"],
     "body.dart.time_step: must be <= 0.05 (got 0.06)"),
    (DartParams, "bound", ["body.dart.bound=1e6"],
     "body.dart.bound: must be <= 100000.0 (got 1000000.0)"),
    (GWRParams, "activity", ['levels.motor.specialisation={rule="gwr", activity=2}'],
     "levels.motor.specialisation.activity: must be <= 1.0 (got 2.0)"),
    (GWRParams, "habituation", ['levels.motor.specialisation={rule="gwr", habituation=-1}'],
     "levels.motor.specialisation.habituation: must be >= 0.0 (got -1.0)"),
    (LagParams, "settle", ["levels.motor.lag.settle=0"],
     "levels.motor.lag.settle: must be >= 1 (got 0)"),
    (LagParams, "settle", ["levels.motor.lag.settle=1001"],
     "levels.motor.lag.settle: must be <= 1000 (got 1001)"),
    (LagParams, "follow_within", ["levels.motor.lag.follow_within=-0.1"],
     "levels.motor.lag.follow_within: must be >= 0.0 (got -0.1)"),
    (LagParams, "follow_within", ["levels.motor.lag.follow_within=3"],
     "levels.motor.lag.follow_within: must be <= 2.0 (got 3.0)"),
    (LagParams, "hold_within", ["levels.motor.lag.hold_within=-0.1"],
     "levels.motor.lag.hold_within: must be >= 0.0 (got -0.1)"),
    (LagParams, "hold_within", ["levels.motor.lag.hold_within=2.5"],
     "levels.motor.lag.hold_within: must be <= 2.0 (got 2.5)"),
    (LagParams, "hold_for", ["levels.motor.lag.hold_for=0"],
     "levels.motor.lag.hold_for: must be >= 1 (got 0)"),
    (LagParams, "hold_for", ["levels.motor.lag.hold_for=1001"],
     "levels.motor.lag.hold_for: must be <= 1000 (got 1001)"),
    (LagParams, "search_within", ["levels.motor.lag.search_within=-0.1"],
     "levels.motor.lag.search_within: must be >= 0.0 (got -0.1)"),
    (LagParams, "search_within", ["levels.motor.lag.search_within=2.5"],
     "levels.motor.lag.search_within: must be <= 2.0 (got 2.5)"),
    (MotorParams, "slope_min", ["levels.motor.slope_min=0"],
     "levels.motor.slope_min: must be > 0.0 (got 0.0)"),
    (MotorParams, "slope_min", ["levels.motor.slope_min=1e7"],
     "levels.motor.slope_min: must be <= 1000000.0 (got 10000000.0)"),
    (AdvantageParams, "scale", ["levels.motor.gain.scale=0"],
     "levels.motor.gain.scale: must be > 0.0 (got 0.0)"),
    (AdvantageParams, "scale", ["levels.motor.gain.scale=11"],
     "levels.motor.gain.scale: must be <= 10.0 (got 11.0)"),
    (AdvantageParams, "rate", ["levels.motor.gain.rate=0"],
     "levels.motor.gain.rate: must be > 0.0 (got 0.0)"),
    (AdvantageParams, "rate", ["levels.motor.gain.rate=1.5"],
     "levels.motor.gain.rate: must be <= 1.0 (got 1.5)"),
    (AdvantageParams, "away", ["levels.motor.gain.away=-0.1"],
     "levels.motor.gain.away: must be >= 0.0 (got -0.1)"),
    (AdvantageParams, "away", ["levels.motor.gain.away=1.5"],
     "levels.motor.gain.away: must be <= 1.0 (got 1.5)"),
    (SensorReadings, "dwell", ["levels.sensor.dwell=-1"],
     "levels.sensor.dwell: must be >= 0 (got -1)"),
    (SensorReadings, "dwell", ["levels.sensor.dwell=1001"],
     "levels.sensor.dwell: must be <= 1000 (got 1001)"),
    (SensorReadings, "horizon", ["levels.sensor.horizon=-1"],
     "levels.sensor.horizon: must be >= 0.0 (got -1.0)"),
    (SensorReadings, "horizon", ["levels.sensor.horizon=1e5"],
     "levels.sensor.horizon: must be <= 10000.0 (got 100000.0)"),
    (SensorReadings, "progress_rate", ["levels.sensor.progress_rate=0"],
     "levels.sensor.progress_rate: must be > 0.0 (got 0.0)"),
    (SensorReadings, "progress_rate", ["levels.sensor.progress_rate=2"],
     "levels.sensor.progress_rate: must be <= 1.0 (got 2.0)"),
    (SensorReadings, "slope_min", ["levels.sensor.slope_min=0"],
     "levels.sensor.slope_min: must be > 0.0 (got 0.0)"),
    (SensorReadings, "slope_min", ["levels.sensor.slope_min=2e6"],
     "levels.sensor.slope_min: must be <= 1000000.0 (got 2000000.0)"),
    (LearnedSensorReadings, "heading_weight", [_learned("heading_weight=-1")],
     "levels.sensor.heading_weight: must be >= 0.0 (got -1.0)"),
    (LearnedSensorReadings, "heading_weight", [_learned("heading_weight=101")],
     "levels.sensor.heading_weight: must be <= 100.0 (got 101.0)"),
    (LearnedSensorReadings, "reach", [_learned("reach=0")],
     "levels.sensor.reach: must be > 0.0 (got 0.0)"),
    (LearnedSensorReadings, "reach", [_learned("reach=2e6")],
     "levels.sensor.reach: must be <= 1000000.0 (got 2000000.0)"),
    (LearnedSensorReadings, "threshold", [_learned("threshold=-0.5")],
     "levels.sensor.threshold: must be >= 0.0 (got -0.5)"),
    (LearnedSensorReadings, "threshold", [_learned("threshold=2e6")],
     "levels.sensor.threshold: must be <= 1000000.0 (got 2000000.0)"),
    (LearnedSensorReadings, "hysteresis", [_learned("hysteresis=-1")],
     "levels.sensor.hysteresis: must be >= 0.0 (got -1.0)"),
    (LearnedSensorReadings, "horizon", [_learned("horizon=1e5")],
     "levels.sensor.horizon: must be <= 10000.0 (got 100000.0)"),
    (LearnedSensorReadings, "progress_rate", [_learned("progress_rate=0")],
     "levels.sensor.progress_rate: must be > 0.0 (got 0.0)"),
    (LearnedSensorReadings, "slope_min", [_learned("slope_min=-1")],
     "levels.sensor.slope_min: must be > 0.0 (got -1.0)"),
    (LearnedSensorReadings, "slope_min", [_learned("slope_min=2e6")],
     "levels.sensor.slope_min: must be <= 1000000.0 (got 2000000.0)"),
    (LearnedSensorReadings, "bearing_weight", [_learned("bearing_weight=0")],
     "levels.sensor.bearing_weight: must be > 0.0 (got 0.0)"),
    (SeenReadings, "curiosity", [_seen("curiosity=-0.5")],
     "levels.context.curiosity: must be >= 0.0 (got -0.5)"),
    (SeenReadings, "novelty", [_seen("novelty=2")],
     "levels.context.novelty: must be <= 1.0 (got 2.0)"),
    (SeenReadings, "near", [_seen("near=-1")],
     "levels.context.near: must be >= 0.0 (got -1.0)"),
    (SeenReadings, "learn_tolerance", [_seen("learn_tolerance=2e6")],
     "levels.context.learn_tolerance: must be <= 1000000.0 (got 2000000.0)"),
    (SeenReadings, "steady", [_seen("steady=-1.5")],
     "levels.context.steady: must be >= 0.0 (got -1.5)"),
    (SeenReadings, "harm", [_seen('harm="sometimes"')],
     "levels.context.harm: must be one of anywhere, in-view (got 'sometimes')"),
    (AroundParams, "cell", _around("cell=0"),
     "levels.context.route.cell: must be > 0.0 (got 0.0)"),
    (AroundParams, "cell", _around("cell=0.01"),
     "levels.context.route.cell: must be at least 2 extent / 2000 = 0.04, or the grid would "
     "have 8000 cells a side, more than 2000 (got 0.01)"),
    (AroundParams, "clearance", _around("clearance=-1"),
     "levels.context.route.clearance: must be >= 0.0 (got -1.0)"),
    (AroundParams, "extent", _around("extent=0"),
     "levels.context.route.extent: must be > 0.0 (got 0.0)"),
    (AroundParams, "join", _around("join=2e6"),
     "levels.context.route.join: must be <= 1000000.0 (got 2000000.0)"),
    (AroundParams, "memory", _around("memory=-1"),
     "levels.context.route.memory: must be >= 0 (got -1)"),
    (AroundParams, "touch", _around("touch=-0.1"),
     "levels.context.route.touch: must be >= 0.0 (got -0.1)"),
    (AroundParams, "margin", _around("margin=-2"),
     "levels.context.route.margin: must be >= 0.0 (got -2.0)"),
    (AroundParams, "associate", _around("associate=-0.5"),
     "levels.context.route.associate: must be >= 0.0 (got -0.5)"),
    (LearnedSensorReadings, "trace_weight", [_learned("trace_weight=101")],
     "levels.sensor.trace_weight: must be <= 100.0 (got 101.0)"),
    (LearnedSensorReadings, "trace_decay", [_learned("trace_decay=-0.5")],
     "levels.sensor.trace_decay: must be >= 0.0 (got -0.5)"),
    (LearnedSensorReadings, "recall_weight", [_learned("recall_weight=-1")],
     "levels.sensor.recall_weight: must be >= 0.0 (got -1.0)"),
    (SensorParams, "noise_scale", ['body.sensors=[{kind="heading", noise_scale=-1}]'],
     "body.sensors[0].noise_scale: must be >= 0.0 (got -1.0)"),
    (RangeParams, "noise_scale", ['body.sensors=[{kind="range", noise_scale=2e6}]'],
     "body.sensors[0].noise_scale: must be <= 1000000.0 (got 2000000.0)"),
    (RangeParams, "rays", ['body.sensors=[{kind="range", rays=0}]'],
     "body.sensors[0].rays: must be >= 1 (got 0)"),
    (RangeParams, "rays", ['body.sensors=[{kind="range", rays=361}]'],
     "body.sensors[0].rays: must be <= 360 (got 361)"),
    (RangeParams, "max_range", ['body.sensors=[{kind="range", max_range=0}]'],
     "body.sensors[0].max_range: must be > 0.0 (got 0.0)"),
    (RangeParams, "fov", ['body.sensors=[{kind="range", fov=361}]'],
     "body.sensors[0].fov: must be <= 360.0 (got 361.0)"),
    (BeaconsParams, "noise_scale", ['body.sensors=[{kind="beacons", noise_scale=-0.1}]'],
     "body.sensors[0].noise_scale: must be >= 0.0 (got -0.1)"),
    (BeaconsParams, "bins", ['body.sensors=[{kind="beacons", bins=0}]'],
     "body.sensors[0].bins: must be >= 1 (got 0)"),
    (BeaconsParams, "max_range", ['body.sensors=[{kind="beacons", max_range=-1}]'],
     "body.sensors[0].max_range: must be > 0.0 (got -1.0)"),
    (BumperParams, "noise_scale", ['body.sensors=[{kind="bumper", noise_scale=-1}]'],
     "body.sensors[0].noise_scale: must be >= 0.0 (got -1.0)"),
    (BumperParams, "bins", ['body.sensors=[{kind="bumper", bins=400}]'],
     "body.sensors[0].bins: must be <= 360 (got 400)"),
    (BumperParams, "margin", ['body.sensors=[{kind="bumper", margin=-0.5}]'],
     "body.sensors[0].margin: must be >= 0.0 (got -0.5)"),
    (GWRParams, "rate", ['levels.motor.specialisation={rule="gwr", rate=0}'],
     "levels.motor.specialisation.rate: must be > 0.0 (got 0.0)"),
    (GWRParams, "winner_rate", ['levels.motor.specialisation={rule="gwr", winner_rate=1.5}'],
     "levels.motor.specialisation.winner_rate: must be <= 1.0 (got 1.5)"),
    (GWRParams, "adapt", ['levels.motor.specialisation={rule="gwr", adapt=1.5}'],
     "levels.motor.specialisation.adapt: must be <= 1.0 (got 1.5)"),
    (GWRParams, "blend", ['levels.motor.specialisation={rule="gwr", blend=-0.5}'],
     "levels.motor.specialisation.blend: must be >= 0.0 (got -0.5)"),
    (FoldParams, "fold_after", ['levels.motor.generalisation={kind="fold", fold_after=-1}'],
     "levels.motor.generalisation.fold_after: must be >= 0 (got -1)"),
    (FoldParams, "prune_after", ['levels.motor.generalisation={kind="fold", prune_after=2e9}'],
     "levels.motor.generalisation.prune_after: must be <= 1000000000 (got 2000000000)"),
]


@pytest.mark.parametrize(
    ("overrides", "message"), [pytest.param(o, m, id=f"{c.__name__}.{f}") for c, f, o, m in _BOUNDS]
)
def test_an_out_of_bound_value_is_refused_in_one_line_naming_key_and_bound(overrides, message):
    kind = "dart" if overrides[0].startswith("body.dart") else "kinematic"
    with pytest.raises(ValidationError) as info:
        config = load_config(None, [f'body.kind="{kind}"', *overrides])
        build_body(config.body, config.body_params)  # bodies validate theirs when built
    assert str(info.value) == message


def test_the_bounds_table_covers_every_number_of_an_agent_file():
    covered = {(c, f) for c, f, _, _ in _BOUNDS}
    numbers = {
        (c, row["name"])
        for c in _params_classes()
        if c.__name__ not in _NOT_IN_AGENT_FILES
        for row in describe_params(c)
        if row["type"] in {"int", "float"}
    }
    assert numbers - covered == set()


def test_a_huge_integer_is_refused_without_converting_it():
    with pytest.raises(ValidationError) as info:
        EdgeParams.from_mapping({"s0": 10**400}, "levels.motor.edges")
    assert str(info.value) == (
        "levels.motor.edges.s0: must be a finite number (got an integer of about 401 digits)"
    )
    with pytest.raises(ValidationError) as info:
        RunParams.from_mapping({"seed": -(10**5000)}, "run")  # too long even to print
    assert str(info.value) == "run.seed: must be >= 0 (got a negative integer of about 5001 digits)"


@pytest.mark.parametrize(
    ("cls", "bad", "fitting", "path", "message"),
    [
        (DartParams, {"substeps": 4, "time_step": 0.01}, {"substeps": 4, "time_step": 0.0125},
         "body.dart",
         "body.dart.time_step: substeps * time_step must equal the cycle of 0.05 s "
         "(got 4 * 0.01 = 0.04)"),
        (SensorReadings, {"hysteresis": 2.0}, {"hysteresis": 1.9}, "levels.sensor",
         "levels.sensor.hysteresis: must be < 2 with prototypes = 'bearing': bearings are unit "
         "vectors, never further apart than 2 (got 2.0)"),
        (SensorReadings, {"hysteresis": 2.0}, {"hysteresis": 2.0, "prototypes": "points"},
         "levels.sensor", None),
        # thresh 0.01 is the state 10 + atanh(2 * 0.01 - 1) / 0.5 = 10 - ln(99) = 5.40488
        (EdgeParams, {"s0": 5.4}, {"s0": 5.41}, "levels.motor.edges",
         "levels.motor.edges.s0: must be >= 5.40488, the state of reliability thresh = 0.01, "
         "or every new edge goes at the next transition (got 5.4)"),
        (EdgeParams, {"s0": -1000}, {"s0": -1000, "thresh": 0.0}, "levels.motor.edges", None),
        (KinematicParams, {"bound": 0.04}, {"bound": 0.05}, "body.kinematic",
         "body.kinematic.bound: must be 0 or at least max_step / 2 = 0.05, or one step could "
         "leave the arena (got 0.04)"),
    ],
)
def test_a_cross_field_conflict_names_its_key_once(cls, bad, fitting, path, message):
    if message is not None:
        with pytest.raises(ConfigError) as info:
            cls.from_mapping(bad, path)
        assert str(info.value) == message
    fitted = cls.from_mapping(fitting, path)  # a pair that fits passes
    assert fitted.to_dict() == {**cls().to_dict(), **fitting}


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("period=61", "viewer.period: must be <= 60.0 (got 61.0)"),
        ("map_period=-1", "viewer.map_period: must be >= 0.0 (got -1.0)"),
        ("check_every=0", "viewer.check_every: must be >= 1 (got 0)"),
        ("trail_points=1000001", "viewer.trail_points: must be <= 1000000 (got 1000001)"),
        ("max_cps=1e8", "viewer.max_cps: must be <= 10000000.0 (got 100000000.0)"),
        ("timeout=601", "viewer.timeout: must be <= 600.0 (got 601.0)"),
    ],
)
def test_a_viewer_setting_out_of_its_bounds_is_refused_naming_it(setting, message):
    from cogarch.viz.live import viewer_params

    with pytest.raises(ValidationError) as info:
        viewer_params([setting])
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("frames", 100_001, "replay.frames: must be <= 100000 (got 100001)"),
        ("map_frames", 1, "replay.map_frames: must be >= 2 (got 1)"),
        ("trail_pieces", 10_001, "replay.trail_pieces: must be <= 10000 (got 10001)"),
        ("map_entries", 0, "replay.map_entries: must be >= 1 (got 0)"),
    ],
)
def test_a_replay_setting_out_of_its_bounds_is_refused_naming_it(field, value, message):
    from cogarch.viz.replay import ReplayParams

    with pytest.raises(ValidationError) as info:
        ReplayParams.from_mapping({field: value})
    assert str(info.value) == message
