"""One exception tree for cogarch; each class is also the matching builtin."""

import math
from typing import Any

__all__ = [
    "shown",
    "CogarchError",
    "ValidationError",
    "NonFiniteError",
    "ConfigError",
    "PluginError",
    "CheckpointError",
]


class CogarchError(Exception):
    """Base of every error cogarch raises on purpose."""


class ValidationError(CogarchError, ValueError):
    """A parameter or input value is invalid; the message names it and its value."""


class ConfigError(ValidationError):
    """A configuration file or override is invalid; the message gives the key path."""


class NonFiniteError(CogarchError, FloatingPointError):
    """A NaN or infinity appeared in a sensor value, a map vector or a body state."""


class PluginError(CogarchError, LookupError):
    """A component could not be found, loaded or built."""


class CheckpointError(CogarchError, ValueError):
    """A checkpoint is missing, damaged or does not fit the run; the message names the file."""


_SHOWN_CHARS = 80
"""Longest ``repr`` a message quotes: an error about a huge value stays one short line."""


def shown(value: Any) -> str:
    """``repr(value)`` cut to a line; a huge integer as its size (its repr may not even exist)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**20:
        digits = math.floor(abs(value).bit_length() * math.log10(2)) + 1
        return f"{'a negative' if value < 0 else 'an'} integer of about {digits} digits"
    text = repr(value)
    return text if len(text) <= _SHOWN_CHARS else text[: _SHOWN_CHARS - 3] + "..."
