"""What every ``cogarch run --out DIR`` leaves besides the curve: replay and pictures."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.levels.snapshot import MapView
from cogarch.run.observers import Observer
from cogarch.viz.frame import PINNED
from cogarch.viz.paths import IterationPath, IterationPaths
from cogarch.viz.replay import ReplayRecorder
from cogarch.viz.scene import READINGS
from cogarch.viz.senses import position_first
from cogarch.worlds.obstacles import obstacles_of

if TYPE_CHECKING:
    from cogarch.run.observer_events import End, Start
    from cogarch.run.runner import IterationRecord

__all__ = ["RunPictures", "by_context", "run_outputs", "shown_paths"]


class RunPictures(Observer):
    """Draws the run's learning curve, the paths of its first and last iterations (when
    ``paths`` recorded them) and its learned maps into ``out`` when it ends.

    ``map.png`` shows the maps of places (space ``world``, such as a learned sensor map)
    together on one plane among the world's obstacles, each in its own colour (a map whose
    nodes a level above parts into contexts: each context in its own colour), then every
    map in space ``motor`` or ``abstract`` (bearing cells, space ``body``, are left out).
    While the body's sensor vector does not start with its position, a map in space
    ``world`` or ``abstract`` holds readings: it joins the maps of places, its prototypes
    where ``replay``'s scene saw them fire on average (without a replay, it is left out).
    """

    def __init__(self, out: Path, paths: IterationPaths | None = None,
                 replay: ReplayRecorder | None = None) -> None:
        self.out = Path(out)
        self.paths = paths
        self.replay = replay
        self._world: Any = None
        self._body: Any = None

    def on_start(self, start: Start) -> None:
        self._world, self._body = start.world, start.body

    def on_end(self, end: End) -> None:
        from cogarch.viz.plots import plot_curve, plot_maps, plot_paths

        result = end.result
        cycles = [r.cycles for r in result.iterations]
        plot_curve([(result.seed, cycles)], self.out / "curve.png",
                   f"seed {result.seed}: {len(cycles)} iterations, {result.cycles:,} cycles")
        if self.paths is not None:
            plot_paths(self._world, shown_paths(self.paths, result.iterations),
                       self.out / "paths.png")
        snapshot = end.snapshot  # baselines have none
        if snapshot is None:
            return
        view = snapshot("all")
        every = [m for level in view.levels for m in level.maps if m.nodes]
        parts = [p for level in view.levels for p in level.parts]
        if position_first(self._body):
            maps = [m for m in every if m.space not in PINNED]
            worldly = [m for m in every if m.space == "world"]
        else:  # maps of readings: drawn where they fired
            maps = [m for m in every if m.space not in (*PINNED, *READINGS)]
            scene = self.replay.scene if self.replay is not None else None
            worldly = [] if scene is None else [
                scene.places.placed_view(m) for m in every if m.space in READINGS]
        places = [c for m in worldly for c in by_context(m, parts)]
        if maps or places:
            plot_maps(maps, self.out / "map.png", places, obstacles_of(self._world))


def by_context(view: MapView, parts: Sequence[tuple[str, str, tuple[int, ...]]]
               ) -> list[MapView]:
    """``view`` as one map a context, where ``parts`` part its nodes (edges within a context
    only; nodes of no context as one more map), else ``view`` itself."""
    mine = [(context, set(nodes)) for name, context, nodes in parts if name == view.name]
    if not mine or view.nodes is None:
        return [view]
    placed = set().union(*(nodes for _, nodes in mine))
    groups = [*mine, ("no context", {n for n, _ in view.nodes} - placed)]
    out = []
    for context, nodes in groups:
        kept = tuple((n, v) for n, v in view.nodes if n in nodes)
        if kept:
            edges = tuple(e for e in view.edges or () if e[0] in nodes and e[1] in nodes)
            firing = view.firing if view.firing in nodes else None
            out.append(MapView(f"{view.name} {context}", view.space, view.dim, firing, kept,
                               edges))
    return out


def shown_paths(paths: IterationPaths, records: Sequence[IterationRecord]
                ) -> list[tuple[IterationPath, str]]:
    """The first and the last finished iteration's paths with their captions (one path when
    they are one iteration; the unfinished one's when none finished)."""
    done = [p for p in (paths.first, paths.last) if p is not None]
    if not done:
        current = paths.current
        return [(current, f"iteration {current.iteration} (unfinished): "
                          f"{current.cycles:,} cycles so far")]
    if len(done) == 2 and done[0] is done[1]:
        done = done[:1]
    shown = []
    for path, which in zip(done, ("first", "last") if len(done) == 2 else ("only",), strict=True):
        record = records[path.iteration - 1] if path.iteration <= len(records) else None
        where = ""
        if record is not None and record.target >= 0:
            where = f", target {record.target} (value {record.target_value:+g})"
        shown.append((path, f"{which}: iteration {path.iteration}, {path.cycles:,} cycles{where}"))
    return shown


def run_outputs(out: Path) -> list[Observer]:
    """The observers that write a run's replay and pictures into ``out``."""
    paths = IterationPaths()
    replay = ReplayRecorder(Path(out) / "replay.html")
    return [replay, paths, RunPictures(out, paths, replay)]
