"""Whether a checkpoint fits where it is resumed: the run in its folder, the plugins installed.

A checkpoint put into another run's folder would turn that folder into its own run, so
it is held to the folder's ``summary.json``; a run that used a plugin since uninstalled
is named with the plugin, from the components the checkpoint records.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from cogarch.checkpoint.files import Checkpoint
from cogarch.core.errors import CheckpointError, PluginError
from cogarch.core.inputs import SUMMARY_LIMIT, read_input
from cogarch.plugins import HOST, registry

__all__ = ["check_same_run", "plugin_components", "plugin_gone"]


def _identity(source: Any, body: Any, seed: Any, iterations: Any, cycles: Any) -> str:
    return f"{source}, body {body}, seed {seed}, {iterations} iterations in {cycles} cycles"


def check_same_run(target: Path, checkpoint: Checkpoint) -> None:
    """Refuse a checkpoint whose run is not the one the ``summary.json`` beside it records.

    A run writes its checkpoint where it ends, so the summary of the folder holding the
    checkpoint (``DIR``, or a killed run's partial folder) has its agent file, body,
    seed, iterations and cycles. A folder without a summary has nothing to compare.
    """
    path = checkpoint.folder.parent / "summary.json"
    if not os.path.lexists(path):
        return
    data = read_input(path, SUMMARY_LIMIT,
                      lambda why: CheckpointError(f"resume {target}: cannot read {path} ({why})"))
    try:
        summary = json.loads(data)
    except (ValueError, RecursionError) as exc:
        raise CheckpointError(f"resume {target}: {path} is not JSON ({exc})") from None
    if not isinstance(summary, dict):
        raise CheckpointError(f"resume {target}: {path} is not a run's summary")
    m = checkpoint.manifest
    saved = _identity(m.get("source"), m.get("body"), m.get("seed"), m.get("iteration"),
                      m.get("cycle"))
    ran = _identity(*(summary.get(k) for k in ("source", "body", "seed", "iterations_done",
                                               "cycles")))
    if saved != ran:
        raise CheckpointError(
            f"resume {target}: the checkpoint is not the run in {path.parent} (checkpoint: "
            f"{saved}; {path.name}: {ran}): not resuming"
        )


def plugin_components() -> dict[str, str]:
    """The plugin components loaded so far, ``kind:name`` to ``distribution version``.

    Called once a run is built, these are the plugin components it uses (cogarch's own
    are left out); a checkpoint records them to name a plugin missing at resume.
    """
    return {
        s.qualified: f"{s.distribution} {s.version}"
        for s in registry().specs()
        if s.loaded and s.status == "ok" and s.distribution.lower() != HOST
    }


def plugin_gone(target: Path, manifest: dict[str, Any], exc: PluginError,
                installed: dict[str, str]) -> CheckpointError | None:
    """The error naming the plugin a resumed run misses, if ``exc`` comes from one.

    Named from the checkpoint's ``components`` (each component's distribution), or,
    for a checkpoint without them, from its ``plugins`` not in ``installed`` now.
    """
    components = manifest.get("components")
    if isinstance(components, dict):
        named = [(str(ident).partition(":"), origin) for ident, origin in components.items()]
        gone = [
            f"{kind} {name!r} of plugin {origin}"
            for (kind, _, name), origin in named
            if kind in registry().kinds and name not in registry().names(kind)
        ]
        if gone:
            return CheckpointError(
                f"resume {target}: the run uses {', '.join(gone)}, not installed now: "
                f"install it again to resume ({exc})"
            )
    plugins = manifest.get("plugins")
    if isinstance(plugins, dict):
        gone = [f"{name} {version}" for name, version in plugins.items() if name not in installed]
        if gone:
            return CheckpointError(
                f"resume {target}: the checkpoint was written with plugin {', '.join(gone)}, "
                f"not installed now ({exc})"
            )
    return None
