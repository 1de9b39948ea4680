"""Replaceable rules that grow (specialisation), shrink (generalisation) and fire maps.

Rules decide (``Fire``, ``Grow``, ``Remove``); levels apply (``apply_successor``, ``apply_prune``).
"""

from cogarch.rules.activation import NearestActivation
from cogarch.rules.base import Activation, Generalisation, Specialisation
from cogarch.rules.decisions import Fire, Grow, Remove, apply_prune, apply_successor
from cogarch.rules.generalisation import ThesisGeneralisation
from cogarch.rules.specialisation import ThesisSpecialisation

__all__ = [
    "Activation",
    "Fire",
    "Generalisation",
    "Grow",
    "NearestActivation",
    "Remove",
    "Specialisation",
    "ThesisGeneralisation",
    "ThesisSpecialisation",
    "apply_prune",
    "apply_successor",
]
