"""Replaceable rules that grow (specialisation), shrink (generalisation) and fire maps."""

from cogarch.rules.activation import NearestActivation
from cogarch.rules.base import Activation, Generalisation, Specialisation
from cogarch.rules.generalisation import ThesisGeneralisation
from cogarch.rules.specialisation import ThesisSpecialisation

__all__ = [
    "Activation",
    "Generalisation",
    "NearestActivation",
    "Specialisation",
    "ThesisGeneralisation",
    "ThesisSpecialisation",
]
