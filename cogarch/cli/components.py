"""``cogarch plugins`` and ``cogarch describe``: the installed components, and one of them."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from cogarch.cli.group import cli

__all__ = ["describe", "plugins"]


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
        from cogarch.compose.resolved import resolved_text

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
