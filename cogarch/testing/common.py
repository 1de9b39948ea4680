"""What every conformance check needs: fresh copies of a component, its name, finite values."""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["finite", "fresh", "name_of"]


def fresh(component: Any, members: Sequence[str]) -> Callable[[], Any]:
    """A maker of fresh copies: the factory itself, or deep copies of an instance."""
    if isinstance(component, type) or not all(hasattr(component, m) for m in members):
        if not callable(component):
            raise AssertionError(f"{component!r}: neither a component nor a factory of one")
        return component
    return lambda: copy.deepcopy(component)


def name_of(component: Any) -> str:
    """The name a check's messages give ``component``: its own, or its class's."""
    return getattr(component, "__name__", None) or type(component).__name__


def finite(values: Any, what: str) -> None:
    """Fail naming ``what`` unless every one of ``values`` is a finite number."""
    arr = np.asarray(values, dtype=float)
    assert np.isfinite(arr).all(), f"{what} must be finite (got {arr.tolist()})"
