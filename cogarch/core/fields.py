"""Checked reading of a state tree: every value a ``restore`` takes is typed and named.

A checkpoint may be damaged or hostile; each class's ``restore`` reads its state
through a :class:`Fields`, so a wrong type or shape is a one-line
:class:`~cogarch.core.errors.CheckpointError` naming the field, never a crash mid-run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np

from cogarch.core.errors import CheckpointError, shown

__all__ = ["Fields", "Stateful"]


@runtime_checkable
class Stateful(Protocol):
    """A part that carries state from one cycle to the next and saves it: ``state()`` as
    JSON-able data, ``restore(fields)`` to take it back on a fresh part."""

    def state(self) -> Any: ...

    def restore(self, f: Fields) -> None: ...


class Fields:
    """A mapping of a state tree at ``where`` (a dotted path used in error messages).

    ``Fields(data, where)`` refuses a ``data`` that is not a mapping; ``data`` stays
    readable as is. Each accessor takes a key, checks the value's type (and bounds,
    length or shape when asked) and returns it, or raises
    :class:`~cogarch.core.errors.CheckpointError` as ``checkpoint <where>.<key>: expected
    <what> (got <value>)``; a missing key is ``checkpoint <where>: missing '<key>'``.
    ``sub`` and ``tables`` descend, naming the path below (``where.key``,
    ``where.key[i]``). docs/plugins.md tabulates the accessors.
    """

    def __init__(self, data: Any, where: str) -> None:
        if not isinstance(data, Mapping):
            raise CheckpointError(f"checkpoint {where}: expected a table (got {shown(data)})")
        self.data = data
        self.where = where

    def _get(self, key: str) -> Any:
        if key not in self.data:
            raise CheckpointError(f"checkpoint {self.where}: missing {key!r}")
        return self.data[key]

    def _bad(self, key: str, what: str, value: Any) -> CheckpointError:
        return CheckpointError(
            f"checkpoint {self.where}.{key}: expected {what} (got {shown(value)})"
        )

    def sub(self, key: str) -> Fields:
        """The table under ``key``."""
        return Fields(self._get(key), f"{self.where}.{key}")

    def tables(self, key: str) -> list[Fields]:
        """The list of tables under ``key``, each named by its index."""
        value = self._get(key)
        if not isinstance(value, list):
            raise self._bad(key, "a list", value)
        return [Fields(v, f"{self.where}.{key}[{i}]") for i, v in enumerate(value)]

    def given(self, key: str) -> bool:
        """Whether ``key`` holds a value other than null (it must be present)."""
        return self._get(key) is not None

    def number(self, key: str) -> float:
        """A finite float (an int is accepted)."""
        value = self._get(key)
        if not _finite(value):
            raise self._bad(key, "a finite number", value)
        return float(value)

    def integer(self, key: str, lo: int | None = None) -> int:
        """An int, at least ``lo`` if given."""
        value = self._get(key)
        if isinstance(value, bool) or not isinstance(value, int) or (lo is not None and value < lo):
            raise self._bad(key, "an integer" + (f" >= {lo}" if lo is not None else ""), value)
        return value

    def optional_integer(self, key: str) -> int | None:
        """An int, or None."""
        return self.integer(key) if self.given(key) else None

    def flag(self, key: str) -> bool:
        """A bool."""
        value = self._get(key)
        if not isinstance(value, bool):
            raise self._bad(key, "true or false", value)
        return value

    def text(self, key: str) -> str:
        """A string."""
        value = self._get(key)
        if not isinstance(value, str):
            raise self._bad(key, "a string", value)
        return value

    def optional_text(self, key: str) -> str | None:
        """A string, or None."""
        return self.text(key) if self.given(key) else None

    def numbers(self, key: str, length: int | None = None) -> list[float]:
        """A list of finite floats, of ``length`` if given."""
        value = self._get(key)
        ok = isinstance(value, list) and (length is None or len(value) == length)
        if not ok or not all(map(_finite, value)):
            size = f"{length} " if length is not None else ""
            raise self._bad(key, f"a list of {size}finite numbers", value)
        return [float(v) for v in value]

    def integers(self, key: str, length: int | None = None, lo: int | None = None) -> list[int]:
        """A list of ints, of ``length`` if given, each at least ``lo`` if given."""
        value = self._get(key)
        ok = isinstance(value, list) and (length is None or len(value) == length)
        if not ok or not all(
            isinstance(v, int) and not isinstance(v, bool) and (lo is None or v >= lo)
            for v in value
        ):
            size = f"{length} " if length is not None else ""
            least = f" >= {lo}" if lo is not None else ""
            raise self._bad(key, f"a list of {size}integers{least}", value)
        return list(value)

    def array(self, key: str, shape: tuple[int, ...]) -> np.ndarray:
        """A float array of exactly ``shape`` (-1: any length on that axis)."""
        value = self._get(key)
        if not isinstance(value, np.ndarray) or value.ndim != len(shape) or any(
            want not in (-1, got) for want, got in zip(shape, value.shape, strict=True)
        ):
            got = value.shape if isinstance(value, np.ndarray) else shown(value)
            want = tuple("any" if n == -1 else n for n in shape)
            raise CheckpointError(
                f"checkpoint {self.where}.{key}: expected an array of shape {want} (got {got})"
            )
        return value.astype(float)


def _finite(value: Any) -> bool:
    """Whether ``value`` is a finite int or float (not a bool)."""
    return not isinstance(value, bool) and isinstance(value, int | float) and math.isfinite(value)
