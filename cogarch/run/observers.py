"""Observers: told by the runner what happens (start, cycles, phases, iterations, end)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, End, Start
    from cogarch.run.runner import IterationRecord
    from cogarch.worlds.tasks import PhaseEnd

__all__ = ["Observer", "Recorder", "RunSetup"]


@dataclass(frozen=True)
class RunSetup:
    """What a run tells an observer chosen by name before it starts (``Observer.setup``).

    ``folder`` is where the run's ``--out`` files are being written (None without
    ``--out``); ``iterations`` is how many the run is to complete in all. An observer's
    own files go under :attr:`observer_dir`: any other name in the folder makes
    ``--overwrite`` and ``cogarch resume`` refuse to replace it.
    """

    iterations: int
    folder: Path | None = None

    @property
    def observer_dir(self) -> Path | None:
        """``folder/observers``, for the files of observers (the observer makes it)."""
        return self.folder / "observers" if self.folder is not None else None


class Observer:
    """Base class: override what you need. ``on_cycle`` is only called when overridden.

    Each callback is given one event (:mod:`cogarch.run.observer_events`) holding what an
    observer reads of the run; an observer watches, so the run is the same without it.
    Within one cycle the runner calls ``on_phase`` for a task that ended, then
    ``on_iteration`` if that ended an iteration, then ``on_cycle``.
    ``cogarch.testing.check_observer`` checks all this. An observer of the older form,
    whose callbacks take the runner, still runs, with a warning
    (:mod:`cogarch.run.older_observers`).
    """

    watched: ClassVar[bool] = False
    """True for an observer that shows the run to someone as it goes (a viewer, a progress
    bar): a run nobody watches, one of a sweep's, leaves it out."""

    def setup(self, run: RunSetup) -> None:
        """Before the run, for an observer chosen by name: what it needs to know of the run.

        An observer that cannot work in this run (one that writes into the run folder,
        given no ``--out``) raises a :class:`~cogarch.core.errors.ConfigError` saying why.
        """

    def on_start(self, start: Start) -> None:
        """The run begins; the body is at its start pose (a resumed run's: the checkpoint's)."""

    def on_cycle(self, cycle: Cycle) -> None:
        """A cycle ended: ``cycle.cycle`` cycles are done, ``cycle.sensor`` is what the body
        sensed after ``cycle.motor`` moved it, ``cycle.pose`` where it is."""

    def on_phase(self, end: PhaseEnd) -> None:
        """A task ended in this cycle: ``end.task`` (explore at target ``end.target``, or
        retreat at home, -1), what it earned (``end.value``), ``end.ends_iteration``."""

    def on_iteration(self, record: IterationRecord) -> None:
        """An iteration (explore + retreat) ended in this cycle: ``record`` holds its number,
        cycles, optimal cycles, target reached, its value and the motor prototypes."""

    def on_end(self, end: End) -> None:
        """The run ended (finished, capped or stopped by a signal; ``end.result.stopped`` says
        why an unfinished one ended), after its last cycle and checkpoint."""


class Recorder(Observer):
    """Keeps the learning curve: one row per iteration with cycles and map size."""

    def __init__(self) -> None:
        self.rows: list[IterationRecord] = []

    def on_start(self, start: Start) -> None:
        self.rows = []

    def on_iteration(self, record: IterationRecord) -> None:
        self.rows.append(record)
