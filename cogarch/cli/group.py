"""The top ``cogarch`` group: cogarch errors as one line, and commands that plugins register."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import click

from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.core.errors import CogarchError, PluginError

__all__ = ["PluginGroup", "cli"]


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


class PluginGroup(_Group):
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
        return sorted(n for n, c in self.commands.items() if isinstance(c, PluginGroup))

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


@click.group(cls=PluginGroup)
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
