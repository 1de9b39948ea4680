"""The CLI with fixture plugins on PYTHONPATH: listing, describe, plugin commands, failures."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import click
import pytest
from click.testing import CliRunner
from plugin_fixtures import write_fixtures

from cogarch.cli import cli

COGARCH = [str(Path(sys.executable).with_name("cogarch"))]


@pytest.fixture(scope="module")
def env(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    root = write_fixtures(tmp_path_factory.mktemp("cli-plugins"))
    out = {k: v for k, v in os.environ.items() if k != "COGARCH_PREFER"}
    out["PYTHONPATH"] = os.pathsep.join([str(root), out.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return out


def _run(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*COGARCH, *args], env=env, capture_output=True, text=True, timeout=120)


def test_plugins_json_lists_everything_and_marks_broken(env: dict[str, str]) -> None:
    res = _run(env, "plugins", "--json")
    assert res.returncode == 0, res.stderr
    rows = {(r["kind"], r["id"], r["distribution"]): r for r in json.loads(res.stdout)}
    good = rows[("specialisation", "good", "fixture-good")]
    assert good["status"] == "ok" and good["version"] == "1.0"
    assert good["entry_point"] == "fixture_good:GoodRule"
    broken = rows[("specialisation", "badimport", "fixture-badimport")]
    assert broken["status"] == "broken" and "RuntimeError" in broken["error"]
    assert rows[("body", "kinematic", "cogarch")]["status"] == "ok"
    assert rows[("body", "kinematic", "fixture-dup")]["status"] == "broken"


def test_plugins_text_marks_broken(env: dict[str, str]) -> None:
    res = _run(env, "plugins", "--kind", "specialisation")
    assert res.returncode == 0, res.stderr
    assert "BROKEN import failed: RuntimeError: this plugin cannot be imported" in res.stdout
    assert "fixture-bad 2.0  fixture_misc:BoomRule" in res.stdout


def test_plugin_command_runs(env: dict[str, str]) -> None:
    res = _run(env, "hello", "--name", "plugins")
    assert (res.returncode, res.stdout.strip()) == (0, "hello plugins")
    listing = _run(env, "--help")
    assert listing.returncode == 0 and "hello" in listing.stdout and "badcmd" in listing.stdout


def test_a_dotted_plugin_command_joins_its_group(env: dict[str, str]) -> None:
    res = _run(env, "bench", "hello", "--name", "bench")
    assert (res.returncode, res.stdout.strip()) == (0, "hello bench")
    listing = _run(env, "bench", "--help")
    assert listing.returncode == 0, listing.stderr
    names = [line.split()[0] for line in listing.stdout.split("Commands:")[1].splitlines()
             if line.strip()]
    assert {"badsub", "hello", "learning", "memory", "speed"} <= set(names)
    top = _run(env, "--help").stdout
    assert "bench.hello" not in top and "bench.badsub" not in top and "nogroup.hello" in top


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["bench", "badsub"], "command 'bench.badsub' from fixture-bad 2.0 "),
        (["bench", "badsub"], "lacks name, main of the command protocol"),
        (["nogroup.hello"], "command 'nogroup.hello' from fixture-bad 2.0 (fixture_good:hello): "
                            "no cogarch group 'nogroup' to join (groups: bench)"),
    ],
)
def test_a_broken_dotted_command_says_why(env: dict[str, str], args: list[str],
                                          message: str) -> None:
    res = _run(env, *args)
    assert res.returncode == 1, (res.stdout, res.stderr)
    assert message in res.stderr and "Traceback" not in res.stderr, res.stderr


def test_a_plugin_cannot_take_a_subcommand_name_cogarch_uses(env: dict[str, str]) -> None:
    res = _run(env, "plugins", "--json")
    key = ("command", "bench.learning")
    rows = [r for r in json.loads(res.stdout) if (r["kind"], r["id"]) == key]
    by_dist = {r["distribution"]: r for r in rows}
    assert by_dist["cogarch"]["status"] == "ok"
    assert by_dist["fixture-bad"]["status"] == "broken"
    assert "duplicate name: cogarch already provides command 'bench.learning'" in \
        by_dist["fixture-bad"]["error"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["badcmd"], "lacks name, main of the command protocol"),
        (["run", "--quiet", "--set", "levels.motor.specialisation={rule='boom'}"],
         "factory raised RuntimeError: boom in factory"),
        (["run", "--quiet", "--set", "levels.motor.specialisation.rule=badimport"],
         "import failed: RuntimeError: this plugin cannot be imported"),
        (["describe", "twin"], "duplicate name"),
        (["describe", "godo"], "did you mean 'good'?"),
    ],
)
def test_broken_plugins_fail_cleanly(env: dict[str, str], args: list[str], message: str) -> None:
    res = _run(env, *args)
    assert res.returncode == 1, (res.stdout, res.stderr)
    assert message in res.stderr and "Traceback" not in res.stderr, res.stderr


def test_an_unknown_name_is_one_line_of_usable_and_broken_names(env: dict[str, str]) -> None:
    res = _run(env, "describe", "specialisation:ghost")
    assert res.returncode == 1
    assert res.stderr == (
        "Error: unknown specialisation 'ghost' "
        "(known: good, gwr, thesis; broken: badimport, boom, module, twin, wrongtype)\n"
    )


def test_describe_prints_doc_and_parameters(env: dict[str, str]) -> None:
    res = _run(env, "describe", "good")
    assert res.returncode == 0, res.stderr
    assert "specialisation:good  from fixture-good 1.0 (fixture_good:GoodRule)" in res.stdout
    assert "Always grow a node" in res.stdout
    assert "reach (float, default 0.5, >= 0.0)" in res.stdout
    assert '[levels.motor.specialisation] with rule = "good"' in res.stdout


def test_run_an_example_agent_file_with_overrides(env: dict[str, str]) -> None:
    example = Path(__file__).parents[1] / "examples" / "thesis.toml"
    res = _run(env, "run", str(example), "--body", "kinematic", "--iterations", "2", "--quiet",
               "--set", "levels.motor.fac=5")
    assert res.returncode == 0, res.stderr
    assert "2/2 iterations" in res.stdout


def test_import_loads_no_plugin_nor_dartpy_nor_meshcat(env: dict[str, str]) -> None:
    code = (
        "import sys, cogarch, cogarch.compose.config, cogarch.cli\n"
        "from cogarch.compose.config import load_config\n"
        "load_config(None, ['body.kind=\"kinematic\"'])\n"
        "bad = [m for m in ('dartpy', 'meshcat', 'fixture_good', 'fixture_misc', 'cogarch_gwr',"
        " 'cogarch.bodies.dart') if m in sys.modules]\n"
        "print(bad)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]"


def _commands(group: click.Group, prefix: str = "") -> list[tuple[str, click.Command]]:
    out = []
    for name, command in group.commands.items():
        out.append((prefix + name, command))
        if isinstance(command, click.Group):
            out += _commands(command, f"{prefix}{name} ")
    return out


@pytest.mark.parametrize(("name", "command"), _commands(cli))
def test_every_command_help_has_examples(name: str, command: click.Command) -> None:
    res = CliRunner().invoke(cli, [*name.split(), "--help"])
    assert res.exit_code == 0
    assert "Example" in res.output, f"cogarch {name} --help shows no example"


@pytest.mark.parametrize("command", [["run"], ["bench", "learning"]])
def test_body_help_lists_the_registered_bodies(env: dict[str, str], command: list[str]) -> None:
    res = _run(env, *command, "--help")
    assert res.returncode == 0, res.stderr
    help_text = " ".join(res.stdout.split())  # unwrapped
    assert "--body NAME Body to use: dart, gym, kinematic, slider (default: the agent file's)." \
        in help_text
