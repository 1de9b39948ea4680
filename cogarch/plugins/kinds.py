"""The component kinds: each one's entry-point group, protocol members and how it is selected."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["KINDS", "Kind"]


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
    ``kind`` names it (``{role}``: the level class's ``role``; ``levels.*.<kind>``: the
    table of that name in the first of the default agent's levels that has one, so a
    component goes where its kind stands in the agent, not where a table says); empty for
    commands.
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
            select="levels.*.specialisation",
        ),
        Kind(
            "generalisation",
            "map rule that removes nodes: prune(pmap, active, clock), touch(pmap, node, clock)",
            members=("prune", "touch"),
            family="rule",
            smoke=True,
            select="levels.*.generalisation",
        ),
        Kind(
            "activation",
            "map rule that picks the firing node for an input: fire(pmap, x)",
            members=("fire",),
            family="rule",
            smoke=True,
            select="levels.*.activation",
        ),
        Kind(
            "evaluation",
            "function scoring a sensor vector from evaluated points",
            "function",
            select="levels.*.evaluation",
        ),
        Kind(
            "exploration",
            "function adding noise growing as evaluation falls",
            "function",
            select="levels.*.exploration",
        ),
        Kind(
            "optimiser",
            "function moving a stored prototype given the executed one",
            "function",
            select="levels.*.optimiser",
        ),
        Kind(
            "lag",
            "what a motor map does about actuators that lag its commands: toward, settled, "
            "holds, searches",
            members=("toward", "settled", "holds", "searches"),
            smoke=True,
            select="levels.*.lag",
            default="thesis",
        ),
        Kind(
            "gain",
            "how far the optimiser moves a prototype for a cycle's outcome: gain(change, "
            "smoothed, fac)",
            members=("gain",),
            smoke=True,
            select="levels.*.gain",
            default="thesis",
        ),
        Kind(
            "route",
            "where a thing seen lies for the evaluation: fit(sensors, where), way(seen, "
            "percept, heading)",
            members=("fit", "way", "state", "restore"),
            smoke=True,
            select="levels.context.route",
            default="straight",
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
