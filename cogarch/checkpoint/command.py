"""The ``cogarch resume`` command (registered under ``cogarch.command``)."""

from __future__ import annotations

from pathlib import Path

import click

from cogarch.core.errors import CogarchError

__all__ = ["resume"]


@click.command()
@click.argument("folder", type=click.Path(file_okay=False, path_type=Path))
@click.option("--iterations", type=click.IntRange(1), default=None, metavar="M",
              help="Iterations in all (default: the run's own); more than the run asked "
              "extends a finished run.")
@click.option("--max-cycles", type=int, default=None, metavar="N",
              help="Cap on cycles in all (default: the run's own run.max_cycles, checked "
              "alike); more than the run has done continues a run stopped at its cap.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.pass_context
def resume(ctx: click.Context, folder: Path, iterations: int | None, max_cycles: int | None,
           quiet: bool) -> None:
    """Continue the run in FOLDER (a cogarch run --out FOLDER) from its last checkpoint.

    The checkpoint is checked whole before the first cycle (a damaged one is refused and
    nothing is written); the continued run writes the files a straight run would have,
    into FOLDER, with the exit statuses of run.

    \b
    Examples:
      cogarch run --out runs/a --iterations 50 --checkpoint-every 10000
      cogarch resume runs/a                    # after a crash, a kill or Ctrl-C
      cogarch resume runs/a --iterations 100   # extend a finished run to 100 iterations
      cogarch resume runs/a --max-cycles 2000000   # go on past the cycle cap it stopped at
    """
    from cogarch.checkpoint.resume import resume_session
    from cogarch.viz.outputs import run_outputs

    try:
        summary = resume_session(folder, iterations=iterations, max_cycles=max_cycles,
                                 outputs=run_outputs, progress=not quiet)
    except CogarchError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(summary.text())
    if summary.exit_status:
        ctx.exit(summary.exit_status)
