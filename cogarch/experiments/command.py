"""``cogarch sweep``: check the sweep file, run it on a cluster, write the results and the plot."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import click

from cogarch.compose.rundir import FolderLock
from cogarch.experiments.design import Sweep, load_sweep
from cogarch.experiments.observing import left_out
from cogarch.experiments.results import ResultsFile
from cogarch.experiments.sweep import run_sweep

__all__ = ["sweep_command"]

EXIT_INTERRUPTED = 130


def sweep_command(
    sweep_file: Path, out: Path, scheduler: str | None, workers: int | None, as_json: bool
) -> None:
    """Validate every point, run what ``out/results.csv`` lacks, draw ``out/sensitivity.png``.

    ``out`` is locked for the whole sweep (``.NAME.lock``, as ``cogarch run`` locks its
    folder), so a second sweep into it is refused before it reads a row.
    """
    sweep = load_sweep(sweep_file)  # refuses a bad point before any cluster starts
    with FolderLock(Path(os.path.realpath(out)), "sweep"):
        _sweep(sweep, out, scheduler, workers, as_json)


def _sweep(sweep: Sweep, out: Path, scheduler: str | None, workers: int | None,
           as_json: bool) -> None:
    results = ResultsFile(out / "results.csv", sweep.keys)  # refuses a results.csv that is not one
    runs = len(sweep.points) * len(sweep.seeds)
    click.echo(f"{sweep.source}: {len(sweep.points)} points x {len(sweep.seeds)} seeds = "
               f"{runs} runs ({sweep.design} design)", err=True)
    skipped = {(c.where, c.kind) for config in sweep.configs for c in left_out(config.observers)}
    for where, kind in sorted(skipped):
        click.echo(f"warning: {where} ({kind}): shows a run to someone watching; "
                   "a sweep's runs leave it out", err=True)
    try:
        with _interrupt_on_term():
            from cogarch.experiments.cluster import dask_client  # imports distributed

            with dask_client(scheduler, workers) as (client, address):
                click.echo(f"scheduler: {address}", err=True)
                report = run_sweep(sweep, results, client, address, sys.stderr)
    except KeyboardInterrupt:
        click.echo(f"interrupted: the runs that finished are in {out / 'results.csv'}", err=True)
        sys.exit(EXIT_INTERRUPTED)
    from cogarch.viz.sensitivity import plot_sensitivity

    log_keys = sweep.log_keys if sweep.design == "random" else None  # listed values: guess
    plot_sensitivity(report.runs, sweep.keys, out / "sensitivity.png", log_keys,
                     f"{sweep.source}: {len(sweep.points)} points x {len(sweep.seeds)} seeds, "
                     "median and range over seeds")
    failed = sum(r["status"] != "ok" for r in report.runs)
    if as_json:
        click.echo(json.dumps({"scheduler": report.scheduler, "runs": report.runs}, indent=2))
    else:
        click.echo(f"{len(report.runs)} runs ({report.ran} run now, {report.skipped} done before, "
                   f"{failed} failed): {out / 'results.csv'}, {out / 'sensitivity.png'}")


@contextlib.contextmanager
def _interrupt_on_term() -> Iterator[None]:
    """SIGTERM and SIGHUP stop the sweep as Ctrl-C does, so the local cluster is torn down."""

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    old = {s: signal.signal(s, interrupt) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
