"""The live viewer's cost: cycles/s of the full agent with and without it (no browser)."""

from __future__ import annotations

import statistics
from typing import Any

from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.run.observers import Observer
from cogarch.viz.live import live_viewer

__all__ = ["viewer_speed"]


def viewer_speed(cycles: int = 20_000, repeats: int = 3, body: str = "kinematic") -> dict[str, Any]:
    """Cycles/s of the full agent with and without the live viewer attached, interleaved."""
    config = load_config(None, [f'body.kind="{body}"', f"run.max_cycles={cycles}"])

    def measure(observers: list[Observer]) -> float:
        result = build_runner(config, observers=observers).run(config.run.max_cycles)
        return result.cycles / result.wall_s

    plain: list[float] = []
    viewed: list[float] = []
    publishes = 0
    with live_viewer() as viewer:
        for r in range(repeats):
            for kind in (("plain", "viewed") if r % 2 == 0 else ("viewed", "plain")):
                if kind == "plain":
                    plain.append(measure([]))
                else:
                    viewed.append(measure([viewer]))
                    publishes += viewer.publishes
                    viewer.publishes = 0
    agent, with_viewer = statistics.median(plain), statistics.median(viewed)
    return {
        "viewer_agent_cps": round(with_viewer),
        "viewer_plain_agent_cps": round(agent),
        "viewer_ratio": round(with_viewer / agent, 3),
        "viewer_publishes_per_run": round(publishes / repeats, 1),
        "viewer_cycles": cycles,
        "viewer_body": body,
    }
