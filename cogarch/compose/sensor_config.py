"""The body's sensors as an agent file declares them, and who may receive the position.

``[[body.sensors]]`` tables, in order, each with ``kind`` (a ``cogarch.sensor``
component), an optional ``name`` (default: the kind; it names the sensor's readings
and percept channel) and the kind's parameters. Without any, the body senses its
position as it always did. Checked when the agent file is read: parameters, looks no
sensor could see, and the position, which a level may need (a level class's optional
``uses_position(params)``) and which a body without a ``position`` sensor, or a world
with ``position_visible = false``, does not give.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from cogarch.core.errors import ConfigError, shown
from cogarch.plugins import registry
from cogarch.sensors.base import Space
from cogarch.worlds.facts import facts_of
from cogarch.worlds.looks import LOOK_PATTERN

__all__ = ["MAX_SENSORS", "SensorSpec", "build_sensors", "check_position", "read_sensors",
           "sensed_space"]

MAX_SENSORS = 32
"""Sanity limit of sensors on a body: each is read every cycle."""

_KEY = "body.sensors"


@dataclass(frozen=True)
class SensorSpec:
    """One declared sensor: its name, kind, validated parameters and the key of its table."""

    name: str
    kind: str
    params: Any
    where: str

    def to_dict(self) -> dict[str, Any]:
        """The table it is read from."""
        to_dict = getattr(self.params, "to_dict", None)
        return {"kind": self.kind, "name": self.name, **(to_dict() if callable(to_dict) else {})}


def read_sensors(raw: Any, world: Any, path: str = _KEY) -> tuple[SensorSpec, ...]:
    """The checked ``[[body.sensors]]`` tables (none: the body senses its position)."""
    if raw is None:
        return ()
    if not isinstance(raw, list) or not raw or len(raw) > MAX_SENSORS:
        raise ConfigError(
            f"{path}: must be a list of 1 to {MAX_SENSORS} tables like {{ kind = \"range\" }} "
            f"(got {shown(raw)})"
        )
    specs: list[SensorSpec] = []
    names: dict[str, str] = {}
    for i, table in enumerate(raw):
        where = f"{path}[{i}]"
        if not isinstance(table, Mapping) or "kind" not in table:
            known = ", ".join(registry().names("sensor"))
            raise ConfigError(
                f"{where}: must be a table naming its kind (known: {known}) (got {shown(table)})"
            )
        table = dict(table)
        kind = table.pop("kind")
        if not isinstance(kind, str):
            raise ConfigError(f"{where}.kind: must be a string (got {shown(kind)})")
        name = table.pop("name", kind)
        if not isinstance(name, str) or not LOOK_PATTERN.fullmatch(name):
            raise ConfigError(
                f"{where}.name: must be 1 to 64 letters, digits, '_' or '-' (got {shown(name)})"
            )
        if name in names:
            raise ConfigError(
                f"{where}.name: {name!r} already names {names[name]}; give this sensor a "
                "name of its own"
            )
        names[name] = where
        cls = registry().params_class("sensor", kind, where=f"{where}.kind")
        specs.append(SensorSpec(name, kind, cls.from_mapping(table, where), where))
    build_sensors(specs, world)  # what only the world can tell: looks no sensor could see
    return tuple(specs)


def build_sensors(specs: Sequence[SensorSpec], world: Any, stride: float | None = None
                  ) -> list[tuple[str, Any]]:
    """Each declared sensor built for ``world``, with its name; a sensor class that takes
    ``stride`` also gets the body's (its ``max_step``, None where the body has none)."""
    built = []
    for s in specs:
        context: dict[str, Any] = {"world": world, "path": s.where}
        if "stride" in _taken(registry().load("sensor", s.kind, where=f"{s.where}.kind")):
            context["stride"] = stride
        built.append((s.name, registry().build("sensor", s.kind, s.params, where=s.where,
                                               context=context)))
    return built


def _taken(cls: Any) -> set[str]:
    """The keywords ``cls`` takes (none, where its signature cannot be read)."""
    try:
        return set(inspect.signature(cls).parameters)
    except (TypeError, ValueError):
        return set()


def sensed_space(built: Sequence[tuple[str, Any]]) -> Space | None:
    """The space of the percept's ``sensor`` vector that the sensors ``built`` (by
    :func:`build_sensors`) give, names ``<sensor>.<reading>`` (as ``SensedBody.space``);
    None without any: the body's own ``sense()``, which only the run shows."""
    if not built:
        return None
    return Space.joined([sensor.space.prefixed(name) for name, sensor in built])


def check_position(levels: Sequence[Any], sensors: Sequence[SensorSpec], world: Any) -> None:
    """Refuse levels that need the position where it is not sensed, and a sensed position
    that the world hides (``world.position_visible = false``)."""
    visible = facts_of(world).position_visible
    positional = [s for s in sensors
                  if getattr(registry().load("sensor", s.kind), "positional", False)]
    sensed = positional or not sensors  # the default sensor is the position
    for spec in levels:
        cls = registry().load("level", spec.kind, where=f"{spec.where}.kind")
        uses = getattr(cls, "uses_position", None)
        why = uses(spec.params) if callable(uses) else None
        if why and not (visible and sensed):
            hidden = ("world.position_visible = false hides it" if not visible else
                      f"no sensor of {_KEY} senses it (add {{ kind = \"position\" }})")
            raise ConfigError(
                f"{spec.where}: kind {spec.kind!r} needs the position ({why}), and {hidden}"
            )
    if visible:
        return
    if not sensors:
        raise ConfigError(
            f"{_KEY}: none declared, so the body senses its position (the default), which "
            "world.position_visible = false hides: declare [[body.sensors]] without it"
        )
    if positional:
        s = positional[0]
        raise ConfigError(
            f"{s.where}.kind: {s.kind!r} senses the position, which world.position_visible = "
            "false hides"
        )
