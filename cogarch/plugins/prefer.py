"""Names claimed by two distributions: which claimant wins, and ``COGARCH_PREFER``."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping

from cogarch.core.errors import ConfigError
from cogarch.plugins.spec import ComponentSpec

__all__ = ["HOST", "PREFER_ENV", "normalised", "parse_prefer", "settle"]

HOST = "cogarch"
"""The distribution whose components keep a name that a plugin also claims."""

PREFER_ENV = "COGARCH_PREFER"
"""Environment variable choosing the winner of a duplicate name: ``kind:name=distribution``."""


def parse_prefer(text: str) -> dict[tuple[str, str], str]:
    """Read ``kind:name=dist,kind:name=dist`` into ``{(kind, name): dist}``."""
    out: dict[tuple[str, str], str] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        key, sep, dist = item.partition("=")
        kind, colon, name = key.strip().partition(":")
        if not sep or not colon or not kind or not name or not dist.strip():
            raise ConfigError(f"{PREFER_ENV}: {item!r} must look like kind:name=distribution")
        out[(kind, name.strip())] = dist.strip()
    return out


def normalised(dist: str) -> str:
    """A distribution name as packaging compares it (``My_Plugin`` is ``my-plugin``)."""
    return re.sub(r"[-_.]+", "-", dist).lower()


def settle(
    key: tuple[str, str], specs: list[ComponentSpec], prefer: Mapping[tuple[str, str], str]
) -> tuple[ComponentSpec | None, list[ComponentSpec]]:
    """Pick the spec that owns ``kind:name`` among its claimants; mark the others."""
    if len(specs) == 1:
        return specs[0], []
    kind, name = key
    how = f"set {PREFER_ENV}={kind}:{name}=<distribution> to choose"
    wanted = prefer.get(key)
    chosen = [s for s in specs if wanted and normalised(s.distribution) == normalised(wanted)]
    if len(chosen) == 1:
        winner = chosen[0]
        return winner, [
            dataclasses.replace(
                s, status="shadowed", error=f"{PREFER_ENV} prefers {winner.origin}"
            )
            for s in specs
            if s is not winner
        ]
    host = [s for s in specs if normalised(s.distribution) == HOST]
    if len(host) == 1:
        winner = host[0]
        return winner, [
            dataclasses.replace(
                s,
                status="broken",
                error=f"duplicate name: {HOST} already provides {kind} {name!r} "
                f"({winner.entry_point}); refused ({how})",
            )
            for s in specs
            if s is not winner
        ]
    broken = []
    for s in specs:
        others = ", ".join(o.origin for o in specs if o is not s)
        broken.append(
            dataclasses.replace(
                s,
                status="broken",
                error=f"duplicate name: {kind} {name!r} is also provided by {others}; "
                f"refused ({how})",
            )
        )
    return None, broken
