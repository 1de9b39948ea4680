"""The component registry: discover entry points, load them on demand, validate, build.

Every replaceable part of cogarch (bodies, worlds, map rules, levels, observers,
CLI commands, ...) is a *component* published under the entry-point group
``cogarch.<kind>``; cogarch's own components are registered through the same
groups in its ``pyproject.toml``. The three steps stay apart:

- discovery reads installed distributions' metadata and imports nothing;
- loading imports one component's ``module:attr`` when it is first used, and a
  failure (import error, a module instead of a callable, a missing method) marks
  that component broken instead of raising from the listing;
- building validates the component's parameters and calls its factory, turning
  any exception or a result of the wrong shape into a :class:`PluginError`.

Each loaded component (commands aside) also knows how it is selected on the default
agent: the ``cogarch run`` arguments of its ``select``. A component that cannot be
selected (a level whose ``role`` names no level of the default agent) is broken.

A name claimed by two distributions is refused: cogarch's own component keeps
it, otherwise neither is usable until ``COGARCH_PREFER=kind:name=distribution``
(comma-separated for several) says which one wins.
"""

from __future__ import annotations

from cogarch.plugins.components import Registry, suggest
from cogarch.plugins.introspect import describe_component
from cogarch.plugins.kinds import KINDS, Kind
from cogarch.plugins.prefer import HOST, PREFER_ENV, parse_prefer
from cogarch.plugins.selection import select_args
from cogarch.plugins.spec import ComponentSpec, NoParams

__all__ = [
    "HOST",
    "KINDS",
    "PREFER_ENV",
    "ComponentSpec",
    "Kind",
    "NoParams",
    "Registry",
    "describe_component",
    "parse_prefer",
    "registry",
    "reset_registry",
    "select_args",
    "suggest",
]


_REGISTRY: Registry | None = None


def registry() -> Registry:
    """The registry of the installed distributions, discovered on first use."""
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = Registry()
    return _REGISTRY


def reset_registry() -> None:
    """Forget the discovered registry (after installing a plugin, or in tests)."""
    global _REGISTRY
    _REGISTRY = None
