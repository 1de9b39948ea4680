"""The import paths of modules that moved into their floor's folder: each still loads the
module, with a warning that names where it lives now (docs/architecture.md)."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
from types import ModuleType

from cogarch.core.deprecation import deprecated

__all__ = ["MOVED", "install"]

MOVED: dict[str, str] = {
    "cogarch.errors": "cogarch.core.errors",
    "cogarch.params": "cogarch.core.params",
    "cogarch.deprecation": "cogarch.core.deprecation",
    "cogarch.rng": "cogarch.core.rng",
    "cogarch.inputs": "cogarch.core.inputs",
    "cogarch.checkpoint.fields": "cogarch.core.fields",
    "cogarch.maps": "cogarch.model.maps",
    "cogarch.evaluation": "cogarch.model.evaluation",
    "cogarch.exploration": "cogarch.model.exploration",
    "cogarch.optimise": "cogarch.model.optimise",
    "cogarch.advantage": "cogarch.model.advantage",
    "cogarch.agent": "cogarch.levels.agent",
    "cogarch.runner": "cogarch.run.runner",
    "cogarch.observers": "cogarch.run.observers",
    "cogarch.observer_events": "cogarch.run.observer_events",
    "cogarch.older_observers": "cogarch.run.older_observers",
    "cogarch.progress": "cogarch.run.progress",
    "cogarch.metrics": "cogarch.run.metrics",
    "cogarch.stack": "cogarch.compose.stack",
    "cogarch.sensor_config": "cogarch.compose.sensor_config",
    "cogarch.extends": "cogarch.compose.extends",
    "cogarch.config": "cogarch.compose.config",
    "cogarch.resolved": "cogarch.compose.resolved",
    "cogarch.observer_config": "cogarch.compose.observer_config",
    "cogarch.build": "cogarch.compose.build",
    "cogarch.rundir": "cogarch.compose.rundir",
    "cogarch.stopping": "cogarch.compose.stopping",
    "cogarch.session": "cogarch.compose.session",
    "cogarch.level_conformance": "cogarch.testing.levels",
    "cogarch.sensor_conformance": "cogarch.testing.sensors",
    "cogarch.observer_conformance": "cogarch.testing.observers",
}
"""Old import path -> where the module lives now."""


class _Moved(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old path and gives the module at its new one (the same module object)."""

    def find_spec(self, fullname: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        deprecated(f"{spec.name} moved to {MOVED[spec.name]}: import it from there")
        return importlib.import_module(MOVED[spec.name])

    def exec_module(self, module: ModuleType) -> None:
        """The module was run where it lives now."""


def install() -> None:
    """Let the old import paths load (once per interpreter)."""
    if not any(isinstance(f, _Moved) for f in sys.meta_path):
        sys.meta_path.append(_Moved())
