"""Levels: the layers of the agent's stack, each owning prototype maps and their rules."""

from cogarch.levels.base import Level
from cogarch.levels.hand_made_contexts import HandMadeContexts
from cogarch.levels.hand_made_sensor import HandMadeSensor
from cogarch.levels.motor import MotorLevel, MotorParams, MotorSettings
from cogarch.levels.motor_maps import MotorMaps
from cogarch.levels.signal import Feedback, Percept, Signal

__all__ = [
    "Feedback",
    "HandMadeContexts",
    "HandMadeSensor",
    "Level",
    "MotorLevel",
    "MotorMaps",
    "MotorParams",
    "MotorSettings",
    "Percept",
    "Signal",
]
