"""docs/plugins.md documents every component kind, and its tutorial plugins work as written.

Each tutorial gives its files as a line naming the path (`` `/tmp/<folder>/<path>`: ``)
followed by a fenced block; the tests write them out, register the entry points of the
tutorial's pyproject.toml (as ``pip install -e`` would) and run what the docs say.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from plugin_fixtures import install_tutorial

from cogarch.plugins import KINDS, Registry

DOC = Path(__file__).parents[1] / "docs" / "plugins.md"
COGARCH = str(Path(sys.executable).with_name("cogarch"))
FILE = re.compile(
    r"^`/tmp/(?P<folder>[\w-]+)/(?P<path>[^`]+)`:\n\n```[a-z]*\n(?P<text>.*?)^```$", re.M | re.S
)


def test_every_kind_has_a_section() -> None:
    sections = set(re.findall(r"^### `([a-z_]+)`$", DOC.read_text(encoding="utf-8"), re.M))
    kinds = set(KINDS) | {s.kind for s in Registry().specs() if s.kind in KINDS}
    missing = sorted(kinds - sections)
    assert not missing, f"docs/plugins.md has no '### `kind`' section for: {', '.join(missing)}"


def test_every_builtin_is_registered_by_entry_point() -> None:
    ours = {s.qualified for s in Registry().specs() if s.distribution == "cogarch"}
    assert {"body:kinematic", "body:dart", "world:arena", "specialisation:thesis",
            "generalisation:thesis", "command:plugins"} <= ours


def _tutorials() -> dict[str, dict[str, str]]:
    """The files of each tutorial plugin, by folder under /tmp, then by path in it."""
    found: dict[str, dict[str, str]] = {}
    for m in FILE.finditer(DOC.read_text(encoding="utf-8")):
        found.setdefault(m["folder"], {})[m["path"]] = m["text"]
    return found


def _install(folder: str, root: Path) -> dict[str, str]:
    """Write tutorial ``folder`` under ``root`` with its entry points; the env that finds it."""
    return install_tutorial(_tutorials()[folder], root)


def _run(env: dict[str, str], cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(args, env=env, cwd=cwd, capture_output=True, text=True, timeout=300)


def test_the_docs_hold_three_tutorial_plugins_with_their_tests() -> None:
    tutorials = _tutorials()
    assert set(tutorials) == {"newplugin", "pointplugin", "logplugin"}
    for files in tutorials.values():
        assert "pyproject.toml" in files and any(p.startswith("tests/") for p in files)


@pytest.mark.slow
@pytest.mark.parametrize("folder", ["newplugin", "pointplugin", "logplugin"])
def test_each_tutorial_plugin_passes_its_own_tests(folder: str, tmp_path: Path) -> None:
    env = _install(folder, tmp_path)
    res = _run(env, tmp_path, sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
               "tests")
    assert res.returncode == 0, res.stdout + res.stderr


def test_the_radius_rule_is_listed_and_described_as_the_docs_say(tmp_path: Path) -> None:
    env = _install("newplugin", tmp_path)
    doc = DOC.read_text(encoding="utf-8")
    for command, shown in (
        (["plugins", "--kind", "specialisation"],
         "radius cogarch-radius 0.1.0 cogarch_radius:RadiusSpecialisation"),
        (["describe", "radius"], "radius (float, default 0.5, > 0.0, <= 1000000.0)"),
    ):
        res = _run(env, tmp_path, COGARCH, *command)
        assert res.returncode == 0, res.stderr
        assert shown in " ".join(doc.split()) and shown in " ".join(res.stdout.split())


@pytest.fixture(scope="module")
def point(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, str], Path]:
    root = tmp_path_factory.mktemp("pointplugin")
    return _install("pointplugin", root), root


@pytest.mark.slow
def test_the_point_body_and_ring_world_run_with_every_output(
    point: tuple[dict[str, str], Path]
) -> None:
    env, root = point
    res = _run(env, root, COGARCH, "run", "ring.toml", "--quiet", "--out", "run")
    assert res.returncode == 0, res.stderr
    written = {p.name for p in (root / "run").iterdir()}
    assert {"curve.csv", "summary.json", "curve.png", "replay.html"} <= written  # replay: scene


def test_the_ring_world_names_a_bad_key(point: tuple[dict[str, str], Path]) -> None:
    env, root = point
    res = _run(env, root, COGARCH, "run", "ring.toml", "--quiet", "--set", "world.count=0")
    assert (res.returncode, res.stderr) == (1, "Error: world.count: must be >= 1 (got 0)\n")


def test_the_point_body_is_listed_and_the_oracle_skipped_as_the_docs_say(
    point: tuple[dict[str, str], Path]
) -> None:
    env, root = point
    helped = _run(env, root, COGARCH, "run", "--help")
    assert "Body to use: dart, gym, kinematic, point " in " ".join(helped.stdout.split())
    res = _run(env, root, COGARCH, "bench", "learning", "--agent", "ring.toml", "--seeds", "1",
               "--iterations", "1", "--max-cycles", "2000", "--baselines", "oracle,random")
    assert res.returncode == 0, res.stderr
    note = ("oracle: skipped: it fits differential drives only, and the body's drive is "
            "'holonomic'")
    assert f"`{note}`" in DOC.read_text(encoding="utf-8")
    assert note in res.stdout.splitlines()


@pytest.mark.slow
def test_the_iteration_log_writes_its_lines_and_needs_a_run_folder(tmp_path: Path) -> None:
    env = _install("logplugin", tmp_path)
    doc = " ".join(DOC.read_text(encoding="utf-8").split())
    res = _run(env, tmp_path, COGARCH, "run", "--body", "kinematic", "--iterations", "3",
               "--quiet", "--observer", "itlog", "--out", "run")
    assert res.returncode == 0, res.stderr
    header, *lines = (tmp_path / "run" / "observers" / "iterations.csv").read_text().splitlines()
    assert header == "iteration,cycles,target,value,efficiency" and f"`{header}`" in doc
    curve = (tmp_path / "run" / "curve.csv").read_text().splitlines()[1:]
    assert [line.split(",")[:2] for line in lines] == [row.split(",")[:2] for row in curve]
    assert all(0 < float(line.split(",")[4]) <= 1 for line in lines)  # shortest over spent
    refused = _run(env, tmp_path, COGARCH, "run", "--body", "kinematic", "--iterations", "1",
                   "--observer", "itlog")
    assert refused.returncode == 1
    assert refused.stderr == ("Error: --observer itlog: the log is written into the run folder: "
                              "give --out DIR\n")
    assert f"`{refused.stderr.strip()}`" in doc
