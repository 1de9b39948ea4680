"""``check_rule``: a map rule driven through its role's protocol, twice and handed over."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cogarch.checkpoint import files
from cogarch.core.fields import Fields
from cogarch.testing.common import fresh, name_of
from cogarch.testing.rule_drives import drive_activation, drive_generalisation, drive_specialisation

__all__ = ["check_rule"]


_ROLES = {
    "specialisation": ("successor",),
    "generalisation": ("prune", "touch"),
    "activation": ("fire",),
}


def _role(component: Any, kind: str | None) -> str:
    if kind is not None:
        assert kind in _ROLES, f"kind must be one of {', '.join(_ROLES)} (got {kind!r})"
        return kind
    probe = component() if isinstance(component, type) else component
    for role, members in _ROLES.items():
        if all(callable(getattr(probe, m, None)) for m in members):
            return role
    raise AssertionError(
        f"{name_of(component)}: implements none of the rule protocols "
        "(specialisation: successor; generalisation: prune and touch; activation: fire)"
    )


def check_rule(
    rule: Any, *, kind: str | None = None, dims: Sequence[int] = (2, 5), steps: int = 200,
    seed: int = 0,
) -> None:
    """Check a map rule (an instance, or a class / factory making one with no arguments).

    The role is taken from the methods it has unless ``kind`` names it. The rule is
    driven ``steps`` times on maps of each dimension in ``dims``, twice from fresh
    copies with the same seed; both runs must agree exactly. Its decisions are checked
    and applied as a level applies them, and it must leave the map unchanged. A rule
    with ``state()``/``restore()`` is driven a third time, handed over halfway to a
    fresh copy restored from its state as a checkpoint stores it; that run must agree too.
    An old-style rule (it changes the map itself) passes with a deprecation warning.
    """
    role = _role(rule, kind)
    make = fresh(rule, _ROLES[role])
    drive = {"specialisation": drive_specialisation, "generalisation": drive_generalisation,
             "activation": drive_activation}[role]
    name = name_of(rule)
    for dim in dims:
        runs = []
        stateful = all(callable(getattr(make(), m, None)) for m in ("state", "restore"))
        for resumed in (False, False, True)[: 3 if stateful else 2]:
            rules = _Handover(make, steps // 2 if resumed else None, name)
            try:
                runs.append(drive(rules, dim, steps, seed, name))
            except AssertionError:
                raise
            except Exception as exc:
                raise AssertionError(
                    f"{name} ({role}, dim {dim}): raised {type(exc).__name__}: {exc}"
                ) from exc
        assert runs[0] == runs[1], (
            f"{name} ({role}, dim {dim}): two runs with seed {seed} differ; "
            "draw randomness only from what the rule is given"
        )
        assert runs[0] == runs[-1], (
            f"{name} ({role}, dim {dim}): a run handed over halfway to a copy restored from "
            "state() differs from a straight run; state() must hold everything the rule keeps"
        )


class _Handover:
    """The rule of a check's run: one from ``make``, replaced at call ``at`` by a restored copy."""

    def __init__(self, make: Callable[[], Any], at: int | None, name: str) -> None:
        self.rule, self._make, self._at, self._name, self._calls = make(), make, at, name, 0

    def __call__(self) -> Any:
        """The rule for the next call."""
        if self._calls == self._at:
            arrays: dict[str, np.ndarray] = {}
            try:
                text = json.dumps(files.encode(self.rule.state(), "rule", {}, arrays),
                                  allow_nan=False)
            except (TypeError, ValueError) as exc:
                raise AssertionError(
                    f"{self._name}: state() must give JSON data, numbers finite, arrays allowed "
                    f"({exc})"
                ) from exc
            fresh = self._make()
            fresh.restore(Fields(files.resolve(json.loads(text), "rule", {}, arrays), "rule"))
            self.rule = fresh
        self._calls += 1
        return self.rule
