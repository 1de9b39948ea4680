"""What the benchmark reads of an agent's levels during a run: which learn, their sizes, and
how well the firing context tracks the hidden phase."""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING, Any

from cogarch.levels.snapshot import AgentView, LevelView
from cogarch.run.observers import Observer

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, End, Moment, Start
    from cogarch.run.runner import IterationRecord

__all__ = ["LevelWatch", "purity"]


def _content(view: LevelView) -> tuple[Any, ...]:
    """A level's maps as comparable data: names, node vectors and edges; what it learned
    outside them."""
    return (*((m.name, m.nodes, m.edges) for m in view.maps), view.learned)


def purity(pairs: Counter[tuple[str | None, str]]) -> float | None:
    """Share of cycles whose firing context is the one whose majority phase is the true one.

    ``pairs`` counts ``(context, true phase)`` over cycles; each context is credited with
    its most frequent phase.
    """
    total = sum(pairs.values())
    if not total:
        return None
    best: dict[str | None, int] = {}
    for (context, _), n in pairs.items():
        best[context] = max(best.get(context, 0), n)
    return sum(best.values()) / total


class LevelWatch(Observer):
    """Records, for one run of an agent with a snapshot, the figures of its levels.

    The context purity counts the cycles of iterations ``window`` (1-based, inclusive:
    the benchmark's last ten).
    """

    def __init__(self, window: tuple[int, int]) -> None:
        self.window = window
        self.levels: list[dict[str, Any]] = []
        self.sensor_nodes = 0
        self.contexts = 0
        self.supplied = False
        self.pairs: Counter[tuple[str | None, str]] = Counter()
        self._start: dict[str, tuple[Any, ...]] = {}
        self._done = 0
        self._task = ""
        self._roles: dict[str, str] = {}

    def on_start(self, start: Start) -> None:
        view = _view(start)
        self._start = {lv.name: _content(lv) for lv in view.levels} if view else {}
        self._done = 0
        self._task = start.task
        self._roles = dict(start.roles)

    def on_cycle(self, cycle: Cycle) -> None:
        phase, self._task = self._task, cycle.task  # the task the cycle acted in
        if self.window[0] <= self._done + 1 <= self.window[1]:
            snapshot = cycle.snapshot
            context = snapshot("none").context if snapshot is not None else None
            self.pairs[(context, phase)] += 1

    def on_iteration(self, record: IterationRecord) -> None:
        self._done = record.iteration

    def on_end(self, end: End) -> None:
        view = _view(end)
        if view is None:
            return
        roles = self._roles
        self.supplied = any(f.supplied for lv in view.levels for f in lv.fields)
        self.levels = [
            {"name": lv.name, "kind": lv.kind, "learns": _content(lv) != self._start.get(lv.name)}
            for lv in view.levels
        ]
        for lv in view.levels:
            nodes = sum(len(m.nodes or ()) for m in lv.maps)
            if roles.get(lv.name) == "sensor":
                self.sensor_nodes += nodes
            elif roles.get(lv.name) == "context":
                self.contexts += (nodes if lv.maps else
                                  len(lv.fields) or len({c for c, _, _ in lv.learned}))


def _view(now: Moment) -> AgentView | None:
    return now.snapshot("all") if now.snapshot is not None else None
