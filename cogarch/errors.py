"""One exception tree for cogarch; each class is also the matching builtin."""

__all__ = [
    "CogarchError",
    "ValidationError",
    "NonFiniteError",
    "ConfigError",
    "PluginError",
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
