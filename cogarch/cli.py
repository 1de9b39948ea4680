"""The ``cogarch`` command line: run agents, benchmark them, inspect components."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from cogarch.errors import CogarchError

__all__ = ["main", "cli"]


class _Group(click.Group):
    """A group whose commands turn cogarch errors into one clear line and exit status 1."""

    def invoke(self, ctx: click.Context) -> object:
        try:
            return super().invoke(ctx)
        except CogarchError as exc:
            raise click.ClickException(str(exc)) from None


@click.group(cls=_Group)
@click.version_option(package_name="cogarch")
def cli() -> None:
    """cogarch: cognitive architectures that learn prototype maps from experience.

    \b
    Examples:
      cogarch run                                  # the thesis robot, embedded default
      cogarch run examples/thesis.toml --body kinematic --iterations 20
      cogarch bench learning --body kinematic --seeds 5 --json
    """


config_argument = click.argument(
    "config", required=False, type=click.Path(dir_okay=False, path_type=Path)
)
set_option = click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a parameter of the agent file, e.g. levels.motor.fac=5 (repeatable).",
)
body_option = click.option(
    "--body", default=None, help="Body to use: dart or kinematic (default: the agent file's)."
)


@cli.command()
@config_argument
@body_option
@set_option
@click.option("--iterations", type=int, default=None, help="Iterations to run (explore + retreat).")
@click.option("--seed", type=int, default=None, help="Seed of the run's random generator.")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for curve.csv and summary.json.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run(
    config: Path | None,
    body: str | None,
    overrides: tuple[str, ...],
    iterations: int | None,
    seed: int | None,
    out: Path | None,
    quiet: bool,
) -> None:
    """Run an agent file (default: the embedded thesis agent) and write its learning curve.

    \b
    Examples:
      cogarch run --out runs/thesis
      cogarch run examples/thesis.toml --body kinematic --seed 3 --set levels.motor.gradient.ssc=20
    """
    from cogarch.session import run_session

    summary = run_session(
        config, body=body, overrides=overrides, iterations=iterations, seed=seed,
        out=out, progress=not quiet,
    )
    click.echo(summary.text())


@cli.group(cls=_Group)
def bench() -> None:
    """Benchmarks: learning against reference controllers, and simulation speed."""


@bench.command("learning")
@click.option("--agent", "agent_file", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Agent file to benchmark (default: the embedded thesis agent).")
@body_option
@set_option
@click.option("--seeds", type=click.IntRange(1), default=5, help="Number of seeds (0..N-1).")
@click.option("--iterations", type=click.IntRange(1), default=50, help="Iterations per seed.")
@click.option("--world", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="TOML file whose [world] table replaces the agent file's.")
@click.option("--baselines", default="random,frozen,oracle", show_default=True,
              help="Comma-separated reference controllers to run beside the agent ('' for none).")
@click.option("--max-cycles", type=click.IntRange(1), default=None,
              help="Cap on cycles per seed (default: the agent file's run.max_cycles).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench_learning(
    agent_file: Path | None,
    body: str | None,
    overrides: tuple[str, ...],
    seeds: int,
    iterations: int,
    world: Path | None,
    baselines: str,
    max_cycles: int | None,
    as_json: bool,
) -> None:
    """Learning benchmark: the agent beside random, frozen and oracle controllers.

    \b
    Example:
      cogarch bench learning --body kinematic --seeds 5 --iterations 50 --json
    """
    from cogarch.bench.learning import learning_benchmark, text_report

    report = learning_benchmark(
        agent_file, body=body, overrides=overrides, seeds=seeds, iterations=iterations,
        world=world, baselines=[b for b in baselines.split(",") if b],
        max_cycles=max_cycles, progress=not as_json and sys.stderr.isatty(),
    )
    click.echo(json.dumps(report, indent=2) if as_json else text_report(report))


def main() -> None:
    """Console-script entry point."""
    cli(prog_name="cogarch")
