"""Agent files: a TOML document composing levels, body, world and run settings.

``load_config(None)`` gives the embedded thesis default (``cogarch/data/thesis.toml``,
the same text as ``examples/thesis.toml``). ``--set key.path=value`` overrides are
applied to the raw document before validation, so they are checked like the file.
"""

from __future__ import annotations

import copy
import dataclasses
import sys
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from cogarch.compose.extends import resolve_extends
from cogarch.compose.observer_config import ObserverChoice, parse_observers
from cogarch.compose.sensor_config import SensorSpec, check_position, read_sensors
from cogarch.compose.stack import LevelSpec, read_stack
from cogarch.core.errors import ConfigError, shown
from cogarch.core.inputs import AGENT_FILE_LIMIT, read_input
from cogarch.core.params import CYCLE_LIMIT, LENGTH_LIMIT, Params, param
from cogarch.plugins import registry
from cogarch.worlds.base import World

__all__ = [
    "DEFAULT_SOURCE",
    "DEFAULT_WORLD",
    "AgentConfig",
    "Option",
    "RunParams",
    "apply_override",
    "build_world",
    "load_config",
    "load_world",
]

DEFAULT_SOURCE = "<embedded thesis default>"
DEFAULT_WORLD = "arena"
_TOP = {"run", "body", "world", "levels", "observers"}
_TOO_LONG = f"an integer of more than {sys.get_int_max_str_digits()} digits"


@dataclass(frozen=True)
class RunParams(Params):
    """How long a run goes and which seed drives it."""

    prefix = "run"

    iterations: int = param(
        50, lo=1, hi=1_000_000,
        doc="explore + retreat pairs to complete (sanity limit: each takes at least a few cycles)",
    )
    seed: int = param(
        0, lo=0, hi=2**32 - 1,
        doc="seed of the run's one random generator (sanity limit: 32 bits, exact in any JSON)",
    )
    max_cycles: int = param(
        500_000, lo=1, hi=CYCLE_LIMIT,
        doc="cap on cycles; the run stops unfinished there (sanity limit: hours of the fastest "
        "loop)",
    )


@dataclass(frozen=True)
class AgentConfig:
    """A validated agent file: what to build and how long to run it."""

    run: RunParams
    body: str
    body_params: dict[str, Any]
    world: World
    levels: tuple[LevelSpec, ...]
    source: str = DEFAULT_SOURCE
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    sensor_offset: float = 0.0
    observers: tuple[ObserverChoice, ...] = ()
    sensors: tuple[SensorSpec, ...] = ()
    """The ``[[body.sensors]]`` tables (none: the body senses its position)."""

    def level(self, name: str) -> LevelSpec:
        """The level called ``name`` in the stack."""
        for spec in self.levels:
            if spec.name == name:
                return spec
        raise KeyError(f"levels.{name}: the stack has no such level "
                       f"({', '.join(s.name for s in self.levels)})")

    def frozen(self) -> AgentConfig:
        """The same agent with optimisation off in every level that offers it (a baseline)."""
        return dataclasses.replace(self, levels=tuple(spec.frozen() for spec in self.levels))


def default_text() -> str:
    """The embedded thesis agent file."""
    return resources.files("cogarch").joinpath("data/thesis.toml").read_text(encoding="utf-8")


def _read(path: str | Path | None, what: str = "agent file") -> tuple[dict[str, Any], str]:
    if path is None:
        return tomllib.loads(default_text()), DEFAULT_SOURCE
    p = Path(path)
    data = read_input(
        p, AGENT_FILE_LIMIT, lambda why: ConfigError(f"{p}: cannot read {what} ({why})")
    )
    try:
        text = data.decode("utf-8-sig")  # a leading byte-order mark is allowed
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ConfigError(
            f"{p}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}, "
            f"line {line}); TOML files are UTF-8"
        ) from None
    try:
        return tomllib.loads(text), str(p)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None
    except ValueError:  # tomllib refuses to convert an integer that long
        raise ConfigError(f"{p}: not usable TOML ({_TOO_LONG})") from None


def _parse_value(text: str, assignment: str) -> Any:
    """The value of a ``--set``: one TOML value, or a bare word (a string) on one line."""
    try:
        parsed = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        if "\n" in text or "\r" in text:
            raise ConfigError(f"--set {shown(assignment)}: the value is not one TOML value "
                              "(a line break outside a string)") from None
        return text  # a bare word is a string: --set levels.sensor.prototypes=points
    except ValueError:  # tomllib refuses to convert an integer that long
        raise ConfigError(f"--set {shown(assignment)}: {_TOO_LONG}") from None
    if set(parsed) != {"v"}:
        more = ", ".join(sorted(k for k in parsed if k != "v"))
        raise ConfigError(f"--set {shown(assignment)}: the value is not one TOML value (it "
                          f"also assigns {more}); give each key its own --set")
    return parsed["v"]


def parse_override(assignment: str) -> tuple[str, Any]:
    """The key path and value of ``a.b.c=value`` (value in TOML syntax, bare words as strings)."""
    key, sep, text = assignment.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise ConfigError(f"--set {shown(assignment)}: must look like key.path=value")
    return key, _parse_value(text.strip(), assignment)


def set_value(raw: dict[str, Any], key: str, value: Any, what: str) -> None:
    """Put ``value`` at the dotted ``key`` of ``raw``, making missing tables; ``what`` (the
    option that gives it) names a refusal when a table on the way is a value."""
    *parents, leaf = key.split(".")
    node = raw
    for i, part in enumerate(parents):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ConfigError(
                f"{what}: {'.'.join(parents[: i + 1])} is not a table (got {shown(child)})"
            )
        node = child
    node[leaf] = value


def apply_override(raw: dict[str, Any], assignment: str) -> None:
    """Apply ``a.b.c=value`` (value in TOML syntax, bare words as strings) to ``raw`` in place."""
    key, value = parse_override(assignment)
    set_value(raw, key, value, f"--set {shown(assignment)}")


@dataclass(frozen=True)
class Option:
    """A command-line option that sets one key of the agent file (``--seed`` is ``run.seed``).

    Its value is data, put in place as it is (never read as TOML text), and validated
    with the rest of the file.
    """

    flag: str
    key: str
    value: Any


_MISSING = object()


def _given(overrides: Sequence[tuple[str, str, Any]], key: str) -> tuple[str, Any] | None:
    """The ``--set`` that last gives ``key`` (itself or a table holding it), and its value."""
    found = None
    for assignment, path, value in overrides:
        if key == path:
            found = (assignment, value)
        elif key.startswith(f"{path}."):
            rest = key.removeprefix(f"{path}.").split(".")
            for part in rest:
                value = value.get(part, _MISSING) if isinstance(value, dict) else _MISSING
            found = None if value is _MISSING else (assignment, value)
    return found


def _same(a: Any, b: Any) -> bool:
    """Equal and of one type: ``--iterations 2`` and ``--set run.iterations=2.0`` are not."""
    return type(a) is type(b) and a == b


def _table(raw: Mapping[str, Any], key: str, path: str) -> dict[str, Any]:
    value = raw.get(key, {})
    if not isinstance(value, Mapping):
        raise ConfigError(f"{path}: must be a table (got {shown(value)})")
    return dict(value)


def build_config(raw: dict[str, Any], source: str = DEFAULT_SOURCE) -> AgentConfig:
    """Validate a raw agent document; errors carry the key path of the bad value."""
    for key in raw:
        if key not in _TOP:
            raise ConfigError(f"{key}: unknown section (known: {', '.join(sorted(_TOP))})")
    levels = _table(raw, "levels", "levels")
    body = _table(raw, "body", "body")
    kind = body.pop("kind", "dart")
    if not isinstance(kind, str):
        raise ConfigError(f"body.kind: must be a string (got {shown(kind)})")
    offset = body.pop("sensor_offset", 0.0)
    if isinstance(offset, bool) or not isinstance(offset, (int, float)) or not (
        0 <= offset <= LENGTH_LIMIT
    ):
        raise ConfigError(
            f"body.sensor_offset: must be a finite number from 0 to {LENGTH_LIMIT} "
            f"(got {shown(offset)})"
        )
    sensors = body.pop("sensors", None)
    for key, value in body.items():
        if not isinstance(value, Mapping):
            raise ConfigError(
                f"body.{key}: must be a table of {key} body parameters (got {shown(value)})"
            )
    run = RunParams.from_mapping(_table(raw, "run", "run"), "run")
    world = build_world(_table(raw, "world", "world"), "world")
    body_params = _body_params(body, kind, world)
    stack = read_stack(levels)
    sensed = read_sensors(sensors, world)
    check_position(stack, sensed, world)
    return AgentConfig(
        run=run,
        body=kind,
        body_params=body_params,
        world=world,
        levels=stack,
        source=source,
        raw=raw,
        sensor_offset=float(offset),
        observers=parse_observers(raw.get("observers", [])),
        sensors=sensed,
    )


def _body_params(body: Mapping[str, Any], kind: str, world: Any) -> dict[str, Any]:
    """The ``[body.<kind>]`` table, filled in by the world where the table leaves keys out.

    A bounded world walls in a body whose parameters have a ``bound`` (half the world's
    size: the square centred on the origin); a world with ``body_params()`` gives each of
    its keys that the body's parameters have. Other keys and bodies are left as they are.
    Walls the body sets itself must hold home and targets.
    """
    from dataclasses import fields, is_dataclass

    from cogarch.worlds.facts import Fitting, facts_of

    params = dict(body.get(kind, {}))
    bound = params.get("bound")
    given: dict[str, Any] = {}
    facts = facts_of(world)
    if facts.bounded:
        given["bound"] = facts.size / 2.0
    if isinstance(world, Fitting):
        given.update(world.body_params())
    if given:
        cls = registry().params_class("body", kind, where="body.kind")
        names = {f.name for f in fields(cls)} if is_dataclass(cls) else set()
        for key, value in given.items():
            if key in names:
                params.setdefault(key, value)
    if _positive(bound):
        points = [("world.home", world.home)]
        points += [(f"world.targets[{i}].at", (t.x, t.y)) for i, t in enumerate(world.targets)]
        for where, (x, y) in points:
            if max(abs(x), abs(y)) > bound:
                raise ConfigError(
                    f"{where}: ({x:g}, {y:g}) lies outside the walls of body.{kind}.bound = {bound}"
                )
    return params


def _positive(value: Any) -> bool:
    """A number in (0, LENGTH_LIMIT], not a bool: a valid ``bound`` that puts walls up.

    Any other value is left to the body's own parameter check, which names it.
    """
    return (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and 0 < value <= LENGTH_LIMIT
    )


def load_config(
    path: str | Path | None = None,
    overrides: Sequence[str] = (),
    *,
    world: str | Path | None = None,
    options: Sequence[Option] = (),
) -> AgentConfig:
    """Read an agent file (or the embedded default), apply overrides and validate it all.

    ``options`` (``--body``, ``--seed`` ...) are applied after the ``--set`` overrides; an
    option and a ``--set`` that give its key different values are refused, so whichever
    comes first, the one value the run gets is the one validated.
    """
    raw, source = _read(path)
    raw = resolve_extends(copy.deepcopy(raw), source, _read)
    if world is not None:
        raw["world"] = load_world(world)
    parsed = []
    for assignment in overrides:
        key, value = parse_override(assignment)
        set_value(raw, key, value, f"--set {shown(assignment)}")
        parsed.append((assignment, key, copy.deepcopy(value)))
    for option in options:
        given = _given(parsed, option.key)
        if given is not None and not _same(given[1], option.value):
            raise ConfigError(
                f"{option.key}: {option.flag} and --set {shown(given[0])} disagree (got "
                f"{shown(option.value)} and {shown(given[1])}); give it once"
            )
        set_value(raw, option.key, option.value, option.flag)
    return build_config(raw, source)


def load_world(path: str | Path) -> dict[str, Any]:
    """The world table of a world file: its ``[world]`` table, or the whole file as one.

    A file with ``[world]`` beside anything else is refused rather than read in part: an
    agent file's ``[run]`` or ``[levels]`` given as ``--world`` would be silently dropped.
    """
    raw, source = _read(path, "world file")
    if "world" not in raw and set(raw) & (_TOP - {"world"}):
        raise ConfigError(f"{source}: an agent file without a [world] table is no world file")
    others = sorted(set(raw) - {"world"}) if "world" in raw else []
    if others:
        raise ConfigError(f"{source}: a world file holds only [world] (got {', '.join(others)})")
    table = raw.get("world", raw)
    build_world(table, f"{source}: world")
    return dict(table)


def build_world(table: Mapping[str, Any], path: str = "world") -> World:
    """The world named by ``table["kind"]`` (default ``arena``) built from the rest of the table."""
    if not isinstance(table, Mapping):
        raise ConfigError(f"{path}: must be a table (got {shown(table)})")
    table = dict(table)
    kind = table.pop("kind", DEFAULT_WORLD)
    if not isinstance(kind, str):
        raise ConfigError(f"{path}.kind: must be a string (got {shown(kind)})")
    registry().spec("world", kind, where=f"{path}.kind")
    return registry().build("world", kind, table, where=path)
