"""Observers are given events carrying the run as it is; the older form, given the runner, still
runs with one warning."""

from __future__ import annotations

import dataclasses
import warnings

import pytest
from test_runner import ARENA, PATH, Recording, ScriptedBody

from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.run.observer_events import Cycle, End, Start
from cogarch.run.observers import Observer, Recorder
from cogarch.run.older_observers import takes_runner
from cogarch.run.progress import ProgressBar
from cogarch.run.runner import Runner
from cogarch.viz.outputs import RunPictures
from cogarch.viz.paths import IterationPaths
from cogarch.viz.replay import ReplayRecorder

# the task on after each of the six cycles of PATH: target 0 reached in cycle 2, home in 4,
# target 1 in 5, home in 6 (worked out in tests/test_runner.py's bookkeeping test)
TASKS = ["explore", "retreat", "retreat", "explore", "retreat", "explore"]


class Events(Observer):
    """Keeps every event it is given, in order."""

    def __init__(self) -> None:
        self.seen: list[object] = []

    def on_start(self, start: Start) -> None:
        self.seen.append(start)

    def on_cycle(self, cycle: Cycle) -> None:
        self.seen.append(cycle)

    def on_phase(self, end: object) -> None:
        self.seen.append(end)

    def on_iteration(self, record: object) -> None:
        self.seen.append(record)

    def on_end(self, end: End) -> None:
        self.seen.append(end)

    def of(self, kind: type) -> list:
        return [e for e in self.seen if isinstance(e, kind)]


class Older(Observer):
    """An observer of the older form: each callback takes the runner."""

    def __init__(self) -> None:
        self.runners: set[int] = set()
        self.cycles: list[int] = []
        self.poses: list[tuple[float, float]] = []
        self.phases: list[str] = []
        self.records: list[int] = []
        self.result = None

    def on_start(self, runner) -> None:
        self.runners.add(id(runner))

    def on_cycle(self, runner) -> None:
        self.runners.add(id(runner))
        self.cycles.append(runner.cycle)
        self.poses.append(tuple(runner.body.pose[:2]))

    def on_phase(self, runner, end) -> None:
        self.phases.append(end.task)

    def on_iteration(self, runner, record) -> None:
        self.records.append(record.iteration)

    def on_end(self, runner, result) -> None:
        self.result = result


class CyclesOnly(Observer):
    """The older form, with only on_cycle of its own."""

    def __init__(self) -> None:
        self.cycles: list[int] = []

    def on_cycle(self, runner) -> None:
        self.cycles.append(runner.cycle)


def _runner(*observers: object, body: ScriptedBody | None = None) -> Runner:
    return Runner(Recording(), body or ScriptedBody(PATH), ARENA, RandomStream(5),
                  list(observers), max_cycles=100)


def test_a_new_form_observer_is_given_the_run_as_it_is_at_each_callback() -> None:
    log, body = Events(), ScriptedBody(PATH)
    runner = _runner(log, body=body)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CogarchDeprecationWarning)  # the new form: no warning
        result = runner.run(2)
    (start,) = log.of(Start)
    assert (start.cycle, start.pose[:2], start.sensor, start.task) == (0, (0.0, 0.0), (),
                                                                       "explore")
    assert start.world is ARENA and start.body is body and start.iterations == ()
    assert start.roles == {} and start.snapshot is None  # a controller without levels
    cycles = log.of(Cycle)
    assert [c.cycle for c in cycles] == [1, 2, 3, 4, 5, 6]
    assert [tuple(c.pose[:2]) for c in cycles] == PATH[1:]  # where the body went
    assert [c.sensor for c in cycles] == PATH[1:]  # it senses its position
    assert [c.task for c in cycles] == TASKS
    assert all(list(c.motor) == [0.0, 0.0] for c in cycles)
    (end,) = log.of(End)
    assert end is log.seen[-1] and end.result is result
    assert (end.cycle, end.pose[:2], end.sensor) == (6, (0.0, 0.0), (0.0, 0.0))
    # within a cycle: the phase end, then the iteration, then the cycle
    kinds = [type(e).__name__ for e in log.seen[1:5]]
    assert kinds == ["Cycle", "PhaseEnd", "Cycle", "Cycle"]
    assert [type(e).__name__ for e in log.seen[5:8]] == ["PhaseEnd", "IterationRecord", "Cycle"]
    assert log.seen[6] == result.iterations[0]


def test_events_are_frozen_and_say_they_are_not_the_runner() -> None:
    log = Events()
    _runner(log).run(1)
    cycle = log.of(Cycle)[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        cycle.cycle = 7  # type: ignore[misc]
    with pytest.raises(AttributeError, match=r"Cycle has no 'body': observers are given the "
                                             r"events of cogarch.run.observer_events"):
        _ = cycle.body  # type: ignore[attr-defined]


def test_a_resumed_run_starts_at_its_checkpoint_with_the_iterations_done() -> None:
    straight = _runner()
    saved: list[dict] = []
    straight.checkpoint, straight.checkpoint_every = lambda r: saved.append(r.state()), 4
    done = straight.run(2)
    body = ScriptedBody(PATH)
    body.i = 4  # the body where it was at cycle 4
    log = Events()
    resumed = _runner(log, body=body)
    resumed.restore(Fields(saved[0], "runner"))
    result = resumed.run(2)
    (start,) = log.of(Start)
    assert start.cycle == 4 and start.iterations == (done.iterations[0],)
    assert start.pose[:2] == PATH[4] and start.sensor == PATH[4]
    assert [c.cycle for c in log.of(Cycle)] == [5, 6]
    assert result.iterations == done.iterations


def test_an_observer_of_the_older_form_still_runs_and_warns_once() -> None:
    older, only, new = Older(), CyclesOnly(), Events()
    runner = _runner(older, only, new)
    with pytest.warns(CogarchDeprecationWarning) as caught:
        result = runner.run(2)
    messages = [str(w.message) for w in caught if w.category is CogarchDeprecationWarning]
    assert len(messages) == 2  # one per older class, however many cycles
    assert messages[0] == (
        "observer Older: callbacks taking the runner are the older form; write on_start(start), "
        "on_cycle(cycle), on_phase(end), on_iteration(record), on_end(end), given the events of "
        "cogarch.run.observer_events"
    )
    assert messages[1].startswith("observer CyclesOnly: ")
    assert older.runners == {id(runner)}
    assert older.cycles == only.cycles == [1, 2, 3, 4, 5, 6]
    assert older.poses == PATH[1:]
    assert older.phases == ["explore", "retreat", "explore", "retreat"]
    assert older.records == [1, 2] and older.result is result
    assert older.cycles == [c.cycle for c in new.of(Cycle)]


def test_the_older_form_is_told_by_its_callbacks_signatures() -> None:
    class TwoArguments(Observer):
        def on_end(self, r, res) -> None:
            pass

    class NamedRunner(Observer):
        def on_start(self, runner) -> None:
            pass

    class Plain:  # not a subclass: judged by its callbacks too
        def on_iteration(self, runner, record) -> None:
            pass

    for older in (Older, CyclesOnly, TwoArguments, NamedRunner, Plain):
        assert takes_runner(older), older
    for newer in (Observer, Events, Recorder, ProgressBar, IterationPaths, ReplayRecorder,
                  RunPictures):
        assert not takes_runner(newer), newer


def test_the_progress_bar_counts_the_cycles_of_a_resumed_run() -> None:
    class Tty:
        def __init__(self) -> None:
            self.text = ""

        def isatty(self) -> bool:
            return True

        def write(self, text: str) -> None:
            self.text += text

        def flush(self) -> None:
            pass

    straight = _runner()
    saved: list[dict] = []
    straight.checkpoint, straight.checkpoint_every = (
        lambda r: saved.append({"runner": r.state(), "task": r.tasks.state()}), 5)
    straight.run(2)
    body = ScriptedBody(PATH)
    body.i = 5
    tty = Tty()
    resumed = _runner(ProgressBar(2, tty), body=body)
    resumed.restore(Fields(saved[0]["runner"], "runner"))
    resumed.tasks.restore(Fields(saved[0]["task"], "task"))
    resumed.run(2)
    # iteration 1 ended at cycle 4 before the checkpoint; iteration 2 at cycle 6, after it
    assert "2/2 iterations, 6 cycles" in tty.text


def test_the_agents_levels_are_read_through_the_events_snapshot() -> None:
    from cogarch.compose.build import build_runner
    from cogarch.compose.config import load_config

    log = Events()
    config = load_config(None, ['body.kind="kinematic"', "run.max_cycles=30"])
    runner = build_runner(config, observers=[log])
    runner.run(1)
    (start,) = log.of(Start)
    assert start.roles == {"context": "context", "sensor": "sensor", "motor": "motor"}
    assert [lv.name for lv in start.snapshot("none").levels] == ["context", "sensor", "motor"]
    last = log.of(Cycle)[-1]
    assert last.cycle == 30 and last.pose == runner.body.pose
    assert last.snapshot("all") == runner.controller.snapshot("all")  # read when asked
