"""Packaging promises: every imported library is declared, every command is listed."""

from __future__ import annotations

import ast
import re
import sys
from importlib import metadata
from pathlib import Path

import click
import pytest

from cogarch.cli import cli

PACKAGE = Path(__file__).resolve().parents[1] / "cogarch"


def _imported_top_modules() -> set[str]:
    names: set[str] = set()
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {"cogarch"}


def _declared() -> set[str]:
    requires = metadata.requires("cogarch") or []
    return {
        re.split(r"[ <>=!~;\[]", r, maxsplit=1)[0].lower().replace("_", "-")
        for r in requires
        if "extra ==" not in r
    }


def test_every_imported_library_is_a_declared_dependency():
    providers = metadata.packages_distributions()
    declared = _declared()
    missing = {}
    for module in _imported_top_modules():
        dists = {d.lower().replace("_", "-") for d in providers.get(module, [module])}
        if not dists & declared:
            missing[module] = sorted(dists)
    assert not missing, f"imported but not declared in pyproject.toml: {missing}"


def test_every_command_of_the_cli_is_a_registered_component():
    registered = {ep.name for ep in metadata.entry_points(group="cogarch.command")}
    own = set(click.Group.list_commands(cli, click.Context(cli)))
    assert own <= registered, f"not listed by cogarch plugins: {sorted(own - registered)}"


@pytest.mark.parametrize("name", sorted(click.Group.list_commands(cli, click.Context(cli))))
def test_help_texts_carry_no_rst_markup(name: str):
    command = cli.commands[name]
    texts = [command.help or ""] + [getattr(p, "help", "") or "" for p in command.params]
    if isinstance(command, click.Group):
        texts += [sub.help or "" for sub in command.commands.values()]
    assert not [t for t in texts if "``" in t]
