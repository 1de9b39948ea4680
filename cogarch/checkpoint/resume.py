"""``cogarch resume DIR``: go on with a run from its last checkpoint, as if never stopped.

The checkpoint is the one in ``DIR/checkpoint`` (a run that ended, was capped or was
stopped by a signal) or, newer, the one in the partial folder a killed run left
beside DIR (or a run whose files the disk refused; if it had done all its iterations,
the resume only writes them). Every check is done before the run is built; the continued
run is built from the checkpoint's own agent file (with ``--iterations`` and
``--max-cycles`` raised if given), takes the earlier run's observer files with it, and
replaces DIR as a whole when it ends, and only then is the killed run's folder removed.
"""

from __future__ import annotations

import copy
import os
import shutil
import stat
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from cogarch.checkpoint import capture, files
from cogarch.checkpoint.fit import check_same_run, plugin_gone
from cogarch.compose.config import RunParams, apply_override, build_config
from cogarch.compose.rundir import OutputError, RunFolder
from cogarch.compose.session import Plan, Summary, execute
from cogarch.core.errors import CheckpointError, ConfigError, PluginError, ValidationError
from cogarch.run.observers import Observer
from cogarch.run.runner import Runner

__all__ = ["resume_session"]


def _source(folder: RunFolder) -> Path:
    """The checkpoint to go on from: a killed run's (the newest) or the finished run's."""
    killed = [c for c in map(files.find, folder.stale()) if c is not None]
    if killed:
        return max(killed, key=lambda c: os.lstat(c / "manifest.json").st_mtime)
    found = files.find(folder.target)
    if found is None:
        raise CheckpointError(
            f"resume {folder.target}: no checkpoint there (a run writes one with --out; "
            "a run killed before its first --checkpoint-every left none)"
        )
    return found


def _carry_over(source: Path, target: Path, where: Path) -> None:
    """Copy the files observers wrote under ``source`` (links as links) into ``target``.

    The continued run's observers then go on in them: a log keeps its earlier lines.
    """
    if not source.is_dir():
        return
    try:
        for root, dirs, names in os.walk(source):
            here = Path(root)
            there = target / here.relative_to(source)
            there.mkdir(parents=True, exist_ok=True)
            for name in [*dirs, *names]:
                path = here / name
                mode = os.lstat(path).st_mode
                if stat.S_ISLNK(mode):
                    os.symlink(os.readlink(path), there / name)
                elif stat.S_ISREG(mode):
                    shutil.copy2(path, there / name)
                elif not stat.S_ISDIR(mode):
                    raise CheckpointError(
                        f"resume {where}: {path} is not a regular file, so it cannot be carried "
                        "into the continued run (remove it to resume)"
                    )
    except OSError as exc:
        raise OutputError(
            f"resume {where}: cannot carry over {source}: {exc.strerror or exc}"
        ) from None


def _check_max_cycles(max_cycles: int | None) -> None:
    """Refuse a ``--max-cycles`` that ``run.max_cycles`` would refuse, before anything is read."""
    if max_cycles is not None:
        try:
            RunParams.from_mapping({"max_cycles": max_cycles}, "run")
        except ValidationError as exc:
            raise ConfigError(f"--max-cycles: {exc}") from None


def resume_session(
    out: str | Path,
    *,
    iterations: int | None = None,
    max_cycles: int | None = None,
    outputs: Callable[[Path], Sequence[Observer]] | None = None,
    progress: bool = True,
) -> Summary:
    """Continue the run in ``out`` to ``iterations`` in all (default: the run's own).

    ``max_cycles`` raises the run's cycle cap (``run.max_cycles``): a run stopped at its
    cap goes on only with a higher one.
    """
    _check_max_cycles(max_cycles)
    read: dict[str, Any] = {}

    def plan(folder: RunFolder | None) -> Plan:
        assert folder is not None
        source = _source(folder)
        checkpoint = files.read(source)
        m = read["manifest"] = checkpoint.manifest
        read["target"] = folder.target
        check_same_run(folder.target, checkpoint)
        raw = m.get("agent")
        if not isinstance(raw, dict):
            raise CheckpointError(f"checkpoint {checkpoint.folder}: manifest holds no agent file")
        raw = copy.deepcopy(raw)
        done, cycle = m.get("iteration"), m.get("cycle")
        if iterations is not None:
            apply_override(raw, f"run.iterations={iterations}")
        if max_cycles is not None:
            apply_override(raw, f"run.max_cycles={max_cycles}")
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
        if isinstance(cycle, int) and config.run.max_cycles <= cycle:
            if max_cycles is not None:
                raise ConfigError(
                    f"--max-cycles: must be more than the {cycle} cycles the run has done "
                    f"(got {max_cycles})"
                )
            raise CheckpointError(
                f"resume {folder.target}: the run stopped at its cycle cap ({cycle} cycles); "
                f"give --max-cycles more than {cycle} to go on"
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
            files.copy(checkpoint, folder.partial / "checkpoint")

        every = m.get("checkpoint_every")
        if isinstance(every, bool) or not isinstance(every, int) or every < 0:
            raise CheckpointError(
                f"checkpoint {checkpoint.folder}: checkpoint_every must be an integer >= 0 "
                f"(got {every!r})"
            )
        # last: the observers, built after this, find their earlier files in place
        _carry_over(checkpoint.folder.parent / "observers", folder.partial / "observers",
                    folder.target)
        return Plan(config, prepare, every)

    try:
        return execute(plan, out=out, overwrite=True, outputs=outputs, progress=progress,
                       resuming=True)
    except PluginError as exc:
        gone = plugin_gone(read.get("target", Path(out)), read.get("manifest", {}), exc,
                           capture.versions()["plugins"])
        if gone is None:
            raise
        raise gone from None
