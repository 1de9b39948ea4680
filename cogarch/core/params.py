"""Validated, frozen parameter objects: every constant of the model lives in one.

A parameter class is a frozen dataclass deriving from :class:`Params` whose fields
are declared with :func:`param` (default, bounds, allowed choices, one-line doc), each a
``float``, ``int``, ``bool``, ``str`` or ``tuple[str, ...]`` (a list of strings).
Values are checked on creation, so an invalid value fails before the first cycle
with a message that names the parameter and the value. Every number has both
bounds: those its meaning implies, or sanity limits (said so in its doc) that keep
a run finite and its numbers within what a float simulation and the viewer handle.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import typing
from collections.abc import Mapping
from typing import Any, ClassVar, Self

from cogarch.core.errors import ConfigError, ValidationError, shown

__all__ = ["CYCLE_LIMIT", "LENGTH_LIMIT", "Params", "param", "describe_params"]

LENGTH_LIMIT = 1e6
"""Sanity limit of every length and |coordinate| in a world: at 1e6, steps of 0.1 keep ten
significant digits in float64, and the viewer's float32 vertices still resolve 0.06."""

CYCLE_LIMIT = 10**9
"""Sanity limit of every count of cycles: hours of the kinematic loop (about 50,000 cycles/s),
days of the DART one (about 7,000 cycles/s)."""


def param(
    default: Any,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    choices: tuple[str, ...] | None = None,
    doc: str = "",
) -> Any:
    """Declare a parameter field with its default, bounds (``lo``/``hi``), choices and doc."""
    meta = {"lo": lo, "hi": hi, "lo_open": lo_open, "choices": choices, "doc": doc}
    return dataclasses.field(default=default, metadata=meta)


def _type_name(kind: type) -> str:
    return {float: "a finite number", int: "an integer", bool: "true or false", str: "a string"}[
        kind
    ]


def _check(owner: str, name: str, kind: type, meta: Mapping[str, Any], value: Any) -> Any:
    """Return ``value`` converted to ``kind`` or raise a ValidationError naming ``owner.name``."""
    where = f"{owner}.{name}" if owner else name
    if kind == tuple[str, ...]:
        return _strings(where, meta, value)
    if kind is bool:
        if not isinstance(value, bool):
            raise ValidationError(f"{where}: must be {_type_name(bool)} (got {shown(value)})")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ValidationError(f"{where}: must be {_type_name(str)} (got {shown(value)})")
        choices = meta.get("choices")
        if choices and value not in choices:
            raise ValidationError(
                f"{where}: must be one of {', '.join(choices)} (got {shown(value)})"
            )
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValidationError(f"{where}: must be {_type_name(kind)} (got {shown(value)})")
    if kind is int:
        if isinstance(value, float) and not value.is_integer():
            raise ValidationError(f"{where}: must be an integer (got {shown(value)})")
        value = int(value)
    elif isinstance(value, int) and abs(value) > _FLOAT_MAX:  # float() would overflow
        raise ValidationError(f"{where}: must be a finite number (got {shown(value)})")
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ValidationError(f"{where}: must be a finite number (got {shown(value)})")
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is not None and (value < lo or (meta.get("lo_open") and value == lo)):
        bound = f"> {lo}" if meta.get("lo_open") else f">= {lo}"
        raise ValidationError(f"{where}: must be {bound} (got {shown(value)})")
    if hi is not None and value > hi:
        raise ValidationError(f"{where}: must be <= {hi} (got {shown(value)})")
    return value


_FLOAT_MAX = sys.float_info.max


def _strings(where: str, meta: Mapping[str, Any], value: Any) -> tuple[str, ...]:
    """``value`` (a list of strings, each among the choices if there are any) as a tuple."""
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise ValidationError(f"{where}: must be a list of strings (got {shown(value)})")
    choices = meta.get("choices")
    for i, v in enumerate(value):
        if choices and v not in choices:
            raise ValidationError(
                f"{where}[{i}]: must be one of {', '.join(choices)} (got {shown(v)})"
            )
    return tuple(value)


class _Conflict(ValidationError):
    """Fields that are valid alone contradict each other; ``key`` is the field blamed."""

    def __init__(self, owner: str, key: str, reason: str) -> None:
        super().__init__(f"{owner}.{key}: {reason}")
        self.key = key
        self.reason = reason


@dataclasses.dataclass(frozen=True)
class Params:
    """Base of all parameter objects: typed, bounded, immutable, built from mappings."""

    prefix: ClassVar[str] = ""

    def __post_init__(self) -> None:
        hints = _hints(type(self))
        owner = self.prefix or type(self).__name__
        for f in dataclasses.fields(self):
            value = _check(owner, f.name, hints[f.name], f.metadata, getattr(self, f.name))
            object.__setattr__(self, f.name, value)
        clash = self.conflict()
        if clash is not None:
            raise _Conflict(owner, *clash)

    def conflict(self) -> tuple[str, str] | None:
        """Cross-field check: ``(field, why)`` when valid fields contradict each other, else None.

        Subclasses override it; the field is named under the path the object was built from.
        """
        return None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "") -> Self:
        """Build from a mapping (a TOML table); unknown keys and bad values name their key path."""
        where = path or cls.prefix or cls.__name__
        if data is not None and not isinstance(data, Mapping):
            raise ConfigError(f"{where}: must be a table of parameters (got {shown(data)})")
        data = dict(data or {})
        names = {f.name for f in dataclasses.fields(cls)}
        for key in data:
            if key not in names:
                known = ", ".join(sorted(names)) or "none"
                raise ConfigError(f"{where}.{key}: unknown parameter (known: {known})")
        hints = _hints(cls)
        fields = {f.name: f for f in dataclasses.fields(cls)}
        values = {
            key: _check(where, key, hints[key], fields[key].metadata, value)
            for key, value in data.items()
        }
        try:
            return cls(**values)
        except _Conflict as exc:  # the fields contradict each other: name the one blamed
            raise ConfigError(f"{where}.{exc.key}: {exc.reason}") from None

    def replace(self, **changes: Any) -> Self:
        """Return a copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the field values (for summaries and saved configs)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


_HINTS: dict[type, dict[str, type]] = {}


def _hints(cls: type) -> dict[str, type]:
    if cls not in _HINTS:
        hints = typing.get_type_hints(cls)
        _HINTS[cls] = {f.name: hints[f.name] for f in dataclasses.fields(cls)}
    return _HINTS[cls]


def describe_params(cls: type[Params]) -> list[dict[str, Any]]:
    """One row per parameter: name, type, default, bounds, choices and doc."""
    hints = _hints(cls)
    rows = []
    for f in dataclasses.fields(cls):
        meta = f.metadata
        rows.append(
            {
                "name": f.name,
                "type": "list[str]" if hints[f.name] == tuple[str, ...] else hints[f.name].__name__,
                "default": f.default,
                "lo": meta.get("lo"),
                "lo_open": bool(meta.get("lo_open")),
                "hi": meta.get("hi"),
                "choices": list(meta["choices"]) if meta.get("choices") else None,
                "doc": meta.get("doc", ""),
            }
        )
    return rows
