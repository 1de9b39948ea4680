"""The package's floors (docs/architecture.md): imports only go down, level kinds stay apart."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "cogarch"

FLOORS: tuple[tuple[str, ...], ...] = (
    ("core", "bodies", "worlds.base", "worlds.facts", "worlds.geometry"),
    ("model", "rules", "plugins"),
    ("worlds", "sensors"),
    ("levels",),
    ("run",),
    ("compose", "checkpoint", "bench", "experiments", "viz"),
    ("testing", "cli", "checkpoint.command"),
)
"""Floors from the ground up, by module or package under ``cogarch`` (the longest name
that matches a module places it)."""


def _module(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def floor_of(module: str) -> int:
    """The floor of ``module`` (dotted, under cogarch): its longest listed prefix's; the
    package's face (``cogarch`` itself) stands on the top floor."""
    if not module:
        return len(FLOORS) - 1
    best, floor = -1, -1
    for i, names in enumerate(FLOORS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and len(name) > best:
                best, floor = len(name), i
    assert floor >= 0, f"cogarch.{module} is on no floor of tests/test_floors.py"
    return floor


def imports_of(path: Path) -> set[str]:
    """The cogarch modules ``path`` imports, anywhere in it (inside functions too)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] if node.module.startswith("cogarch.") else []
            if node.module == "cogarch":
                names = [f"cogarch.{a.name}" for a in node.names]
            found.update(names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("cogarch."))
    return {name.removeprefix("cogarch.") for name in found}


def test_the_floor_table_places_every_module_and_a_prefix_rule_by_hand():
    assert floor_of("levels.signal") == 3 and floor_of("core.fields") == 0
    assert floor_of("checkpoint.command") == 6 and floor_of("checkpoint.files") == 5
    for path in PACKAGE.rglob("*.py"):
        floor_of(_module(path))


def test_no_import_points_up_a_floor():
    up = []
    for path in sorted(PACKAGE.rglob("*.py")):
        here = _module(path)
        for target in sorted(imports_of(path)):
            if floor_of(target) > floor_of(here):
                up.append(f"cogarch.{here} (floor {floor_of(here) + 1}) imports cogarch.{target} "
                          f"(floor {floor_of(target) + 1})")
    assert not up, "imports that point up a floor:\n" + "\n".join(up)


def test_no_level_kind_imports_another_level_kind():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    kinds = {value.split(":")[0].removeprefix("cogarch.")
             for value in project["project"]["entry-points"]["cogarch.level"].values()}
    assert len(kinds) >= 5
    crossed = [(kind, other) for kind in kinds
               for other in imports_of(PACKAGE / (kind.replace(".", "/") + ".py"))
               if other in kinds and other != kind]
    assert not crossed, f"level kinds importing another kind: {crossed}"
