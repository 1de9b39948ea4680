"""``cogarch run``: one run of an agent file, watched live or written to a folder."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import click

from cogarch.cli.group import cli
from cogarch.cli.options import body_option, config_argument, set_option

if TYPE_CHECKING:
    from cogarch.run.observers import Observer

__all__ = ["run"]


@cli.command()
@config_argument
@body_option
@set_option
@click.option("--iterations", type=int, default=None, help="Iterations to run (explore + retreat).")
@click.option("--seed", type=int, default=None, help="Seed of the run's random generator.")
@click.option("--world", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="World file: its [world] table (and nothing else) replaces the agent "
              "file's.")
@click.option("--max-cycles", type=click.IntRange(1), default=None,
              help="Cap on the run's cycles (default: the agent file's run.max_cycles).")
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Folder for the run's files: curve.csv, summary.json, curve.png, paths.png, "
              "map.png and replay.html. They appear together when the run ends; a folder that "
              "already holds a run is refused unless --overwrite.")
@click.option("--overwrite", is_flag=True,
              help="With --out: replace a folder that holds an earlier run, as a whole.")
@click.option("--checkpoint-every", type=click.IntRange(1), default=None, metavar="N",
              help="With --out: write a checkpoint every N cycles into DIR/checkpoint (one is "
              "always written at the end); continue it with cogarch resume DIR.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--view", is_flag=True,
              help="Watch the run live in a browser (meshcat; prints the URL).")
@click.option("--keep-open", is_flag=True,
              help="With --view: keep the viewer up after the run, until Ctrl-C.")
@click.option("--host", default=None, metavar="ADDRESS",
              help="With --view: serve the viewer on ADDRESS (default 127.0.0.1, this machine "
                   "only; 0.0.0.0 lets any machine that reaches this one watch).")
@click.option("--view-set", "view_overrides", multiple=True, metavar="KEY=VALUE",
              help="With --view: viewer parameter, e.g. period=0.1 or max_cps=2000 (repeatable).")
@click.option("--observer", "named", multiple=True, metavar="NAME",
              help="Attach the observer NAME (repeatable), as the agent file's observers list "
              "does; cogarch plugins --kind observer lists them. replay writes replay.html into "
              "--out (needs it), progress is the progress bar, meshcat is --view.")
@click.pass_context
def run(
    ctx: click.Context,
    config: Path | None,
    body: str | None,
    overrides: tuple[str, ...],
    iterations: int | None,
    seed: int | None,
    world: Path | None,
    max_cycles: int | None,
    out: str | None,
    overwrite: bool,
    checkpoint_every: int | None,
    quiet: bool,
    view: bool,
    keep_open: bool,
    host: str | None,
    view_overrides: tuple[str, ...],
    named: tuple[str, ...],
) -> None:
    """Run an agent file (default: the embedded thesis agent) and write its learning curve.

    Ctrl-C or SIGTERM stops the run after the current cycle; what exists is written
    (summary.json says "completed": false and why). Before the first cycle (while the
    inputs are read and the run is built) it ends the command, writing nothing; a run
    with --overwrite stopped before its first iteration leaves DIR as it was.

    \b
    Exit status:
      0    the run completed its iterations
      1    an error (bad input, an output folder that cannot be written)
      3    the run stopped at its cycle cap (run.max_cycles) before the last iteration
      130  stopped by SIGINT (Ctrl-C); 143 by SIGTERM, 129 by SIGHUP

    \b
    Examples:
      cogarch run --out runs/thesis
      cogarch run examples/thesis.toml --body kinematic --seed 3 --set levels.motor.gradient.ssc=20
      cogarch run --view --keep-open --view-set max_cps=2000
      cogarch run --out runs/a --observer replay --observer my-logger
      cogarch run examples/egocentric-around.toml --world examples/world-wall.toml
    """
    import contextlib

    from cogarch.compose.session import run_session
    from cogarch.compose.stopping import StopSignals

    view = view or "meshcat" in named
    named = tuple(n for n in named if n != "meshcat")
    watchers: list[Observer] = []
    outputs: Callable[[Path], list[Observer]] | None = None
    if checkpoint_every is not None and out is None:
        raise click.UsageError("--checkpoint-every needs --out DIR (the checkpoints go there)")
    if out is not None:
        from cogarch.viz.outputs import run_outputs as outputs
    with contextlib.ExitStack() as stack:
        # from here a signal ends the process until the run cycles, then asks it to stop
        stop = stack.enter_context(StopSignals())
        if view:
            from cogarch.viz.live import live_viewer, viewer_params
            from cogarch.viz.server import exposure_warning

            viewer = stack.enter_context(live_viewer(viewer_params(view_overrides), host))
            if warning := exposure_warning(host):
                click.echo(warning, err=True)
            click.echo(f"viewer: {viewer.url}")
            watchers.insert(0, viewer)
        elif host is not None:
            raise click.UsageError("--host needs --view (or --observer meshcat)")
        elif view_overrides or keep_open:
            flag = "--view-set" if view_overrides else "--keep-open"
            raise click.UsageError(f"{flag} needs --view (or --observer meshcat)")
        summary = run_session(
            config, body=body, overrides=overrides, iterations=iterations, seed=seed,
            world=world, max_cycles=max_cycles, out=out, overwrite=overwrite, outputs=outputs,
            progress=not quiet, observers=watchers, checkpoint_every=checkpoint_every or 0,
            named=named, stop=stop,
        )
        click.echo(summary.text())
        if view and keep_open and summary.signal is None:
            stop.wait(f"viewer still open at {viewer.url} (Ctrl-C to stop)")
        if summary.exit_status:
            ctx.exit(summary.exit_status)
