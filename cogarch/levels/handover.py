"""Handover credit by mean progress, shared by the sensor levels (docs/model.md, "Credit beyond
the thesis"): what a motor map earns when another sensor prototype takes over."""

from __future__ import annotations

from collections.abc import MutableMapping
from typing import Any, Protocol

__all__ = ["Means", "NodeMeans", "progress_handover"]


class Means(Protocol):
    """Each sensor prototype's mean progress: read with a default, and set."""

    def get(self, node: int, default: float, /) -> float: ...

    def __setitem__(self, node: int, value: float, /) -> None: ...


class NodeMeans:
    """Mean progress kept as the ``progress`` attribute of a map's nodes."""

    def __init__(self, nodes: MutableMapping[int, dict[str, Any]]) -> None:
        self.nodes = nodes

    def get(self, node: int, default: float, /) -> float:
        return float(self.nodes[node].get("progress", default))

    def __setitem__(self, node: int, value: float, /) -> None:
        self.nodes[node]["progress"] = value


def progress_handover(means: Means, before: int, now: int, delta: float, *, horizon: float,
                      rate: float) -> float | None:
    """Fold ``delta`` into ``before``'s mean; when ``now`` took over from it, return the credit.

    The credit is ``horizon`` times the new prototype's mean progress less the old one's,
    both as they stood before this cycle; none when nothing changed hands or the
    evaluation did not move.
    """
    old = means.get(before, 0.0)
    credit = None
    if now != before and delta != 0.0:
        credit = horizon * (means.get(now, 0.0) - old)
    means[before] = old + rate * (delta - old)
    return credit
