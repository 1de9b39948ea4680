"""Observers chosen by name: an agent file's ``observers`` list and ``cogarch run --observer``.

Each entry is an observer's name (``"replay"``) or a table ``{kind = "replay", fps = 60}``
whose other keys are the observer's parameters. Names and parameters are checked when the
agent file is read; the observers are built afresh for each run (and for each resume,
from the checkpoint's agent file), so a resumed run has the observers of the first.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.core.errors import ConfigError, shown
from cogarch.core.params import Params
from cogarch.plugins import registry
from cogarch.run.observers import Observer, RunSetup

__all__ = [
    "ObserverChoice", "build_observers", "join_observers", "named_observers", "parse_observers",
]


@dataclass(frozen=True)
class ObserverChoice:
    """One observer chosen by name: its id, its validated parameters and the key that chose it."""

    kind: str
    params: Params
    where: str


def _choice(kind: Any, table: Mapping[str, Any], where: str, kind_key: str) -> ObserverChoice:
    if not isinstance(kind, str):
        raise ConfigError(f"{kind_key}: must be an observer's name (got {shown(kind)})")
    cls = registry().params_class("observer", kind, where=kind_key)
    return ObserverChoice(kind, cls.from_mapping(table, where), where)


def parse_observers(value: Any, path: str = "observers") -> tuple[ObserverChoice, ...]:
    """The entries of an agent file's ``observers`` list, each checked under its key."""
    if not isinstance(value, list):
        raise ConfigError(
            f"{path}: must be a list of observer names or tables (got {shown(value)})"
        )
    out = []
    for i, entry in enumerate(value):
        where = f"{path}[{i}]"
        if isinstance(entry, str):
            out.append(_choice(entry, {}, where, where))
        elif isinstance(entry, Mapping):
            table = dict(entry)
            if "kind" not in table:
                raise ConfigError(f"{where}.kind: missing (the observer's name, e.g. kind = "
                                  '"replay")')
            out.append(_choice(table.pop("kind"), table, where, f"{where}.kind"))
        else:
            raise ConfigError(
                f"{where}: must be an observer's name or a table with kind (got {shown(entry)})"
            )
    return tuple(out)


def named_observers(names: Iterable[str], option: str = "--observer") -> tuple[ObserverChoice, ...]:
    """Observers named on the command line, with their default parameters."""
    return tuple(_choice(name, {}, f"{option} {name}", option) for name in names)


def join_observers(
    listed: Sequence[ObserverChoice], names: Iterable[str], option: str = "--observer"
) -> tuple[ObserverChoice, ...]:
    """The observers ``names`` adds to those ``listed`` already: one instance of each.

    A name already listed with the same parameters (or named twice) adds nothing; one
    listed with other parameters is refused, as the two cannot both be meant.
    """
    added: list[ObserverChoice] = []
    for choice in named_observers(names, option):
        same = [c for c in (*listed, *added) if c.kind == choice.kind]
        if any(c.params == choice.params for c in same):
            continue
        if same:
            ours, theirs = choice.params.to_dict(), same[0].params.to_dict()
            differ = ", ".join(f"{k} = {shown(v)}" for k, v in theirs.items() if ours[k] != v)
            raise ConfigError(
                f"{option} {choice.kind}: {same[0].where} attaches it already, with other "
                f"parameters (got {differ}); give it in one place"
            )
        added.append(choice)
    return tuple(added)


def build_observers(
    choices: Sequence[ObserverChoice], run: RunSetup, stack: contextlib.ExitStack
) -> list[Observer]:
    """Build each chosen observer, tell it of the run, and enter those that are context managers.

    A context-manager observer (the live viewer, which serves a page) is entered into
    ``stack`` and so lasts as long as it; a ``setup`` refusal is named by the choosing key.
    """
    built = []
    for c in choices:
        observer = registry().build("observer", c.kind, c.params, where=c.where)
        setup = getattr(observer, "setup", None)
        if callable(setup):
            try:
                setup(run)
            except ConfigError as exc:
                raise ConfigError(f"{c.where}: {exc}") from None
        built.append(observer)
    return [
        stack.enter_context(o) if hasattr(o, "__enter__") and hasattr(o, "__exit__") else o
        for o in built
    ]
