"""docs/sensors.md names every sensor kind, and its tutorial sensor works as written.

The tutorial's files are lines naming a path (`` `/tmp/sensorplugin/<path>`: ``) followed by
a fenced block; the test writes them out, registers the entry points of its pyproject.toml
(as ``pip install -e`` would) and runs what the docs say.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from plugin_fixtures import install_tutorial

DOC = Path(__file__).parents[1] / "docs" / "sensors.md"
COGARCH = str(Path(sys.executable).with_name("cogarch"))
FILE = re.compile(
    r"^`/tmp/sensorplugin/(?P<path>[^`]+)`:\n\n```[a-z]*\n(?P<text>.*?)^```$", re.M | re.S
)
KINDS = ("position", "heading", "range", "beacons", "bumper", "odometry")


def test_every_built_in_kind_has_a_row() -> None:
    text = DOC.read_text(encoding="utf-8")
    missing = [k for k in KINDS if not re.search(rf"^\| `{k}` \|", text, re.M)]
    assert not missing, f"docs/sensors.md has no row for: {', '.join(missing)}"


@pytest.fixture(scope="module")
def plugin(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, str], Path]:
    root = tmp_path_factory.mktemp("sensorplugin")
    files = {m["path"]: m["text"] for m in FILE.finditer(DOC.read_text(encoding="utf-8"))}
    assert {"pyproject.toml", "clearance.toml"} <= set(files)
    env = install_tutorial(files, root)
    return env, root


def _run(env: dict[str, str], cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(args, env=env, cwd=cwd, capture_output=True, text=True, timeout=600)


def test_the_tutorial_sensor_passes_its_own_tests(plugin: tuple[dict[str, str], Path]) -> None:
    env, root = plugin
    res = _run(env, root, sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests")
    assert res.returncode == 0, res.stdout + res.stderr


def test_the_tutorial_sensor_is_listed_and_runs_as_the_docs_say(
    plugin: tuple[dict[str, str], Path]
) -> None:
    env, root = plugin
    listed = _run(env, root, COGARCH, "plugins", "--kind", "sensor")
    assert listed.returncode == 0 and "clearance" in listed.stdout, listed.stderr
    res = _run(env, root, COGARCH, "run", "clearance.toml", "--quiet", "--out", "run")
    assert res.returncode == 0, res.stderr
    assert len((root / "run" / "curve.csv").read_text(encoding="utf-8").splitlines()) == 3
    bad = _run(env, root, COGARCH, "run", "clearance.toml", "--set",
               'body.sensors=[{kind = "position"}, {kind = "clearance", clearance = -1}]')
    doc = " ".join(DOC.read_text(encoding="utf-8").split())
    shown = "body.sensors[1].clearance: unknown parameter (known: max_range, noise, noise_scale)"
    assert bad.returncode == 1 and bad.stderr.strip() == f"Error: {shown}" and shown in doc
