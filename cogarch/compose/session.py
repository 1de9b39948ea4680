"""One ``cogarch run``: load the agent file, run it, write its files into ``--out`` together."""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import errno
import io
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from cogarch.checkpoint import files
from cogarch.checkpoint.capture import Checkpointer, check_capturable
from cogarch.compose.build import build_runner
from cogarch.compose.config import AgentConfig, Option, load_config
from cogarch.compose.observer_config import build_observers, join_observers
from cogarch.compose.rundir import OutputError, RunFolder, write_atomic
from cogarch.compose.stopping import StopSignals
from cogarch.core.fields import Stateful
from cogarch.run import metrics
from cogarch.run.observers import Observer, RunSetup
from cogarch.run.progress import ProgressBar
from cogarch.run.runner import Runner, RunResult, motor_nodes_of

__all__ = [
    "CURVE_FIELDS", "EXIT_CAPPED", "Summary", "prepare_config", "run_session", "write_atomic",
]

EXIT_CAPPED = 3
"""Exit status of ``cogarch run`` when the run stopped at its cycle cap."""

CURVE_FIELDS = ("iteration", "cycles", "optimal_cycles", "target", "target_value", "motor_nodes")


@dataclass(frozen=True)
class Summary:
    """The end-of-run figures written to ``summary.json`` and printed.

    ``first10_*`` and ``last10_*`` cover the iterations ``first10_iterations`` and
    ``last10_iterations`` name (cogarch.run.metrics); ``notes`` says why a figure is null.
    """

    source: str
    body: str
    seed: int
    iterations_done: int
    iterations_asked: int
    completed: bool
    stopped: str | None
    cycles: int
    wall_s: float
    first10_iterations: str | None
    last10_iterations: str | None
    first10_median: float | None
    last10_median: float | None
    learning_ratio: float | None
    path_efficiency_last10: float | None
    motor_nodes: int
    out: str | None
    signal: int | None = None
    notes: dict[str, str] = field(default_factory=dict)

    @property
    def exit_status(self) -> int:
        """0 completed, 3 stopped at the cycle cap, 128 + N stopped by signal N."""
        if self.signal is not None:
            return 128 + self.signal
        return 0 if self.completed else EXIT_CAPPED

    def text(self) -> str:
        """A short human summary."""
        state = "completed" if self.completed else str(self.stopped)
        lines = [
            f"{self.source}, body {self.body}, seed {self.seed}: {state}, "
            f"{self.iterations_done}/{self.iterations_asked} iterations in {self.cycles} cycles "
            f"({self.wall_s:.1f} s, {self.cycles / max(self.wall_s, 1e-9):,.0f} cycles/s)"
        ]
        if not self.iterations_done:
            lines.append(f"no iteration completed; motor prototypes: {self.motor_nodes}")
        else:
            first = f"iterations {self.first10_iterations}"
            last = f"iterations {self.last10_iterations}"
            medians = (
                f"{first} {_num(self.first10_median)}"
                if first == last
                else f"{first} {_num(self.first10_median)}, {last} {_num(self.last10_median)}"
            )
            ratio = self.learning_ratio
            lines += [
                f"median cycles per iteration: {medians}; learning ratio "
                + (f"{ratio}" if ratio is not None else f"none ({self.notes['learning_ratio']})"),
                f"path efficiency of {last}: {self.path_efficiency_last10}; "
                f"motor prototypes: {self.motor_nodes}",
            ]
        if self.out:
            lines.append(f"written: {self.out}")
        return "\n".join(lines)


def _num(value: float | None) -> str:
    if value is None:
        return "none"
    return f"{value:,.0f}" if value == int(value) else f"{value:,.1f}"


OPTION_KEYS = {
    "body": ("--body", "body.kind"),
    "iterations": ("--iterations", "run.iterations"),
    "seed": ("--seed", "run.seed"),
    "max_cycles": ("--max-cycles", "run.max_cycles"),
}
"""The options of :func:`prepare_config`: the flag of each and the key it sets."""


def prepare_config(
    path: str | Path | None,
    *,
    body: str | None = None,
    overrides: Sequence[str] = (),
    iterations: int | None = None,
    seed: int | None = None,
    world: str | Path | None = None,
    max_cycles: int | None = None,
    observers: Sequence[str] = (),
) -> AgentConfig:
    """Load an agent file with the CLI's shortcuts applied to their keys (validated alike).

    ``--body``, ``--iterations``, ``--seed`` and ``--max-cycles`` set ``body.kind`` and
    ``run.*`` after the ``--set`` overrides; one that a ``--set`` contradicts is refused.
    ``observers`` (``--observer`` names) join the file's ``observers`` list, in the
    config and in the agent file a checkpoint keeps, so a resumed run has them too; one
    the list has already is not added twice (:func:`join_observers`).
    """
    given = {"body": body, "iterations": iterations, "seed": seed, "max_cycles": max_cycles}
    options = [Option(flag, key, given[name]) for name, (flag, key) in OPTION_KEYS.items()
               if given[name] is not None]
    config = load_config(path, overrides, world=world, options=options)
    added = join_observers(config.observers, observers)
    if not added:
        return config
    raw = {**config.raw, "observers": [*config.raw.get("observers", []), *(c.kind for c in added)]}
    return dataclasses.replace(config, observers=(*config.observers, *added), raw=raw)


def run_session(
    path: str | Path | None,
    *,
    body: str | None = None,
    overrides: Sequence[str] = (),
    iterations: int | None = None,
    seed: int | None = None,
    world: str | Path | None = None,
    max_cycles: int | None = None,
    out: str | Path | None = None,
    overwrite: bool = False,
    outputs: Callable[[Path], Sequence[Observer]] | None = None,
    progress: bool = True,
    observers: Sequence[Observer] = (),
    checkpoint_every: int = 0,
    named: Sequence[str] = (),
    stop: StopSignals | None = None,
) -> Summary:
    """Run an agent file; put its files into ``out`` together, even when a signal stops it.

    ``out`` is checked and locked before the first cycle (cogarch.compose.rundir); ``outputs``
    makes the observers that write the other files into the folder being built. A
    SIGINT/SIGTERM/SIGHUP before the first cycle ends the process (cogarch.compose.stopping), later
    it ends the run at a cycle boundary with what exists. With
    ``out``, a checkpoint is written every ``checkpoint_every`` cycles (0: only at the end).
    ``observers`` are built already; ``named`` are observers to build by name (``--observer``).
    ``stop``, entered already by the caller, catches signals from before the run is built.
    ``world`` (a world file) and ``max_cycles`` are read as :func:`prepare_config` reads them.
    """
    config = prepare_config(path, body=body, overrides=overrides, iterations=iterations, seed=seed,
                            world=world, max_cycles=max_cycles, observers=named)
    return execute(
        lambda folder: Plan(config, checkpoint_every=checkpoint_every), out=out,
        overwrite=overwrite, outputs=outputs, progress=progress, observers=observers, stop=stop,
    )


@dataclass(frozen=True)
class Plan:
    """What to run: the config, what to do to the built runner first, checkpoint spacing."""

    config: AgentConfig
    prepare: Callable[[Runner], None] | None = None
    checkpoint_every: int = 0


def execute(
    plan: Callable[[RunFolder | None], Plan],
    *,
    out: str | Path | None,
    overwrite: bool = False,
    outputs: Callable[[Path], Sequence[Observer]] | None = None,
    progress: bool = True,
    observers: Sequence[Observer] = (),
    resuming: bool = False,
    stop: StopSignals | None = None,
) -> Summary:
    """Run what ``plan`` gives, writing into ``out`` as :func:`run_session` describes.

    ``plan`` is called once ``out`` is locked, so a resume reads its checkpoint under the
    lock; ``resuming`` keeps an interrupted run's partial folder for it to read. The
    config's observers chosen by name are built last; one of the class of a default
    observer (the progress bar; with ``out``, the replay) takes that one's place.

    A signal that stops a run replacing another before its first iteration leaves ``out``
    as it was. A disk that fails the run's files keeps the partial folder's checkpoint.
    """
    with (StopSignals() if stop is None else contextlib.nullcontext(stop)) as signals, (
        RunFolder(out, overwrite, resuming) if out is not None else contextlib.nullcontext()
    ) as folder, contextlib.ExitStack() as stack:
        planned = plan(folder)
        config, prepare, checkpoint_every = (
            planned.config, planned.prepare, planned.checkpoint_every
        )
        setup = RunSetup(config.run.iterations, folder.partial if folder is not None else None)
        chosen = build_observers(config.observers, setup, stack)
        defaults: list[Observer] = []
        if folder is not None and outputs is not None:
            defaults += outputs(folder.partial)
        if progress:
            defaults.append(ProgressBar(config.run.iterations))
        replaced = {type(o) for o in chosen}
        watchers = [*observers, *(d for d in defaults if type(d) not in replaced), *chosen]
        runner = build_runner(config, observers=watchers)
        if prepare is not None:
            prepare(runner)
        if folder is not None and (checkpoint_every or _capturable(runner)):
            check_capturable(runner)
            runner.checkpoint_every = checkpoint_every
            runner.checkpoint = Checkpointer(folder.partial / "checkpoint", config,
                                             checkpoint_every)
        signals.attach(runner)
        try:
            result = runner.run(config.run.iterations)
            summary = summarise(
                config, result, out, motor_nodes_of(runner.controller),
                signals.signum,
            )
            if folder is not None and _nothing_new(folder, result, signals):
                print(f"--out {folder.target}: left as it was (interrupted before a first "
                      "iteration: nothing new to keep)", file=sys.stderr, flush=True)
                return dataclasses.replace(summary, out=None)
            if folder is not None:
                write_outputs(folder.partial, result, summary)
                folder.commit()
        except OutputError as exc:
            if folder is None:
                raise OutputError(f"--out {out}: {exc} (nothing written)") from None
            raise OutputError(f"--out {folder.target}: {exc} ({_kept(folder, exc)})",
                              exc.errno) from None
    return summary


def _nothing_new(folder: RunFolder, result: RunResult, signals: StopSignals) -> bool:
    """Whether a signal stopped a run that would replace another before it completed an
    iteration (a resumed run goes on from its checkpoint's, so it always has something)."""
    stopped = signals.signum is not None and not result.iterations
    return stopped and folder.replacing and not folder.resuming


def _kept(folder: RunFolder, exc: OutputError) -> str:
    """After a write refused by the system, keep the checkpoint and say how to go on.

    The checkpoints written were whole (fsynced, renamed into place), so a full disk or any
    other refusal of the system does not make them wrong; the run's other files (and, for
    a resumed run, the folder it went on from) are removed, freeing their space. An error
    of the run itself removes everything.
    """
    if exc.errno is None or files.find(folder.partial) is None:
        return "nothing written"
    folder.keep({"checkpoint", files.OLD})
    if folder.resuming:  # its checkpoint is that of the killed run it went on from, or newer
        folder.remove_stale()
    space = exc.errno in (errno.ENOSPC, errno.EDQUOT)
    then = "free some space, then" if space else "once that is put right,"
    return (f"the run's last checkpoint is kept in {folder.partial}: {then} continue it with "
            f"'cogarch resume {folder.target}'")


def _capturable(runner: Runner) -> bool:
    """Whether the runner's controller and body can give and take back their state (plugins
    may not: their runs are then not checkpointed unless asked, and refused if asked)."""
    return all(isinstance(p, Stateful) for p in (runner.controller, runner.body))


def summarise(
    config: AgentConfig,
    result: RunResult,
    out: str | Path | None,
    motor_nodes: int,
    signum: int | None = None,
) -> Summary:
    """Figures of one run, over the windows of cogarch.run.metrics for the iterations done."""
    done = len(result.iterations)
    cycles = [r.cycles for r in result.iterations]
    first_w, last_w = metrics.first10(done), metrics.last10(done)
    first = metrics.median(first_w.of(cycles)) if first_w else None
    last = metrics.median(last_w.of(cycles)) if last_w else None
    ratio, why = metrics.learning_ratio(first, last, done)
    eff = metrics.path_efficiency(result.iterations, last_w)
    return Summary(
        source=config.source,
        body=config.body,
        seed=result.seed,
        iterations_done=done,
        iterations_asked=config.run.iterations,
        completed=result.completed,
        stopped=result.stopped,
        cycles=result.cycles,
        wall_s=round(result.wall_s, 3),
        first10_iterations=first_w.span if first_w else None,
        last10_iterations=last_w.span if last_w else None,
        first10_median=first,
        last10_median=last,
        learning_ratio=ratio,
        path_efficiency_last10=round(eff, 4) if eff is not None else None,
        motor_nodes=motor_nodes,
        out=str(out) if out else None,
        signal=signum,
        notes={"learning_ratio": why} if why else {},
    )


def write_outputs(out: Path, result: RunResult, summary: Summary) -> None:
    """Write the curve and the summary, each atomically (a temp file renamed into place)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CURVE_FIELDS)
    for r in result.iterations:
        writer.writerow(
            [
                getattr(r, f) if f != "optimal_cycles" else round(r.optimal_cycles, 2)
                for f in CURVE_FIELDS
            ]
        )
    write_atomic(out / "curve.csv", buf.getvalue())
    write_atomic(out / "summary.json", json.dumps(asdict(summary), indent=2) + "\n")
