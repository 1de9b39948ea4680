"""A learned context level: the fragments of the sensor map are the contexts (thesis 3.5).

The level below (``learned-sensor`` with ``maps = "one"``) reports on the way up
(``ascend``) its firing prototype and the weakly connected components of its map. Each
fragment is a context: a node of this level's own PrototypeMap, whose edges learn the
transitions between contexts under local pressure as any map's do, and which holds its
own evaluation, learned from feedback. The firing context is the fragment of the firing
sensor prototype, one cycle late. The task's name is never read.

Fragment identity over time (the rule, docs/model.md "Contexts that split off"): when
the map's fragments change, each context goes to the new fragment holding most of its
prototypes, largest overlaps first, one fragment a context; a fragment left without one
split off, and gets a context of its own when it next fires, starting with a copy of
the points of the context it split from; a context left without a fragment (merged
into a larger one, or pruned away) goes.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

from cogarch.core.errors import CheckpointError, ConfigError, ValidationError
from cogarch.core.fields import Fields, Stateful
from cogarch.core.rng import RandomStream
from cogarch.levels.base import Wiring
from cogarch.levels.components import Choice, choose
from cogarch.levels.finite_evaluation import finite_evaluation, finite_gradient
from cogarch.levels.point_memory import MemoryParams, PointMemory
from cogarch.levels.sensed import SensedWidth
from cogarch.levels.signal import Fragments, Signal
from cogarch.levels.slope import rises
from cogarch.levels.snapshot import Detail, FieldView, LevelView, map_view, wanted
from cogarch.model.evaluation import Evaluate, gradient_of
from cogarch.model.maps import PrototypeMap
from cogarch.rules.base import Generalisation
from cogarch.rules.decisions import apply_prune
from cogarch.sensors.base import Space
from cogarch.worlds.base import World

__all__ = ["LearnedContexts", "LearnedContextsParams", "LearnedContextsReadings"]


LearnedContextsReadings = MemoryParams
"""The readings of the learned context level: how each context learns its points, and its
search (``points`` can only be ``learned``; ``search`` defaults to ``first``, the reading
that measured best here: docs/model.md, "Contexts that split off")."""

_DEFAULTS: dict[str, Any] = {"points": "learned", "search": "first"}


_GENERALISATION = {"kind": "thesis", "drop_fragments": False}
"""Contexts left without edges go; a context map in parts keeps them (each is a context)."""


@dataclass(frozen=True)
class LearnedContextsParams:
    """The readings, the ``evaluation`` and the ``generalisation`` component tables."""

    readings: MemoryParams = field(default_factory=lambda: MemoryParams(**_DEFAULTS))
    evaluation: Choice | None = None
    generalisation: Choice | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "context"
                     ) -> LearnedContextsParams:
        """Build from the level's table (without ``kind``)."""
        data = dict(data or {})
        evaluation = choose("evaluation", data.pop("evaluation", None), f"{path}.evaluation",
                            "extrapolated")
        generalisation = choose("generalisation", data.pop("generalisation", _GENERALISATION),
                                f"{path}.generalisation", "thesis")
        readings = MemoryParams.from_mapping({**_DEFAULTS, **data}, path)
        if readings.points != "learned":
            raise ConfigError(
                f"{path}.points: learned contexts learn their points from feedback (got "
                f"{readings.points!r}); supplied points need contexts named by the task "
                "(kind = \"hand-made-contexts\")"
            )
        return cls(readings, evaluation, generalisation)

    def to_dict(self) -> dict[str, Any]:
        """The table this is read from."""
        built = self.with_defaults()
        assert built.evaluation is not None and built.generalisation is not None
        return {**self.readings.to_dict(), "evaluation": built.evaluation.to_dict(),
                "generalisation": built.generalisation.to_dict()}

    def with_defaults(self) -> LearnedContextsParams:
        """The same, with the default components where none was chosen."""
        return LearnedContextsParams(
            self.readings,
            self.evaluation or choose("evaluation", None, "context.evaluation", "extrapolated"),
            self.generalisation or choose("generalisation", _GENERALISATION,
                                          "context.generalisation", "thesis"),
        )


class LearnedContexts:
    """Contexts found as the fragments of the sensor map below; each learns its evaluation.

    Gives the firing ``context`` (``f"c{node}"``), its ``evaluation`` of the sensor
    vector, the change ``delta`` since the last cycle (0 when the context changed) and
    a ``gradient`` function, as the hand-made contexts do, so the levels below run
    unchanged.
    """

    role: ClassVar[str] = "context"
    needs: ClassVar[tuple[str, ...]] = ()
    gives: ClassVar[tuple[str, ...]] = ("context", "evaluation", "delta", "gradient", "slope")
    select_with: ClassVar[tuple[str, ...]] = (  # the sensor map whose fragments it reads
        "--set", 'levels.sensor={kind = "learned-sensor", maps = "one", feedback_edge = '
        '"enter", recall_weight = 0.5}', "--set", "world.bounded=true",
    )

    @classmethod
    def wiring(cls, params: LearnedContextsParams | None) -> Wiring:
        """Its fields, and the fragments it hears on the way up."""
        return Wiring(cls.needs, cls.gives, hears=("fragments",))

    def __init__(
        self,
        params: LearnedContextsParams | None = None,
        *,
        name: str = "context",
        world: World,
        owners: Sequence[str] = (),
        senses: Space | None = None,
    ) -> None:
        self.params = (params or LearnedContextsParams()).with_defaults()
        self._readings = self.params.readings.for_world(world)  # search = "auto" resolved
        self.name = name
        assert self.params.evaluation is not None and self.params.generalisation is not None
        self.evaluation_kind = self.params.evaluation.id
        self._where = f"levels.{name}.evaluation"  # the component's key, in its errors
        self._evaluate: Evaluate = self.params.evaluation.build()
        self._gradient = gradient_of(self._evaluate)
        self.sized = SensedWidth.of(world, senses)  # its points are sensor vectors
        self.dim = self.sized.width
        self.map = PrototypeMap(self.dim, name=f"{name}.contexts")
        self.rule: Generalisation = self.params.generalisation.build()
        self.memories: dict[int, PointMemory] = {}
        self.label: dict[int, int] = {}  # sensor prototype -> its fragment's context
        self.heir: dict[int, int] = {}  # prototype of a fragment split off -> context it left
        self.parts: list[set[int]] = []  # the sensor map's fragments, as last reported
        self.part_of: dict[int, int] = {}  # prototype -> index in parts
        self.signature: tuple[int, ...] | None = None  # of the sensor map at the last relabel
        self.below = ""  # the name of the sensor map
        self.firing = -1  # the context the next step uses (set on the way up)
        self._active = -1  # the context the last step used
        self._prev_eval = 0.0
        self.clock = 0

    def step(self, signal: Signal, rng: RandomStream) -> Signal:
        """Learn from a phase that ended, evaluate the sensor vector in the firing context."""
        fb, vs = signal.feedback, signal.percept.sensor
        misfit = self.sized.misfit(len(vs))
        if misfit is not None:
            raise ValidationError(f"levels.{self.name}: {misfit}")
        if fb.ended is not None and self._active in self.memories:
            self.memories[self._active].learn(vs, fb.value)
        if self.firing == -1:  # the first cycle: one context, before the map has a prototype
            self.firing = self._new_context(vs, None)
        ctx = self.firing
        self.clock += 1
        self.rule.touch(self.map, ctx, self.clock)
        memory = self.memories[ctx]
        memory.visit(vs)
        where, kind = self._where, self.evaluation_kind
        evaluation = finite_evaluation(memory.evaluate(self._evaluate, vs), where, kind, vs)
        signal.context = f"c{ctx}"
        signal.evaluation = evaluation
        signal.delta = evaluation - self._prev_eval if ctx == self._active else 0.0
        gradient = self._gradient  # computed once a cycle, however many levels read it
        rises(signal, lambda: finite_gradient(memory.gradient(gradient, vs), where, kind, vs))
        self._active, self._prev_eval = ctx, evaluation
        return signal

    def ascend(self, signal: Signal) -> None:
        """Read the sensor map's fragments; the firing prototype's names the next context."""
        report = signal.fragments
        if not isinstance(report, Fragments):
            raise ValidationError(
                f"levels.{self.name}: the level below reports no fragments of a sensor map; "
                "learned contexts need a learned-sensor level below with maps = \"one\""
            )
        if report.signature != self.signature:
            self._relabel(report.parts())
            self.signature = report.signature
            self.below = report.map
        ctx = self.label.get(report.firing)
        if ctx is None:
            ctx = self._claim(report.firing, signal.percept.sensor)
        if ctx != self.firing:
            if self.firing in self.map:
                self._transition(self.firing, ctx)
            self.firing = ctx

    def _relabel(self, parts: list[set[int]]) -> None:
        """Carry the contexts over to the map's new fragments (the rule of the module doc)."""
        label, heir = self.label, self.heir
        counts = [Counter(label[n] for n in part if n in label) for part in parts]
        pairs = sorted(((n, ctx, i) for i, c in enumerate(counts) for ctx, n in c.items()),
                       key=lambda t: (-t[0], t[1], t[2]))
        owner: dict[int, int] = {}
        taken: set[int] = set()
        for _, ctx, i in pairs:
            if i not in owner and ctx not in taken:
                owner[i] = ctx
                taken.add(ctx)
        new_label: dict[int, int] = {}
        new_heir: dict[int, int] = {}
        for i, part in enumerate(parts):
            if i in owner:
                new_label.update(dict.fromkeys(part, owner[i]))
                continue
            left = counts[i] + Counter(heir[n] for n in part if n in heir)
            if left:
                new_heir.update(dict.fromkeys(part, min(left, key=lambda k: (-left[k], k))))
        for ctx in set(label.values()) - taken:  # held a fragment, holds none now
            self._forget(ctx)
        self.label = new_label
        self.heir = {n: c for n, c in new_heir.items() if c in self.memories}
        self.parts = parts
        self.part_of = {n: i for i, part in enumerate(parts) for n in part}

    def _claim(self, firing: int, vs: Sequence[float]) -> int:
        """A context for the fragment of ``firing``, which has none: the first context while
        it holds no fragment, else a new one (a copy of the context it split from)."""
        part = self.parts[self.part_of[firing]] if firing in self.part_of else {firing}
        if self.firing in self.memories and self.firing not in set(self.label.values()):
            ctx = self.firing
        else:
            ctx = self._new_context(vs, self.memories.get(self.heir.get(firing, -1)))
        for n in part:
            self.label[n] = ctx
            self.heir.pop(n, None)
        return ctx

    def _new_context(self, vs: Sequence[float], parent: PointMemory | None) -> int:
        """A context node at ``vs`` (where it first fired), its points a copy of ``parent``'s."""
        node = self.map.add_node(list(map(float, vs)))
        self.memories[node] = (self._memory(parent.points, parent.values) if parent
                               else self._memory())
        return node

    def _memory(self, points: Sequence[Sequence[float]] = (), values: Sequence[float] = ()
                ) -> PointMemory:
        return PointMemory(self._readings, points, values)

    def _forget(self, ctx: int) -> None:
        """Drop context ``ctx``: its node, its points; its prototypes keep no label."""
        if ctx in self.map:
            self.map.remove_node(ctx)
        self.memories.pop(ctx, None)
        if self._active == ctx:  # the next step changes context (its delta is 0)
            self._active = -1

    def _transition(self, old: int, new: int) -> None:
        """Learn ``old -> new`` in the context map; contexts the generalisation prunes go."""
        self.map.transition(old, new)
        self.rule.touch(self.map, new, self.clock)
        gone = apply_prune(self.map, new, self.rule.prune(self.map, new, self.clock),
                           rule=self.rule)
        for ctx in gone:
            self.memories.pop(ctx, None)
        if gone:
            dropped = set(gone)
            self.label = {n: c for n, c in self.label.items() if c not in dropped}
            self.heir = {n: c for n, c in self.heir.items() if c not in dropped}

    def snapshot(self, detail: Detail = "all") -> LevelView:
        """The context map (abstract space), the firing context and each context's points."""
        firing = self._active if self._active in self.map else None
        view = map_view(self.map, "abstract", firing, wanted(detail, True))
        fields = tuple(
            FieldView(f"c{ctx}", tuple(m.points), tuple(m.values), self.evaluation_kind,
                      len(m.points))
            for ctx, m in self.memories.items()
        )
        context = f"c{self._active}" if self._active != -1 else None
        members: dict[int, list[int]] = {}
        if detail != "none":
            for node, ctx in sorted(self.label.items()):
                members.setdefault(ctx, []).append(node)
        parts = tuple((self.below, f"c{ctx}", tuple(nodes)) for ctx, nodes in members.items())
        return LevelView(self.name, "learned-contexts", (view,), self.map.name, context, fields,
                         parts)

    def state(self) -> dict[str, Any]:
        """The context map and its rule, each context's points, the fragments' labels."""
        return {
            "map": self.map.snapshot(),
            "rule": self.rule.state() if isinstance(self.rule, Stateful) else None,
            "memories": {str(ctx): m.state() for ctx, m in self.memories.items()},
            "label": {"nodes": list(self.label), "contexts": list(self.label.values())},
            "heir": {"nodes": list(self.heir), "contexts": list(self.heir.values())},
            "parts": [sorted(p) for p in self.parts],
            "signature": None if self.signature is None else list(self.signature),
            "below": self.below,
            "firing": self.firing,
            "active": self._active,
            "prev_eval": self._prev_eval,
            "clock": self.clock,
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`; every context named must be a node of the map."""
        self.map.restore(f.sub("map"))
        if isinstance(self.rule, Stateful):
            self.rule.restore(f.sub("rule"))
        memories = f.sub("memories")
        restored: dict[int, PointMemory] = {}
        for key in memories.data:
            if not key.isdigit() or int(key) not in self.map:
                raise CheckpointError(f"checkpoint {memories.where}: no context node {key!r}")
            m = restored[int(key)] = self._memory()
            m.restore(memories.sub(key), self.dim)
        self.memories = restored
        self.label, self.heir = self._pairs(f, "label"), self._pairs(f, "heir")
        raw = f.data.get("parts")
        if not isinstance(raw, list):
            raise CheckpointError(f"checkpoint {f.where}.parts: expected a list of fragments")
        self.parts = [set(Fields({"p": p}, f"{f.where}.parts").integers("p", lo=0))
                      for p in raw]
        self.part_of = {n: i for i, part in enumerate(self.parts) for n in part}
        self.signature = (tuple(f.integers("signature", 4, lo=0)) if f.given("signature")
                          else None)
        self.below = f.text("below")
        self.firing, self._active = f.integer("firing", -1), f.integer("active", -1)
        for key in ("firing", "active"):
            value = getattr(self, "firing" if key == "firing" else "_active")
            if value != -1 and value not in restored:
                raise CheckpointError(f"checkpoint {f.where}.{key}: no context {value}")
        self._prev_eval, self.clock = f.number("prev_eval"), f.integer("clock", 0)

    def _pairs(self, f: Fields, key: str) -> dict[int, int]:
        """A prototype -> context table of :meth:`state`; each context must be in the map."""
        sub = f.sub(key)
        nodes = sub.integers("nodes", lo=0)
        contexts = sub.integers("contexts", len(nodes), lo=0)
        if any(c not in self.map for c in contexts):
            raise CheckpointError(f"checkpoint {sub.where}.contexts: names a context not in "
                                  "the map")
        return dict(zip(nodes, contexts, strict=True))
