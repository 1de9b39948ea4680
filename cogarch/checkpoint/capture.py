"""A runner's whole state as a checkpoint, and back into a freshly built runner.

Each part owns its state through ``state()`` and ``restore()`` (the random stream,
the runner's loop, the task, the agent and its levels and maps, the body, and each
observer that has them, such as the replay's recorder); this module only gathers
them with the run's identity into a manifest.
"""

from __future__ import annotations

import sys
from importlib import metadata
from pathlib import Path
from typing import Any, cast

from cogarch.checkpoint import files
from cogarch.checkpoint.fit import plugin_components
from cogarch.compose.config import AgentConfig
from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields, Stateful
from cogarch.run.runner import Runner

__all__ = ["Checkpointer", "check_capturable", "restore", "versions"]


def versions() -> dict[str, Any]:
    """cogarch's version and those of the installed plugins (distributions of components)."""
    plugins = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name and name != "cogarch" and any(
            ep.group.startswith("cogarch.") for ep in dist.entry_points
        ):
            plugins[name] = dist.version
    return {
        "cogarch": metadata.version("cogarch"),
        "plugins": dict(sorted(plugins.items())),
        "python": sys.version.split()[0],
    }


def stateful_observers(runner: Runner) -> dict[str, Stateful]:
    """The runner's observers that give their state, by class name (``#2``... if repeated)."""
    found: dict[str, Stateful] = {}
    for o in runner.observers:
        if isinstance(o, Stateful):
            name, n = type(o).__name__, 1
            while name in found:
                n += 1
                name = f"{type(o).__name__}#{n}"
            found[name] = cast(Stateful, o)
    return found


def check_capturable(runner: Runner) -> None:
    """Refuse, before the run, a controller or body that cannot give its state."""
    for what, part in (("controller", runner.controller), ("body", runner.body)):
        if not isinstance(part, Stateful):
            raise CheckpointError(
                f"--checkpoint-every: the {what} {type(part).__name__} has no state()/restore(), "
                "so its run cannot be checkpointed"
            )


class Checkpointer:
    """Called by the runner at checkpoint cycles: writes ``folder`` (atomically) each time."""

    def __init__(self, folder: Path, config: AgentConfig, every: int) -> None:
        self.folder = Path(folder)
        self.config = config
        self.every = every
        self._versions = versions()
        self._components = plugin_components()  # the run is built: what it loaded, it uses

    def __call__(self, runner: Runner) -> None:
        runner_state = runner.state()
        manifest = {
            "format": files.FORMAT_VERSION,
            **self._versions,
            "components": self._components,
            "source": self.config.source,
            "agent": self.config.raw,
            "body": self.config.body,
            "seed": runner.rng.seed,
            "cycle": runner_state["cycle"],
            "iteration": len(runner_state["iterations"]),
            "checkpoint_every": self.every,
            "random": runner.rng.state(),
            "runner": runner_state,
            "task": runner.tasks.state(),
        }
        agent, body = cast(Stateful, runner.controller), cast(Stateful, runner.body)
        observers = {name: o.state() for name, o in stateful_observers(runner).items()}
        files.write(self.folder, manifest, agent.state(), body.state(), observers)


def restore(runner: Runner, checkpoint: files.Checkpoint) -> None:
    """Put the checkpoint's state into ``runner`` (built from the checkpoint's agent file)."""
    m = Fields(checkpoint.manifest, "manifest")
    check_capturable(runner)
    runner.rng.restore(m.sub("random"))
    runner.tasks.restore(m.sub("task"))
    runner.restore(m.sub("runner"))
    cast(Stateful, runner.controller).restore(Fields(checkpoint.agent, "agent"))
    cast(Stateful, runner.body).restore(Fields(checkpoint.body, "body"))
    saved = Fields(checkpoint.observers, "observers")
    for name, o in stateful_observers(runner).items():
        if name in saved.data:  # an observer the checkpoint lacks starts afresh
            o.restore(saved.sub(name))
