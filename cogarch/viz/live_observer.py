"""The live viewer chosen by name: ``observers = ["meshcat"]`` in an agent file.

``cogarch run --observer meshcat`` is ``--view`` itself (so ``--host``, ``--keep-open``
and ``--view-set`` apply). Chosen in an agent file, the viewer takes its parameters from
its table and serves its page on 127.0.0.1 while the run lasts.
"""

from __future__ import annotations

import contextlib
from typing import TYPE_CHECKING, Any

from cogarch.errors import CogarchError
from cogarch.observers import Observer
from cogarch.viz.live import MeshcatViewer, ViewerParams, live_viewer

if TYPE_CHECKING:
    from cogarch.runner import Runner, RunResult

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

    def on_start(self, runner: Runner) -> None:
        self._live().on_start(runner)

    def on_cycle(self, runner: Runner) -> None:
        self._live().on_cycle(runner)

    def on_phase(self, runner: Runner, end: Any) -> None:
        self._live().on_phase(runner, end)

    def on_iteration(self, runner: Runner, record: Any) -> None:
        self._live().on_iteration(runner, record)

    def on_end(self, runner: Runner, result: RunResult) -> None:
        self._live().on_end(runner, result)
