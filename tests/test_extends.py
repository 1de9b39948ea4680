"""Agent files that extend another and state only what differs; the resolved stack printed."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import tomli_w

from cogarch.compose.config import load_config
from cogarch.compose.extends import _levels
from cogarch.compose.resolved import resolved_document
from cogarch.core.errors import ConfigError

COGARCH = str(Path(sys.executable).with_name("cogarch"))
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _stack(config):
    return [spec.to_dict() | {"name": spec.name} for spec in config.levels]


def test_a_file_extending_the_default_is_the_default_with_its_changes(tmp_path):
    mine = tmp_path / "mine.toml"
    mine.write_text('extends = "thesis"\n[levels.motor]\nfac = 5.0\n[levels.motor.lag]\n'
                    "settle = 4\n", encoding="utf-8")
    want = load_config(None, ["levels.motor.fac=5.0", "levels.motor.lag.settle=4"])
    got = load_config(mine)
    assert _stack(got) == _stack(want)
    assert got.world == want.world and got.run == want.run and got.body == want.body
    assert got.source == str(mine)


def test_a_level_of_another_kind_replaces_the_base_level_whole(tmp_path):
    mine = tmp_path / "mine.toml"
    mine.write_text('extends = "thesis"\n[levels.sensor]\nkind = "learned-sensor"\n',
                    encoding="utf-8")
    config = load_config(mine)
    assert [s.kind for s in config.levels] == ["hand-made-contexts", "learned-sensor", "motor"]
    # the hand-made sensor's keys (sectors, prototypes...) did not leak into the new kind
    assert config.level("sensor").to_dict() == load_config(
        None, ['levels.sensor={kind = "learned-sensor"}']).level("sensor").to_dict()


def test_a_new_level_goes_above_the_next_base_level_the_file_lists():
    base = {"context": {"kind": "c"}, "sensor": {"kind": "s"}, "motor": {"kind": "m"}}
    top = {"watch": {"kind": "w"}, "sensor": {"hysteresis": 0.1}, "tail": {"kind": "t"}}
    out = _levels(base, top)
    assert list(out) == ["context", "watch", "sensor", "motor", "tail"]
    assert out["sensor"] == {"kind": "s", "hysteresis": 0.1}


def test_a_path_is_read_relative_to_the_extending_file_and_chains(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "base.toml").write_text('extends = "thesis"\n[run]\niterations = 7\n',
                                        encoding="utf-8")
    (tmp_path / "sub" / "top.toml").write_text('extends = "../base.toml"\n[run]\nseed = 3\n',
                                               encoding="utf-8")
    config = load_config(tmp_path / "sub" / "top.toml")
    assert (config.run.iterations, config.run.seed) == (7, 3)


def test_a_chain_that_leads_back_or_a_bad_value_is_refused_in_one_line(tmp_path):
    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    a.write_text('extends = "b.toml"\n', encoding="utf-8")
    b.write_text('extends = "a.toml"\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"extends: 'a\.toml' leads back to .*a\.toml "
                       r"\(chain: .*a\.toml -> .*b\.toml\)$"):
        load_config(a)
    a.write_text("extends = 3\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r'a\.toml: extends: must be "thesis" or the path of '
                       r"an agent file \(got 3\)$"):
        load_config(a)
    a.write_text('extends = "missing.toml"\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"missing\.toml: cannot read agent file"):
        load_config(a)


def test_describe_agent_prints_a_whole_file_that_reads_back_to_the_same_agent(tmp_path):
    mine = tmp_path / "mine.toml"
    mine.write_text('extends = "thesis"\n[levels.motor]\nfac = 5.0\n', encoding="utf-8")
    out = subprocess.run([COGARCH, "describe", "--agent", str(mine)], capture_output=True,
                         text=True, check=True).stdout
    doc = tomllib.loads(out)
    assert doc["levels"]["motor"]["fac"] == 5.0
    assert list(doc["levels"]) == ["context", "sensor", "motor"]
    whole = tmp_path / "whole.toml"
    whole.write_text(out, encoding="utf-8")
    again = load_config(whole)
    assert resolved_document(again) == resolved_document(load_config(mine))
    bad = subprocess.run([COGARCH, "describe"], capture_output=True, text=True)
    assert bad.returncode == 2 and "give either ID or --agent FILE" in bad.stderr


def test_the_resolved_file_keeps_the_declared_sensors_and_reads_back(tmp_path):
    config = load_config(EXAMPLES / "egocentric-around.toml")
    doc = resolved_document(config)
    assert [(s["kind"], s["name"]) for s in doc["body"]["sensors"]] == [
        ("beacons", "beacons"), ("range", "range"), ("odometry", "odometry")]
    assert doc["body"]["sensors"][1]["rays"] == 32
    whole = tmp_path / "whole.toml"
    whole.write_text(tomli_w.dumps(doc), encoding="utf-8")
    assert resolved_document(load_config(whole)) == doc
