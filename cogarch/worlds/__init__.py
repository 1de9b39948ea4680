"""Worlds: arenas with evaluated points, and the tasks that alternate in them."""

from cogarch.worlds.arena import Arena, Target
from cogarch.worlds.tasks import ExploreRetreat, PhaseEnd

__all__ = ["Arena", "Target", "ExploreRetreat", "PhaseEnd"]
