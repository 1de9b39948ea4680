"""``cogarch resume DIR``: go on with a run from its last checkpoint, as if never stopped.

The checkpoint is the one in ``DIR/checkpoint`` (a run that ended, was capped or was
stopped by a signal) or, newer, the one in the partial folder a killed run left
beside DIR (or a run whose files the disk refused; if it had done all its iterations,
the resume only writes them). Every check is done before the run is built; the continued
run is built from the checkpoint's own agent file and replaces DIR as a whole when it
ends, and only then is the killed run's folder removed.
"""

from __future__ import annotations

import copy
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from cogarch.checkpoint import capture, files
from cogarch.config import apply_override, build_config
from cogarch.errors import CheckpointError
from cogarch.observers import Observer
from cogarch.rundir import RunFolder
from cogarch.runner import Runner
from cogarch.session import Plan, Summary, execute

__all__ = ["resume_session"]


def _source(folder: RunFolder) -> Path:
    """The checkpoint to go on from: a killed run's (the newest) or the finished run's."""
    killed = [c for c in map(files.find, folder.stale()) if c is not None]
    if killed:
        return max(killed, key=lambda c: (c / "manifest.json").stat().st_mtime)
    found = files.find(folder.target)
    if found is None:
        raise CheckpointError(
            f"resume {folder.target}: no checkpoint there (a run writes one with --out; "
            "a run killed before its first --checkpoint-every left none)"
        )
    return found


def resume_session(
    out: str | Path,
    *,
    iterations: int | None = None,
    outputs: Callable[[Path], Sequence[Observer]] | None = None,
    progress: bool = True,
) -> Summary:
    """Continue the run in ``out`` to ``iterations`` in all (default: the run's own)."""

    def plan(folder: RunFolder | None) -> Plan:
        assert folder is not None
        source = _source(folder)
        checkpoint = files.read(source)
        m = checkpoint.manifest
        raw = m.get("agent")
        if not isinstance(raw, dict):
            raise CheckpointError(f"checkpoint {checkpoint.folder}: manifest holds no agent file")
        raw = copy.deepcopy(raw)
        done = m.get("iteration")
        if iterations is not None:
            apply_override(raw, f"run.iterations={iterations}")
        config = build_config(raw, str(m.get("source", "checkpoint")))
        # a run whose files never reached DIR (killed, or refused by the disk) may have done
        # all its iterations: resuming it to as many only writes its files
        unwritten = source.parent != folder.target
        asked = config.run.iterations
        if isinstance(done, int) and (asked < done or (asked == done and not unwritten)):
            raise CheckpointError(
                f"resume {folder.target}: the run has done {done} iterations already; give "
                f"--iterations more than {done} to extend it"
            )
        written = m.get("cogarch")
        now = capture.versions()["cogarch"]
        if written != now:
            print(f"note: checkpoint written by cogarch {written}, resumed by {now}: the "
                  "continuation may differ from a straight run", file=sys.stderr)

        def prepare(runner: Runner) -> None:
            capture.restore(runner, checkpoint)
            caveat = getattr(runner.body, "restore_caveat", None)
            if caveat:
                print(f"note: {caveat}", file=sys.stderr)
            files.copy(checkpoint.folder, folder.partial / "checkpoint")

        every = m.get("checkpoint_every")
        if isinstance(every, bool) or not isinstance(every, int) or every < 0:
            raise CheckpointError(
                f"checkpoint {checkpoint.folder}: checkpoint_every must be an integer >= 0 "
                f"(got {every!r})"
            )
        return Plan(config, prepare, every)

    return execute(plan, out=out, overwrite=True, outputs=outputs, progress=progress,
                   resuming=True)
