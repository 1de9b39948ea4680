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
from typing import Any

import numpy as np

from cogarch.core.fields import Fields
from cogarch.core.params import Params, param
from cogarch.model.maps import PrototypeMap
from cogarch.rules.decisions import Fire, Grow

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

    Its state (each node's ``habituation``, 1 until it first declines or wins) is its
    own, so one rule object serves one map; the map is only read.
    """

    Params = GWRParams

    def __init__(self, params: GWRParams | None = None) -> None:
        self.params = params or GWRParams()
        self._habituation: dict[int, float] = {}

    def successor(self, pmap: PrototypeMap, active: int, probe: Sequence[float]) -> Fire | Grow:
        """What fires after ``active``, which is leaving on a decline of evaluation."""
        p = self.params
        habituation = self._habituation
        for node in [n for n in habituation if n not in pmap]:  # forget removed nodes
            del habituation[node]
        h_active = habituation.get(active, 1.0) * (1.0 - p.rate)
        habituation[active] = h_active
        current = pmap.vector(active)
        ids, keys = pmap.origins() if p.query == "origin" else pmap.vectors()
        diff = keys - np.asarray(probe, dtype=float)
        dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        dist[ids.index(active)] = math.inf
        row = int(np.argmin(dist))
        if not math.isfinite(dist[row]):  # the active node is alone: nothing else can fire
            return self._grow(pmap, current, None, current)
        best = ids[row]
        if math.exp(-dist[row]) < p.activity and h_active < p.habituation:
            return self._grow(pmap, current, best, keys[row])
        h_best = habituation.get(best, 1.0)
        habituation[best] = h_best * (1.0 - p.winner_rate)
        if not p.adapt:
            return Fire(best)
        origin = pmap.origin(best)
        return Fire(best, origin=origin + p.adapt * h_best * (current - origin))

    def _grow(
        self, pmap: PrototypeMap, current: np.ndarray, best: int | None, best_key: np.ndarray
    ) -> Grow:
        """A new node, its origin between the activation and the best match's key."""
        p = self.params
        origin = current + p.blend * (best_key - current)
        vector = pmap.vector(best) if best is not None and p.init == "best" else [0.0] * pmap.dim
        return Grow(vector, origin=origin)

    def state(self) -> dict[str, Any]:
        """Each node's habituation, for a checkpoint."""
        return {"nodes": list(self._habituation), "habituation": list(self._habituation.values())}

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f``."""
        nodes = f.integers("nodes", lo=0)
        values = f.numbers("habituation", len(nodes))
        self._habituation = dict(zip(nodes, values, strict=True))
