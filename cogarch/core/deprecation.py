"""Warnings for old forms that still work: each names the new form to write instead."""

from __future__ import annotations

import warnings

__all__ = ["CogarchDeprecationWarning", "deprecated"]


class CogarchDeprecationWarning(FutureWarning):
    """An old agent-file key or plugin interface was used; the message says what to change.

    A FutureWarning, so that it is shown to users by default (the CLI prints it as
    one ``warning:`` line).
    """


def deprecated(message: str) -> None:
    """Warn once per message that an old form was read; ``message`` names the new form."""
    warnings.warn(message, CogarchDeprecationWarning, stacklevel=3)
