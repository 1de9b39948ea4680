"""The thesis's generalisation: drop edgeless nodes and detached fragments (3.3.1, line 31)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from cogarch.maps import PrototypeMap
from cogarch.params import CYCLE_LIMIT, Params, param

__all__ = ["GeneralisationParams", "ThesisGeneralisation"]


@dataclass(frozen=True)
class GeneralisationParams(Params):
    """What a motor map forgets besides orphan nodes."""

    prefix = "generalisation"

    drop_fragments: bool = param(
        True, doc="drop parts of the map disconnected from the active node (motor maps)"
    )
    prune_after: int = param(
        0, lo=0, hi=CYCLE_LIMIT,
        doc="drop nodes not fired for this many cycles of their map (0: never; sanity limit, "
        "as run.max_cycles)",
    )


class ThesisGeneralisation:
    """Remove orphan nodes, fragments cut off from the active node and, optionally, stale nodes."""

    def __init__(self, params: GeneralisationParams | None = None) -> None:
        self.params = params or GeneralisationParams()

    def touch(self, pmap: PrototypeMap, node: int, clock: int) -> None:
        pmap.graph.nodes[node]["fired"] = clock

    def prune(self, pmap: PrototypeMap, active: int, clock: int) -> list[int]:
        p = self.params
        removed: list[int] = []
        if p.prune_after:
            horizon = clock - p.prune_after
            stale = [n for n, t in pmap.graph.nodes(data="fired", default=clock) if t < horizon]
            removed += self._remove(pmap, stale, active)
        if not removed and pmap.graph.graph.get("pruned_at") == _signature(pmap):
            return removed  # orphans and fragments only appear when an edge or node came or went
        doomed = set(pmap.orphans())
        if p.drop_fragments and len(pmap) > 1:
            parts = pmap.components()
            if len(parts) > 1:
                doomed.update(n for c in parts if active not in c for n in c)
        removed = sorted(removed + self._remove(pmap, doomed, active))
        # nothing is left to remove unless the active node was spared (it may not be next time)
        pmap.graph.graph["pruned_at"] = None if active in doomed else _signature(pmap)
        return removed

    @staticmethod
    def _remove(pmap: PrototypeMap, nodes: Iterable[int], active: int) -> list[int]:
        gone = [n for n in nodes if n != active]
        for node in gone:
            pmap.remove_node(node)
        return gone


def _signature(pmap: PrototypeMap) -> tuple[int, int, int]:
    """Changes that can leave orphans or fragments: edges cut, nodes added, nodes removed."""
    return pmap.cuts, pmap.added, len(pmap)
