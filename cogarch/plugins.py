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

import dataclasses
import difflib
import functools
import importlib.metadata as metadata
import inspect
import json
import os
import re
import tomllib
import types
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from typing import Any

from cogarch.errors import CogarchError, ConfigError, PluginError, shown
from cogarch.params import Params, describe_params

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

HOST = "cogarch"
"""The distribution whose components keep a name that a plugin also claims."""

PREFER_ENV = "COGARCH_PREFER"
"""Environment variable choosing the winner of a duplicate name: ``kind:name=distribution``."""


@dataclass(frozen=True)
class Kind:
    """A component kind: its entry-point group, what a loaded object must offer, how it is built.

    ``style`` is ``"class"`` (a factory called with the parameter object, or with
    nothing when the component has no parameters), ``"function"`` (used as it is)
    or ``"object"`` (an instance, used as it is). ``members`` must exist on the
    loaded object and on what the factory builds; ``built_members`` only on the latter.
    ``smoke`` kinds are built with default parameters when the registry is validated.
    A ``table_factory`` names a class method called with the raw parameter table and
    its key path instead (worlds validate their own tables). ``select`` says how the
    default agent takes a component of this kind (see :func:`select_args`): a
    ``cogarch run`` option given its id, or the key path of the agent-file table whose
    ``kind`` names it (``{role}``: the level class's ``role``); empty for commands.
    ``default`` is the id that such a table without ``kind`` selects. A key path ending in
    ``[]`` names a list of such tables (``body.sensors[]``).
    """

    name: str
    doc: str
    style: str = "class"
    members: tuple[str, ...] = ()
    built_members: tuple[str, ...] = ()
    family: str = ""
    smoke: bool = False
    table_factory: str = ""
    select: str = ""
    default: str = ""

    @property
    def group(self) -> str:
        """The entry-point group of this kind."""
        return f"cogarch.{self.name}"


_OBSERVER = ("on_start", "on_cycle", "on_phase", "on_iteration", "on_end")

KINDS: dict[str, Kind] = {
    k.name: k
    for k in (
        Kind(
            "level",
            "a level of the agent's stack: step(signal, rng), snapshot(detail), state(), restore()",
            members=("step", "snapshot", "state", "restore"),
            select="levels.{role}",
        ),
        Kind(
            "specialisation",
            "map rule that picks or grows the next node: successor(pmap, active, probe)",
            members=("successor",),
            family="rule",
            smoke=True,
            select="levels.motor.specialisation",
        ),
        Kind(
            "generalisation",
            "map rule that removes nodes: prune(pmap, active, clock), touch(pmap, node, clock)",
            members=("prune", "touch"),
            family="rule",
            smoke=True,
            select="levels.motor.generalisation",
        ),
        Kind(
            "activation",
            "map rule that picks the firing node for an input: fire(pmap, x)",
            members=("fire",),
            family="rule",
            smoke=True,
            select="levels.sensor.activation",
        ),
        Kind(
            "evaluation",
            "function scoring a sensor vector from evaluated points",
            "function",
            select="levels.context.evaluation",
        ),
        Kind(
            "exploration",
            "function adding noise growing as evaluation falls",
            "function",
            select="levels.motor.exploration",
        ),
        Kind(
            "optimiser",
            "function moving a stored prototype given the executed one",
            "function",
            select="levels.motor.optimiser",
        ),
        Kind(
            "lag",
            "what a motor map does about actuators that lag its commands: toward, settled, "
            "holds, searches",
            members=("toward", "settled", "holds", "searches"),
            smoke=True,
            select="levels.motor.lag",
            default="thesis",
        ),
        Kind(
            "gain",
            "how far the optimiser moves a prototype for a cycle's outcome: gain(change, "
            "smoothed, fac)",
            members=("gain",),
            smoke=True,
            select="levels.motor.gain",
            default="thesis",
        ),
        Kind(
            "body",
            "a body: reset(seed, pose), apply(motor), sense(), pose, max_step",
            members=("reset", "apply", "sense", "pose"),
            built_members=("max_step",),
            select="--body",
        ),
        Kind(
            "sensor",
            "a sensor of the body, a [[body.sensors]] table: space, read(body)",
            members=("read",),
            built_members=("space",),
            select="body.sensors[]",
            default="position",
        ),
        Kind(
            "world",
            "an arena built from the [world] table: home, targets, radius, contexts, ...",
            members=("from_mapping", "contexts", "optimal_cycles"),
            built_members=("home", "targets", "radius"),
            table_factory="from_mapping",
            select="world",
            default="arena",
        ),
        Kind(
            "observer",
            "told by the runner what happens (recorders, viewers, checkpointers)",
            members=_OBSERVER,
            select="--observer",
        ),
        Kind("command", "a click command added to the cogarch CLI", "object", ("name", "main")),
    )
}


@dataclass(frozen=True)
class ComponentSpec:
    """One registered component; ``params``, ``doc``, ``select`` and ``loaded`` are filled on load.

    ``status`` is ``"ok"``, ``"broken"`` (``error`` says why) or ``"shadowed"``
    (another distribution's component of the same name was preferred). ``select``
    holds the ``cogarch run`` arguments that choose it on the default agent.
    """

    id: str
    kind: str
    entry_point: str
    distribution: str
    version: str
    params: type[Any] | None = None  # a Params class, or a dataclass of Params parts
    doc: str = ""
    status: str = "ok"
    error: str | None = None
    loaded: bool = False
    select: tuple[str, ...] | None = None

    @property
    def qualified(self) -> str:
        """``kind:id``, unique over all kinds."""
        return f"{self.kind}:{self.id}"

    @property
    def origin(self) -> str:
        """Where it comes from: distribution, version and entry point."""
        return f"{self.distribution} {self.version} ({self.entry_point})"

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready fields (``params`` as the class's dotted name; no ``select`` for
        a command, which is not selected: it is a subcommand)."""
        out = dataclasses.asdict(self)
        out["params"] = _qualname(self.params) if self.params else None
        if self.kind == "command":
            del out["select"]
        else:
            out["select"] = list(self.select) if self.select is not None else None
        return out


@dataclass(frozen=True)
class NoParams(Params):
    """The parameter object of a component that takes no parameters."""


def _qualname(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def parse_prefer(text: str) -> dict[tuple[str, str], str]:
    """Read ``kind:name=dist,kind:name=dist`` into ``{(kind, name): dist}``."""
    out: dict[tuple[str, str], str] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        key, sep, dist = item.partition("=")
        kind, colon, name = key.strip().partition(":")
        if not sep or not colon or not kind or not name or not dist.strip():
            raise ConfigError(f"{PREFER_ENV}: {item!r} must look like kind:name=distribution")
        out[(kind, name.strip())] = dist.strip()
    return out


def _norm(dist: str) -> str:
    return re.sub(r"[-_.]+", "-", dist).lower()


@functools.cache
def _default_agent() -> dict[str, Any]:
    """The embedded default agent file (``cogarch/data/thesis.toml``) as a TOML document."""
    text = resources.files("cogarch").joinpath("data/thesis.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def _table_at(doc: Mapping[str, Any], path: str) -> Any:
    """The value at the dotted key ``path`` of ``doc`` (None where it is missing)."""
    node: Any = doc
    for part in path.split("."):
        node = node.get(part) if isinstance(node, Mapping) else None
    return node


def _toml_word(ident: str) -> str:
    """``ident`` as a ``--set`` value: bare when TOML would not read it as something else."""
    try:
        tomllib.loads(f"v = {ident}")
    except tomllib.TOMLDecodeError:
        if re.fullmatch(r"[A-Za-z0-9_-]+", ident):
            return ident
    return json.dumps(ident)


def select_args(
    template: str, ident: str, agent: Mapping[str, Any], default: str = ""
) -> tuple[str, ...]:
    """The ``cogarch run`` arguments that select ``ident`` the way ``template`` says.

    An option template (``--body``) takes the id. A key path ending in ``[]`` names a list
    of tables: the component joins the kinds the agent's list holds (a missing list holds the
    ``default``): ``--set 'body.sensors=[{kind = "position"}, {kind = "range"}]'``.
    Another key path names the table to choose in:
    the component ``agent`` already uses there (its ``kind``, else ``default``) is named
    by its ``kind`` alone, keeping the table's parameters (``--set world.kind=arena``);
    any other replaces the whole table, so it starts from its own defaults
    (``--set 'world={kind = "other"}'``).
    """
    if template.startswith("--"):
        return (template, ident)
    if template.endswith("[]"):
        return ("--set", _joined(template[:-2], ident, agent, default))
    table = _table_at(agent, template)
    if isinstance(table, Mapping) and table.get("kind", default) == ident:
        return ("--set", f"{template}.kind={_toml_word(ident)}")
    return ("--set", f"{template}={{kind = {json.dumps(ident)}}}")


def _joined(path: str, ident: str, agent: Mapping[str, Any], default: str) -> str:
    """``path=[...]``: the kinds of the agent's list at ``path`` (a missing list holds the
    ``default`` alone), with ``ident`` after them unless it is among them already."""
    listed = _table_at(agent, path)
    if isinstance(listed, list):
        kinds = [t.get("kind", default) for t in listed if isinstance(t, Mapping)]
    else:
        kinds = [default] if default else []
    if ident not in kinds:
        kinds.append(ident)
    return f"{path}=[{', '.join(f'{{kind = {json.dumps(k)}}}' for k in kinds)}]"


def suggest(name: str, known: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest known name, or nothing."""
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


class Registry:
    """Components of the given distributions (default: every installed one), by kind and id.

    Creating a registry only reads metadata; :meth:`load` imports one component,
    :meth:`validate` loads them all, each guarded so that one broken plugin
    never stops the others. ``agent`` is the agent document that ``select`` is
    worked out for (default: the embedded default agent).
    """

    def __init__(
        self,
        distributions: Iterable[metadata.Distribution] | None = None,
        *,
        prefer: Mapping[tuple[str, str], str] | None = None,
        kinds: Mapping[str, Kind] = KINDS,
        agent: Mapping[str, Any] | None = None,
    ) -> None:
        self.kinds = dict(kinds)
        self._agent = agent
        env = os.environ.get(PREFER_ENV, "")
        self.prefer = dict(parse_prefer(env) if prefer is None else prefer)
        self._specs: dict[tuple[str, str], ComponentSpec] = {}
        self._extra: list[ComponentSpec] = []  # refused duplicates and unknown groups
        self._objects: dict[tuple[str, str], Any] = {}
        self._discover(metadata.distributions() if distributions is None else distributions)

    # -- discovery: metadata only ------------------------------------------------
    def _discover(self, distributions: Iterable[metadata.Distribution]) -> None:
        claims: dict[tuple[str, str], list[ComponentSpec]] = {}
        seen: set[str] = set()
        for dist in distributions:
            dname = dist.metadata["Name"] or "?"
            if _norm(dname) in seen:  # the same distribution twice on the path: the first wins
                continue
            seen.add(_norm(dname))
            for ep in dist.entry_points:
                if not ep.group.startswith("cogarch."):
                    continue
                kind = ep.group.removeprefix("cogarch.")
                spec = ComponentSpec(ep.name, kind, ep.value, dname, dist.version or "?")
                if kind not in self.kinds:
                    hint = suggest(kind, self.kinds)
                    self._extra.append(
                        dataclasses.replace(
                            spec,
                            status="broken",
                            error=f"unknown component kind {kind!r} (group {ep.group}){hint}",
                        )
                    )
                    continue
                claims.setdefault((kind, ep.name), []).append(spec)
        for key, specs in claims.items():
            winner, losers = self._settle(key, specs)
            if winner is not None:
                self._specs[key] = winner
            self._extra.extend(losers)

    def _settle(
        self, key: tuple[str, str], specs: list[ComponentSpec]
    ) -> tuple[ComponentSpec | None, list[ComponentSpec]]:
        """Pick the spec that owns ``kind:name`` among its claimants; mark the others."""
        if len(specs) == 1:
            return specs[0], []
        kind, name = key
        how = f"set {PREFER_ENV}={kind}:{name}=<distribution> to choose"
        wanted = self.prefer.get(key)
        chosen = [s for s in specs if wanted and _norm(s.distribution) == _norm(wanted)]
        if len(chosen) == 1:
            winner = chosen[0]
            return winner, [
                dataclasses.replace(
                    s, status="shadowed", error=f"{PREFER_ENV} prefers {winner.origin}"
                )
                for s in specs
                if s is not winner
            ]
        host = [s for s in specs if _norm(s.distribution) == HOST]
        if len(host) == 1:
            winner = host[0]
            return winner, [
                dataclasses.replace(
                    s,
                    status="broken",
                    error=f"duplicate name: {HOST} already provides {kind} {name!r} "
                    f"({winner.entry_point}); refused ({how})",
                )
                for s in specs
                if s is not winner
            ]
        broken = []
        for s in specs:
            others = ", ".join(o.origin for o in specs if o is not s)
            broken.append(
                dataclasses.replace(
                    s,
                    status="broken",
                    error=f"duplicate name: {kind} {name!r} is also provided by {others}; "
                    f"refused ({how})",
                )
            )
        return None, broken

    # -- queries ------------------------------------------------------------------
    def specs(self, kind: str | None = None) -> list[ComponentSpec]:
        """Every component (broken and shadowed ones included), sorted by kind then id."""
        order = {k: i for i, k in enumerate(self.kinds)}
        every = [*self._specs.values(), *self._extra]
        if kind is not None:
            every = [s for s in every if s.kind == kind]
        return sorted(every, key=lambda s: (order.get(s.kind, len(order)), s.kind, s.id, s.status))

    def names(self, kind: str) -> list[str]:
        """Ids of ``kind`` that own their name (possibly not loaded yet)."""
        return sorted(name for k, name in self._specs if k == kind)

    def spec(self, kind: str, name: str, *, where: str = "") -> ComponentSpec:
        """The spec of ``kind:name``; an unknown name answers with the closest usable one.

        ``where`` (the key that named it, such as ``body.kind``) starts the message.
        """
        self._check_kind(kind)
        key = (kind, name)
        if key in self._specs:
            return self._specs[key]
        at = f"{where}: " if where else ""
        refused = [s for s in self._extra if s.kind == kind and s.id == name]
        if refused:
            raise PluginError(f"{at}{kind} {name!r} is unusable: {refused[0].error}")
        specs = self.validate(kind)  # only now: to tell the usable names from the broken ones
        usable = sorted({s.id for s in specs if s.status == "ok"})
        broken = sorted({s.id for s in specs if s.status == "broken"} - set(usable))
        listed = f"known: {', '.join(usable) or 'none'}"
        if broken:
            listed += f"; broken: {', '.join(broken)}"
        raise PluginError(f"{at}unknown {kind} {name!r}{suggest(name, usable)} ({listed})")

    def find(self, ident: str) -> ComponentSpec:
        """The spec of ``kind:name`` or of a bare ``name`` that only one kind uses."""
        if ":" in ident:
            kind, _, name = ident.partition(":")
            return self.spec(kind, name)
        hits = [s for s in self.specs() if s.id == ident and s.status != "shadowed"]
        owners = [s for s in hits if (s.kind, s.id) in self._specs]
        if len(owners) == 1:
            return owners[0]
        if len(owners) > 1:
            choices = ", ".join(s.qualified for s in owners)
            raise PluginError(f"{ident!r} names several components ({choices}); say which")
        if hits:
            raise PluginError(f"{hits[0].qualified} is unusable: {hits[0].error}")
        known = sorted({s.id for s in self.specs()} | {s.qualified for s in self.specs()})
        raise PluginError(f"unknown component {ident!r}{suggest(ident, known)}")

    def _check_kind(self, kind: str) -> Kind:
        if kind not in self.kinds:
            raise PluginError(f"unknown component kind {kind!r}{suggest(kind, self.kinds)}")
        return self.kinds[kind]

    # -- loading: one guarded import ------------------------------------------------
    def load(self, kind: str, name: str, *, where: str = "") -> Any:
        """Import ``kind:name`` (once) and return its object; a failure raises PluginError."""
        spec = self.spec(kind, name, where=where)
        key = (kind, name)
        if key not in self._objects and spec.status == "ok":
            self._specs[key] = spec = self._load(spec)
        if spec.status != "ok":
            at = f"{where}: " if where else ""
            raise PluginError(f"{at}{kind} {name!r} from {spec.origin} is broken: {spec.error}")
        return self._objects[key]

    def _load(self, spec: ComponentSpec) -> ComponentSpec:
        kind = self.kinds[spec.kind]
        try:
            obj = metadata.EntryPoint(spec.id, spec.entry_point, kind.group).load()
        except Exception as exc:
            return self._broken(spec, f"import failed: {type(exc).__name__}: {exc}")
        if isinstance(obj, types.ModuleType):
            return self._broken(
                spec, f"points at module {obj.__name__!r}, not a {kind.style}: write 'module:Name'"
            )
        if kind.style != "object" and not callable(obj):
            return self._broken(spec, f"points at a {type(obj).__name__}, not a callable")
        missing = [m for m in kind.members if not hasattr(obj, m)]
        if missing and (kind.style == "object" or isinstance(obj, type)):
            return self._broken(spec, f"lacks {', '.join(missing)} of the {kind.name} protocol")
        select = self._select(kind, spec.id, obj)
        if isinstance(select, str):
            return self._broken(spec, select)
        self._objects[(spec.kind, spec.id)] = obj
        doc = (getattr(obj, "__doc__", None) or "").strip().splitlines()
        if kind.style == "object":
            doc = (getattr(obj, "help", None) or "").strip().splitlines() or doc
        return dataclasses.replace(
            spec, params=_params_of(obj), doc=doc[0] if doc else "", loaded=True, select=select
        )

    def _select(self, kind: Kind, ident: str, obj: Any) -> tuple[str, ...] | str | None:
        """The arguments selecting a loaded component, None if its kind has none, or why not.

        A component that runs only beside others names what else it needs in a
        ``select_with`` class attribute (``cogarch run`` arguments), appended to its own.
        """
        if not kind.select:
            return None
        agent = _default_agent() if self._agent is None else self._agent
        template = kind.select
        if "{role}" in template:
            levels = _table_at(agent, "levels")
            roles = sorted(levels) if isinstance(levels, Mapping) else []
            role = getattr(obj, "role", None)
            known = f"the default agent's levels: {', '.join(roles) or 'none'}"
            if not isinstance(role, str) or role not in roles:
                what = "has no role" if role is None else f"has role {role!r}, which names no level"
                return f"cannot be selected: {what} ({known})"
            template = template.format(role=role)
        also = getattr(obj, "select_with", ())
        if not isinstance(also, tuple) or not all(isinstance(a, str) for a in also):
            return f"cannot be selected: select_with must be a tuple of strings (got {shown(also)})"
        return select_args(template, ident, agent, kind.default) + also

    def _broken(self, spec: ComponentSpec, error: str) -> ComponentSpec:
        return dataclasses.replace(spec, status="broken", error=error, loaded=False)

    def params_class(self, kind: str, name: str, *, where: str = "") -> type[Any]:
        """The parameter class of ``kind:name`` (:class:`NoParams` when it takes none)."""
        self.load(kind, name, where=where)
        return self._specs[(kind, name)].params or NoParams

    # -- building: validated parameters, guarded factory ------------------------------
    def build(
        self,
        kind: str,
        name: str,
        params: Params | Mapping[str, Any] | None = None,
        *,
        where: str = "",
        context: Mapping[str, Any] | None = None,
    ) -> Any:
        """Build ``kind:name`` with ``params`` (an object, or a table validated under ``where``).

        ``context`` goes to the factory as keyword arguments (a level gets its name, the
        world and the levels above it).
        """
        obj = self.load(kind, name, where=where)
        k = self.kinds[kind]
        if k.style != "class":
            return obj
        spec = self._specs[(kind, name)]
        if k.table_factory:
            if isinstance(params, Params):
                params = params.to_dict()
            table = dict(params or {})
            factory = getattr(obj, k.table_factory)
            return self._make(spec, factory, table, where or kind, where=where)
        cls = spec.params or NoParams
        if isinstance(params, Params) or (
            params is not None and cls is not NoParams and isinstance(params, cls)
        ):
            if not isinstance(params, cls):
                at = f"{where}: " if where else ""
                raise PluginError(
                    f"{at}{kind} {name!r} takes {cls.__name__}, not {type(params).__name__}"
                )
            value = params
        else:
            value = cls.from_mapping(params, where or f"{kind}.{name}")
        ctx = dict(context or {})
        if spec.params is None:
            return self._make(spec, obj, where=where, **ctx)
        arg = _param_argument(obj, spec.params)  # type: ignore[arg-type]  # a class hashes
        if arg is None:
            return self._make(spec, obj, value, where=where, **ctx)
        return self._make(spec, obj, where=where, **{arg: value}, **ctx)

    def _make(
        self, spec: ComponentSpec, factory: Any, *args: Any, where: str = "", **kwargs: Any
    ) -> Any:
        """Call the factory; an exception or a result lacking the protocol is a PluginError."""
        k = self.kinds[spec.kind]
        try:
            built = factory(*args, **kwargs)
        except CogarchError:
            raise
        except Exception as exc:
            cause = f"factory raised {type(exc).__name__}: {exc}"
            raise _Failure(spec, cause, where) from exc
        missing = [m for m in (*k.members, *k.built_members) if not hasattr(built, m)]
        if missing:
            cause = (
                f"built a {type(built).__name__}, which lacks {', '.join(missing)} "
                f"of the {spec.kind} protocol"
            )
            raise _Failure(spec, cause, where)
        return built

    def validate(self, kind: str | None = None) -> list[ComponentSpec]:
        """Load every component (and build the ``smoke`` kinds with defaults); return all specs."""
        for spec in self.specs(kind):
            key = (spec.kind, spec.id)
            if spec.status != "ok" or self._specs.get(key) is not spec:
                continue
            try:
                self.load(*key)
                if self.kinds[spec.kind].smoke:
                    self.build(*key)
            except _Failure as exc:
                self._specs[key] = self._broken(self._specs[key], exc.cause)
            except CogarchError as exc:
                current = self._specs[key]
                if current.status == "ok":
                    self._specs[key] = self._broken(current, f"default build failed: {exc}")
        return self.specs(kind)


class _Failure(PluginError):
    """A component's factory failed; ``cause`` is the reason without the component's name."""

    def __init__(self, spec: ComponentSpec, cause: str, where: str = "") -> None:
        at = f"{where}: " if where else ""
        super().__init__(f"{at}{spec.kind} {spec.id!r} from {spec.origin}: {cause}")
        self.cause = cause


def _params_of(obj: Any) -> type[Any] | None:
    """The parameter class of a loaded component: its ``Params`` attribute or annotated argument."""
    declared = getattr(obj, "Params", None)
    if isinstance(declared, type) and issubclass(declared, Params):
        return declared
    target = obj.__init__ if isinstance(obj, type) else obj  # type: ignore[misc]
    try:
        hints = typing.get_type_hints(target)
    except Exception:
        return None
    for arg, hint in hints.items():
        if arg == "return":
            continue
        for t in (hint, *typing.get_args(hint)):
            if isinstance(t, type) and issubclass(t, Params):
                return t
            if isinstance(t, type) and dataclasses.is_dataclass(t) and _parts(t):
                return t
    return None


@functools.cache  # read once per factory: a learned level builds a motor map per prototype
def _param_argument(obj: Any, cls: type) -> str | None:
    """The argument annotated with ``cls``, when the factory does not take it first.

    A factory takes its parameter object first, or by the name annotated with its class
    (``ReplayRecorder(path=None, params: ReplayParams | None = None)``).
    """
    target = obj.__init__ if isinstance(obj, type) else obj  # type: ignore[misc]
    try:
        hints = typing.get_type_hints(target)
        names = list(inspect.signature(obj).parameters)
    except Exception:
        return None
    for arg in names:
        hint = hints.get(arg)
        if hint is cls or cls in typing.get_args(hint):
            return None if arg == names[0] else arg
    return None


def _parts(cls: type) -> dict[str, type[Params]]:
    """Fields of a settings dataclass that are parameter classes (a composite's parts)."""
    hints = typing.get_type_hints(cls)
    return {
        f.name: hints[f.name]
        for f in dataclasses.fields(cls)
        if isinstance(hints.get(f.name), type) and issubclass(hints[f.name], Params)
    }


def describe_component(cls: type | None) -> list[dict[str, Any]]:
    """Parameter rows of a component's parameter class, each named by its key in the
    component's table (what ``--set levels.<name>.KEY`` takes).

    A composite (a level's settings) reads some parts from sub-tables (``gradient.need``)
    and others from its own table (a level's ``readings``, the motor's own constants):
    which is which, and the defaults, come from the table its defaults write
    (``from_mapping({}).to_dict()``), the table it reads.
    """
    if cls is None:
        return []
    if issubclass(cls, Params):
        return describe_params(cls)
    table = _default_table(cls)
    rows = []
    for part, sub in _parts(cls).items():
        inline = table is not None and not isinstance(table.get(part), Mapping)
        values = table if inline else (table or {}).get(part)
        for row in describe_params(sub):
            name, default = row["name"], row["default"]
            if isinstance(values, Mapping):
                default = values.get(name, default)
            rows.append({**row, "name": name if inline else f"{part}.{name}",
                         "default": default})
    return rows


def _default_table(cls: type) -> Mapping[str, Any] | None:
    """The table of a composite's defaults (``from_mapping({}).to_dict()``); None when it
    has no such pair, or no defaults (a table it cannot read without a key)."""
    from_mapping = getattr(cls, "from_mapping", None)
    if not callable(from_mapping):
        return None
    try:
        defaults = from_mapping({})
    except CogarchError:
        return None
    to_dict = getattr(defaults, "to_dict", None)
    table = to_dict() if callable(to_dict) else None
    return table if isinstance(table, Mapping) else None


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
