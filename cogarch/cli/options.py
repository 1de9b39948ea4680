"""Arguments and options that several commands share: the agent file, ``--set``, ``--body``."""

from __future__ import annotations

from pathlib import Path

import click

__all__ = ["body_option", "config_argument", "set_option"]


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
