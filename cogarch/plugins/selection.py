"""How the default agent takes a component: the ``cogarch run`` arguments that select it."""

from __future__ import annotations

import functools
import json
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from typing import Any

__all__ = ["default_agent", "select_args", "table_at"]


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
