"""``cogarch sweep``: a sweep file's runs on Dask."""

from __future__ import annotations

from pathlib import Path

import click

from cogarch.cli.group import cli

__all__ = ["sweep"]


@cli.command()
@click.argument("sweep_file", metavar="SWEEP.toml", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder for results.csv (one row per run) and sensitivity.png; runs "
              "already in its results.csv are skipped.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run on the Dask cluster at this address (default: a local cluster).")
@click.option("--workers", type=click.IntRange(1), default=None,
              help="Worker processes of the local cluster (default: the CPU count).")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"scheduler": ..., "runs": [...]} on stdout (progress stays on stderr).')
def sweep(sweep_file: Path, out: Path, scheduler: str | None, workers: int | None,
          as_json: bool) -> None:
    """Run every point of a sweep file's design x its seeds on Dask (docs/experiments.md).

    Every point is checked before the first run. A run that fails is recorded as
    failed and the sweep goes on; Ctrl-C stops it, keeping the rows written so far.

    \b
    Example:
      cogarch sweep examples/sweeps/default-random.toml --out runs/sweep --workers 2
    """
    from cogarch.experiments.command import sweep_command

    sweep_command(sweep_file, out, scheduler, workers, as_json)
