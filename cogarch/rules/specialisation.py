"""The thesis's specialisation: successor search on ``origin`` vectors (3.3.2, pseudocode 6-10)."""

from __future__ import annotations

from dataclasses import dataclass

from cogarch.core.params import Params, param
from cogarch.model.maps import PrototypeMap, Vector
from cogarch.rules.decisions import Fire, Grow, Successor

__all__ = ["SpecialisationParams", "ThesisSpecialisation"]


@dataclass(frozen=True)
class SpecialisationParams(Params):
    """Readings of the successor search; see docs/model.md."""

    prefix = "specialisation"

    query: str = param(
        "origin",
        choices=("origin", "activation"),
        doc="nearest-neighbour query on the nodes' origin vectors (Table 2) or their activations",
    )
    origin_update: bool = param(
        True, doc="on a transition a -> b set b's origin to a's activation (thesis 5.2)"
    )


class ThesisSpecialisation:
    """Fire the node whose ``origin`` is nearest the probe; if that is the active node, grow one.

    The new node starts with activation zero and ``origin`` equal to the active
    node's current activation; the level connects it from the active node (state ``s0``).
    """

    def __init__(self, params: SpecialisationParams | None = None) -> None:
        self.params = params or SpecialisationParams()

    def successor(self, pmap: PrototypeMap, active: int, probe: Vector) -> Successor:
        p = self.params
        found = pmap.nearest(probe, key="origin" if p.query == "origin" else "vector")
        current = pmap.vector(active)
        if found == active:
            return Grow([0.0] * pmap.dim, origin=current)
        return Fire(found, origin=current if p.origin_update else None)
