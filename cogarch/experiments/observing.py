"""The agent file's observers in a sweep's runs: built on the worker, their files kept per run.

A run of a sweep has no ``--out`` folder where its worker runs (often another machine):
its observers write into a scratch folder there, and what they wrote travels back with
the run's row, to be put into ``DIR/runs/RUN/`` as a ``cogarch run --out`` folder holds
it (``replay.html``, ``observers/...``). An observer that shows a run to someone
watching it (``watched``: the live viewer, the progress bar) is left out of a sweep:
nobody watches a worker, and a viewer per worker would serve pages from each.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path, PurePosixPath

from cogarch.bench.learning import run_controller
from cogarch.compose.config import AgentConfig
from cogarch.compose.observer_config import ObserverChoice, build_observers
from cogarch.compose.rundir import OutputError
from cogarch.plugins import registry
from cogarch.run.observers import RunSetup
from cogarch.run.runner import RunResult

__all__ = ["keep_files", "left_out", "observed_run"]


def left_out(choices: Iterable[ObserverChoice]) -> list[ObserverChoice]:
    """The observers of ``choices`` a sweep does not run: those shown to someone watching."""
    return [c for c in choices if _watched(c)]


def _watched(choice: ObserverChoice) -> bool:
    return bool(getattr(registry().load("observer", choice.kind, where=choice.where), "watched",
                        False))


def observed_run(
    config: AgentConfig, seed: int, iterations: int
) -> tuple[RunResult, dict[str, bytes]]:
    """One seed of the agent with its file's observers; the files they wrote, by relative path."""
    chosen = [c for c in config.observers if not _watched(c)]
    with tempfile.TemporaryDirectory(prefix="cogarch-sweep-run-") as scratch:
        folder = Path(scratch)
        with contextlib.ExitStack() as stack:
            observers = build_observers(chosen, RunSetup(iterations, folder), stack)
            result = run_controller("agent", config, seed, iterations, observers=observers)
        files = {p.relative_to(folder).as_posix(): p.read_bytes()
                 for p in sorted(folder.rglob("*")) if p.is_file()}
    return result, files


def keep_files(folder: Path, files: Mapping[str, bytes]) -> None:
    """Put ``files`` (relative path -> content) in ``folder`` whole: built aside, renamed in.

    A folder there already is an earlier try of the same run whose row was never written.
    """
    partial = folder.parent / f".{folder.name}.partial-{os.getpid()}"
    try:
        shutil.rmtree(partial, ignore_errors=True)
        for rel, data in files.items():
            parts = PurePosixPath(rel).parts
            if not parts or PurePosixPath(rel).is_absolute() or ".." in parts:
                raise OutputError(f"cannot write {folder}: a run sent the file name {rel!r}")
            path = partial.joinpath(*parts)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        if folder.exists():
            shutil.rmtree(folder)
        os.rename(partial, folder)
    except OSError as exc:
        shutil.rmtree(partial, ignore_errors=True)
        raise OutputError(f"cannot write {folder}: {exc.strerror or exc}") from None
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
