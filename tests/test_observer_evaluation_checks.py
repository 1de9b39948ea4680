"""check_evaluation and check_observer pass cogarch's own components and catch broken ones."""

from __future__ import annotations

import itertools
import math
import random
from typing import Any

import pytest

from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.model.evaluation import extrapolated_evaluation
from cogarch.run.observers import Observer, Recorder, RunSetup
from cogarch.testing import check_evaluation, check_observer
from cogarch.viz.paths import IterationPaths


def test_the_extrapolated_evaluation_conforms() -> None:
    check_evaluation(extrapolated_evaluation)


def _plain(vs, points, values):
    return extrapolated_evaluation(vs, points, values)


def _far_is_nan(vs, points, values):
    return math.nan if abs(vs[0]) > 11 else _plain(vs, points, values)


def _a_list(vs, points, values):
    return [_plain(vs, points, values)]


def _noisy(vs, points, values):
    return _plain(vs, points, values) + random.random()


def _sorts_values(vs, points, values):
    values.sort()
    return _plain(vs, points, values)


def _inverse_distance(vs, points, values):
    return sum(v / math.dist(vs, p) for p, v in zip(points, values, strict=True))


def _short_gradient(vs, points, values):
    return [0.0]


def _downhill(vs, points, values):
    return [-g for g in extrapolated_evaluation.gradient(vs, points, values)]


_with_short_gradient = _plain.__class__(_plain.__code__, globals(), "_with_short_gradient")
_with_short_gradient.gradient = _short_gradient  # type: ignore[attr-defined]
_with_downhill = _plain.__class__(_plain.__code__, globals(), "_with_downhill")
_with_downhill.gradient = _downhill  # type: ignore[attr-defined]


@pytest.mark.parametrize(("evaluation", "message"), [
    (_far_is_nan, r"_far_is_nan \(evaluation, dim 2\), sample \d+: f\(vs, points, values\) "
                  r"must be finite \(got \[nan\]\)"),
    (_a_list, r"must return a number \(got \[-?\d"),
    (_noisy, r"then .* for the same arguments; an evaluation depends on its arguments only"),
    (_sorts_values, r"f changed its arguments \(vs, points or values\)"),
    (_inverse_distance, r"sample 0: f raised ZeroDivisionError"),
    (_with_short_gradient, r"gradient\(vs, points, values\) must give 2 numbers \(got \[0\.0\]\)"),
    (_with_downhill, r"gradient \[.*\] points where f falls"),
])
def test_broken_evaluations_are_caught(evaluation: Any, message: str) -> None:
    with pytest.raises(AssertionError, match=message):
        check_evaluation(evaluation)


def test_cogarchs_own_observers_conform() -> None:
    check_observer(Recorder, iterations=2)
    check_observer(IterationPaths, iterations=2)  # with a state: checkpointed and resumed


class _OlderCounter(Observer):
    """Of the older form: keeps the runner's cycle and the iterations it was told of."""

    def __init__(self) -> None:
        self.cycle = self.iterations = 0

    def on_cycle(self, runner: Any) -> None:
        self.cycle = runner.cycle

    def on_iteration(self, runner: Any, record: Any) -> None:
        self.iterations = record.iteration

    def state(self) -> dict[str, int]:
        return {"cycle": self.cycle, "iterations": self.iterations}

    def restore(self, fields: Any) -> None:
        self.cycle, self.iterations = fields.integer("cycle"), fields.integer("iterations")


def test_an_observer_of_the_older_form_conforms_with_a_warning_naming_it() -> None:
    with pytest.warns(CogarchDeprecationWarning,
                      match=r"observer _OlderCounter: callbacks taking the runner are the older "
                            r"form; write on_start\(start\), on_cycle\(cycle\)"):
        check_observer(_OlderCounter, iterations=2)


class _Draws(Observer):
    """Of the older form, given the runner: draws from its random stream."""

    def on_cycle(self, runner: Any) -> None:
        runner.rng.uniform()


class _NoEnd(Observer):
    def on_phase(self) -> None:  # type: ignore[override]
        pass


class _NoEndOlder(Observer):
    def on_phase(self, runner: Any) -> None:  # type: ignore[override]
        pass


class _NotAnObserver:
    def on_start(self, start: Any) -> None:
        pass


class _NotAnObserverOlder:
    def on_start(self, runner: Any) -> None:
        pass


class _Raises(Observer):
    def on_iteration(self, record: Any) -> None:
        raise KeyError("target")


_made = itertools.count()


class _Numbered(Observer):
    """Its state says which instance it is: two runs differ."""

    def __init__(self) -> None:
        self.number = next(_made)

    def state(self) -> dict[str, int]:
        return {"number": self.number}

    def restore(self, fields: Any) -> None:
        pass


class _Forgets(Observer):
    """Counts cycles, but restore() takes nothing back."""

    def __init__(self) -> None:
        self.cycles = 0

    def on_cycle(self, cycle: Any) -> None:
        self.cycles += 1

    def state(self) -> dict[str, int]:
        return {"cycles": self.cycles}

    def restore(self, fields: Any) -> None:
        pass


class _NaN(Observer):
    def state(self) -> dict[str, float]:
        return {"x": math.nan}

    def restore(self, fields: Any) -> None:
        pass


class _Scribbles(Observer):
    """Writes which instance it is into its folder."""

    def setup(self, run: RunSetup) -> None:
        self.folder = run.observer_dir

    def on_end(self, end: Any) -> None:
        assert self.folder is not None
        self.folder.mkdir(exist_ok=True)
        (self.folder / "me.txt").write_text(str(next(_made)))


@pytest.mark.parametrize(("observer", "message"), [
    (_NoEnd, r"_NoEnd \(observer\): on_phase must accept \(end\), as the runner calls "
             r"it \(its signature is \(\)"),
    (_NoEndOlder, r"_NoEndOlder \(observer\): on_phase must accept \(runner, end\), as the "
                  r"runner calls it \(its signature is \(runner"),
    (_NotAnObserver, r"lacks on_cycle\(cycle\); subclass cogarch.run.observers.Observer"),
    (_NotAnObserverOlder, r"lacks on_cycle\(runner\); subclass cogarch.run.observers.Observer"),
    (_Draws, r"the run differs with the observer attached"),
    (_Raises, r"_Raises \(observer\): on_iteration\(record\) raised KeyError: 'target'"),
    (_Numbered, r"two runs with seed 0 leave different states"),
    (_Scribbles, r"two runs with seed 0 leave different files in observer_dir"),
    (_NaN, r"state\(\) must give JSON data, numbers finite"),
    (_Forgets, r"resumed from a checkpoint after 1 iterations, it ends in another state"),
])
def test_broken_observers_are_caught(observer: type, message: str) -> None:
    with pytest.raises(AssertionError, match=message):
        check_observer(observer, iterations=2)
