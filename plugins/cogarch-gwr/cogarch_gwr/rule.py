"""Grow When Required (Marsland, Shapiro and Nehmzow 2002) as a cogarch specialisation rule.

The thesis rule grows a node on *ambiguity*: when the best match for the probe is
the active node itself. This rule grows one where the map is *both* poorly matched
and well trained, as GWR does: every node carries a habituation in (0, 1] that
falls each time evaluation declines while it is active (its accumulated error); a
node is inserted only when the best other node matches the probe with an activity
``exp(-distance)`` below ``activity`` and the active node's habituation is below
``habituation``. Otherwise the best other node fires and its origin moves towards
the current activation by ``adapt`` times its habituation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.maps import PrototypeMap
from cogarch.params import Params, param

__all__ = ["GWRParams", "GWRSpecialisation"]


@dataclass(frozen=True)
class GWRParams(Params):
    """Thresholds and rates of Grow When Required."""

    prefix = "gwr"

    query: str = param(
        "origin",
        choices=("origin", "activation"),
        doc="match the probe against the nodes' origin vectors (as the thesis) or their vectors",
    )
    activity: float = param(
        0.8, lo=0.0, hi=1.0, doc="insert only if the best match's exp(-distance) is below this"
    )
    habituation: float = param(
        0.3, lo=0.0, hi=1.0, doc="... and the active node's habituation is below this"
    )
    rate: float = param(
        0.35, lo=0.0, hi=1.0, lo_open=True,
        doc="fraction of habituation the active node loses at each decline",
    )
    winner_rate: float = param(
        0.1, lo=0.0, hi=1.0, doc="fraction of habituation a chosen existing node loses"
    )
    adapt: float = param(
        1.0, lo=0.0, hi=1.0,
        doc="a chosen node's origin moves this far (times its habituation) to the activation",
    )
    blend: float = param(
        0.0, lo=0.0, hi=1.0,
        doc="a new node's origin: 0 at the current activation, 0.5 midway to the best match",
    )
    init: str = param(
        "zero", choices=("zero", "best"),
        doc="a new node's vector: zero (as the thesis) or a copy of the best match's",
    )


class GWRSpecialisation:
    """Grow a node where the map is poorly matched and well trained; else fire the best match.

    State (each node's ``habituation``) lives on the map's nodes, so one rule object
    can serve any number of maps of any dimension.
    """

    Params = GWRParams

    def __init__(self, params: GWRParams | None = None) -> None:
        self.params = params or GWRParams()

    def successor(
        self, pmap: PrototypeMap, active: int, probe: Sequence[float]
    ) -> tuple[int, bool]:
        """Return ``(node, created)`` for the active node ``active`` leaving on a decline."""
        p = self.params
        nodes = pmap.graph.nodes
        h_active = nodes[active].get("habituation", 1.0) * (1.0 - p.rate)
        nodes[active]["habituation"] = h_active
        current = pmap.vector(active)
        ids, keys = pmap.origins() if p.query == "origin" else pmap.vectors()
        diff = keys - np.asarray(probe, dtype=float)
        dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        dist[ids.index(active)] = math.inf
        row = int(np.argmin(dist))
        if not math.isfinite(dist[row]):  # the active node is alone: nothing else can fire
            return self._insert(pmap, active, current, None, current)
        best = ids[row]
        if math.exp(-dist[row]) < p.activity and h_active < p.habituation:
            return self._insert(pmap, active, current, best, keys[row])
        h_best = nodes[best].get("habituation", 1.0)
        if p.adapt:
            origin = pmap.origin(best)
            pmap.set_origin(best, origin + p.adapt * h_best * (current - origin))
        nodes[best]["habituation"] = h_best * (1.0 - p.winner_rate)
        return best, False

    def _insert(
        self,
        pmap: PrototypeMap,
        active: int,
        current: np.ndarray,
        best: int | None,
        best_key: np.ndarray,
    ) -> tuple[int, bool]:
        """Add a node reached from ``active``, its origin between the activation and the match."""
        p = self.params
        origin = current + p.blend * (best_key - current)
        vector = pmap.vector(best) if best is not None and p.init == "best" else [0.0] * pmap.dim
        new = pmap.add_node(vector, origin=origin, habituation=1.0)
        pmap.transition(active, new)
        return new, True
