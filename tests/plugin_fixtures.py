"""Tiny fixture plugin distributions (dist-info folders and modules) written to a folder."""

from __future__ import annotations

import textwrap
from pathlib import Path

__all__ = ["DISTS", "write_fixtures"]

MODULES = {
    "fixture_good.py": '''
        """A working fixture plugin: a specialisation rule with parameters, and a command."""
        from dataclasses import dataclass

        import click

        from cogarch.params import Params, param


        @dataclass(frozen=True)
        class GoodParams(Params):
            """Parameters of the good rule."""

            reach: float = param(0.5, lo=0.0, doc="how far the rule looks")


        class GoodRule:
            """Always grow a node: the simplest specialisation there is."""

            def __init__(self, params: GoodParams | None = None) -> None:
                self.params = params or GoodParams()

            def successor(self, pmap, active, probe):
                new = pmap.add_node([0.0] * pmap.dim, origin=pmap.vector(active))
                pmap.transition(active, new)
                return new, True


        @click.command()
        @click.option("--name", default="world")
        def hello(name):
            """Say hello (a command added by a plugin)."""
            click.echo(f"hello {name}")
    ''',
    "fixture_badimport.py": '''
        raise RuntimeError("this plugin cannot be imported")
    ''',
    "fixture_misc.py": '''
        """Plugins that go wrong after importing."""


        class BoomRule:
            """Raises when built."""

            def __init__(self):
                raise RuntimeError("boom in factory")

            def successor(self, pmap, active, probe):
                return active, False


        def make_wrong():
            """Returns a string instead of a rule."""
            return "not a rule"


        class FakeBody:
            """Claims the name of cogarch's kinematic body."""

            def reset(self, seed, pose): ...
            def apply(self, motor): ...
            def sense(self): return (0.0, 0.0)
            pose = (0.0, 0.0, 0.0)


        class Twin:
            """Claimed by two fixture distributions."""

            def successor(self, pmap, active, probe):
                return active, False


        not_a_command = 42
    ''',
}

DISTS = {
    "fixture_good-1.0": """
        [cogarch.specialisation]
        good = fixture_good:GoodRule
        twin = fixture_misc:Twin

        [cogarch.command]
        hello = fixture_good:hello
    """,
    "fixture_badimport-1.0": """
        [cogarch.specialisation]
        badimport = fixture_badimport:Rule
    """,
    "fixture_bad-2.0": """
        [cogarch.specialisation]
        boom = fixture_misc:BoomRule
        module = fixture_misc
        wrongtype = fixture_misc:make_wrong

        [cogarch.command]
        badcmd = fixture_misc:not_a_command
        run = fixture_good:hello

        [cogarch.rule]
        typo = fixture_misc:Twin
    """,
    "fixture_dup-1.0": """
        [cogarch.body]
        kinematic = fixture_misc:FakeBody

        [cogarch.specialisation]
        twin = fixture_misc:Twin
    """,
}


def write_fixtures(root: Path) -> Path:
    """Write the fixture modules and their dist-info folders under ``root``; return it."""
    for name, text in MODULES.items():
        (root / name).write_text(textwrap.dedent(text).lstrip(), encoding="utf-8")
    for dist, entry_points in DISTS.items():
        info = root / f"{dist}.dist-info"
        info.mkdir()
        name, version = dist.split("-")
        (info / "METADATA").write_text(
            f"Metadata-Version: 2.1\nName: {name.replace('_', '-')}\nVersion: {version}\n",
            encoding="utf-8",
        )
        (info / "entry_points.txt").write_text(textwrap.dedent(entry_points), encoding="utf-8")
    return root
