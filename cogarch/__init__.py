"""cogarch: cognitive architectures that learn prototype maps from a stream of experience.

Importing cogarch loads neither plugins nor dartpy nor meshcat.
"""

from cogarch.core import moved
from cogarch.core.errors import CogarchError, NonFiniteError, ValidationError
from cogarch.model.maps import EdgeParams, PrototypeMap

moved.install()

__all__ = ["CogarchError", "EdgeParams", "NonFiniteError", "PrototypeMap", "ValidationError"]
__version__ = "0.1.0"
