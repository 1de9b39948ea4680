"""Read the agent state of an older checkpoint format as this format's (nothing saved is lost).

Formats 1 and 2 saved the thesis agent as contexts owning sensor maps owning motor levels,
and the thesis generalisation's state on its map; format 3 saves a stack of levels by
name, each rule keeping its own state. The older agent was always the thesis stack, so
its state maps onto the levels ``context``, ``sensor`` and ``motor``.
"""

from __future__ import annotations

from typing import Any

from cogarch.core.errors import CheckpointError

__all__ = ["upgrade_agent"]


def upgrade_agent(agent: Any, where: str) -> Any:
    """The format 3 agent state of a format 1 or 2 ``agent`` (checked as it is read)."""
    if not isinstance(agent, dict) or not isinstance(agent.get("contexts"), dict):
        raise CheckpointError(f"checkpoint {where}: expected the contexts of the thesis agent")
    contexts: dict[str, Any] = {}
    cells: dict[str, Any] = {}
    maps: dict[str, Any] = {}
    for name, ctx in agent["contexts"].items():
        if not isinstance(ctx, dict) or not isinstance(ctx.get("motors"), dict):
            raise CheckpointError(f"checkpoint {where}.contexts.{name}: expected a context")
        contexts[name] = {"points": ctx.get("points"), "values": ctx.get("values")}
        cells[name] = {"firing": ctx.get("firing"), "map": ctx.get("sensors")}
        for node, motor in ctx["motors"].items():
            if not isinstance(motor, dict) or not isinstance(motor.get("map"), dict):
                raise CheckpointError(
                    f"checkpoint {where}.contexts.{name}.motors.{node}: expected a motor level"
                )
            maps[str(motor["map"].get("name"))] = _rules_own_state(motor)
    active = agent.get("context")
    return {
        "levels": {
            "context": {"contexts": contexts, "active": active,
                        "prev_eval": agent.get("prev_eval")},
            "sensor": {"cells": cells, "context": active, "firing": agent.get("firing")},
            "motor": {"maps": maps, "running": agent.get("motor")},
        }
    }


def _rules_own_state(motor: dict[str, Any]) -> dict[str, Any]:
    """The motor level's state with the generalisation's firing clocks and cache moved
    from its map (node attribute ``fired``, graph attribute ``pruned_at``) into the rule."""
    if "generalisation" in motor:
        return motor
    pmap = dict(motor["map"])
    link = dict(pmap.get("node_link") or {})
    nodes = [dict(n) for n in link.get("nodes", []) if isinstance(n, dict)]
    fired = [(n["id"], n.pop("fired")) for n in nodes if "fired" in n]
    graph = dict(link.get("graph") or {})
    pruned = graph.pop("pruned_at", None)
    link.update(nodes=nodes, graph=graph)
    pmap["node_link"] = link
    return {
        **motor,
        "map": pmap,
        "generalisation": {
            "fired_nodes": [node for node, _ in fired],
            "fired_clocks": [clock for _, clock in fired],
            "pruned_at": list(pruned) if pruned is not None else None,
        },
    }
