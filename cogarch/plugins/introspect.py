"""A loaded component's parameters: its parameter class, how its factory takes it, its rows."""

from __future__ import annotations

import dataclasses
import functools
import inspect
import typing
from collections.abc import Mapping
from typing import Any

from cogarch.core.errors import CogarchError
from cogarch.core.params import Params, describe_params

__all__ = ["describe_component", "param_argument", "params_of"]


def params_of(obj: Any) -> type[Any] | None:
    """The parameter class of a loaded component: its ``Params`` attribute or annotated argument."""
    declared = getattr(obj, "Params", None)
    if isinstance(declared, type) and issubclass(declared, Params):
        return declared
    target = obj.__init__ if isinstance(obj, type) else obj  # type: ignore[misc]
    try:
        hints = typing.get_type_hints(target)
    except Exception:
        return None
    for arg, hint in hints.items():
        if arg == "return":
            continue
        for t in (hint, *typing.get_args(hint)):
            if isinstance(t, type) and issubclass(t, Params):
                return t
            if isinstance(t, type) and dataclasses.is_dataclass(t) and _parts(t):
                return t
    return None


@functools.cache  # read once per factory: a learned level builds a motor map per prototype
def param_argument(obj: Any, cls: type) -> str | None:
    """The argument annotated with ``cls``, when the factory does not take it first.

    A factory takes its parameter object first, or by the name annotated with its class
    (``ReplayRecorder(path=None, params: ReplayParams | None = None)``).
    """
    target = obj.__init__ if isinstance(obj, type) else obj  # type: ignore[misc]
    try:
        hints = typing.get_type_hints(target)
        names = list(inspect.signature(obj).parameters)
    except Exception:
        return None
    for arg in names:
        hint = hints.get(arg)
        if hint is cls or cls in typing.get_args(hint):
            return None if arg == names[0] else arg
    return None


def _parts(cls: type) -> dict[str, type[Params]]:
    """Fields of a settings dataclass that are parameter classes (a composite's parts)."""
    hints = typing.get_type_hints(cls)
    return {
        f.name: hints[f.name]
        for f in dataclasses.fields(cls)
        if isinstance(hints.get(f.name), type) and issubclass(hints[f.name], Params)
    }


def describe_component(cls: type | None) -> list[dict[str, Any]]:
    """Parameter rows of a component's parameter class, each named by its key in the
    component's table (what ``--set levels.<name>.KEY`` takes).

    A composite (a level's settings) reads some parts from sub-tables (``gradient.need``)
    and others from its own table (a level's ``readings``, the motor's own constants):
    which is which, and the defaults, come from the table its defaults write
    (``from_mapping({}).to_dict()``), the table it reads.
    """
    if cls is None:
        return []
    if issubclass(cls, Params):
        return describe_params(cls)
    table = _default_table(cls)
    rows = []
    for part, sub in _parts(cls).items():
        inline = table is not None and not isinstance(table.get(part), Mapping)
        values = table if inline else (table or {}).get(part)
        for row in describe_params(sub):
            name, default = row["name"], row["default"]
            if isinstance(values, Mapping):
                default = values.get(name, default)
            rows.append({**row, "name": name if inline else f"{part}.{name}",
                         "default": default})
    return rows


def _default_table(cls: type) -> Mapping[str, Any] | None:
    """The table of a composite's defaults (``from_mapping({}).to_dict()``); None when it
    has no such pair, or no defaults (a table it cannot read without a key)."""
    from_mapping = getattr(cls, "from_mapping", None)
    if not callable(from_mapping):
        return None
    try:
        defaults = from_mapping({})
    except CogarchError:
        return None
    to_dict = getattr(defaults, "to_dict", None)
    table = to_dict() if callable(to_dict) else None
    return table if isinstance(table, Mapping) else None
