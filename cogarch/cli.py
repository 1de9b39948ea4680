"""The ``cogarch`` command line: run agents, benchmark them, inspect components."""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from cogarch.deprecation import CogarchDeprecationWarning
from cogarch.errors import CogarchError, PluginError
from cogarch.params import CYCLE_LIMIT

if TYPE_CHECKING:
    from cogarch.observers import Observer

MEMORY_MIN_CYCLES, MEMORY_MAX_CYCLES = 100, 10_000_000
"""Bounds of ``cogarch bench memory --cycles`` (10M cycles is about an hour)."""

SPEED_MIN_CYCLES, SPEED_MIN_REPEATS = 100, 3
"""Least ``cogarch bench speed --cycles`` and ``--repeats``: fewer cycles time start-up and
the clock more than the loop, and the noise figure (max - min) / median needs three rounds
at least to be a spread about a median rather than about one of two samples."""
__all__ = ["cli", "main"]


class _Group(click.Group):
    """A group whose commands turn cogarch errors into one clear line and exit status 1,
    and print each deprecation of an old form as one ``warning:`` line."""

    def invoke(self, ctx: click.Context) -> object:
        with warnings.catch_warnings():
            warnings.simplefilter("default", CogarchDeprecationWarning)
            warnings.showwarning = _one_line(warnings.showwarning)
            try:
                return super().invoke(ctx)
            except CogarchError as exc:
                raise click.ClickException(str(exc)) from None


def _one_line(show: Callable[..., None]) -> Callable[..., None]:
    """``warnings.showwarning`` printing cogarch's own warnings as one line on stderr."""

    def showwarning(message: Warning | str, category: type[Warning], *args: Any,
                    **kwargs: Any) -> None:
        if issubclass(category, CogarchDeprecationWarning):
            click.echo(f"warning: {message}", err=True)
        else:
            show(message, category, *args, **kwargs)

    return showwarning


class _PluginGroup(_Group):
    """A group of cogarch's commands plus those registered for it under ``cogarch.command``.

    The top group takes the entry-point names without a dot; a subgroup takes those
    named ``GROUP.NAME`` (``bench.peers`` is ``cogarch bench peers``). A dotted name
    whose GROUP is no such subgroup stays at the top, broken. A plugin command is
    imported only when it is listed or run; one that fails to load is replaced by a
    stand-in that reports the cause and exits with status 1.
    """

    def _plugin_names(self, ctx: click.Context) -> dict[str, str]:
        """{command name in this group: entry-point name} of the plugin commands it takes."""
        from cogarch.plugins import registry

        names = registry().names("command")
        if self is not cli:
            prefix = f"{self.name}."
            return {n.removeprefix(prefix): n for n in names if n.startswith(prefix)}
        groups = self._groups()
        return {n: n for n in names if "." not in n or n.split(".", 1)[0] not in groups}

    def _groups(self) -> list[str]:
        """This group's own subgroups that take plugin commands."""
        return sorted(n for n, c in self.commands.items() if isinstance(c, _PluginGroup))

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*super().list_commands(ctx), *self._plugin_names(ctx)})

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        own = super().get_command(ctx, cmd_name)
        if own is not None:
            return own
        from cogarch.plugins import registry

        entry = self._plugin_names(ctx).get(cmd_name)
        if entry is None:
            return None
        reg = registry()
        try:
            if "." in cmd_name:
                raise PluginError(
                    f"command {cmd_name!r} from {reg.spec('command', entry).origin}: no cogarch "
                    f"group {cmd_name.split('.', 1)[0]!r} to join "
                    f"(groups: {', '.join(self._groups())})"
                )
            command = reg.load("command", entry)
            if not isinstance(command, click.Command):
                spec = reg.spec("command", entry)
                raise PluginError(
                    f"command {entry!r} from {spec.origin} is a {type(command).__name__}, "
                    "not a click command"
                )
        except PluginError as exc:
            return _broken_command(cmd_name, str(exc))
        return command

    def resolve_command(
        self, ctx: click.Context, args: list[str]
    ) -> tuple[str | None, click.Command | None, list[str]]:
        name = args[0] if args else ""
        if name and not name.startswith("-") and self.get_command(ctx, name) is None:
            from cogarch.plugins import suggest

            hint = suggest(name, self.list_commands(ctx))
            ctx.fail(f"No such command {name!r}{hint}")
        return super().resolve_command(ctx, args)


def _broken_command(name: str, message: str) -> click.Command:
    """A stand-in for a plugin command that cannot be loaded: running it reports why."""

    def fail() -> None:
        raise PluginError(message)

    return click.Command(
        name, callback=fail, help=f"Broken plugin command: {message}",
        short_help="(broken plugin command; run it to see why)",
    )


@click.group(cls=_PluginGroup)
@click.version_option(package_name="cogarch")
def cli() -> None:
    """cogarch: cognitive architectures that learn prototype maps from experience.

    \b
    Examples:
      cogarch run                                  # the thesis robot, embedded default
      cogarch run examples/thesis.toml --body kinematic --iterations 20
      cogarch run examples/gwr.toml --set levels.motor.specialisation.insert_error=3
      cogarch bench learning --body kinematic --seeds 5 --json
      cogarch plugins                              # every component, by kind
      cogarch describe specialisation:thesis       # a component's doc and parameters
    """


config_argument = click.argument(
    "config", required=False, type=click.Path(dir_okay=False, path_type=Path)
)
set_option = click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a parameter of the agent file, e.g. levels.motor.fac=5 (repeatable); VALUE "
    "is one TOML value (a bare word is a string). An option such as --seed that gives the "
    "same key another value is refused.",
)
class _BodyOption(click.Option):
    """``--body``, whose help lists the bodies registered when the help is shown."""

    def get_help_record(self, ctx: click.Context) -> tuple[str, str] | None:
        from cogarch.plugins import registry

        names = ", ".join(registry().names("body")) or "none registered"
        self.help = f"Body to use: {names} (default: the agent file's)."
        return super().get_help_record(ctx)


body_option = click.option("--body", cls=_BodyOption, default=None, metavar="NAME")


@cli.command()
@config_argument
@body_option
@set_option
@click.option("--iterations", type=int, default=None, help="Iterations to run (explore + retreat).")
@click.option("--seed", type=int, default=None, help="Seed of the run's random generator.")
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
    """
    import contextlib

    from cogarch.session import run_session
    from cogarch.stopping import StopSignals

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
            out=out, overwrite=overwrite, outputs=outputs, progress=not quiet,
            observers=watchers, checkpoint_every=checkpoint_every or 0, named=named, stop=stop,
        )
        click.echo(summary.text())
        if view and keep_open and summary.signal is None:
            stop.wait(f"viewer still open at {viewer.url} (Ctrl-C to stop)")
        if summary.exit_status:
            ctx.exit(summary.exit_status)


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
    from cogarch.stopping import StopSignals
    from cogarch.viz.replay import serve_replay

    with StopSignals(early="stopped") as stop, serve_replay(folder, port) as (url, _):
        stop.wait(f"replay: {url} (Ctrl-C to stop)")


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


@cli.group(cls=_PluginGroup)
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


_TABLES = {
    "specialisation": '[levels.motor.specialisation] with rule = "{id}"',
    "generalisation": '[levels.motor.generalisation] with rule = "{id}"',
    "body": '[body] kind = "{id}", parameters in [body.{id}]',
    "world": '[world] kind = "{id}"',
}


@cli.command("plugins")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON list, one object a component.")
@click.option("--kind", default=None, help="Only components of this kind (e.g. specialisation).")
def plugins(as_json: bool, kind: str | None) -> None:
    """List every component by kind, with its distribution and version; broken ones marked.

    Each component is imported to check it (map rules are also built with their
    default parameters); one that fails is listed as BROKEN with the cause. Each
    usable one but commands shows the cogarch run arguments that select it on the
    default agent (select, a list of strings in --json).

    \b
    Examples:
      cogarch plugins
      cogarch plugins --kind specialisation
      cogarch plugins --json
    """
    from cogarch.plugins import KINDS, registry

    if kind is not None and kind not in KINDS:
        registry().spec(kind, "")  # raises with the closest kind
    specs = registry().validate(kind)
    if as_json:
        click.echo(json.dumps([s.to_dict() for s in specs], indent=2))
        return
    kinds = [kind] if kind else sorted({*KINDS, *(s.kind for s in specs)}, key=_kind_order)
    for k in kinds:
        click.echo(f"{k}:" if k in KINDS else f"{k}: (unknown kind)")
        rows = [s for s in specs if s.kind == k]
        if not rows:
            click.echo("  (none)")
        for s in rows:
            mark = {"ok": "", "broken": "BROKEN ", "shadowed": "shadowed "}[s.status]
            click.echo(f"  {s.id:<14} {s.distribution} {s.version}  {s.entry_point}")
            text = f"{mark}{s.error}" if s.error else s.doc
            if text:
                click.echo(f"  {'':<14} {text}")
            if s.select:
                click.echo(f"  {'':<14} select: {_select_line(s.select)}")


def _select_line(select: tuple[str, ...]) -> str:
    """The command line that selects a component, quoted for a POSIX shell."""
    import shlex

    return shlex.join(["cogarch", "run", *select])


def _kind_order(kind: str) -> int:
    from cogarch.plugins import KINDS

    return list(KINDS).index(kind) if kind in KINDS else len(KINDS)


@cli.command("describe")
@click.argument("ident", metavar="[ID]", required=False)
@click.option("--agent", "agent", type=click.Path(dir_okay=False, path_type=Path),
              help="Print this agent file's whole resolved stack instead (its extends "
              "followed, every parameter given), as TOML; 'default' for the embedded default.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def describe(ident: str | None, agent: Path | None, as_json: bool) -> None:
    """Print a component's doc and parameters (type, default, bounds, doc), or with
    --agent the whole resolved agent file.

    ID is kind:name, or a bare name that only one kind uses.

    \b
    Examples:
      cogarch describe kinematic
      cogarch describe specialisation:thesis
      cogarch describe gwr --json
      cogarch describe --agent my-agent.toml
    """
    from cogarch.plugins import describe_component, registry

    if (ident is None) == (agent is None):
        raise click.UsageError("give either ID or --agent FILE")
    if agent is not None:
        from cogarch.resolved import resolved_text

        click.echo(resolved_text(None if str(agent) == "default" else agent, as_json), nl=False)
        return
    assert ident is not None

    reg = registry()
    spec = reg.find(ident)
    obj = reg.load(spec.kind, spec.id)
    spec = reg.spec(spec.kind, spec.id)
    rows = describe_component(spec.params)
    doc = (getattr(obj, "help", None) if spec.kind == "command" else None) or obj.__doc__ or ""
    if as_json:
        click.echo(json.dumps({**spec.to_dict(), "doc": _dedent(doc), "parameters": rows},
                              indent=2, default=str))
        return
    click.echo(f"{spec.qualified}  from {spec.origin}")
    click.echo(_dedent(doc) or "(no documentation)")
    if spec.kind in _TABLES:
        click.echo(f"\nIn an agent file: {_TABLES[spec.kind].format(id=spec.id)}")
    if spec.select:
        gap = "" if spec.kind in _TABLES else "\n"
        click.echo(f"{gap}Select it on the default agent: {_select_line(spec.select)}")
    click.echo("\nParameters:" if rows else "\nParameters: none")
    for r in rows:
        click.echo(f"  {r['name']} ({r['type']}, default {r['default']!r}{_bounds(r)})")
        if r["doc"]:
            click.echo(f"      {r['doc']}")


def _dedent(text: str) -> str:
    import inspect

    return inspect.cleandoc(text)


def _bounds(row: dict[str, Any]) -> str:
    """``, >= 0, <= 1`` or ``, one of a|b`` for a parameter row."""
    parts = []
    if row["lo"] is not None:
        parts.append(f"{'>' if row.get('lo_open') else '>='} {row['lo']}")
    if row["hi"] is not None:
        parts.append(f"<= {row['hi']}")
    if row["choices"]:
        parts.append("one of " + "|".join(map(str, row["choices"])))
    return "".join(f", {p}" for p in parts)


def main() -> None:
    """Console-script entry point."""
    cli(prog_name="cogarch")
