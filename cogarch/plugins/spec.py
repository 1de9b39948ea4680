"""What the registry knows of one component: its ``ComponentSpec``, and ``NoParams``."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from cogarch.core.params import Params

__all__ = ["ComponentSpec", "NoParams"]


@dataclass(frozen=True)
class ComponentSpec:
    """One registered component; ``params``, ``doc``, ``select`` and ``loaded`` are filled on load.

    ``status`` is ``"ok"``, ``"broken"`` (``error`` says why) or ``"shadowed"``
    (another distribution's component of the same name was preferred). ``select``
    holds the ``cogarch run`` arguments that choose it on the default agent.
    """

    id: str
    kind: str
    entry_point: str
    distribution: str
    version: str
    params: type[Any] | None = None  # a Params class, or a dataclass of Params parts
    doc: str = ""
    status: str = "ok"
    error: str | None = None
    loaded: bool = False
    select: tuple[str, ...] | None = None

    @property
    def qualified(self) -> str:
        """``kind:id``, unique over all kinds."""
        return f"{self.kind}:{self.id}"

    @property
    def origin(self) -> str:
        """Where it comes from: distribution, version and entry point."""
        return f"{self.distribution} {self.version} ({self.entry_point})"

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready fields (``params`` as the class's dotted name; no ``select`` for
        a command, which is not selected: it is a subcommand)."""
        out = dataclasses.asdict(self)
        out["params"] = _qualname(self.params) if self.params else None
        if self.kind == "command":
            del out["select"]
        else:
            out["select"] = list(self.select) if self.select is not None else None
        return out


@dataclass(frozen=True)
class NoParams(Params):
    """The parameter object of a component that takes no parameters."""


def _qualname(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"
