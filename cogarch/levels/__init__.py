"""Levels: the layers of the agent's stack, each owning prototype maps and their rules."""

from cogarch.levels.base import Level
from cogarch.levels.hand_made_contexts import HandMadeContexts
from cogarch.levels.hand_made_sensor import HandMadeSensor
from cogarch.levels.motor import MotorMap, MotorParams, MotorSettings
from cogarch.levels.motor_maps import MotorMaps
from cogarch.levels.signal import Feedback, Percept, Signal

__all__ = [
    "Feedback",
    "HandMadeContexts",
    "HandMadeSensor",
    "Level",
    "MotorMap",
    "MotorMaps",
    "MotorParams",
    "MotorSettings",
    "Percept",
    "Signal",
]


def __getattr__(name: str) -> object:
    """``MotorLevel``, the older name of :class:`MotorMap`, still loads (with a warning)."""
    if name == "MotorLevel":
        from cogarch.levels import motor

        return motor.MotorLevel
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
