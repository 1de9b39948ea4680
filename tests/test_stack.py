"""The stack declared in the agent file, and every component kind replaced by a plugin's."""

from __future__ import annotations

import importlib.metadata as metadata
import sys
import textwrap
from pathlib import Path

import pytest

from cogarch import plugins
from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.core.errors import CogarchError, ConfigError, NonFiniteError
from cogarch.plugins import Registry

ROOT = Path(__file__).resolve().parents[1]
KINEMATIC = ['body.kind="kinematic"', "run.max_cycles=400", "run.iterations=50"]

PARTS = '''
"""A plugin replacing every component kind a run looks up by name."""
from dataclasses import dataclass

from cogarch.levels.snapshot import LevelView, MapView
from cogarch.core.params import Params, param


def flat(vs, points, values):
    """No evaluation anywhere."""
    return 0.0


def steady(vector, evaluation, params, rng):
    """The same probe every cycle, from the parameters."""
    return [params.speed] * len(vector)


@dataclass(frozen=True)
class SteadyParams(Params):
    speed: float = param(0.5, lo=-1.0, hi=1.0, doc="the probe of every wheel")


steady.Params = SteadyParams


def broken(vector, evaluation, params, rng):
    """A probe that is no number."""
    return [float("nan")] * len(vector)


def keep(stored, toward, gain, lo, hi):
    """Never move a prototype."""
    return list(stored)


class Farthest:
    """The node farthest from the input fires."""

    def fire(self, pmap, x):
        ids, vectors = pmap.vectors()
        d = ((vectors - x) ** 2).sum(axis=1)
        return ids[int(d.argmax())]


class Straight:
    """A sensor level with one cell per context, drawn as an abstract one-node map."""

    role = "sensor"
    needs = ("context",)
    gives = ("owner",)

    def __init__(self, params=None, *, name, world, owners):
        self.name = name
        self.handed = owners
        self.contexts = list(world.contexts())
        self.last = None
        self.cycles = 0

    def owners(self):
        return [f"{c}.straight" for c in self.contexts]

    def step(self, signal, rng):
        signal.owner = f"{signal.context}.straight"
        self.last, self.cycles = signal.context, self.cycles + 1
        return signal

    def snapshot(self, detail="all"):
        maps = tuple(
            MapView(f"{c}.cell", "abstract", 1, 0 if c == self.last else None,
                    ((0, (1.0, 2.0)),), ())
            for c in self.contexts
        )
        return LevelView(self.name, "straight", maps, f"{self.last}.cell", self.last)

    def state(self):
        return {"last": self.last, "cycles": self.cycles}

    def restore(self, f):
        self.last, self.cycles = f.optional_text("last"), f.integer("cycles", 0)


class Older(Straight):
    """The same level written for the older form: handed the levels above, not names."""

    def __init__(self, params=None, *, name, world, above):
        super().__init__(params, name=name, world=world, owners=())
        self.above = above


class _Plain:
    """A level without maps that counts its cycles."""

    def __init__(self, params=None, *, name, world, owners=()):
        self.name = name
        self.cycles = 0

    def snapshot(self, detail="all"):
        return LevelView(self.name, type(self).__name__.lower())

    def state(self):
        return {"cycles": self.cycles}

    def restore(self, f):
        self.cycles = f.integer("cycles", 0)


class Beacon(_Plain):
    """Gives a field of its own: the target of this cycle's task, in the plane."""

    role = "context"
    needs = ()
    gives = ("beacon",)

    def step(self, signal, rng):
        signal.extra["beacon"] = signal.feedback.task
        self.cycles += 1
        return signal


class Follower(Straight):
    """The one-cell sensor level, reading the beacon above as well as the context."""

    needs = ("context", "beacon")

    def step(self, signal, rng):
        assert signal.extra["beacon"] == signal.feedback.task
        return super().step(signal, rng)


class Damper(_Plain):
    """Reads the evaluation and sets it again, halved: a filter between two levels."""

    role = "context"
    needs = ("evaluation",)
    gives = ("evaluation",)

    def step(self, signal, rng):
        signal.evaluation = 0.5 * signal.evaluation
        self.cycles += 1
        return signal
'''

ENTRY_POINTS = """
[cogarch.level]
straight = fixture_parts:Straight
older = fixture_parts:Older
beacon = fixture_parts:Beacon
follower = fixture_parts:Follower
damper = fixture_parts:Damper

[cogarch.evaluation]
flat = fixture_parts:flat

[cogarch.exploration]
steady = fixture_parts:steady
broken = fixture_parts:broken

[cogarch.optimiser]
keep = fixture_parts:keep

[cogarch.activation]
farthest = fixture_parts:Farthest
"""


@pytest.fixture
def reg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Registry:
    (tmp_path / "fixture_parts.py").write_text(textwrap.dedent(PARTS), encoding="utf-8")
    info = tmp_path / "fixture_parts-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fixture-parts\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    monkeypatch.syspath_prepend(str(tmp_path))
    registry = Registry(metadata.distributions(path=[str(tmp_path), *sys.path]))
    monkeypatch.setattr(plugins, "_REGISTRY", registry)
    return registry


def _run(overrides, cycles=300):
    config = load_config(None, [*KINEMATIC, f"run.max_cycles={cycles}", *overrides])
    runner = build_runner(config, seed=0)
    runner.run(50)
    return runner


def test_an_exploration_plugin_makes_every_probe(reg):
    runner = _run(['levels.motor.exploration={kind = "steady", speed = 0.25}'], cycles=50)
    assert list(runner.motor) == [0.25, 0.25]
    assert runner.cycle == 50


def test_a_non_finite_probe_is_refused_before_it_reaches_a_map(reg):
    with pytest.raises(NonFiniteError, match=r"levels\.motor\.exploration: 'broken' returned "
                                             r"\[nan, nan\] for a 2-dimensional motor prototype"):
        _run(['levels.motor.exploration={kind = "broken"}'], cycles=5)


def test_an_optimiser_plugin_decides_how_prototypes_move(reg):
    runner = _run(['levels.motor.optimiser={kind = "keep"}'])
    moved = runner.controller.snapshot("all").level("motor")
    vectors = [v for m in moved.maps for _, v in m.nodes]
    assert vectors and all(v == (0.0, 0.0) for v in vectors)  # grown nodes start at zero too
    default = _run([]).controller.snapshot("all").level("motor")
    assert any(v != (0.0, 0.0) for m in default.maps for _, v in m.nodes)


def test_an_evaluation_plugin_scores_the_sensor_vector(reg):
    runner = _run(['levels.context.evaluation={kind = "flat"}'])
    agent = runner.controller
    assert agent.level("context").evaluate("explore", (3.0, 4.0)) == 0.0
    # no rising direction anywhere: the bearing is straight ahead, so only sector 0 ever fires
    ran = {name for name, m in agent.level("motor").maps.items() if m.clock}
    assert ran <= {"explore.motor0", "retreat.motor0"} and ran


@pytest.mark.parametrize(("activation", "fired"), [("farthest", {0, 1, 2, 3}), ("nearest", {4})])
def test_an_activation_plugin_picks_the_firing_prototype(reg, activation, fired):
    # the first cycle senses home (0, 0): targets 1-4 lie 8.49 away, target 5 (node 4) 8 away
    runner = _run(['levels.sensor.prototypes="points"',
                   f'levels.sensor.activation={{kind = "{activation}"}}'], cycles=1)
    view = runner.controller.snapshot("all").level("sensor")
    assert next(m for m in view.maps if m.name == "explore.sensor").firing in fired


def test_a_level_written_for_the_older_above_form_still_runs_with_a_warning(reg):
    with pytest.warns(CogarchDeprecationWarning, match=r"levels\.sensor: level kind 'older' "
                      r"takes above=.*take owners= instead"):
        runner = _run(['levels.sensor={kind = "older"}'], cycles=20)
    agent = runner.controller
    assert agent.level("sensor").above == (agent.level("context"),)
    assert agent.level("sensor").cycles == 20


def test_a_level_plugin_replaces_a_level_of_the_stack(reg):
    runner = _run(['levels.sensor={kind = "straight"}'])
    agent = runner.controller
    assert [type(level).__name__ for level in agent.levels] == [
        "HandMadeContexts", "Straight", "MotorMaps"
    ]
    assert sorted(agent.level("motor").maps) == ["explore.straight", "retreat.straight"]
    assert agent.level("sensor").cycles == 300
    assert agent.level("sensor").handed == ("explore", "retreat")  # the contexts, as names
    view = agent.snapshot("active").level("sensor")
    assert view.kind == "straight" and view.maps[0].space == "abstract"


def _stack(tmp_path: Path, *tables: str) -> Path:
    """The example agent file with its level tables replaced by ``tables``, top first."""
    text = (ROOT / "examples" / "thesis.toml").read_text()
    path = tmp_path / "stack.toml"
    path.write_text(text[: text.index("[levels.")] + "\n".join(tables))
    return path


CONTEXT, SENSOR, MOTOR = ('[levels.context]\nkind = "hand-made-contexts"\n',
                          '[levels.sensor]\nkind = "hand-made-sensor"\n',
                          '[levels.motor]\nkind = "motor"\n')


@pytest.mark.parametrize(
    ("tables", "message"),
    [
        # A01: a second motor level under the first: the upper one's command never reaches
        ((CONTEXT, SENSOR, MOTOR, MOTOR.replace("motor]", "motor2]")),
         r"levels\.motor: every field it gives is set again below before any level reads it "
         r"\('motor' by levels\.motor2\): the work of kind 'motor' would be lost every cycle"),
        # A03: a second context level under the first
        ((CONTEXT, CONTEXT.replace("context]", "context2]"), SENSOR, MOTOR),
         r"levels\.context: every field it gives is set again below before any level reads it "
         r"\('context', 'evaluation', 'delta', 'gradient', 'slope' by levels\.context2\)"),
        # two different sensor kinds: the upper one's owner is overwritten before the motor
        ((CONTEXT, '[levels.cell]\nkind = "straight"\n', SENSOR, MOTOR),
         r"levels\.cell: every field it gives is set again below .*\('owner' by levels\.sensor\)"),
    ],
)
def test_a_level_whose_work_is_overwritten_unread_is_refused(reg, tmp_path, tables, message):
    with pytest.raises(ConfigError, match=message):
        load_config(_stack(tmp_path, *tables), KINEMATIC)


def test_a_level_with_an_extra_motor_level_set_from_the_command_line_is_refused():
    # A02: a table added with --set goes to the bottom, under the motor level
    with pytest.raises(ConfigError, match=r"levels\.motor: .*\('motor' by levels\.extra\)"):
        load_config(None, [*KINEMATIC, 'levels.extra={kind = "motor"}'])


def test_a_stack_of_four_whose_levels_all_reach_a_reader_is_accepted(reg, tmp_path):
    # a beacon level gives a field of its own, read two levels down; a damper reads the
    # evaluation and sets it again (it is read, then overwritten): no level's work is lost
    tables = (CONTEXT, '[levels.beacon]\nkind = "beacon"\n', '[levels.damp]\nkind = "damper"\n',
              '[levels.sensor]\nkind = "follower"\n', MOTOR)
    config = load_config(_stack(tmp_path, *tables), KINEMATIC)
    assert [s.name for s in config.levels] == ["context", "beacon", "damp", "sensor", "motor"]
    runner = build_runner(config, seed=0)
    runner.run(50)
    agent = runner.controller
    assert runner.cycle == 400
    assert agent.level("beacon").cycles == agent.level("damp").cycles == 400
    assert sorted(agent.level("motor").maps) == ["explore.straight", "retreat.straight"]


def test_the_file_order_is_the_stack_order(tmp_path: Path):
    text = (ROOT / "examples" / "thesis.toml").read_text()
    motor = text.index("[levels.motor]")
    moved = text[motor:] + "\n" + text[:motor]  # the motor tables first: on top of the stack
    path = tmp_path / "upside-down.toml"
    path.write_text(moved)
    with pytest.raises(ConfigError, match=r"levels\.motor: kind 'motor' needs 'evaluation' from a "
                                          r"level above, and none gives it \(levels above: none\)"):
        load_config(path)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (['levels.motor.kind="hand-made-sensor"'],
         r"levels\.motor\.fac: unknown parameter \(known: dwell, handover, "),
        (['levels.sensor.kind="sensr"'],
         r"levels\.sensor\.kind: unknown level 'sensr' \(known: hand-made-contexts, "),
        (["levels.sensor.kind=3"], r"levels\.sensor\.kind: must be a string \(got 3\)"),
        (['levels.extra={kind = "hand-made-contexts"}'],
         r"levels\.extra: no level gives the motor command \(the bottom level, kind "
         r"'hand-made-contexts', must\)"),
        (["levels.motor=3"], r"levels\.motor: must be a table with the level's kind \(got 3\)"),
        (['levels.context.evaluation="learned"'],
         r"levels\.context\.evaluation: must be a table .* write levels\.context\.points = "
         r"'learned'"),
        (['levels.motor.exploration={kind = "nosuch"}'],
         r"levels\.motor\.exploration\.kind: unknown exploration 'nosuch'"),
    ],
)
def test_a_bad_stack_is_refused_by_key(overrides, message):
    with pytest.raises(CogarchError, match=message):
        load_config(None, [*KINEMATIC, *overrides])


def test_an_agent_file_of_the_older_form_runs_the_same_with_warnings(tmp_path: Path):
    new = (ROOT / "examples" / "thesis.toml").read_text()
    head = new[: new.index("# The stack, top first")]
    old = head + textwrap.dedent("""
        [levels.sensor]
        prototypes = "bearing"
        sectors = 8
        hysteresis = 0.2
        evaluation = "supplied"
        handover = "progress"
        horizon = 10.0
        progress_rate = 0.01
        progress = "slope"

        [levels.motor]
        fac = 10.0
        gain = "advantage"
        toward = "actuated"
        settle = 3
        follow_within = 0.2
        score = "slope"

        [levels.motor.edges]
        weak = 0.5

        [levels.motor.advantage]
        scale = 0.3
        rate = 0.01
        away = 0.3

        [levels.motor.gradient]
        need = 5e-5
        ssc = 4.0

        [levels.motor.exploration]
        radius_max = 0.9

        [levels.motor.specialisation]
        rule = "thesis"
    """)
    path = tmp_path / "old.toml"
    path.write_text(old)
    with pytest.warns(CogarchDeprecationWarning) as seen:
        config = load_config(path, KINEMATIC)
    said = " | ".join(str(w.message) for w in seen)
    assert 'write [levels.context] kind = "hand-made-contexts"' in said
    assert "levels.sensor.evaluation is read as levels.context.points" in said
    assert "levels.motor.specialisation.rule is read as levels.motor.specialisation.kind" in said
    old_run = build_runner(config, seed=3).run(5)
    new_run = build_runner(load_config(None, KINEMATIC), seed=3).run(5)
    assert [r.cycles for r in old_run.iterations] == [r.cycles for r in new_run.iterations]


def test_hand_made_contexts_refuse_a_world_that_hides_its_tasks():
    config = load_config(None, [*KINEMATIC, "world.task_visible=false"])
    with pytest.raises(ConfigError, match=r"levels\.context: hand-made contexts are chosen by the "
                                          r"task's name, which world\.task_visible = false hides"):
        build_runner(config, seed=0)
    with pytest.raises(ConfigError, match=r"world\.task_visible: must be true or false \(got 1\)"):
        load_config(None, [*KINEMATIC, "world.task_visible=1"])


def test_a_level_that_hears_what_no_level_below_reports_is_refused_before_the_run():
    # learned contexts read the fragments of one sensor map; per-context maps report none
    with pytest.raises(ConfigError, match=r"^levels\.context: kind 'learned-contexts' hears "
                       r"'fragments' from a level below, and none reports it "
                       r"\(levels below: sensor, motor\)$"):
        load_config(None, [*KINEMATIC, 'levels.context={kind = "learned-contexts"}',
                           'levels.sensor={kind = "learned-sensor", maps = "per-context"}',
                           "world.bounded=true"])
    config = load_config(None, [*KINEMATIC, 'levels.context={kind = "learned-contexts"}',
                                'levels.sensor={kind = "learned-sensor", maps = "one"}',
                                "world.bounded=true"])
    assert [spec.kind for spec in config.levels] == ["learned-contexts", "learned-sensor",
                                                     "motor"]


def test_what_a_level_needs_follows_its_parameters():
    # scores up the slope need the slope; the straight sensor level above gives none, so
    # the motor level's need is checked against the contexts' gives alone
    from cogarch.levels.base import wiring_of
    from cogarch.levels.motor import MotorParams, MotorSettings
    from cogarch.levels.motor_maps import MotorMaps

    assert wiring_of(MotorMaps, MotorSettings()).needs == ("evaluation", "delta")
    slope = MotorSettings(motor=MotorParams(score="slope"))
    assert wiring_of(MotorMaps, slope).needs == ("evaluation", "delta", "slope")
