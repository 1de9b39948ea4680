"""The agent's stack as an agent file declares it: ``[levels.<name>]`` tables, top first.

Each table names its level's ``kind`` (a ``cogarch.level`` component) beside that
kind's parameters; the tables' order in the file is the stack's order. A file whose
level tables name no kind (the older form) is read as the thesis stack, with a warning.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.core.deprecation import deprecated
from cogarch.core.errors import ConfigError, shown
from cogarch.levels.base import Wiring, wiring_of
from cogarch.plugins import registry

__all__ = ["THESIS_STACK", "LevelSpec", "check_stack", "read_stack"]

THESIS_STACK = (
    ("context", "hand-made-contexts"),
    ("sensor", "hand-made-sensor"),
    ("motor", "motor"),
)
"""The thesis's stack: the level names and kinds of an agent file without kinds."""

_MOVED = {"evaluation": "points", "learn_tolerance": "learn_tolerance"}
"""Keys of the older ``[levels.sensor]`` that belong to the context level now."""


@dataclass(frozen=True)
class LevelSpec:
    """One level of the stack: its name, kind and validated parameters."""

    name: str
    kind: str
    params: Any

    @property
    def where(self) -> str:
        """The key path of its table."""
        return f"levels.{self.name}"

    def to_dict(self) -> dict[str, Any]:
        """The table this level is read from."""
        to_dict = getattr(self.params, "to_dict", None)
        return {"kind": self.kind, **(to_dict() if callable(to_dict) else {})}

    def frozen(self) -> LevelSpec:
        """The same level with optimisation off, for a level whose parameters offer it."""
        frozen = getattr(self.params, "frozen", None)
        return dataclasses.replace(self, params=frozen()) if callable(frozen) else self


def read_stack(levels: Mapping[str, Any]) -> tuple[LevelSpec, ...]:
    """The validated stack of a ``[levels]`` table."""
    tables: dict[str, dict[str, Any]] = {}
    for name, table in levels.items():
        if not isinstance(table, Mapping):
            raise ConfigError(
                f"levels.{name}: must be a table with the level's kind (got {shown(table)})"
            )
        tables[name] = dict(table)
    if not any("kind" in t for t in tables.values()):
        tables = _thesis_stack(tables)
    for name, table in tables.items():
        if "kind" not in table:
            known = ", ".join(registry().names("level"))
            raise ConfigError(f"levels.{name}.kind: missing; every level names its kind "
                              f"(known: {known})")
    _move_sensor_keys(tables)
    specs = []
    for name, table in tables.items():
        kind = table.pop("kind")
        where = f"levels.{name}"
        if not isinstance(kind, str):
            raise ConfigError(f"{where}.kind: must be a string (got {shown(kind)})")
        cls = registry().params_class("level", kind, where=f"{where}.kind")
        specs.append(LevelSpec(name, kind, cls.from_mapping(table, where)))
    check_stack(specs)
    return tuple(specs)


def _thesis_stack(tables: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Read level tables without kinds (the older form) as the thesis stack."""
    names = dict(THESIS_STACK)
    unknown = [name for name in tables if name not in ("sensor", "motor")]
    if unknown:
        raise ConfigError(f"levels.{unknown[0]}.kind: missing; every level names its kind")
    if tables:
        new = ", ".join(f'[levels.{n}] kind = "{k}"' for n, k in THESIS_STACK)
        deprecated(f"levels: tables without kind are read as the thesis stack; write {new}")
    return {name: {"kind": names[name], **tables.get(name, {})} for name, _ in THESIS_STACK}


def _move_sensor_keys(tables: dict[str, dict[str, Any]]) -> None:
    """Move the older ``[levels.sensor]`` keys of the context level to the context level."""
    contexts = [n for n, t in tables.items() if t.get("kind") == "hand-made-contexts"]
    for name, table in tables.items():
        if table.get("kind") != "hand-made-sensor":
            continue
        for old, new in _MOVED.items():
            if old not in table or isinstance(table[old], Mapping):
                continue
            if not contexts:
                raise ConfigError(f"levels.{name}.{old}: belongs to a hand-made-contexts level, "
                                  "and this stack has none")
            deprecated(f"levels.{name}.{old} is read as levels.{contexts[0]}.{new}: write that")
            tables[contexts[0]][new] = table.pop(old)


def check_stack(specs: Sequence[LevelSpec]) -> None:
    """Refuse a stack where a level needs a signal field no level above gives, hears on the
    way up a field no level below reports, where the bottom level gives no motor command,
    or where a level's work is lost.

    What each level reads and writes comes from its kind's declared wiring for its
    parameters (:func:`~cogarch.levels.base.wiring_of`), before the first cycle.
    """
    if not specs:
        raise ConfigError("levels: the stack is empty; the bottom level must give the motor "
                          "command")
    wirings = [
        wiring_of(registry().load("level", spec.kind, where=f"{spec.where}.kind"), spec.params)
        for spec in specs
    ]
    given: set[str] = set()
    for i, (spec, wiring) in enumerate(zip(specs, wirings, strict=True)):
        for need in wiring.needs:
            if need not in given:
                above = ", ".join(s.name for s in specs[:i]) or "none"
                raise ConfigError(
                    f"{spec.where}: kind {spec.kind!r} needs {need!r} from a level above, and "
                    f"none gives it (levels above: {above})"
                )
        given.update(wiring.gives)
        reported = {field for w in wirings[i + 1:] for field in w.reports}
        for heard in wiring.hears:
            if heard not in reported:
                below = ", ".join(s.name for s in specs[i + 1:]) or "none"
                raise ConfigError(
                    f"{spec.where}: kind {spec.kind!r} hears {heard!r} from a level below, and "
                    f"none reports it (levels below: {below})"
                )
    bottom = specs[-1]
    if "motor" not in wirings[-1].gives:
        raise ConfigError(
            f"{bottom.where}: no level gives the motor command (the bottom level, kind "
            f"{bottom.kind!r}, must)"
        )
    _refuse_lost_work(specs, wirings)


def _refuse_lost_work(specs: Sequence[LevelSpec], wirings: Sequence[Wiring]) -> None:
    """Refuse a level every field of whose ``gives`` a level below sets again before any
    level reads it (``needs``): its work would be overwritten, unread, every cycle.

    A field read on the way down, or left to the end of the descent (the final signal
    that the body and ``ascend`` hear), is not lost; a level that gives nothing is left be.
    """
    for i, (spec, wiring) in enumerate(zip(specs, wirings, strict=True)):
        gives = tuple(dict.fromkeys(wiring.gives))
        lost: dict[str, str] = {}  # field: the level below that sets it again unread
        for name in gives:
            for below, low in zip(specs[i + 1:], wirings[i + 1:], strict=True):
                if name in low.needs:
                    break
                if name in low.gives:
                    lost[name] = below.where
                    break
        if gives and len(lost) == len(gives):
            by: dict[str, list[str]] = {}
            for name, where in lost.items():
                by.setdefault(where, []).append(repr(name))
            sets = "; ".join(f"{', '.join(names)} by {where}" for where, names in by.items())
            raise ConfigError(
                f"{spec.where}: every field it gives is set again below before any level reads "
                f"it ({sets}): the work of kind {spec.kind!r} would be lost every cycle"
            )
