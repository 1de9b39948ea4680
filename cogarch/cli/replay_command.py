"""``cogarch replay``: a run's replay page served on localhost."""

from __future__ import annotations

from pathlib import Path

import click

from cogarch.cli.group import cli

__all__ = ["replay"]


@cli.command()
@click.argument("folder", type=click.Path(file_okay=False, exists=True, path_type=Path))
@click.option("--port", type=click.IntRange(0, 65535), default=0,
              help="Port on 127.0.0.1 (default: any free one).")
def replay(folder: Path, port: int) -> None:
    """Serve the replay.html of a run's --out FOLDER on localhost until Ctrl-C.

    Only that page is served (no other file, no listing, no link out of FOLDER).

    \b
    Example:
      cogarch run --out runs/thesis && cogarch replay runs/thesis
    """
    from cogarch.compose.stopping import StopSignals
    from cogarch.viz.replay import serve_replay

    with StopSignals(early="stopped") as stop, serve_replay(folder, port) as (url, _):
        stop.wait(f"replay: {url} (Ctrl-C to stop)")
