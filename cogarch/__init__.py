"""cogarch: cognitive architectures that learn prototype maps from a stream of experience.

Importing cogarch loads neither plugins nor dartpy nor meshcat.
"""

from cogarch.errors import CogarchError, NonFiniteError, ValidationError
from cogarch.maps import EdgeParams, PrototypeMap

__all__ = ["CogarchError", "EdgeParams", "NonFiniteError", "PrototypeMap", "ValidationError"]
__version__ = "0.1.0"
