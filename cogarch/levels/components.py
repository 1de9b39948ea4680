"""Component sub-tables of a level's table: ``[levels.<name>.<kind>]`` with ``kind = "..."``.

A table names its component with ``kind`` beside that component's own parameters;
the older ``rule = "..."`` of rule tables is still read, with a warning.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from cogarch.core.deprecation import deprecated
from cogarch.core.errors import ConfigError, shown
from cogarch.core.params import Params
from cogarch.plugins import registry

__all__ = ["Choice", "choose"]


@dataclass(frozen=True)
class Choice:
    """A selected component: its kind (registry group), id, and validated parameters."""

    kind: str
    id: str
    params: Params
    where: str

    def build(self) -> Any:
        """The component: a rule object built with its parameters, or the function itself."""
        return registry().build(self.kind, self.id, self.params, where=self.where)

    def to_dict(self) -> dict[str, Any]:
        """The table this choice is read from."""
        return {"kind": self.id, **self.params.to_dict()}


def choose(kind: str, table: Any, where: str, default: str) -> Choice:
    """The component of ``kind`` that ``table`` (a sub-table, or None) selects."""
    if table is not None and not isinstance(table, Mapping):
        raise ConfigError(f"{where}: must be a table such as {{kind = {default!r}}} "
                          f"(got {shown(table)})")
    table = dict(table or {})
    key = "kind"
    if "rule" in table:  # the older key; it wins over a kind beside it (a --set of the old key)
        deprecated(f"{where}.rule is read as {where}.kind: write kind = {table['rule']!r}")
        table.pop("kind", None)
        table["kind"], key = table.pop("rule"), "rule"
    ident = table.pop("kind", default)
    if not isinstance(ident, str):
        raise ConfigError(f"{where}.{key}: must be a string (got {shown(ident)})")
    cls = registry().params_class(kind, ident, where=f"{where}.{key}")
    return Choice(kind, ident, cls.from_mapping(table, where), where)
