"""The thesis's generalisation: drop edgeless nodes and detached fragments (3.3.1, line 31)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import networkx as nx

from cogarch.core.fields import Fields
from cogarch.core.params import CYCLE_LIMIT, Params, param
from cogarch.model.maps import PrototypeMap
from cogarch.rules.decisions import Remove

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
    """Remove orphan nodes, fragments cut off from the active node and, optionally, stale nodes.

    Its state is its own: when each node last fired, and the map's shape at the last
    prune that left nothing to remove. One object serves one map.
    """

    def __init__(self, params: GeneralisationParams | None = None) -> None:
        self.params = params or GeneralisationParams()
        self._fired: dict[int, int] = {}
        self._pruned_at: tuple[int, int, int] | None = None

    def touch(self, pmap: PrototypeMap, node: int, clock: int) -> None:
        self._fired[node] = clock

    def prune(self, pmap: PrototypeMap, active: int, clock: int) -> Remove:
        p = self.params
        graph: nx.DiGraph = pmap.graph
        stale: list[int] = []
        if p.prune_after:
            horizon, fired = clock - p.prune_after, self._fired
            stale = [n for n in graph if n != active and fired.get(n, clock) < horizon]
            if stale:  # what follows is decided on the map as it will be without them
                gone = set(stale)
                graph = graph.subgraph([n for n in graph if n not in gone])
        if not stale and self._pruned_at == _signature(pmap):
            return Remove()  # orphans and fragments only appear when an edge or node came or went
        doomed = set([n for n, degree in graph.degree() if degree == 0])
        if p.drop_fragments and len(pmap) - len(stale) > 1:
            parts = [set(c) for c in nx.weakly_connected_components(graph)]
            if len(parts) > 1:
                doomed.update(n for c in parts if active not in c for n in c)
        removed = stale + [n for n in doomed if n != active]
        # nothing is left to remove unless the active node was spared (it may not be next time)
        self._pruned_at = None if active in doomed else (
            pmap.cuts, pmap.added, len(pmap) - len(removed)
        )
        for node in removed:
            self._fired.pop(node, None)
        return Remove(removed)

    def state(self) -> dict[str, Any]:
        """When each node last fired, and the cached shape of the map (for a checkpoint)."""
        return {
            "fired_nodes": list(self._fired),
            "fired_clocks": list(self._fired.values()),
            "pruned_at": None if self._pruned_at is None else list(self._pruned_at),
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f``."""
        nodes = f.integers("fired_nodes", lo=0)
        clocks = f.integers("fired_clocks", length=len(nodes))
        self._fired = dict(zip(nodes, clocks, strict=True))
        pruned = f.integers("pruned_at", length=3, lo=0) if f.given("pruned_at") else None
        self._pruned_at = None if pruned is None else (pruned[0], pruned[1], pruned[2])


def _signature(pmap: PrototypeMap) -> tuple[int, int, int]:
    """Changes that can leave orphans or fragments: edges cut, nodes added, nodes removed."""
    return pmap.cuts, pmap.added, len(pmap)
