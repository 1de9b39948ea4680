"""Conformance checks for component authors, in the spirit of gymnasium's ``check_env``.

Each check drives a component through its protocol with seeded inputs and raises
``AssertionError`` with a message naming the component and what went wrong:
wrong types, outputs that are not finite, and runs that differ under the same seed.
Call them from a plugin's own tests::

    from cogarch.testing import check_rule
    def test_my_rule_conforms():
        check_rule(MyRule)
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cogarch.bodies.base import Pose
from cogarch.checkpoint import files
from cogarch.checkpoint.fields import Fields
from cogarch.errors import PluginError
from cogarch.level_conformance import check_level
from cogarch.maps import PrototypeMap
from cogarch.observer_conformance import check_observer
from cogarch.rules.decisions import (
    Fire,
    Grow,
    Merge,
    Remove,
    apply_prune,
    apply_release,
    apply_successor,
)
from cogarch.sensor_conformance import check_sensor
from cogarch.worlds.tasks import tasks_of

__all__ = ["check_body", "check_evaluation", "check_level", "check_observer", "check_rule",
           "check_sensor", "check_world"]

_ROLES = {
    "specialisation": ("successor",),
    "generalisation": ("prune", "touch"),
    "activation": ("fire",),
}


def _fresh(component: Any, members: Sequence[str]) -> Callable[[], Any]:
    """A maker of fresh copies: the factory itself, or deep copies of an instance."""
    if isinstance(component, type) or not all(hasattr(component, m) for m in members):
        if not callable(component):
            raise AssertionError(f"{component!r}: neither a component nor a factory of one")
        return component
    return lambda: copy.deepcopy(component)


def _name(component: Any) -> str:
    return getattr(component, "__name__", None) or type(component).__name__


def _finite(values: Any, what: str) -> None:
    arr = np.asarray(values, dtype=float)
    assert np.isfinite(arr).all(), f"{what} must be finite (got {arr.tolist()})"


def _role(component: Any, kind: str | None) -> str:
    if kind is not None:
        assert kind in _ROLES, f"kind must be one of {', '.join(_ROLES)} (got {kind!r})"
        return kind
    probe = component() if isinstance(component, type) else component
    for role, members in _ROLES.items():
        if all(callable(getattr(probe, m, None)) for m in members):
            return role
    raise AssertionError(
        f"{_name(component)}: implements none of the rule protocols "
        "(specialisation: successor; generalisation: prune and touch; activation: fire)"
    )


def check_rule(
    rule: Any, *, kind: str | None = None, dims: Sequence[int] = (2, 5), steps: int = 200,
    seed: int = 0,
) -> None:
    """Check a map rule (an instance, or a class / factory making one with no arguments).

    The role is taken from the methods it has unless ``kind`` names it. The rule is
    driven ``steps`` times on maps of each dimension in ``dims``, twice from fresh
    copies with the same seed; both runs must agree exactly. Its decisions are checked
    and applied as a level applies them, and it must leave the map unchanged. A rule
    with ``state()``/``restore()`` is driven a third time, handed over halfway to a
    fresh copy restored from its state as a checkpoint stores it; that run must agree too.
    An old-style rule (it changes the map itself) passes with a deprecation warning.
    """
    role = _role(rule, kind)
    make = _fresh(rule, _ROLES[role])
    drive = {"specialisation": _drive_specialisation, "generalisation": _drive_generalisation,
             "activation": _drive_activation}[role]
    name = _name(rule)
    for dim in dims:
        runs = []
        stateful = all(callable(getattr(make(), m, None)) for m in ("state", "restore"))
        for resumed in (False, False, True)[: 3 if stateful else 2]:
            rules = _Handover(make, steps // 2 if resumed else None, name)
            try:
                runs.append(drive(rules, dim, steps, seed, name))
            except AssertionError:
                raise
            except Exception as exc:
                raise AssertionError(
                    f"{name} ({role}, dim {dim}): raised {type(exc).__name__}: {exc}"
                ) from exc
        assert runs[0] == runs[1], (
            f"{name} ({role}, dim {dim}): two runs with seed {seed} differ; "
            "draw randomness only from what the rule is given"
        )
        assert runs[0] == runs[-1], (
            f"{name} ({role}, dim {dim}): a run handed over halfway to a copy restored from "
            "state() differs from a straight run; state() must hold everything the rule keeps"
        )


class _Handover:
    """The rule of a check's run: one from ``make``, replaced at call ``at`` by a restored copy."""

    def __init__(self, make: Callable[[], Any], at: int | None, name: str) -> None:
        self.rule, self._make, self._at, self._name, self._calls = make(), make, at, name, 0

    def __call__(self) -> Any:
        """The rule for the next call."""
        if self._calls == self._at:
            arrays: dict[str, np.ndarray] = {}
            try:
                text = json.dumps(files.encode(self.rule.state(), "rule", {}, arrays),
                                  allow_nan=False)
            except (TypeError, ValueError) as exc:
                raise AssertionError(
                    f"{self._name}: state() must give JSON data, numbers finite, arrays allowed "
                    f"({exc})"
                ) from exc
            fresh = self._make()
            fresh.restore(Fields(files.resolve(json.loads(text), "rule", {}, arrays), "rule"))
            self.rule = fresh
        self._calls += 1
        return self.rule


def _snapshot(pmap: PrototypeMap) -> tuple[Any, ...]:
    ids, vectors = pmap.vectors()
    _, origins = pmap.origins()
    edges = sorted((u, v, round(s, 12)) for u, v, s in pmap.graph.edges(data="s"))
    return tuple(ids), vectors.round(12).tolist(), origins.round(12).tolist(), edges


def _whole(pmap: PrototypeMap) -> tuple[Any, ...]:
    """Everything a rule could change in ``pmap``: to check that it changed nothing."""
    ids, vectors = pmap.vectors()
    _, origins = pmap.origins()
    return (ids, vectors.tolist(), origins.tolist(), list(pmap.graph.edges(data=True)),
            repr(list(pmap.graph.nodes(data=True))), repr(pmap.graph.graph), pmap.added)


def _drive_specialisation(
    rules: _Handover, dim: int, steps: int, seed: int, name: str
) -> list[Any]:
    rng = np.random.default_rng(seed)
    pmap = PrototypeMap(dim, name=f"check.{dim}d")
    active = pmap.add_node([0.0] * dim)
    trace: list[Any] = []
    where = f"{name} (specialisation, dim {dim})"
    for step in range(steps):
        before, whole = set(pmap), _whole(pmap)
        probe = tuple(rng.uniform(-1.0, 1.0, dim).tolist())
        rule = rules()
        out = rule.successor(pmap, active, probe)
        at = f"{where}, call {step}"
        if isinstance(out, Fire | Grow):
            _check_successor(out, pmap, active, dim, at)
            assert _whole(pmap) == whole, (
                f"{at}: successor() changed the map; return its decision and leave the map "
                "to the level"
            )
        else:
            _check_old_successor(out, pmap, active, before, at)
        node, created = apply_successor(pmap, active, out, rule=rule)
        for n in pmap:
            _finite(pmap.vector(n), f"{at}: vector of node {n}")
            _finite(pmap.origin(n), f"{at}: origin of node {n}")
        moved = (pmap.vector(node) + rng.uniform(-0.2, 0.2, dim)).clip(-1.0, 1.0)
        pmap.set_vector(node, moved)  # what optimisation does between switches
        active = int(node)
        trace.append((active, created))
    return [trace, _snapshot(pmap)]


def _check_successor(out: Fire | Grow, pmap: PrototypeMap, active: int, dim: int, at: str) -> None:
    """A decision names a node of the map other than ``active``, or gives finite vectors."""
    if isinstance(out, Fire):
        assert out.node in pmap, f"{at}: Fire({out.node}): node {out.node} is not in the map"
        assert out.node != active, (
            f"{at}: Fire({out.node}): an existing successor must differ from the active node"
        )
    vectors = {"origin": out.origin} if isinstance(out, Fire) else {
        "vector": out.vector, "origin": out.origin}
    for what, vector in vectors.items():
        if vector is not None:
            assert len(vector) == dim, (
                f"{at}: {type(out).__name__}'s {what} must have {dim} values (got {len(vector)})"
            )
            _finite(vector, f"{at}: {type(out).__name__}'s {what}")


def _check_old_successor(
    out: Any, pmap: PrototypeMap, active: int, before: set[int], at: str
) -> None:
    """An old-style ``(node, created)``: a new node connected from ``active``, or an old one."""
    assert isinstance(out, tuple) and len(out) == 2, (
        f"{at}: successor() must return Fire or Grow (got {out!r})"
    )
    node, created = out
    assert isinstance(created, bool), f"{at}: 'created' must be a bool (got {created!r})"
    assert isinstance(node, (int, np.integer)) and not isinstance(node, bool), (
        f"{at}: 'node' must be an int node id (got {node!r})"
    )
    node = int(node)
    assert node in pmap, f"{at}: returned node {node} is not in the map"
    assert active in pmap, f"{at}: the active node {active} was removed"
    if created:
        assert node not in before, f"{at}: created=True but node {node} already existed"
        assert pmap.state(active, node) is not None, (
            f"{at}: a new node must be connected from the active node {active}"
        )
    else:
        assert node in before, f"{at}: created=False but node {node} is new"
        assert node != active, (
            f"{at}: an existing successor must differ from the active node {active}"
        )


def _random_map(dim: int, size: int, rng: np.random.Generator) -> PrototypeMap:
    pmap = PrototypeMap(dim, name=f"check.{dim}d")
    nodes = [pmap.add_node(rng.uniform(-1.0, 1.0, dim).tolist()) for _ in range(size)]
    for _ in range(size * 2):
        u, v = rng.choice(nodes, 2, replace=False).tolist()
        pmap.transition(u, v)
    return pmap


def _drive_generalisation(
    rules: _Handover, dim: int, steps: int, seed: int, name: str
) -> list[Any]:
    rng = np.random.default_rng(seed)
    pmap = _random_map(dim, 12, rng)
    where = f"{name} (generalisation, dim {dim})"
    trace: list[Any] = []
    for clock in range(1, steps + 1):
        at = f"{where}, clock {clock}"
        if len(pmap) < 4 or rng.uniform() < 0.2:
            new = pmap.add_node(rng.uniform(-1.0, 1.0, dim).tolist())
            pmap.transition(next(iter(pmap)), new)
        nodes = list(pmap)
        active = nodes[int(rng.integers(len(nodes)))]
        if len(nodes) > 1 and rng.uniform() < 0.5:
            other = nodes[int(rng.integers(len(nodes)))]
            if other != active:
                pmap.transition(other, active)
        before, whole = set(pmap), _whole(pmap)
        rule = rules()
        rule.touch(pmap, active, clock)
        out = rule.prune(pmap, active, clock)
        if isinstance(out, Remove):
            assert _whole(pmap) == whole, (
                f"{at}: touch() or prune() changed the map; return Remove(ids) and leave "
                "removing them to the level"
            )
            assert active not in out.nodes, f"{at}: prune() would remove the active node {active}"
            unknown = sorted(set(out.nodes) - before)
            assert not unknown, f"{at}: Remove names nodes {unknown}, which are not in the map"
        else:
            _check_old_prune(out, pmap, active, before, at)
        removed = apply_prune(pmap, active, out, rule=rule)
        trace.append(sorted(int(n) for n in removed))
        if callable(getattr(rule, "release", None)) and rng.uniform() < 0.25:
            trace.append(_release(rule, pmap, active, clock, at))
    return [trace, _snapshot(pmap)]


def _release(rule: Any, pmap: PrototypeMap, active: int, clock: int, at: str) -> list[Any]:
    """Hand the map over: ``release`` must decide ``Merge`` or None and leave the map as it is."""
    before, whole = set(pmap), _whole(pmap)
    out = rule.release(pmap, active, clock)
    assert _whole(pmap) == whole, (
        f"{at}: release() changed the map; return Merge(into, vector, nodes) and leave "
        "folding to the level"
    )
    assert out is None or isinstance(out, Merge), (
        f"{at}: release() must return Merge or None (got {out!r})"
    )
    if out is not None:
        unknown = sorted({out.into, *out.nodes} - before)
        assert not unknown, f"{at}: Merge names nodes {unknown}, which are not in the map"
        assert out.into not in out.nodes, f"{at}: Merge would remove node {out.into}, its target"
        _finite(out.vector, f"{at}: Merge's vector")
    into = apply_release(pmap, active, out, rule=rule)
    return ["release", into, sorted(pmap)]


def _check_old_prune(
    out: Any, pmap: PrototypeMap, active: int, before: set[int], at: str
) -> None:
    """An old-style prune: it removed nodes itself, never ``active``, and lists exactly those."""
    assert isinstance(out, list), f"{at}: prune() must return Remove(ids) (got {out!r})"
    assert all(isinstance(n, (int, np.integer)) for n in out), (
        f"{at}: prune() must return node ids (got {out!r})"
    )
    assert active not in out and active in pmap, f"{at}: the active node was removed"
    assert set(out) <= before, f"{at}: prune() reports nodes that were not in the map"
    gone = before - set(pmap)
    assert gone == set(out), f"{at}: prune() returned {sorted(out)} but removed {sorted(gone)}"


def _drive_activation(rules: _Handover, dim: int, steps: int, seed: int, name: str) -> list[Any]:
    rng = np.random.default_rng(seed)
    pmap = _random_map(dim, 10, rng)
    where = f"{name} (activation, dim {dim})"
    trace = []
    for step in range(steps):
        x = tuple(rng.uniform(-1.0, 1.0, dim).tolist())
        node = rules().fire(pmap, x)
        at = f"{where}, call {step}"
        assert isinstance(node, (int, np.integer)) and not isinstance(node, bool), (
            f"{at}: fire() must return an int node id (got {node!r})"
        )
        assert node in pmap, f"{at}: fire() returned {node}, which is not in the map"
        trace.append(int(node))
    return [trace, _snapshot(pmap)]


def check_body(body: Any, *, cycles: int = 300, seed: int = 0) -> None:
    """Check a body (an instance, or a class / factory making one with no arguments).

    It must offer ``reset``, ``apply``, ``sense``, ``pose`` and a positive ``max_step``;
    from a reset it must report the reset pose, keep every sense and pose finite,
    travel at most ``max_step`` per cycle, and repeat itself exactly under one seed.
    """
    members = ("reset", "apply", "sense", "pose", "max_step")
    make = _fresh(body, members)
    name = _name(body)
    runs = []
    for _ in range(2):
        try:
            runs.append(_drive_body(make(), cycles, seed, name))
        except AssertionError:
            raise
        except Exception as exc:
            raise AssertionError(f"{name} (body): raised {type(exc).__name__}: {exc}") from exc
    assert runs[0] == runs[1], (
        f"{name} (body): two runs with seed {seed} and the same commands differ; "
        "all randomness must come from reset(seed, ...)"
    )


def _drive_body(body: Any, cycles: int, seed: int, name: str) -> list[Any]:
    for m in ("reset", "apply", "sense", "pose", "max_step"):
        assert hasattr(body, m), f"{name} (body): lacks '{m}' of the Body protocol"
    step = body.max_step
    assert isinstance(step, (int, float)) and math.isfinite(step) and step > 0, (
        f"{name} (body): max_step must be a positive finite number (got {step!r})"
    )
    rng = np.random.default_rng(seed)
    start = Pose(1.0, -2.0, 0.5)
    body.reset(seed, start)
    pose = tuple(body.pose)
    assert len(pose) == 3, f"{name} (body): pose must be (x, y, heading) (got {pose!r})"
    _finite(pose, f"{name} (body): pose after reset")
    assert math.dist(pose[:2], start[:2]) < 1e-6, (
        f"{name} (body): after reset(seed, {tuple(start)}) the pose is {pose}"
    )
    trace = []
    last = body.sense()
    for cycle in range(cycles):
        motor = rng.uniform(-1.0, 1.0, 2).tolist()
        body.apply(motor)
        sense = body.sense()
        at = f"{name} (body), cycle {cycle}"
        assert isinstance(sense, Sequence) and len(sense) >= 2, (
            f"{at}: sense() must return a sequence of at least (x, y) (got {sense!r})"
        )
        _finite(sense, f"{at}: sense()")
        pose = tuple(body.pose)
        _finite(pose, f"{at}: pose")
        moved = math.dist(pose[:2], tuple(last[:2])) if cycle else 0.0
        assert moved <= step * 1.05 + 1e-9, (
            f"{at}: moved {moved:.4g} in one cycle, more than max_step {step}"
        )
        last = sense
        trace.append(tuple(round(float(v), 9) for v in (*sense, *pose)))
    return trace


def check_world(world: Any) -> None:
    """Check a built world (an instance: ``MyWorld.from_mapping(table)``, not the class).

    Home, targets and radius must be finite; every task of the world (``explore`` and
    ``retreat`` for a world without ``tasks()``) needs a context of finite points with
    one value each; ``optimal_cycles`` must be finite and non-negative, and repeat
    itself; ``type(world).from_mapping(world.to_dict())`` must give an equal world; the
    tasks must start on their first name and give back their state.
    """
    if isinstance(world, type):
        raise AssertionError(
            f"{world.__name__} (world): check_world takes a built world, not its class; "
            f"pass {world.__name__}.from_mapping(table) with a [world] table"
        )
    name = type(world).__name__
    for m in ("home", "targets", "radius", "contexts", "optimal_cycles", "to_dict"):
        assert hasattr(world, m), f"{name} (world): lacks '{m}' of the World protocol"
    assert len(world.home) == 2, f"{name} (world): home must be (x, y) (got {world.home!r})"
    _finite(world.home, f"{name} (world): home")
    assert world.targets, f"{name} (world): needs at least one target"
    for i, t in enumerate(world.targets):
        _finite([t.x, t.y, t.value], f"{name} (world): target {i}")
    assert math.isfinite(world.radius) and world.radius > 0, (
        f"{name} (world): radius must be positive and finite (got {world.radius!r})"
    )
    try:
        tasks = tasks_of(world)
    except PluginError as exc:
        raise AssertionError(str(exc)) from None
    contexts = world.contexts()
    missing = [t for t in tasks.names if t not in contexts]
    assert not missing, (
        f"{name} (world): contexts() must include every task, {', '.join(tasks.names)} "
        f"(got {sorted(contexts)})"
    )
    for ctx, pair in contexts.items():
        points, values = pair
        assert len(points) == len(values) and points, (
            f"{name} (world): context {ctx!r} needs points with one value each"
        )
        _finite(points, f"{name} (world): points of context {ctx!r}")
        _finite(values, f"{name} (world): values of context {ctx!r}")
    assert contexts == world.contexts(), f"{name} (world): contexts() changed between calls"
    for start in (world.home, (world.targets[0].x, world.targets[0].y), (3.0, -4.0)):
        cycles = world.optimal_cycles(start, 0.1)
        assert isinstance(cycles, (int, float)) and math.isfinite(cycles) and cycles >= 0, (
            f"{name} (world): optimal_cycles({start}, 0.1) must be finite and >= 0 (got {cycles!r})"
        )
        assert cycles == world.optimal_cycles(start, 0.1), (
            f"{name} (world): optimal_cycles({start}, 0.1) changed between calls"
        )
    again = type(world).from_mapping(world.to_dict())
    assert again == world, (
        f"{name} (world): from_mapping(to_dict()) gives {again!r}, not the same world"
    )
    _check_tasks(world, tasks, name)


def _check_tasks(world: Any, tasks: Any, name: str) -> None:
    """Reset starts on the first task; phase ends are well formed; state survives JSON.

    The tasks are checked at home and at every target in turn, which takes the thesis's
    explore/retreat through both tasks; after each check a fresh copy restored from
    ``state()`` (through JSON, as a checkpoint stores it) must have the same task on.
    """
    tasks.reset()
    assert tasks.task == tasks.names[0], (
        f"{name} (world): after reset() the task is {tasks.task!r}, not the first of "
        f"{list(tasks.names)}"
    )
    places = [world.home, *((t.x, t.y) for t in world.targets)]
    for _ in range(2):
        for x, y in places:
            before = tasks.task
            end = tasks.check(Pose(float(x), float(y), 0.0))
            at = f"{name} (world): tasks.check at ({x:g}, {y:g}) during {before!r}"
            if end is not None:
                for m in ("task", "target", "value", "ends_iteration"):
                    assert hasattr(end, m), f"{at}: gave {end!r}, which lacks '{m}' of PhaseEnd"
                assert end.task == before, f"{at}: ended task {end.task!r}, not the one on"
                _finite([end.value], f"{at}: the value of the phase end")
            assert tasks.task in tasks.names, f"{at}: put on {tasks.task!r}, not one of its names"
            fresh = tasks_of(world)
            fresh.restore(Fields(json.loads(json.dumps(tasks.state())), "tasks"))
            assert fresh.task == tasks.task, (
                f"{at}: restore(state()) put on {fresh.task!r}, not {tasks.task!r}"
            )


def check_evaluation(evaluation: Any, *, dims: Sequence[int] = (2, 5), samples: int = 200,
                     seed: int = 0) -> None:
    """Check an evaluation component: ``f(vs, points, values) -> float`` and its ``gradient``.

    On ``samples`` seeded contexts of each dimension in ``dims`` (1 to 8 points within
    10 of the origin, values in [-1, 1], and ``vs`` anywhere near them, on a point too),
    ``f`` must give a finite number, the same for the same arguments, and leave them
    unchanged. A ``gradient`` attribute, if there is one, must give ``len(vs)`` finite
    numbers, the same for the same arguments, pointing where ``f`` rises (its central
    differences may not fall along it).
    """
    name = _name(evaluation)
    assert callable(evaluation), f"{name} (evaluation): must be callable as f(vs, points, values)"
    gradient = getattr(evaluation, "gradient", None)
    assert gradient is None or callable(gradient), (
        f"{name} (evaluation): its gradient attribute must be callable as "
        f"gradient(vs, points, values) (got {gradient!r})"
    )
    for dim in dims:
        rng = np.random.default_rng(seed)
        for sample in range(samples):
            count = int(rng.integers(1, 9))
            points = [tuple(rng.uniform(-10.0, 10.0, dim).tolist()) for _ in range(count)]
            values = rng.uniform(-1.0, 1.0, count).tolist()
            vs = points[0] if sample % 10 == 0 else tuple(rng.uniform(-12.0, 12.0, dim).tolist())
            at = f"{name} (evaluation, dim {dim}), sample {sample}"
            value = _evaluated(evaluation, vs, points, values, at)
            assert isinstance(value, (int, float, np.floating)) and not isinstance(value, bool), (
                f"{at}: f(vs, points, values) must return a number (got {value!r})"
            )
            _finite([value], f"{at}: f(vs, points, values)")
            again = _evaluated(evaluation, vs, points, values, at)
            assert again == value, (
                f"{at}: f gave {value!r}, then {again!r} for the same arguments; an "
                "evaluation depends on its arguments only"
            )
            if gradient is not None and sample % 10 != 0:  # not on a point, where f may kink
                _check_gradient(evaluation, gradient, vs, points, values, at)


def _evaluated(f: Callable[..., Any], vs: Sequence[float], points: list[tuple[float, ...]],
               values: list[float], at: str, what: str = "f") -> Any:
    """``f(vs, points, values)``, failing if it raises or changes its arguments."""
    args = (list(vs), [tuple(p) for p in points], list(values))
    try:
        out = f(*args)
    except Exception as exc:
        raise AssertionError(f"{at}: {what} raised {type(exc).__name__}: {exc}") from exc
    assert args == (list(vs), points, values), (
        f"{at}: {what} changed its arguments (vs, points or values); leave them as given"
    )
    return out


def _check_gradient(f: Callable[..., Any], gradient: Callable[..., Any], vs: Sequence[float],
                    points: list[tuple[float, ...]], values: list[float], at: str) -> None:
    """``gradient`` at ``vs``: finite, repeatable, of ``len(vs)``, never pointing downhill."""
    grad = _evaluated(gradient, vs, points, values, at, "gradient")
    assert isinstance(grad, Sequence | np.ndarray) and len(grad) == len(vs), (
        f"{at}: gradient(vs, points, values) must give {len(vs)} numbers (got {grad!r})"
    )
    _finite(grad, f"{at}: gradient(vs, points, values)")
    again = _evaluated(gradient, vs, points, values, at, "gradient")
    assert list(again) == list(grad), f"{at}: gradient changed for the same arguments"
    g = np.asarray(grad, dtype=float)
    norm = float(np.linalg.norm(g))
    if norm == 0.0:
        return
    h = 1e-4 * max(1.0, float(np.abs(vs).max()))
    up = float(f(list(np.asarray(vs) + h * g / norm), points, values))
    down = float(f(list(np.asarray(vs) - h * g / norm), points, values))
    assert up >= down - 1e-9 * max(1.0, abs(up)), (
        f"{at}: gradient {g.tolist()} points where f falls (f {down!r} behind, {up!r} ahead); "
        "it must point where the evaluation rises"
    )
