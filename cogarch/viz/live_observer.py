"""The live viewer chosen by name: ``observers = ["meshcat"]`` in an agent file.

``cogarch run --observer meshcat`` is ``--view`` itself (so ``--host``, ``--keep-open``
and ``--view-set`` apply). Chosen in an agent file, the viewer takes its parameters from
its table and serves its page on 127.0.0.1 while the run lasts.
"""

from __future__ import annotations

import contextlib
from typing import TYPE_CHECKING

from cogarch.core.errors import CogarchError
from cogarch.run.observers import Observer
from cogarch.viz.live import MeshcatViewer, ViewerParams, live_viewer

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, End, Start
    from cogarch.run.runner import IterationRecord
    from cogarch.worlds.tasks import PhaseEnd

__all__ = ["LiveViewer"]


class LiveViewer(Observer):
    """The live viewer, as --view: draws the run in a meshcat page served while it lasts.

    A context manager: entering it starts the page's server (and prints its URL).
    """

    watched = True

    def __init__(self, params: ViewerParams | None = None) -> None:
        self.params = params or ViewerParams()
        self.viewer: MeshcatViewer | None = None
        self._stack = contextlib.ExitStack()

    def __enter__(self) -> LiveViewer:
        self.viewer = self._stack.enter_context(live_viewer(self.params))
        print(f"viewer: {self.viewer.url}", flush=True)
        return self

    def __exit__(self, *exc: object) -> None:
        self._stack.close()
        self.viewer = None

    def _live(self) -> MeshcatViewer:
        if self.viewer is None:
            raise CogarchError("observer meshcat: its server is not running (enter it first)")
        return self.viewer

    def on_start(self, start: Start) -> None:
        self._live().on_start(start)

    def on_cycle(self, cycle: Cycle) -> None:
        self._live().on_cycle(cycle)

    def on_phase(self, end: PhaseEnd) -> None:
        self._live().on_phase(end)

    def on_iteration(self, record: IterationRecord) -> None:
        self._live().on_iteration(record)

    def on_end(self, end: End) -> None:
        self._live().on_end(end)
