"""Every listed component says how it is selected (``select``), and that selection runs."""

from __future__ import annotations

import copy
import importlib.metadata as metadata
import json
import sys
import tomllib
from pathlib import Path

import pytest
from click.testing import CliRunner
from plugin_fixtures import write_fixtures

from cogarch import plugins
from cogarch.cli import cli
from cogarch.compose.config import DEFAULT_WORLD, apply_override, default_text

TABLES = {
    "world": "world",
    "specialisation": "levels.motor.specialisation",
    "generalisation": "levels.motor.generalisation",
    "exploration": "levels.motor.exploration",
    "optimiser": "levels.motor.optimiser",
    "lag": "levels.motor.lag",
    "gain": "levels.motor.gain",
    "activation": "levels.sensor.activation",
    "evaluation": "levels.context.evaluation",
    "route": "levels.context.route",
}
"""Where each kind is chosen on the default agent (the agent-file syntax of issue 9)."""

OPTIONS = {"body": "--body", "observer": "--observer"}

LISTS = {"sensor": "body.sensors"}
"""Kinds chosen as an entry of a list of tables: the selected one is the list's last."""

def _listing() -> list[dict]:
    res = CliRunner().invoke(cli, ["plugins", "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.output)


LISTED = [row for row in _listing() if row["kind"] != "command"]


def _at(doc: dict, path: str):
    for part in path.split("."):
        doc = doc[part]
    return doc


def _selected(row: dict) -> str:
    """The id the row's select puts where its kind is chosen, worked out from the arguments
    (its first two: a component's ``select_with`` follows them)."""
    select = row["select"][:2]
    if row["kind"] in OPTIONS:
        assert select[0] == OPTIONS[row["kind"]], select
        return select[1]
    assert select[0] == "--set", select
    raw = tomllib.loads(default_text())
    apply_override(raw, select[1])
    if row["kind"] in LISTS:
        return _at(raw, LISTS[row["kind"]])[-1]["kind"]
    if row["kind"] == "level":
        key = select[1].partition("=")[0].removesuffix(".kind")
        assert key.startswith("levels.") and key.count(".") == 1, key
        return _at(raw, key)["kind"]
    return _at(raw, TABLES[row["kind"]])["kind"]


def test_commands_have_no_select_and_every_other_kind_does() -> None:
    rows = _listing()
    assert all("select" not in r for r in rows if r["kind"] == "command")
    assert {r["kind"] for r in rows} - {"command"} == {*TABLES, *OPTIONS, *LISTS, "level"}
    assert all("select" in r for r in LISTED)


@pytest.mark.parametrize("row", LISTED, ids=[f"{r['kind']}:{r['id']}" for r in LISTED])
def test_select_of_each_usable_component_names_it_where_its_kind_is_chosen(row: dict) -> None:
    if row["status"] != "ok":
        assert row["select"] is None and "cannot be selected" in row["error"], row
        return
    assert all(isinstance(a, str) for a in row["select"])
    assert _selected(row) == row["id"]


def _case(row: dict):
    return pytest.param(row, id=f"{row['kind']}:{row['id']}")


@pytest.mark.parametrize("row", [_case(r) for r in LISTED])
def test_select_of_each_listed_component_runs(row: dict, tmp_path: Path) -> None:
    assert row["select"], row.get("error")
    args = ["run", "--body", "kinematic", *row["select"], "--iterations", "1",
            "--set", "run.max_cycles=300", "--out", str(tmp_path / "run"), "--quiet"]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code in (0, 3), res.output


def test_listing_and_describe_show_the_select_line() -> None:
    listing = CliRunner().invoke(cli, ["plugins", "--kind", "world"]).output
    assert "select: cogarch run --set world.kind=arena" in listing
    described = CliRunner().invoke(cli, ["describe", "observer:replay"]).output
    assert "Select it on the default agent: cogarch run --observer replay" in described


@pytest.fixture
def reg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> plugins.Registry:
    root = write_fixtures(tmp_path)
    monkeypatch.syspath_prepend(str(root))
    monkeypatch.delenv(plugins.PREFER_ENV, raising=False)
    return plugins.Registry(metadata.distributions(path=[str(root), *sys.path]))


def test_a_level_is_selected_by_its_role_or_is_broken_saying_why(reg: plugins.Registry) -> None:
    specs = {s.id: s for s in reg.validate("level")}
    assert specs["sensor-stand-in"].select == (
        "--set", 'levels.sensor={kind = "sensor-stand-in"}')
    levels = ", ".join(sorted(tomllib.loads(default_text())["levels"]))
    assert specs["norole"].status == "broken"
    assert specs["norole"].error == f"cannot be selected: has no role (the default agent's " \
        f"levels: {levels})"
    assert specs["planner"].error == "cannot be selected: has role 'planner', which names no " \
        f"level (the default agent's levels: {levels})"
    assert reg.validate("observer") and reg.spec("observer", "counter").select == (
        "--observer", "counter")


def test_a_component_that_needs_others_ends_its_select_with_them(
    reg: plugins.Registry, monkeypatch: pytest.MonkeyPatch
) -> None:
    import fixture_shapes

    also = ("--set", 'world={kind = "track"}')
    monkeypatch.setattr(fixture_shapes.Slider, "select_with", also, raising=False)
    assert reg.load("body", "slider") is not None
    assert reg.spec("body", "slider").select == ("--body", "slider", *also)


def test_a_select_with_that_is_no_tuple_of_strings_is_broken(
    reg: plugins.Registry, monkeypatch: pytest.MonkeyPatch
) -> None:
    import fixture_shapes

    monkeypatch.setattr(fixture_shapes.Slider, "select_with", ["--body"], raising=False)
    [spec] = [s for s in reg.validate("body") if s.id == "slider"]
    assert spec.status == "broken"
    assert spec.error == "cannot be selected: select_with must be a tuple of strings " \
        "(got ['--body'])"


def test_a_level_role_is_checked_against_the_agent_it_is_selected_on(tmp_path: Path) -> None:
    root = write_fixtures(tmp_path)
    sys.path.insert(0, str(root))
    try:
        agent = {"levels": {"planner": {"kind": "planner"}}}
        reg = plugins.Registry(metadata.distributions(path=[str(root), *sys.path]), agent=agent)
        assert reg.load("level", "planner") is not None
        assert reg.spec("level", "planner").select == ("--set", "levels.planner.kind=planner")
    finally:
        sys.path.remove(str(root))


@pytest.mark.parametrize(
    ("ident", "agent", "expected"),
    [
        ("arena", {"world": {"kind": "arena", "size": 9.0}}, "world.kind=arena"),
        ("arena", {"world": {"size": 9.0}}, "world.kind=arena"),  # no kind: the default
        ("other", {"world": {"size": 9.0}}, 'world={kind = "other"}'),
        ("other", {"world": {"kind": "arena"}}, 'world={kind = "other"}'),
        ("true", {"world": {"kind": "true"}}, 'world.kind="true"'),
        ("inf", {"world": {"kind": "inf"}}, 'world.kind="inf"'),
        ('odd"name', {}, 'world={kind = "odd\\"name"}'),
    ],
)
def test_select_args_keep_the_default_agent_table_only_for_its_own_component(
    ident: str, agent: dict, expected: str
) -> None:
    select = plugins.select_args("world", ident, agent, "arena")
    assert select == ("--set", expected)
    raw = copy.deepcopy(agent)
    apply_override(raw, select[1])
    assert raw["world"]["kind"] == ident  # read back as the very id, a string
    kept = agent.get("world", {}).get("kind", "arena") == ident
    assert raw["world"] == ({**agent["world"], "kind": ident} if kept else {"kind": ident})


def test_the_world_a_table_without_kind_selects_is_the_one_the_agent_file_builds() -> None:
    assert plugins.KINDS["world"].default == DEFAULT_WORLD


def test_a_component_is_selected_where_its_kind_stands_in_the_agent() -> None:
    from cogarch.plugins.selection import placed

    agent = {"levels": {"top": {"kind": "x"}, "middle": {"kind": "y", "activation": {}},
                        "bottom": {"kind": "z", "activation": {"kind": "nearest"},
                                   "lag": {"kind": "thesis"}}}}
    # the first level, top first, whose table holds one of that kind's tables
    assert placed("levels.*.activation", agent) == "levels.middle.activation"
    assert placed("levels.*.lag", agent) == "levels.bottom.lag"
    assert placed("levels.*.gain", agent) is None  # no level has one
    assert placed("levels.motor.gain", agent) == "levels.motor.gain"  # a key path as it is
    assert placed("levels.*.activation", {"levels": {"top": {"activation": "nearest"}}}) is None
