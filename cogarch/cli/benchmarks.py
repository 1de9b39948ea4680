"""``cogarch bench``: the learning, plotting, speed, level-cost and memory benchmarks."""

from __future__ import annotations

import json
from pathlib import Path

import click

from cogarch.cli.group import PluginGroup, cli
from cogarch.cli.options import body_option, set_option
from cogarch.core.params import CYCLE_LIMIT

__all__ = ["MEMORY_MAX_CYCLES", "MEMORY_MIN_CYCLES", "SPEED_MIN_CYCLES", "SPEED_MIN_REPEATS",
           "bench", "bench_blocks", "bench_learning", "bench_levels", "bench_memory",
           "bench_speed"]


MEMORY_MIN_CYCLES, MEMORY_MAX_CYCLES = 100, 10_000_000
"""Bounds of ``cogarch bench memory --cycles`` (10M cycles is about an hour)."""

SPEED_MIN_CYCLES, SPEED_MIN_REPEATS = 100, 3
"""Least ``cogarch bench speed --cycles`` and ``--repeats``: fewer cycles time start-up and
the clock more than the loop, and the noise figure (max - min) / median needs three rounds
at least to be a spread about a median rather than about one of two samples."""


@cli.group(cls=PluginGroup)
def bench() -> None:
    """Benchmarks: learning against reference controllers, and simulation speed.

    \b
    Examples:
      cogarch bench learning --body kinematic --seeds 5 --iterations 50 --json
      cogarch bench learning --agent examples/gwr.toml --body kinematic --baselines ''
      cogarch bench blocks blocks.png --report default=default.json
    """


@bench.command("learning")
@click.option("--agent", "agent_file", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Agent file to benchmark (default: the embedded thesis agent).")
@body_option
@set_option
@click.option("--seeds", type=click.IntRange(1, 10_000), default=5,
              help="Number of seeds (0..N-1), at most 10,000.")
@click.option("--iterations", type=click.IntRange(1, 1_000_000), default=50,
              help="Iterations per seed (at most 1,000,000, as run.iterations).")
@click.option("--world", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="World file: its [world] table (and nothing else) replaces the agent "
              "file's.")
@click.option("--baselines", default="random,frozen,oracle", show_default=True,
              help="Comma-separated reference controllers to run beside the agent ('' for none).")
@click.option("--max-cycles", type=click.IntRange(1), default=None,
              help="Cap on cycles per seed (default: the agent file's run.max_cycles).")
@click.option("--baseline-cycles", type=click.IntRange(1, CYCLE_LIMIT), default=None,
              help="Cap on cycles per seed of the baselines, at most 1e9 as run.max_cycles "
              "(default: the same as the agent's).")
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object on stdout (progress stays on stderr).")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also draw the agent's learning curves into this PNG file.")
def bench_learning(
    agent_file: Path | None,
    body: str | None,
    overrides: tuple[str, ...],
    seeds: int,
    iterations: int,
    world: Path | None,
    baselines: str,
    max_cycles: int | None,
    baseline_cycles: int | None,
    as_json: bool,
    plot: Path | None,
) -> None:
    """Learning benchmark: the agent beside random, frozen and oracle controllers.

    One line per controller and seed goes to stderr as each finishes.

    \b
    Example:
      cogarch bench learning --body kinematic --seeds 5 --iterations 50 --json
    """
    from cogarch.bench.learning import learning_benchmark, text_report

    report = learning_benchmark(
        agent_file, body=body, overrides=overrides, seeds=seeds, iterations=iterations,
        world=world, baselines=[b for b in baselines.split(",") if b],
        max_cycles=max_cycles, baseline_cycles=baseline_cycles, progress=True,
    )
    if plot is not None:
        from cogarch.viz.plots import plot_learning_report

        plot_learning_report(report, plot)
    click.echo(json.dumps(report, indent=2) if as_json else text_report(report))


@bench.command("blocks")
@click.argument("out", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--report", "reports", multiple=True, metavar="LABEL=FILE[:BASELINE]",
              help="A `bench learning --json` report: its agent's runs, or a baseline's "
              "(repeatable); cycles from 1 to 1e9 and path efficiencies in [0, 10] a run.")
@click.option("--point", "points", multiple=True, metavar="LABEL=BLOCK:VALUE",
              help="A figure measured elsewhere, e.g. PPO=5:0.546 (repeatable).")
@click.option("--title", default="", help="Title of the plot.")
def bench_blocks(out: Path, reports: tuple[str, ...], points: tuple[str, ...], title: str) -> None:
    """Plot path efficiency per block of ten iterations into OUT (PNG); print the table.

    \b
    Example:
      cogarch bench learning --body kinematic --baselines oracle --json > default.json
      cogarch bench blocks blocks.png --report default=default.json \\
        --report oracle=default.json:oracle --point PPO=5:0.546
    """
    from cogarch.bench.blocks import plot_blocks, read_point, read_series, table

    if not reports and not points:
        raise click.UsageError("give at least one --report or --point")
    series = [read_series(spec) for spec in reports]
    marks = [read_point(spec) for spec in points]
    plot_blocks(series, marks, out, title)
    click.echo(table(series, marks))


@bench.command("speed")
@click.option("--cycles", type=click.IntRange(SPEED_MIN_CYCLES, CYCLE_LIMIT), default=10_000,
              show_default=True,
              help=f"Control cycles per measurement (at least {SPEED_MIN_CYCLES}).")
@click.option("--repeats", type=click.IntRange(SPEED_MIN_REPEATS), default=5, show_default=True,
              help=f"Interleaved rounds; medians are reported, and the noise figure over them "
              f"(at least {SPEED_MIN_REPEATS}).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench_speed(cycles: int, repeats: int, as_json: bool) -> None:
    """Speed benchmark: cycles/s of the DART and kinematic bodies, alone and under the agent.

    \b
    Example:
      cogarch bench speed --cycles 10000 --json
    """
    from cogarch.bench.speed import speed_benchmark, text_report

    report = speed_benchmark(cycles, repeats)
    click.echo(json.dumps(report, indent=2) if as_json else text_report(report))


@bench.command("levels")
@click.option("--cycles", type=click.IntRange(1, 1_000_000), default=5000, show_default=True,
              help="Cycles per measurement.")
@click.option("--scope", type=click.Choice(["all", "successors"]), default="all",
              show_default=True, help="The learned sensor level's activation scope.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench_levels(cycles: int, scope: str, as_json: bool) -> None:
    """Step cost of the learned sensor level at 10, 100 and 1,000 prototypes.

    Also the cycles per second of two agents over it: under hand-made contexts, and
    under learned contexts (the learned agent's stack).

    \b
    Example:
      cogarch bench levels --scope successors --json
    """
    from cogarch.bench.level_cost import level_cost, text_report

    report = level_cost(cycles=cycles, scope=scope)
    click.echo(json.dumps(report, indent=2) if as_json else text_report(report))


@bench.command("memory")
@click.option("--cycles", type=click.IntRange(MEMORY_MIN_CYCLES, MEMORY_MAX_CYCLES),
              default=1_000_000, show_default=True,
              help=f"Cycles of the run ({MEMORY_MIN_CYCLES:,} to {MEMORY_MAX_CYCLES:,}).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench_memory(cycles: int, as_json: bool) -> None:
    """Memory benchmark: RSS, replay size and output time of a long run with every --out file.

    RSS is sampled at a tenth of the run and at its end (before the outputs are written).

    \b
    Example:
      cogarch bench memory --cycles 1000000 --json
    """
    from cogarch.bench.memory import memory_benchmark, text_report

    report = memory_benchmark(cycles)
    click.echo(json.dumps(report, indent=2) if as_json else text_report(report))
