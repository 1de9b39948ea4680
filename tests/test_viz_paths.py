"""paths.png: the arena under the paths of the first and the last iterations, as recorded."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from PIL import Image

import cogarch.viz.plots as plots
from cogarch.compose.session import run_session
from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.run.observers import Observer
from cogarch.viz.outputs import run_outputs
from cogarch.viz.paths import IterationPaths


class Track(Observer):
    """The chassis position at the start and after every cycle, and the cycle each iteration
    ended at: what the paths must show, recorded apart from the recorder under test."""

    def __init__(self) -> None:
        self.at: list[tuple[float, float]] = []
        self.ends: list[int] = []
        self._cycle = 0

    def on_start(self, start: Any) -> None:
        self.at = [(start.pose[0], start.pose[1])]

    def on_iteration(self, record: Any) -> None:
        self.ends.append(self._cycle + 1)  # it ends in the cycle under way

    def on_cycle(self, cycle: Any) -> None:
        self._cycle = cycle.cycle
        self.at.append((cycle.pose[0], cycle.pose[1]))


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """The figures the run's pictures are written from, by file name."""
    figures: dict[str, Any] = {}
    save = plots.save_png

    def keep(fig: Any, path: Path, dpi: int = 110) -> None:
        figures[Path(path).name] = fig
        save(fig, path, dpi)

    monkeypatch.setattr(plots, "save_png", keep)
    return figures


def _paths(fig: Any) -> dict[str, np.ndarray]:
    """Each path line the figure draws, by its gid."""
    return {line.get_gid(): line.get_xydata() for ax in fig.axes for line in ax.get_lines()
            if line.get_gid()}


def _run(out: Path, track: Track, iterations: int, *sets: str) -> Any:
    return run_session(None, body="kinematic", iterations=iterations, seed=3, out=out,
                       progress=False, outputs=run_outputs, observers=[track], overrides=sets)


def test_paths_png_draws_the_first_and_last_iterations_as_recorded(tmp_path: Path, drawn):
    track = Track()
    assert _run(tmp_path / "run", track, 4).completed
    assert len(track.ends) == 4
    with Image.open(tmp_path / "run" / "paths.png") as picture:
        assert picture.format == "PNG"
    fig = drawn["paths.png"]
    lines = _paths(fig)
    assert set(lines) == {"path-1", "path-4"}
    np.testing.assert_array_equal(lines["path-1"], track.at[: track.ends[0] + 1])
    np.testing.assert_array_equal(lines["path-4"], track.at[track.ends[2]: track.ends[3] + 1])
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles[0].startswith(f"first: iteration 1, {track.ends[0]:,} cycles, target ")
    assert titles[1].startswith(f"last: iteration 4, {track.ends[3] - track.ends[2]:,} cycles")


def test_one_iteration_is_one_panel_and_an_unfinished_one_is_drawn_as_such(tmp_path: Path,
                                                                             drawn):
    track = Track()
    _run(tmp_path / "one", track, 1)
    assert list(_paths(drawn["paths.png"])) == ["path-1"]
    np.testing.assert_array_equal(_paths(drawn["paths.png"])["path-1"], track.at)
    capped = Track()
    assert not _run(tmp_path / "capped", capped, 1, "run.max_cycles=40").completed
    fig = drawn["paths.png"]
    np.testing.assert_array_equal(_paths(fig)["path-1"], capped.at)
    assert len(capped.at) == 41
    assert fig.axes[0].get_title() == "iteration 1 (unfinished): 40 cycles so far"


def test_a_long_iteration_is_thinned_and_keeps_its_task_ends():
    recorder = IterationPaths(max_points=50)
    recorder.on_start(SimpleNamespace(cycle=0, pose=(0.0, 0.0, 0.0)))
    for cycle in range(1, 1001):
        if cycle in (333, 1000):
            recorder.on_phase(SimpleNamespace())
        if cycle == 1000:
            recorder.on_iteration(SimpleNamespace())
        recorder.on_cycle(SimpleNamespace(cycle=cycle, pose=(float(cycle), -float(cycle), 0.0)))
    path = recorder.first
    assert path is not None and path is recorder.last and path.cycles == 1000
    assert len(path.points) <= 50 and path.stride == 32
    assert path.points == [(float(c), -float(c)) for c in path.at]  # each at its cycle
    assert all(c % path.stride == 0 or c in (333, 1000) for c in path.at)
    assert path.at[0] == 0 and {333, 1000} <= set(path.at) and path.reached == [333, 1000]
    assert recorder.current.points == [(1000.0, -1000.0)]  # the next starts where it ended


def test_a_damaged_path_in_a_checkpoint_is_refused_naming_the_field():
    good = {"iteration": 1, "x": [0.0, 1.0], "y": [0.0, 0.5], "at": [0, 1], "reached": [1],
            "stride": 1, "cycles": 1}
    recorder = IterationPaths()
    recorder.restore(Fields({"first": None, "last": None, "current": good}, "observers.P"))
    assert recorder.current.points == [(0.0, 0.0), (1.0, 0.5)]
    for bad, message in (({"x": [0.0]}, r"observers\.P\.current\.x: expected a list of 2 finite"),
                         ({"at": [1, 0]}, r"observers\.P\.current\.at: not increasing"),
                         ({"reached": [5]}, r"observers\.P\.current\.reached: cycles with no")):
        with pytest.raises(CheckpointError, match=message):
            IterationPaths().restore(Fields({"first": None, "last": None,
                                             "current": {**good, **bad}}, "observers.P"))
