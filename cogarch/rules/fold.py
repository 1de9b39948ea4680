"""Folding a motor map into one prototype as it hands over (generalisation beyond the thesis).

A map grows successors while it runs (on DART mostly to leave commands the wheels' lag
spoiled); when another map takes over, the nodes it used are folded into one, so the
map keeps between its visits what it did, not every node it grew. See docs/model.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cogarch.core.fields import Fields
from cogarch.core.params import CYCLE_LIMIT, param
from cogarch.model.maps import PrototypeMap
from cogarch.rules.decisions import Merge, Remove
from cogarch.rules.generalisation import GeneralisationParams, ThesisGeneralisation

__all__ = ["FoldGeneralisation", "FoldParams"]


@dataclass(frozen=True)
class FoldParams(GeneralisationParams):
    """The thesis's pruning, and how a map folds when it hands over."""

    fold: str = param(
        "mean",
        choices=("mean", "most-used"),
        doc="fold into the most-used node, moved to the nodes' mean weighted by the cycles "
        "each fired since the last fold (mean), or kept where it is (most-used)",
    )
    fold_after: int = param(
        100, lo=0, hi=CYCLE_LIMIT,
        doc="fold only once the map has run this many cycles since it last folded (0: at "
        "every handover; sanity limit, as run.max_cycles)",
    )


class FoldGeneralisation(ThesisGeneralisation):
    """The thesis's rule, and ``release``: fold the map into one node as it hands over.

    Its state adds the cycles each node fired since the last fold.
    """

    Params = FoldParams

    def __init__(self, params: FoldParams | None = None) -> None:
        super().__init__(params or FoldParams())
        self.params: FoldParams
        self._used: dict[int, int] = {}  # cycles each node fired since the last fold
        self._since = 0  # cycles the map ran since the last fold

    def touch(self, pmap: PrototypeMap, node: int, clock: int) -> None:
        super().touch(pmap, node, clock)
        self._used[node] = self._used.get(node, 0) + 1
        self._since += 1

    def prune(self, pmap: PrototypeMap, active: int, clock: int) -> Remove:
        out = super().prune(pmap, active, clock)
        for node in out.nodes:
            self._used.pop(node, None)
        return out

    def release(self, pmap: PrototypeMap, active: int, clock: int) -> Merge | None:
        """``Merge`` every node into the most-used one, or None while too few cycles ran."""
        if len(pmap) > 1 and self._since < self.params.fold_after:
            return None
        used, ids = self._used, list(pmap)
        self._used, self._since = {}, 0
        total = sum(used.get(n, 0) for n in ids)
        if len(ids) <= 1 or not total:
            return None
        into = max(ids, key=lambda n: (used.get(n, 0), -n))  # the oldest of equals
        vector: Any = pmap.vector(into)
        if self.params.fold == "mean":
            vector = sum(used.get(n, 0) * pmap.vector(n) for n in ids) / total
        return Merge(into, vector, [n for n in ids if n != into])

    def state(self) -> dict[str, Any]:
        out = super().state()
        out["used_nodes"] = list(self._used)
        out["used_cycles"] = list(self._used.values())
        out["since_fold"] = self._since
        return out

    def restore(self, f: Fields) -> None:
        super().restore(f)
        nodes = f.integers("used_nodes", lo=0)
        cycles = f.integers("used_cycles", length=len(nodes), lo=0)
        self._used = dict(zip(nodes, cycles, strict=True))
        self._since = f.integer("since_fold", lo=0)
