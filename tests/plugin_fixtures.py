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

        from cogarch.core.params import Params, param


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
    "fixture_shapes.py": '''
        """A body that is no differential drive and has no bound, as a plugin may write one."""
        import math
        from dataclasses import dataclass

        from cogarch.bodies.base import Pose
        from cogarch.core.params import Params, param


        @dataclass(frozen=True)
        class SliderParams(Params):
            """Only a step length: no walls."""

            max_step: float = param(0.1, lo=0.0, lo_open=True, hi=10.0, doc="step at full command")


        class Slider:
            """Moves by (vx, vy) * max_step a cycle, heading unchanged."""

            Params = SliderParams
            drive = "holonomic"

            def __init__(self, params: SliderParams | None = None) -> None:
                self.max_step = (params or SliderParams()).max_step
                self._pose = Pose(0.0, 0.0, 0.0)

            def reset(self, seed, pose):
                self._pose = Pose(*pose)

            def apply(self, motor):
                vx, vy = (max(-1.0, min(1.0, m)) for m in motor)
                step = self.max_step / max(1.0, math.hypot(vx, vy))
                x, y, h = self._pose
                self._pose = Pose(x + vx * step, y + vy * step, h)

            def sense(self):
                return (self._pose.x, self._pose.y)

            @property
            def pose(self):
                return self._pose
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
    "fixture_observe.py": '''
        """A plugin observer with parameters and state, and level kinds with and without a role."""
        import json
        from dataclasses import dataclass

        from cogarch.run.observers import Observer
        from cogarch.core.params import Params, param

        CALLS = ("on_start", "on_cycle", "on_phase", "on_iteration", "on_end")


        @dataclass(frozen=True)
        class CounterParams(Params):
            """Parameters of the counting observer."""

            label: str = param("counts", doc="name of the JSON file written into the run folder")


        class Counter(Observer):
            """Counts the runner's calls; writes them into the run folder when the run ends."""

            def __init__(self, params: CounterParams | None = None):
                self.params = params or CounterParams()
                self.counts = dict.fromkeys(CALLS, 0)
                self.run = None

            def setup(self, run):
                self.run = run

            def _count(self, name):
                self.counts[name] += 1

            def on_start(self, start): self._count("on_start")
            def on_cycle(self, cycle): self._count("on_cycle")
            def on_phase(self, end): self._count("on_phase")
            def on_iteration(self, record): self._count("on_iteration")

            def on_end(self, end):
                self._count("on_end")
                if self.run is not None and self.run.observer_dir is not None:
                    text = json.dumps({**self.counts, "iterations": self.run.iterations})
                    self.run.observer_dir.mkdir(exist_ok=True)
                    (self.run.observer_dir / f"{self.params.label}.json").write_text(text)

            def state(self):
                return dict(self.counts)

            def restore(self, f):
                self.counts = {name: f.integer(name) for name in CALLS}


        class _Level:
            """Just the members of the level protocol (never run)."""

            needs = ()
            gives = ()

            def step(self, signal, rng):
                return signal

            def snapshot(self, detail="all"):
                raise NotImplementedError

            def state(self):
                return {}

            def restore(self, f):
                return None


        class SensorStandIn(_Level):
            """A level kind that can stand in for the default agent's sensor level."""

            role = "sensor"


        class NoRole(_Level):
            """A level kind without a role."""


        class Planner(_Level):
            """A level kind whose role names no level of the default agent."""

            role = "planner"
    ''',
    "fixture_evaluation.py": '''
        """Evaluation components that go wrong: a NaN evaluation, and a NaN gradient."""
        import math


        def nan_evaluation(vs, points, values):
            """NaN wherever it is asked."""
            return math.nan


        def flat(vs, points, values):
            """0 everywhere, but its own gradient is NaN."""
            return 0.0


        flat.gradient = lambda vs, points, values: [math.nan] * len(vs)
    ''',
}

DISTS = {
    "fixture_good-1.0": """
        [cogarch.specialisation]
        good = fixture_good:GoodRule
        twin = fixture_misc:Twin

        [cogarch.command]
        hello = fixture_good:hello
        bench.hello = fixture_good:hello
    """,
    "fixture_shapes-1.0": """
        [cogarch.body]
        slider = fixture_shapes:Slider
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
        bench.badsub = fixture_misc:not_a_command
        bench.learning = fixture_good:hello
        nogroup.hello = fixture_good:hello

        [cogarch.rule]
        typo = fixture_misc:Twin
    """,
    "fixture_observe-1.0": """
        [cogarch.observer]
        counter = fixture_observe:Counter

        [cogarch.level]
        sensor-stand-in = fixture_observe:SensorStandIn
        norole = fixture_observe:NoRole
        planner = fixture_observe:Planner
    """,
    "fixture_evaluation-1.0": """
        [cogarch.evaluation]
        nan = fixture_evaluation:nan_evaluation
        nangradient = fixture_evaluation:flat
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


def install_tutorial(files: dict[str, str], root: Path) -> dict[str, str]:
    """Write a tutorial's ``files`` under ``root`` with a dist-info folder declaring its
    pyproject's entry points; the environment in which Python finds it there."""
    import os
    import tomllib

    for path, text in files.items():
        (root / path).parent.mkdir(parents=True, exist_ok=True)
        (root / path).write_text(text, encoding="utf-8")
    project = tomllib.loads(files["pyproject.toml"])["project"]
    info = root / f"{project['name'].replace('-', '_')}-{project['version']}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {project['name']}\nVersion: {project['version']}\n",
        encoding="utf-8",
    )
    groups = [
        f"[{group}]\n" + "".join(f"{name} = {value}\n" for name, value in points.items())
        for group, points in project["entry-points"].items()
    ]
    (info / "entry_points.txt").write_text("\n".join(groups), encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k != "COGARCH_PREFER"}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(root), env.get("PYTHONPATH")) if p)
    return env
