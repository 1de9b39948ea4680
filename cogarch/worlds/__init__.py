"""Worlds: arenas with evaluated points, and the tasks that alternate in them."""

from cogarch.worlds.arena import Arena, Target
from cogarch.worlds.base import World
from cogarch.worlds.tasks import ExploreRetreat, PhaseEnd, Tasks, tasks_of

__all__ = ["Arena", "Target", "World", "ExploreRetreat", "PhaseEnd", "Tasks", "tasks_of"]
