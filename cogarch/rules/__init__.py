"""Replaceable rules that grow (specialisation), shrink (generalisation) and fire maps."""

from cogarch.rules.base import Generalisation, Specialisation
from cogarch.rules.generalisation import ThesisGeneralisation
from cogarch.rules.specialisation import ThesisSpecialisation

__all__ = ["Generalisation", "Specialisation", "ThesisGeneralisation", "ThesisSpecialisation"]
