"""The runner: iteration bookkeeping, determinism of whole runs, the NaN sensor guard."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from cogarch.bodies import KinematicBody, Pose
from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.compose.session import run_session
from cogarch.core.errors import NonFiniteError, ValidationError
from cogarch.core.rng import RandomStream
from cogarch.levels.agent import Feedback
from cogarch.run.observers import Observer, Recorder
from cogarch.run.runner import Runner
from cogarch.worlds import Arena, Target

KINEMATIC = ['body.kind="kinematic"']


# -- fakes ----------------------------------------------------------------------------


class ScriptedBody:
    """A body that visits given positions, one per cycle."""

    max_step = 1.0

    def __init__(self, positions):
        self.positions = list(positions)
        self.i = 0
        self.reset_args = None

    def reset(self, seed, pose):
        self.reset_args = (seed, pose)
        self.i = 0

    def apply(self, motor):
        self.i += 1

    def sense(self):
        return self.positions[min(self.i, len(self.positions) - 1)]

    @property
    def pose(self):
        x, y = self.sense()
        return Pose(x, y, 0.0)


class Recording:
    """A controller that remembers what it was told."""

    motor_nodes = 3

    def __init__(self):
        self.calls: list[tuple[tuple[float, ...], Feedback]] = []

    def step(self, percept, feedback):
        self.calls.append((percept.sensor, feedback))
        return [0.0, 0.0]


class Log(Observer):
    def __init__(self):
        self.events: list[tuple] = []

    def on_start(self, start):
        self.events.append(("start",))

    def on_cycle(self, cycle):
        self.events.append(("cycle", cycle.cycle, cycle.sensor))

    def on_phase(self, end):
        self.events.append(("phase", end.task, end.target))

    def on_iteration(self, record):
        self.events.append(("iteration", record.iteration))

    def on_end(self, end):
        self.events.append(("end", end.result.cycles))


class NaNAfter(KinematicBody):
    """A kinematic body whose sensor reads ``bad`` once ``cycle`` control cycles have run."""

    def __init__(self, cycle: int, bad: float = math.nan):
        super().__init__()
        self.nan_cycle = cycle
        self.bad = bad
        self.applied = 0

    def reset(self, seed, pose):
        super().reset(seed, pose)
        self.applied = 0

    def apply(self, motor):
        super().apply(motor)
        self.applied += 1

    def sense(self):
        x, y = super().sense()
        return (x, self.bad) if self.applied >= self.nan_cycle else (x, y)


ARENA = Arena.from_mapping(
    {"targets": [{"at": [5.0, 0.0], "value": 1.0}, {"at": [0.0, 5.0], "value": -1.0}]}
)
PATH = [(0.0, 0.0), (2.0, 0.0), (4.5, 0.0), (2.0, 0.0), (0.5, 0.0), (0.0, 4.2), (0.0, 0.0)]


# -- bookkeeping ----------------------------------------------------------------------


def test_iterations_feedback_and_records_by_hand():
    body, ctrl, log = ScriptedBody(PATH), Recording(), Log()
    runner = Runner(ctrl, body, ARENA, RandomStream(5), [log], max_cycles=100)
    result = runner.run(2)
    assert result.completed and result.cycles == 6 and result.seed == 5
    seed, pose = body.reset_args
    assert seed == 5 and pose[:2] == (0.0, 0.0) and -math.pi <= pose.heading <= math.pi
    # what the controller saw before each of the six cycles
    assert [c[0] for c in ctrl.calls] == PATH[:6]
    assert [c[1] for c in ctrl.calls] == [
        Feedback("explore"),
        Feedback("explore"),
        Feedback("retreat", 1.0, "explore"),  # target 0 (+1) was reached in cycle 2
        Feedback("retreat"),
        Feedback("explore", 1.0, "retreat"),  # home reached in cycle 4
        Feedback("retreat", -1.0, "explore"),  # the harmful target 1 in cycle 5
    ]
    first, second = result.iterations
    # iteration 1: 4 cycles from (0, 0); optimum: out 5 - 1 = 4, back |(4, 0)| - 1 = 3 -> 7 cycles
    assert (first.iteration, first.cycles, first.target, first.target_value) == (1, 4, 0, 1.0)
    assert first.optimal_cycles == pytest.approx(7.0)
    assert first.motor_nodes == 3
    # iteration 2: 2 cycles from (0.5, 0); optimum via (5, 0): 3.5 + 3 = 6.5
    assert (second.iteration, second.cycles, second.target, second.target_value) == (2, 2, 1, -1.0)
    assert second.optimal_cycles == pytest.approx(6.5)
    assert result.unfinished_cycles == 0


def test_observers_are_told_everything_in_order():
    log = Log()
    Runner(Recording(), ScriptedBody(PATH), ARENA, RandomStream(0), [log], 100).run(2)
    kinds = [e[0] for e in log.events]
    assert kinds[0] == "start" and kinds[-1] == "end"
    assert [e for e in log.events if e[0] == "phase"] == [
        ("phase", "explore", 0), ("phase", "retreat", -1),
        ("phase", "explore", 1), ("phase", "retreat", -1),
    ]
    # every cycle that ran is reported, the last one included
    assert [e[1] for e in log.events if e[0] == "cycle"] == [1, 2, 3, 4, 5, 6]
    assert [e[2] for e in log.events if e[0] == "cycle"][-1] == (0.0, 0.0)
    assert log.events[-1] == ("end", 6)


def test_cycle_cap_stops_unfinished():
    result = Runner(Recording(), ScriptedBody(PATH), ARENA, RandomStream(0), (), 3).run(2)
    assert not result.completed
    assert result.cycles == 3 and result.iterations == []
    assert result.unfinished_cycles == 3
    result = Runner(Recording(), ScriptedBody(PATH), ARENA, RandomStream(0), (), 5).run(2)
    assert len(result.iterations) == 1 and result.unfinished_cycles == 1


def test_invalid_run_lengths_are_refused():
    with pytest.raises(ValidationError, match=r"run\.max_cycles.*0"):
        Runner(Recording(), ScriptedBody(PATH), ARENA, RandomStream(0), (), 0)
    runner = Runner(Recording(), ScriptedBody(PATH), ARENA, RandomStream(0), (), 10)
    with pytest.raises(ValidationError, match=r"run\.iterations.*0"):
        runner.run(0)


# -- determinism ----------------------------------------------------------------------


class Trajectory(Observer):
    def __init__(self):
        self.points = []

    def on_cycle(self, cycle):
        self.points.append(cycle.sensor)


def _run(seed: int, iterations: int = 2, max_cycles: int = 15_000, extra=()):
    config = load_config(overrides=[*KINEMATIC, f"run.max_cycles={max_cycles}", *extra])
    rec, traj = Recorder(), Trajectory()
    result = build_runner(config, seed=seed, observers=[rec, traj]).run(iterations)
    return result, rec.rows, traj.points


def test_same_seed_gives_the_identical_run():
    a, rows_a, traj_a = _run(1)
    _run(2)  # nothing is shared between runs
    b, rows_b, traj_b = _run(1)
    assert len(rows_a) == 2  # the run is long enough to mean something
    assert rows_a == rows_b == a.iterations == b.iterations
    assert a.cycles == b.cycles
    assert traj_a == traj_b


def test_different_seeds_give_different_runs():
    _, rows_1, traj_1 = _run(1)
    _, rows_3, traj_3 = _run(3)
    assert traj_1 != traj_3
    assert traj_1[:50] != traj_3[:50]  # they differ from the start, not only late
    assert [r.cycles for r in rows_1] != [r.cycles for r in rows_3]


def test_seed_of_the_file_is_used_unless_one_is_given():
    config = load_config(overrides=[*KINEMATIC, "run.max_cycles=2000", "run.seed=4"])
    t1, t2 = Trajectory(), Trajectory()
    build_runner(config, observers=[t1]).run(1)
    build_runner(config, seed=4, observers=[t2]).run(1)
    assert t1.points == t2.points and len(t1.points) > 0


def test_squared_noise_and_leaky_sum_runs_are_deterministic_too():
    extra = ["levels.motor.exploration.noise=squared", "levels.motor.gradient.smoothing=leaky"]
    a = _run(2, iterations=1, max_cycles=3000, extra=extra)
    b = _run(2, iterations=1, max_cycles=3000, extra=extra)
    assert a[2] == b[2] and a[0].cycles == b[0].cycles


# -- the NaN sensor guard -------------------------------------------------------------


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_sensor_is_caught_at_its_cycle(bad):
    config = load_config(overrides=[*KINEMATIC, "run.max_cycles=1000"])
    body = NaNAfter(37, bad)
    runner = build_runner(config, seed=0, body=body)
    calls = []
    inner = runner.controller.step

    def counting(percept, feedback):
        assert all(math.isfinite(v) for v in percept.sensor)  # the agent never sees the bad value
        calls.append(1)
        return inner(percept, feedback)

    runner.controller.step = counting  # type: ignore[method-assign]
    with pytest.raises(NonFiniteError, match=r"cycle 37\b") as info:
        runner.run(5)
    assert repr(bad) in str(info.value)
    assert len(calls) == 37
    assert runner.cycle == 36  # the last cycle completed


def test_non_finite_initial_sensor_is_caught_at_cycle_0():
    config = load_config(overrides=KINEMATIC)
    with pytest.raises(NonFiniteError, match=r"cycle 0\b"):
        build_runner(config, body=NaNAfter(0)).run(1)


def test_run_session_writes_the_curve_of_the_run(tmp_path: Path):
    out = tmp_path / "out"
    summary = run_session(
        None, body="kinematic", iterations=2, seed=1, out=out, progress=False,
        overrides=["run.max_cycles=15000"],
    )
    _, rows, _ = _run(1)
    lines = (out / "curve.csv").read_text().splitlines()
    assert lines[0] == "iteration,cycles,optimal_cycles,target,target_value,motor_nodes"
    assert [int(line.split(",")[1]) for line in lines[1:]] == [r.cycles for r in rows]
    assert summary.completed and summary.iterations_done == 2 and summary.body == "kinematic"
    assert summary.cycles == sum(r.cycles for r in rows)
    assert (out / "summary.json").exists()
    names = sorted(p.name for p in out.iterdir())
    assert names == ["checkpoint", "curve.csv", "summary.json"]  # no temp files


class _StopAt(Observer):
    """Asks ``runner`` to stop at a given cycle, as the signal handler does (which holds it)."""

    def __init__(self, cycle: int) -> None:
        self.cycle = cycle
        self.ended = None
        self.runner: Runner | None = None

    def on_cycle(self, cycle):
        if cycle.cycle == self.cycle:
            self.runner.stop_reason = "interrupted (SIGINT)"

    def on_end(self, end):
        self.ended = end.result


def test_a_stop_request_ends_the_run_at_that_cycle_with_what_exists():
    _, rows, traj = _run(1, iterations=3)
    stop_cycle = sum(r.cycles for r in rows[:2]) + 5  # 5 cycles into iteration 3
    config = load_config(overrides=[*KINEMATIC, "run.max_cycles=15000"])
    stopper, trail = _StopAt(stop_cycle), Trajectory()
    stopper.runner = build_runner(config, seed=1, observers=[stopper, trail])
    result = stopper.runner.run(3)
    assert result.cycles == stop_cycle and stopper.ended is result
    assert result.iterations == rows[:2] and not result.completed
    assert result.stopped == "interrupted (SIGINT)"
    assert trail.points == traj[:stop_cycle]  # the same run up to the stop


def test_a_capped_run_says_so():
    result, _, _ = _run(1, iterations=3, max_cycles=200)
    assert result.stopped == "stopped at the cycle cap (200 cycles)"
    assert _run(1, iterations=1)[0].stopped is None


def test_the_world_supplies_its_tasks_and_the_runner_only_counts():
    from world_helpers import Tour

    config = load_config(overrides=[*KINEMATIC, "run.max_cycles=60000"])
    tour = Tour.from_mapping({"targets": [{"at": [0.0, 4.0], "value": 1.0},
                                          {"at": [4.0, 4.0], "value": 1.0}]})
    config = dataclasses.replace(config, world=tour)
    seen: list[tuple[str, int]] = []

    class Phases(Observer):
        def on_phase(self, end):
            seen.append((end.task, end.target))

    result = build_runner(config, seed=0, observers=[Phases()]).run(2)
    assert result.completed
    # the tour's own tasks, in its order; each second phase completes an iteration
    assert seen == [("target0", 0), ("target1", 1), ("target0", 0), ("target1", 1)]
    assert [r.target for r in result.iterations] == [1, 1]  # the last target reached in each
    assert sum(r.cycles for r in result.iterations) == result.cycles


def test_a_task_without_a_context_is_named():
    from world_helpers import Tour

    class Half(Tour):
        def contexts(self):
            return dict(list(super().contexts().items())[:1])

    config = load_config(overrides=[*KINEMATIC, "run.max_cycles=60000"])
    half = Half.from_mapping({"targets": [{"at": [0.0, 2.0], "value": 1.0},
                                          {"at": [4.0, 4.0], "value": 1.0}]})
    config = dataclasses.replace(config, world=half)
    with pytest.raises(ValidationError, match=r"levels\.context: the world's task 'target1' has "
                                              r"no context \(world\.contexts\(\) gives target0\)"):
        build_runner(config, seed=0).run(1)


def test_a_hidden_task_tells_the_agent_only_that_a_phase_ended():
    # a target within reach of home, which a world file may not hold (built directly here):
    # explore and retreat each end on the cycle they start
    world = Arena((0.0, 0.0), (Target(0.5, 0.0, 0.7),), task_visible=False)
    controller = Recording()
    ends: list = []

    class Phases(Observer):
        def on_phase(self, end):
            ends.append(end)

    runner = Runner(controller, KinematicBody(), world, RandomStream(0), [Phases()],
                    max_cycles=100)
    result = runner.run(3)
    assert result.completed and [e.task for e in ends] == ["explore", "retreat"] * 3
    told = [fb for _, fb in controller.calls]
    assert {fb.task for fb in told} == {"hidden"}
    # each phase end reaches the agent on the next cycle, with its value and no name
    assert [(fb.ended, fb.value) for fb in told[1:]] == [("hidden", e.value) for e in ends[:-1]]
