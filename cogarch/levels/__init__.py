"""Levels: a prototype map plus the rules that grow, shrink and fire it."""

from cogarch.levels.context import Context, ContextParams, HandMadeContexts
from cogarch.levels.motor import MotorLevel, MotorParams, MotorSettings

__all__ = [
    "Context",
    "ContextParams",
    "HandMadeContexts",
    "MotorLevel",
    "MotorParams",
    "MotorSettings",
]
