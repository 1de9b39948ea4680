"""What every ``cogarch run --out DIR`` leaves besides the curve: replay and pictures."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from cogarch.observers import Observer
from cogarch.viz.frame import PINNED
from cogarch.viz.replay import ReplayRecorder

if TYPE_CHECKING:
    from cogarch.runner import Runner, RunResult

__all__ = ["RunPictures", "run_outputs"]


class RunPictures(Observer):
    """Draws the run's learning curve and its learned maps into ``out`` when it ends.

    ``map.png`` shows the maps of places (space ``world``, such as a learned sensor map)
    together on one plane, each in its own colour, then every map in space ``motor`` or
    ``abstract`` (bearing cells, space ``body``, are left out).
    """

    def __init__(self, out: Path) -> None:
        self.out = Path(out)

    def on_end(self, runner: Runner, result: RunResult) -> None:
        from cogarch.viz.plots import plot_curve, plot_maps

        cycles = [r.cycles for r in result.iterations]
        plot_curve([(result.seed, cycles)], self.out / "curve.png",
                   f"seed {result.seed}: {len(cycles)} iterations, {result.cycles:,} cycles")
        snapshot = getattr(runner.controller, "snapshot", None)  # baselines have none
        if snapshot is None:
            return
        every = [m for level in snapshot("all").levels for m in level.maps if m.nodes]
        maps = [m for m in every if m.space not in PINNED]
        places = [m for m in every if m.space == "world"]
        if maps or places:
            plot_maps(maps, self.out / "map.png", places)


def run_outputs(out: Path) -> list[Observer]:
    """The observers that write a run's replay and pictures into ``out``."""
    return [ReplayRecorder(Path(out) / "replay.html"), RunPictures(out)]
