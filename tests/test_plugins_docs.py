"""docs/plugins.md documents every component kind the registry knows."""

from __future__ import annotations

import re
from pathlib import Path

from cogarch.plugins import KINDS, Registry

DOC = Path(__file__).parents[1] / "docs" / "plugins.md"


def test_every_kind_has_a_section() -> None:
    sections = set(re.findall(r"^### `([a-z_]+)`$", DOC.read_text(encoding="utf-8"), re.M))
    kinds = set(KINDS) | {s.kind for s in Registry().specs() if s.kind in KINDS}
    missing = sorted(kinds - sections)
    assert not missing, f"docs/plugins.md has no '### `kind`' section for: {', '.join(missing)}"


def test_every_builtin_is_registered_by_entry_point() -> None:
    ours = {s.qualified for s in Registry().specs() if s.distribution == "cogarch"}
    assert {"body:kinematic", "body:dart", "world:arena", "specialisation:thesis",
            "generalisation:thesis", "command:plugins"} <= ours
