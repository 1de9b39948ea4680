"""Agent files and --set overrides: every bad value fails before the first cycle, named."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from cogarch.compose.build import build_runner
from cogarch.compose.config import RunParams, apply_override, default_text, load_config
from cogarch.core.errors import CogarchError, ConfigError, PluginError, ValidationError
from cogarch.levels.motor import MotorSettings
from cogarch.model.evaluation import GradientParams
from cogarch.model.maps import EdgeParams

KINEMATIC = 'body.kind="kinematic"'
ROOT = Path(__file__).resolve().parents[1]


def test_embedded_default_is_the_example_file():
    assert default_text() == (ROOT / "examples" / "thesis.toml").read_text(encoding="utf-8")
    from_file = load_config(ROOT / "examples" / "thesis.toml", [KINEMATIC])
    embedded = load_config(None, [KINEMATIC])
    assert (from_file.run, from_file.world, from_file.level("motor").params) == (
        embedded.run, embedded.world, embedded.level("motor").params
    )
    assert embedded.source == "<embedded thesis default>"


def test_config_holds_the_values_of_the_file():
    # the defaults are being tuned: compare with the file rather than with fixed numbers
    raw = tomllib.loads(default_text())
    c = load_config(overrides=[KINEMATIC])
    assert c.body == "kinematic"
    assert c.run.to_dict() == {**RunParams().to_dict(), **raw["run"]}
    motor = raw["levels"]["motor"]
    settings = c.level("motor").params
    assert settings.gradient.to_dict() == {**GradientParams().to_dict(), **motor["gradient"]}
    assert settings.edges.to_dict() == {**EdgeParams().to_dict(), **motor["edges"]}
    assert c.level("sensor").params.readings.prototypes == raw["levels"]["sensor"]["prototypes"]
    assert c.world.to_dict() == {**c.world.to_dict(), **raw["world"]}


def test_overrides_are_applied_and_typed():
    c = load_config(
        overrides=[
            KINEMATIC,
            "levels.motor.gradient.ssc=20",
            "levels.motor.gradient.smoothing=leaky",  # a bare word is a string
            'levels.sensor.prototypes="points"',
            "levels.motor.specialisation.origin_update=false",
            "run.iterations=7",
            "body.kinematic.max_step=0.25",
            "world.bounded=true",
        ]
    )
    assert c.level("motor").params.gradient.ssc == 20.0
    assert c.level("motor").params.gradient.smoothing == "leaky"
    assert c.level("sensor").params.readings.prototypes == "points"
    assert c.level("motor").params.specialisation.origin_update is False
    assert c.run.iterations == 7
    assert c.body_params["max_step"] == 0.25
    assert c.world.bounded is True
    default = load_config(overrides=[KINEMATIC])
    assert c.level("motor").params.gradient.need == default.level("motor").params.gradient.need


def test_later_override_wins_and_raw_default_is_not_mutated():
    c = load_config(overrides=[KINEMATIC, "run.seed=3", "run.seed=4"])
    assert c.run.seed == 4
    assert load_config(overrides=[KINEMATIC]).run.seed == 0


@pytest.mark.parametrize(
    ("override", "fragments"),
    [
        ("levels.motor.gradient.ssc=-1", ["levels.motor.gradient.ssc", "-1"]),
        ("levels.motor.edges.weak=-0.05", ["levels.motor.edges.weak", "-0.05"]),
        ("levels.motor.fac=nan", ["levels.motor.fac", "nan"]),
        ("levels.motor.exploration.radius_max=inf", ["levels.motor.exploration.radius_max", "inf"]),
        ("levels.motor.gradient.sscc=20", ["levels.motor.gradient.sscc", "unknown"]),
        ("levels.motor.facc=1", ["levels.motor.facc", "unknown"]),
        ('levels.motor.fac="ten"', ["levels.motor.fac", "'ten'"]),
        ("levels.motor.gradient.smoothing=sum", ["levels.motor.gradient.smoothing", "'sum'"]),
        ("levels.motor.gradient=5", ["levels.motor.gradient", "5"]),
        ("levels.motor.generalisation.prune_after=2.5", ["prune_after", "2.5"]),
        ("levels.motor.specialisation.origin_update=1", ["origin_update", "1"]),
        ("levels.sensor.evaluation=guessed", ["levels.context.points", "'guessed'"]),
        ("levels.planning.depth=3", ["levels.planning.kind", "missing"]),
        ("levels.motor=3", ["levels.motor", "3"]),
        ("runs.seed=1", ["runs", "unknown section"]),
        ("run.seed=-1", ["run.seed", "-1"]),
        ("run.iterations=0", ["run.iterations", "0"]),
        ("run.max_cycles=true", ["run.max_cycles", "True"]),
        ("run.seed.x=1", ["run.seed", "not a table"]),
        ("world.radius=-1", ["world.radius", "-1"]),
        ("world.targets=[]", ["world.targets"]),
        ("body.kind=3", ["body.kind", "3"]),
        ("body.kinematic=0.1", ["body.kinematic", "0.1"]),
        ("run.seed", ["run.seed", "key.path=value"]),
        ("=3", ["key.path=value"]),
        ("run..seed=3", ["key.path=value"]),
    ],
)
def test_invalid_override_names_parameter_and_value(override, fragments):
    with pytest.raises(ValidationError) as info:  # ConfigError or its base ValidationError
        load_config(overrides=[KINEMATIC, override])
    for fragment in fragments:
        assert fragment in str(info.value)


@pytest.mark.parametrize(
    ("override", "fragments", "kind"),
    [
        ("body.kinematic.max_step=-0.1", ["body.kinematic.max_step", "-0.1"], ValidationError),
        ("body.kinematic.track=nan", ["body.kinematic.track", "nan"], ValidationError),
        ("body.kinematic.wheels=3", ["body.kinematic.wheels", "unknown"], ValidationError),
        ('body.kind="hovercraft"', ["body.kind", "'hovercraft'"], PluginError),
    ],
)
def test_invalid_body_fails_when_the_run_is_built(override, fragments, kind):
    config = load_config(overrides=[KINEMATIC, override])
    with pytest.raises(kind) as info:
        build_runner(config)  # before any cycle: the runner is not even there yet
    for fragment in fragments:
        assert fragment in str(info.value)
    assert isinstance(info.value, CogarchError)


def test_unreadable_and_malformed_files(tmp_path: Path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[run\nseed = 1\n")
    with pytest.raises(ConfigError, match=r"bad\.toml: not valid TOML"):
        load_config(bad)
    typo = tmp_path / "typo.toml"
    typo.write_text("[run]\nsed = 1\n")
    with pytest.raises(ConfigError, match=r"run\.sed: unknown parameter"):
        load_config(typo)


def test_world_file_replaces_the_world(tmp_path: Path):
    world = tmp_path / "world.toml"
    world.write_text('[world]\nhome = [1.0, 2.0]\ntargets = [{ at = [5.0, 5.0], value = 1.0 }]\n')
    c = load_config(overrides=[KINEMATIC], world=world)
    assert c.world.home == (1.0, 2.0) and len(c.world.targets) == 1
    world.write_text("targets = []\n")
    with pytest.raises(ConfigError, match="targets"):
        load_config(overrides=[KINEMATIC], world=world)


def test_apply_override_builds_missing_tables():
    raw: dict = {}
    apply_override(raw, "levels.motor.edges.slope = 0.375")
    assert raw == {"levels": {"motor": {"edges": {"slope": 0.375}}}}


def test_motor_settings_round_trip():
    c = load_config(overrides=[KINEMATIC, "levels.motor.edges.slope=0.375"])
    assert MotorSettings.from_mapping(c.level("motor").params.to_dict()) == c.level("motor").params


@pytest.mark.parametrize("kind", ["kinematic", "dart"])
def test_a_bounded_world_walls_the_body_in(kind):
    config = load_config(None, [f'body.kind="{kind}"', "world.bounded=true", "world.size=16"])
    assert config.body_params["bound"] == 8.0  # half the square's side, centred on the origin
    explicit = load_config(
        None, [f'body.kind="{kind}"', "world.bounded=true", f"body.{kind}.bound=8.5"]
    )
    assert explicit.body_params["bound"] == 8.5
    assert "bound" not in load_config(None, [f'body.kind="{kind}"']).body_params


def test_walls_the_body_sets_itself_must_hold_the_targets():
    with pytest.raises(ConfigError) as info:
        load_config(None, [KINEMATIC, "body.kinematic.bound=5"])  # targets at (6, 6) and beyond
    assert str(info.value) == (
        "world.targets[0].at: (6, 6) lies outside the walls of body.kinematic.bound = 5"
    )
    with pytest.raises(ConfigError, match=r"^world\.home: \(0, 7\) lies outside the walls"):
        load_config(None, [KINEMATIC, "world.home=[0, 7]", "body.kinematic.bound=6.5",
                           "world.targets=[{at=[1, 1]}]"])
    assert load_config(None, [KINEMATIC, "body.kinematic.bound=8"]).body_params["bound"] == 8


@pytest.mark.parametrize("as_world", [False, True])
def test_a_file_that_is_not_utf8_names_the_byte_and_its_place(tmp_path: Path, as_world: bool):
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b"[world]\ntargets = [{ at = [1.0, 1.0] }]\n# caf\xe9\n")  # Latin-1 e-acute
    with pytest.raises(ConfigError) as info:
        load_config(None, [KINEMATIC], world=bad) if as_world else load_config(bad)
    # two lines of 8 and 32 bytes, then "# caf": the byte at offset 45, on line 3
    assert str(info.value) == (
        f"{bad}: not UTF-8 text (byte 0xe9 at offset 45, line 3); TOML files are UTF-8"
    )


def test_a_byte_order_mark_is_read_past(tmp_path: Path):
    marked = tmp_path / "bom.toml"
    marked.write_bytes(b"\xef\xbb\xbf[run]\nseed = 7\n[world]\ntargets = [{ at = [1.0, 1.0] }]\n")
    assert load_config(marked, [KINEMATIC]).run.seed == 7


def test_an_integer_too_long_for_python_is_one_line(tmp_path: Path):
    digits = "1" + "0" * 5000
    with pytest.raises(ConfigError) as info:
        load_config(None, [KINEMATIC, f"run.seed={digits}"])
    assert str(info.value).endswith(": an integer of more than 4300 digits")
    assert str(info.value).startswith("--set 'run.seed=1000")
    assert len(str(info.value)) < 150
    long = tmp_path / "long.toml"
    long.write_text(f"[run]\nseed = {digits}\n")
    with pytest.raises(ConfigError) as info:
        load_config(long)
    assert str(info.value) == f"{long}: not usable TOML (an integer of more than 4300 digits)"


def test_a_folder_or_an_agent_file_without_world_is_no_world_file(tmp_path: Path):
    with pytest.raises(ConfigError, match=r"cannot read agent file \(Is a directory\)"):
        load_config(tmp_path)
    with pytest.raises(ConfigError, match=r"cannot read world file \(Is a directory\)"):
        load_config(None, [KINEMATIC], world=tmp_path)
    agent = tmp_path / "agent.toml"
    agent.write_text("[run]\nseed = 1\n")
    with pytest.raises(ConfigError) as info:
        load_config(None, [KINEMATIC], world=agent)
    assert str(info.value) == f"{agent}: an agent file without a [world] table is no world file"


@pytest.mark.parametrize(
    ("options", "override", "message"),
    [
        # B02: --body first, then --set, ran the --set's body
        ({"body": "kinematic"}, "body.kind=dart",
         r"^body\.kind: --body and --set 'body\.kind=dart' disagree \(got 'kinematic' and "
         r"'dart'\); give it once$"),
        # B04, B05: the option won and the --set's value was never looked at
        ({"iterations": 1}, "run.iterations=-5",
         r"^run\.iterations: --iterations and --set 'run\.iterations=-5' disagree \(got 1 and "
         r"-5\)"),
        ({"seed": 2}, 'run.seed="abc"',
         r"^run\.seed: --seed and --set 'run\.seed=\"abc\"' disagree"),
        ({"max_cycles": 3000}, "run.max_cycles=1000000000000000000000",
         r"^run\.max_cycles: --max-cycles and --set .* disagree \(got 3000 and an integer of "
         r"about 22 digits\)"),
        # a table holding the key, and a value of another type that compares equal
        ({"seed": 2}, "run={seed = 3}",
         r"^run\.seed: --seed and --set 'run=\{seed = 3\}' disagree"),
        ({"iterations": 2}, "run.iterations=2.0", r"\(got 2 and 2\.0\)"),
    ],
)
def test_an_option_and_a_set_that_disagree_are_refused(options, override, message):
    from cogarch.compose.session import prepare_config

    with pytest.raises(ConfigError, match=message):
        prepare_config(None, overrides=[KINEMATIC, override], **options)


def test_an_option_and_a_set_that_agree_give_the_one_value_whichever_is_given():
    from cogarch.compose.session import prepare_config

    assert prepare_config(None, body="kinematic", overrides=["body.kind=kinematic"]).body == (
        "kinematic")
    both = prepare_config(None, overrides=[KINEMATIC, "run.iterations=3"], iterations=3, seed=5)
    assert (both.run.iterations, both.run.seed) == (3, 5)
    # a table without the key leaves it to the option; the --set alone sets it too
    table = prepare_config(None, overrides=[KINEMATIC, "run={max_cycles = 90}"], seed=4)
    assert (table.run.seed, table.run.max_cycles, table.run.iterations) == (4, 90, 50)
    assert prepare_config(None, overrides=[KINEMATIC, "run.seed=6"]).run.seed == 6
    with pytest.raises(ValidationError, match=r"^run\.seed: must be >= 0 \(got -1\)$"):
        prepare_config(None, overrides=[KINEMATIC, "run.seed=-1"], seed=-1)


def test_body_option_is_data_not_toml():
    from cogarch.compose.session import prepare_config

    # B12: spliced into body.kind="...", the quote ended the string and '#' the rest: DART ran
    config = prepare_config(None, body='dart" #')
    assert config.body == 'dart" #'
    with pytest.raises(PluginError, match=r"^body\.kind: unknown body 'dart\" #'"):
        build_runner(config)
    sneaked = prepare_config(None, body='kinematic"\nrun.seed = 3 #')
    assert sneaked.body == 'kinematic"\nrun.seed = 3 #' and sneaked.run.seed == 0


@pytest.mark.parametrize(
    ("override", "message"),
    [
        # B13: the second line's key was parsed and dropped: run.bogus was never reported
        ("run.seed=3\nrun.bogus = 1", r"the value is not one TOML value \(it also assigns run\); "
                                      r"give each key its own --set"),
        ("run.seed=3\n[levels.motor]\nfac = -5", r"\(it also assigns levels\)"),
        ("levels.sensor.prototypes=points\nrun.bogus", r"\(a line break outside a string\)"),
    ],
)
def test_a_set_value_that_holds_more_than_one_value_is_refused(override, message):
    with pytest.raises(ConfigError, match=r"^--set 'run\.seed=3\\n|^--set 'levels") as info:
        load_config(None, [KINEMATIC, override])
    assert len(str(info.value).splitlines()) == 1
    assert info.match(message)


def test_a_set_value_with_a_line_break_inside_a_string_is_one_value():
    config = load_config(None, [KINEMATIC, 'levels.sensor.prototypes="""\npoints"""'])
    assert config.level("sensor").params.readings.prototypes == "points"


def _toml(value):
    """``value`` as a TOML value, the way one writes it after --set KEY=."""
    import json

    if isinstance(value, bool):
        return "true" if value else "false"
    return json.dumps(value) if isinstance(value, str) else repr(value)


def test_every_key_describe_lists_for_a_level_kind_is_taken_by_set_with_its_default():
    from cogarch.plugins import describe_component, registry

    reg = registry()
    kinds = [k for k in reg.names("level") if reg.spec("level", k).distribution == "cogarch"]
    assert {"hand-made-contexts", "hand-made-sensor", "learned-contexts", "learned-sensor",
            "motor"} <= set(kinds)
    for kind in kinds:
        cls = reg.load("level", kind)
        spec = reg.spec("level", kind)  # loaded: its params and select are filled in
        select = [arg for flag, arg in zip(spec.select[::2], spec.select[1::2], strict=True)
                  if flag == "--set"]
        role = cls.role
        rows = describe_component(spec.params)
        assert rows, kind
        for row in rows:
            # readings.prototypes was listed, and levels.sensor.readings.prototypes refused
            override = f"levels.{role}.{row['name']}={_toml(row['default'])}"
            config = load_config(None, [KINEMATIC, *select, override])
            table = config.level(role).to_dict()
            for part in row["name"].split("."):
                table = table[part]
            assert table == row["default"], (kind, row["name"])


def _with_observers(tmp_path: Path, listed: str) -> Path:
    path = tmp_path / "watched.toml"
    path.write_text(default_text().replace("[run]", f"observers = {listed}\n\n[run]", 1))
    return path


def test_an_observer_named_again_is_attached_once(tmp_path: Path):
    from cogarch.compose.session import prepare_config

    agent = _with_observers(tmp_path, '["replay"]')
    config = prepare_config(agent, overrides=[KINEMATIC], observers=["replay", "recorder",
                                                                      "recorder"])
    assert [c.kind for c in config.observers] == ["replay", "recorder"]
    assert config.raw["observers"] == ["replay", "recorder"]  # what a checkpoint keeps
    same = _with_observers(tmp_path, '[{ kind = "replay", frames = 3000 }]')  # the default
    assert len(prepare_config(same, observers=["replay"]).observers) == 1


def test_an_observer_named_again_with_other_parameters_is_refused(tmp_path: Path):
    from cogarch.compose.session import prepare_config

    agent = _with_observers(tmp_path, '["recorder", { kind = "replay", frames = 100 }]')
    with pytest.raises(ConfigError) as info:
        prepare_config(agent, overrides=[KINEMATIC], observers=["replay"])
    assert str(info.value) == ("--observer replay: observers[1] attaches it already, with other "
                               "parameters (got frames = 100); give it in one place")


def test_a_world_file_with_other_tables_is_refused_not_read_in_part(tmp_path: Path):
    # I15: [run] max_cycles = 7 and an invalid [levels.motor] fac = -5 ran as if not there
    world = tmp_path / "world.toml"
    world.write_text("[world]\ntargets = [{ at = [5.0, 5.0], value = 1.0 }]\n\n"
                     "[run]\nmax_cycles = 7\n\n[levels.motor]\nfac = -5\n")
    with pytest.raises(ConfigError) as info:
        load_config(None, [KINEMATIC], world=world)
    assert str(info.value) == f"{world}: a world file holds only [world] (got levels, run)"
    world.write_text("note = 1\n[world]\ntargets = [{ at = [5.0, 5.0], value = 1.0 }]\n")
    with pytest.raises(ConfigError, match=r"holds only \[world\] \(got note\)$"):
        load_config(None, [KINEMATIC], world=world)
    world.write_text("[world]\ntargets = [{ at = [5.0, 5.0], value = 1.0 }]\n")
    assert len(load_config(None, [KINEMATIC], world=world).world.targets) == 1
