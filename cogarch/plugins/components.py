"""The ``Registry``: components found by kind and id, each loaded and built under guard."""

from __future__ import annotations

import dataclasses
import difflib
import importlib.metadata as metadata
import os
import types
from collections.abc import Iterable, Mapping
from typing import Any

from cogarch.core.errors import CogarchError, PluginError, shown
from cogarch.core.params import Params
from cogarch.plugins.introspect import param_argument, params_of
from cogarch.plugins.kinds import KINDS, Kind
from cogarch.plugins.prefer import PREFER_ENV, normalised, parse_prefer, settle
from cogarch.plugins.selection import default_agent, placed, select_args, table_at
from cogarch.plugins.spec import ComponentSpec, NoParams

__all__ = ["Registry", "suggest"]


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
            if normalised(dname) in seen:  # the same distribution twice on the path: the first wins
                continue
            seen.add(normalised(dname))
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
            winner, losers = settle(key, specs, self.prefer)
            if winner is not None:
                self._specs[key] = winner
            self._extra.extend(losers)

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
            spec, params=params_of(obj), doc=doc[0] if doc else "", loaded=True, select=select
        )

    def _select(self, kind: Kind, ident: str, obj: Any) -> tuple[str, ...] | str | None:
        """The arguments selecting a loaded component, None if its kind has none, or why not.

        A component that runs only beside others names what else it needs in a
        ``select_with`` class attribute (``cogarch run`` arguments), appended to its own.
        """
        if not kind.select:
            return None
        agent = default_agent() if self._agent is None else self._agent
        template = kind.select
        if "{role}" in template:
            levels = table_at(agent, "levels")
            roles = sorted(levels) if isinstance(levels, Mapping) else []
            role = getattr(obj, "role", None)
            known = f"the default agent's levels: {', '.join(roles) or 'none'}"
            if not isinstance(role, str) or role not in roles:
                what = "has no role" if role is None else f"has role {role!r}, which names no level"
                return f"cannot be selected: {what} ({known})"
            template = template.format(role=role)
        found = placed(template, agent)
        if found is None:
            return (f"cannot be selected: no level of the default agent has a "
                    f"[levels.<name>.{kind.name}] table")
        template = found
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
        arg = param_argument(obj, spec.params)  # type: ignore[arg-type]  # a class hashes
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
