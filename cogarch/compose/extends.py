"""Agent files that start from another: ``extends = "thesis"`` or a path, then only changes.

The base document (the embedded default for ``"thesis"``, else the file at the path,
relative to the extending file) is read first, then the file's own keys are laid over it:
tables merge key by key, any other value replaces the base's. A level table whose
``kind`` differs from the base level's replaces that level whole (another kind's
parameters do not apply); a level the base lacks goes just above the first base level
that the file lists after it, else at the bottom. The result is validated like any
whole file; ``cogarch describe --agent FILE`` prints it.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from cogarch.core.errors import ConfigError, shown

__all__ = ["DEFAULT_BASE", "MAX_DEPTH", "resolve_extends"]

DEFAULT_BASE = "thesis"
"""The name of the embedded default agent file as a base."""

MAX_DEPTH = 8
"""Most files in one chain of ``extends`` (a longer one is a mistake, not a design)."""

Reader = Callable[[str | Path | None], tuple[dict[str, Any], str]]
"""Reads an agent file (None: the embedded default) into its document and source name."""


def resolve_extends(raw: dict[str, Any], source: str, read: Reader) -> dict[str, Any]:
    """``raw`` with its chain of ``extends`` resolved (``raw`` itself when it has none)."""
    chain = [source]
    while "extends" in raw:
        base = raw.pop("extends")
        if not isinstance(base, str) or not base:
            raise ConfigError(f"{source}: extends: must be \"{DEFAULT_BASE}\" or the path of "
                              f"an agent file (got {shown(base)})")
        path: str | Path | None = None
        if base != DEFAULT_BASE:
            here = Path(source).parent if source and not source.startswith("<") else Path()
            path = here / base
        base_raw, base_source = read(path)
        if base_source in chain:
            raise ConfigError(f"{source}: extends: {base!r} leads back to {base_source} "
                              f"(chain: {' -> '.join(chain)})")
        chain.append(base_source)
        if len(chain) > MAX_DEPTH:
            raise ConfigError(f"{chain[0]}: extends: more than {MAX_DEPTH} files in one chain "
                              f"({' -> '.join(chain)})")
        raw = _lay_over(copy.deepcopy(base_raw), raw)
        source = base_source
    return raw


def _lay_over(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``top``'s keys laid over ``base``; the ``levels`` table by the rule of the module."""
    for key, value in top.items():
        if key == "levels" and isinstance(value, Mapping) and isinstance(base.get(key), Mapping):
            base[key] = _levels(dict(base[key]), value)
        else:
            base[key] = _merged(base.get(key), value)
    return base


def _merged(base: Any, top: Any) -> Any:
    """Tables merge key by key; any other value replaces the base's."""
    if isinstance(base, Mapping) and isinstance(top, Mapping):
        out = dict(base)
        for key, value in top.items():
            out[key] = _merged(out.get(key), value)
        return out
    return copy.deepcopy(top)


def _levels(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """The base stack with ``top``'s levels laid over it, in the base's order."""
    names = list(base)
    merged = dict(base)
    pending: list[str] = []  # new levels waiting for the next base level the file lists
    for name, table in top.items():
        old = merged.get(name)
        if name in base:
            same = (isinstance(old, Mapping) and isinstance(table, Mapping)
                    and table.get("kind", old.get("kind")) == old.get("kind"))
            merged[name] = _merged(old, table) if same else copy.deepcopy(table)
            at = names.index(name)
            names[at:at] = [n for n in pending if n not in names]
            pending = []
        else:
            merged[name] = copy.deepcopy(table)
            pending.append(name)
    names += [n for n in pending if n not in names]
    return {name: merged[name] for name in names}
