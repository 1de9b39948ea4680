"""cogarch-gwr: a Grow-When-Required specialisation rule for cogarch prototype maps."""

from cogarch_gwr.rule import GWRParams, GWRSpecialisation

__all__ = ["GWRParams", "GWRSpecialisation"]
__version__ = "0.1.0"
