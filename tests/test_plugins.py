"""The registry: discovery without import, guarded loading, validation, duplicates, building."""

from __future__ import annotations

import importlib.metadata as metadata
import re
import sys
from pathlib import Path

import pytest
from plugin_fixtures import write_fixtures

from cogarch import plugins
from cogarch.compose.build import build_body
from cogarch.compose.config import load_config
from cogarch.core.errors import ConfigError, PluginError, ValidationError
from cogarch.plugins import Registry, parse_prefer


@pytest.fixture(scope="module")
def fixture_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_fixtures(tmp_path_factory.mktemp("plugins"))


@pytest.fixture
def reg(fixture_dir: Path, monkeypatch: pytest.MonkeyPatch) -> Registry:
    """A registry of the fixtures and everything installed, also serving as the global one."""
    monkeypatch.syspath_prepend(str(fixture_dir))
    monkeypatch.delenv(plugins.PREFER_ENV, raising=False)
    registry = Registry(metadata.distributions(path=[str(fixture_dir), *sys.path]))
    monkeypatch.setattr(plugins, "_REGISTRY", registry)
    return registry


def _by_id(specs, kind, name):
    return [s for s in specs if s.kind == kind and s.id == name]


def test_discovery_imports_nothing(reg: Registry) -> None:
    spec = reg.spec("specialisation", "badimport")
    assert spec.status == "ok" and not spec.loaded  # not imported yet, so not known broken
    assert spec.distribution == "fixture-badimport" and spec.version == "1.0"
    assert spec.entry_point == "fixture_badimport:Rule"


def test_builtins_come_through_the_same_entry_points(reg: Registry) -> None:
    for kind, name in [("body", "kinematic"), ("body", "dart"), ("world", "arena"),
                       ("specialisation", "thesis"), ("generalisation", "thesis")]:
        spec = reg.spec(kind, name)
        assert spec.distribution == "cogarch"


def test_good_plugin_loads_with_params_and_doc(reg: Registry) -> None:
    rule = reg.build("specialisation", "good", {"reach": 2.0})
    assert rule.params.reach == 2.0
    spec = reg.spec("specialisation", "good")
    assert spec.loaded and spec.params.__name__ == "GoodParams"
    assert spec.doc == "Always grow a node: the simplest specialisation there is."


def test_listing_marks_each_broken_plugin_with_its_cause(reg: Registry) -> None:
    specs = reg.validate()
    causes = {
        ("specialisation", "badimport"): "import failed: RuntimeError: this plugin cannot be",
        ("specialisation", "boom"): "factory raised RuntimeError: boom in factory",
        ("specialisation", "module"): "points at module 'fixture_misc'",
        ("specialisation", "wrongtype"): "built a str, which lacks successor",
        ("command", "badcmd"): "lacks name, main of the command protocol",
        ("command", "run"): "duplicate name: cogarch already provides command 'run'",
        ("body", "kinematic"): "duplicate name: cogarch already provides body 'kinematic'",
        ("rule", "typo"): "unknown component kind 'rule' (group cogarch.rule)",
    }
    for (kind, name), cause in causes.items():
        broken = [s for s in _by_id(specs, kind, name) if s.status == "broken"]
        assert broken, (kind, name)
        assert cause in broken[0].error, broken[0].error
    twins = _by_id(specs, "specialisation", "twin")
    assert {s.distribution for s in twins} == {"fixture-good", "fixture-dup"}
    assert all(s.status == "broken" and "also provided by" in s.error for s in twins)
    # the others keep working
    ok = {s.qualified for s in specs if s.status == "ok"}
    assert {"specialisation:good", "specialisation:thesis", "body:kinematic", "command:hello"} <= ok
    assert reg.spec("body", "kinematic").distribution == "cogarch"


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("badimport", "is broken: import failed: RuntimeError"),
        ("module", "points at module 'fixture_misc', not a class"),
        ("boom", "factory raised RuntimeError: boom in factory"),
        ("wrongtype", "built a str, which lacks successor of the specialisation protocol"),
        ("twin", "is unusable: duplicate name"),
    ],
)
def test_using_a_broken_plugin_is_a_plugin_error(reg: Registry, name: str, message: str) -> None:
    with pytest.raises(PluginError, match=message):
        reg.build("specialisation", name)


def test_unknown_names_suggest_the_closest(reg: Registry) -> None:
    with pytest.raises(PluginError, match=r"unknown specialisation 'thesys'; did you mean 'thesis"):
        reg.spec("specialisation", "thesys")
    with pytest.raises(PluginError, match=r"unknown component kind 'bodi'; did you mean 'body'\?"):
        reg.spec("bodi", "kinematic")
    with pytest.raises(PluginError, match=r"did you mean 'kinematic'\?"):
        reg.find("kinematik")
    with pytest.raises(PluginError, match="names several components"):
        reg.find("thesis")


def test_known_names_leave_the_broken_ones_out(reg: Registry) -> None:
    # nothing loaded yet: the error loads the kind's components to tell which work
    with pytest.raises(PluginError) as info:
        reg.spec("specialisation", "ghost")
    assert str(info.value) == (
        "unknown specialisation 'ghost' "
        "(known: good, gwr, thesis; broken: badimport, boom, module, twin, wrongtype)"
    )
    with pytest.raises(PluginError) as info:
        reg.spec("body", "ghost")
    # its twin refused
    assert str(info.value) == "unknown body 'ghost' (known: dart, gym, kinematic, slider)"


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda r: r.spec("body", "ghost", where="body.kind"),
         re.escape("body.kind: unknown body 'ghost' (known: dart, gym, kinematic, slider)")),
        (lambda r: r.build("specialisation", "boom", where="levels.motor.specialisation"),
         re.escape("levels.motor.specialisation: specialisation 'boom' from fixture-bad 2.0 "
                   "(fixture_misc:BoomRule): factory raised RuntimeError: boom in factory")),
        (lambda r: r.load("specialisation", "badimport", where="levels.motor.specialisation.rule"),
         re.escape("levels.motor.specialisation.rule: specialisation 'badimport' from "
                   "fixture-badimport 1.0 (fixture_badimport:Rule) is broken: import failed: "
                   "RuntimeError: this plugin cannot be imported")),
        (lambda r: r.spec("specialisation", "twin", where="levels.motor.specialisation.rule"),
         r"levels\.motor\.specialisation\.rule: specialisation 'twin' is unusable: duplicate "
         r"name: specialisation 'twin' is also provided by fixture-(good|dup) 1\.0 [^;]*; "
         r"refused \(set COGARCH_PREFER=specialisation:twin=<distribution> to choose\)"),
    ],
)
def test_each_message_says_its_key_once(reg: Registry, call, message: str) -> None:
    with pytest.raises(PluginError) as info:
        call(reg)
    assert re.fullmatch(message, str(info.value)), str(info.value)


def test_without_a_key_a_message_starts_with_what_is_wrong(reg: Registry) -> None:
    # not "body: unknown body 'ghost'" (the kind said twice)
    with pytest.raises(PluginError, match=r"^unknown body 'ghost'"):
        reg.spec("body", "ghost")
    with pytest.raises(PluginError, match=r"^specialisation 'badimport' from fixture-badimport"):
        reg.build("specialisation", "badimport")


def test_prefer_overrides_a_duplicate(fixture_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(fixture_dir))
    prefer = "specialisation:twin=fixture-dup, body:kinematic=fixture-dup"
    monkeypatch.setenv(plugins.PREFER_ENV, prefer)
    reg = Registry(metadata.distributions(path=[str(fixture_dir), *sys.path]))
    assert reg.spec("specialisation", "twin").distribution == "fixture-dup"
    assert reg.spec("body", "kinematic").distribution == "fixture-dup"
    shadowed = [s for s in reg.specs("body") if s.status == "shadowed"]
    assert [s.distribution for s in shadowed] == ["cogarch"]


def test_prefer_syntax_is_checked() -> None:
    assert parse_prefer("body:dart=my-dist") == {("body", "dart"): "my-dist"}
    with pytest.raises(ConfigError, match="must look like kind:name=distribution"):
        parse_prefer("dart=my-dist")


def test_agent_file_selects_a_plugin_rule_with_its_params(reg: Registry) -> None:
    config = load_config(None, ['levels.motor.specialisation={rule="good", reach=3.0}'])
    assert config.level("motor").params.specialisation_rule == "good"
    assert config.level("motor").params.specialisation.reach == 3.0
    assert type(config.level("motor").params.make_specialisation()).__name__ == "GoodRule"
    motor = config.level("motor").params
    assert motor.to_dict()["specialisation"] == {"kind": "good", "reach": 3.0}


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("levels.motor.fac=x", r"^levels\.motor\.fac: must be a finite number \(got 'x'\)$"),
        ('levels.motor.specialisation.rule="goood"',
         r"specialisation\.rule: unknown specialisation 'goood'; did you mean 'good'"),
        ('levels.motor.specialisation={rule="good", reach=-1}',
         r"levels\.motor\.specialisation\.reach: must be >= 0\.0 \(got -1"),
        ('levels.motor.specialisation={rule="good", query="origin"}',
         r"levels\.motor\.specialisation\.query: unknown parameter \(known: reach\)"),
        ('levels.motor.specialisation.rule="badimport"',
         r"levels\.motor\.specialisation\.rule: specialisation 'badimport' from fixture-badimport"),
        ("levels.motor.specialisation.rule=3", r"specialisation\.rule: must be a string \(got 3\)"),
        ('body.kind="kinematc"', r"body\.kind: unknown body 'kinematc'; did you mean 'kinematic'"),
        ('world.kind="arean"', r"world\.kind: unknown world 'arean'; did you mean 'arena'"),
    ],
)
def test_agent_file_errors_name_the_key(reg: Registry, override: str, message: str) -> None:
    from cogarch.compose.build import build_body

    with pytest.raises((ValidationError, PluginError), match=message):
        config = load_config(None, [override])
        build_body(config.body, config.body_params)


def test_default_agent_keeps_the_thesis_rules(reg: Registry) -> None:
    from cogarch.compose.build import build_agent
    from cogarch.core.rng import RandomStream

    config = load_config(None)
    motor = config.level("motor").params
    assert motor.specialisation_rule == motor.generalisation_rule == "thesis"
    agent = build_agent(config, RandomStream(0))
    level = next(iter(agent.level("motor").maps.values()))
    assert type(level.specialisation).__name__ == "ThesisSpecialisation"
    assert type(level.generalisation).__name__ == "ThesisGeneralisation"


def test_spec_json_is_plain(reg: Registry) -> None:
    import json

    reg.load("specialisation", "good")
    row = reg.spec("specialisation", "good").to_dict()
    assert json.loads(json.dumps(row))["params"] == "fixture_good.GoodParams"


def test_a_bounded_world_walls_in_only_bodies_that_take_a_bound(reg: Registry) -> None:
    walls = ["world.bounded=true", "world.size=30.0"]
    kinematic = load_config(None, [*walls, "body.kind=kinematic"])
    assert kinematic.body_params["bound"] == 15.0  # half the 30 x 30 square
    slider = load_config(None, [*walls, "body.kind=slider"])
    assert "bound" not in slider.body_params  # its parameters have no bound
    assert build_body(slider.body, slider.body_params).max_step == 0.1
    with pytest.raises(PluginError, match=r"^body\.kind: unknown body 'slidr'; did you mean"):
        load_config(None, [*walls, "body.kind=slidr"])
