"""How the default agent takes a component: the ``cogarch run`` arguments that select it."""

from __future__ import annotations

import functools
import json
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from typing import Any

__all__ = ["ANY_LEVEL", "default_agent", "placed", "select_args", "table_at"]

ANY_LEVEL = "levels.*."
"""The start of a ``select`` that the agent's levels place: ``levels.*.<kind>`` is the
kind's table in the first level (in stack order) whose table holds one."""


@functools.cache
def default_agent() -> dict[str, Any]:
    """The embedded default agent file (``cogarch/data/thesis.toml``) as a TOML document."""
    text = resources.files("cogarch").joinpath("data/thesis.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def table_at(doc: Mapping[str, Any], path: str) -> Any:
    """The value at the dotted key ``path`` of ``doc`` (None where it is missing)."""
    node: Any = doc
    for part in path.split("."):
        node = node.get(part) if isinstance(node, Mapping) else None
    return node


def placed(template: str, agent: Mapping[str, Any]) -> str | None:
    """``template`` with a ``levels.*.<kind>`` resolved where ``agent`` holds that kind:
    the first level table (top first) with a ``<kind>`` table; None when none has one."""
    if not template.startswith(ANY_LEVEL):
        return template
    key = template[len(ANY_LEVEL):]
    levels = table_at(agent, "levels")
    for name, table in (levels.items() if isinstance(levels, Mapping) else ()):
        if isinstance(table, Mapping) and isinstance(table.get(key), Mapping):
            return f"levels.{name}.{key}"
    return None


def _toml_word(ident: str) -> str:
    """``ident`` as a ``--set`` value: bare when TOML would not read it as something else."""
    try:
        tomllib.loads(f"v = {ident}")
    except tomllib.TOMLDecodeError:
        if re.fullmatch(r"[A-Za-z0-9_-]+", ident):
            return ident
    return json.dumps(ident)


def select_args(
    template: str, ident: str, agent: Mapping[str, Any], default: str = ""
) -> tuple[str, ...]:
    """The ``cogarch run`` arguments that select ``ident`` the way ``template`` says.

    An option template (``--body``) takes the id. A key path ending in ``[]`` names a list
    of tables: the component joins the kinds the agent's list holds (a missing list holds the
    ``default``): ``--set 'body.sensors=[{kind = "position"}, {kind = "range"}]'``.
    Another key path names the table to choose in:
    the component ``agent`` already uses there (its ``kind``, else ``default``) is named
    by its ``kind`` alone, keeping the table's parameters (``--set world.kind=arena``);
    any other replaces the whole table, so it starts from its own defaults
    (``--set 'world={kind = "other"}'``).
    """
    if template.startswith("--"):
        return (template, ident)
    if template.endswith("[]"):
        return ("--set", _joined(template[:-2], ident, agent, default))
    table = table_at(agent, template)
    if isinstance(table, Mapping) and table.get("kind", default) == ident:
        return ("--set", f"{template}.kind={_toml_word(ident)}")
    return ("--set", f"{template}={{kind = {json.dumps(ident)}}}")


def _joined(path: str, ident: str, agent: Mapping[str, Any], default: str) -> str:
    """``path=[...]``: the kinds of the agent's list at ``path`` (a missing list holds the
    ``default`` alone), with ``ident`` after them unless it is among them already."""
    listed = table_at(agent, path)
    if isinstance(listed, list):
        kinds = [t.get("kind", default) for t in listed if isinstance(t, Mapping)]
    else:
        kinds = [default] if default else []
    if ident not in kinds:
        kinds.append(ident)
    return f"{path}=[{', '.join(f'{{kind = {json.dumps(k)}}}' for k in kinds)}]"
