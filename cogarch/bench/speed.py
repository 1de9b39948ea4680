"""Simulation speed: control cycles per second of each body alone and under the agent.

Each body first runs the thesis agent once while its commands are recorded; then, in
interleaved rounds, six things are timed: the body alone replaying the recorded
commands, the full agent loop (a fresh agent each round, so every round repeats
the same deterministic run), and the DART agent loop in the thesis arena walled and with
looks, without and with a body that also reads 16 range rays and 16 beacon bins per look
(what the walls and the senses cost). Medians over rounds are reported with their
spread, because shared machines vary by up to 2x between runs but much less within one.
"""

from __future__ import annotations

import resource
import statistics
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from cogarch.bodies.base import CYCLE_SECONDS, Pose
from cogarch.compose.build import build_body, build_runner
from cogarch.compose.config import AgentConfig, load_config
from cogarch.run.observers import Observer

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, Start

__all__ = ["speed_benchmark", "text_report", "THESIS_STEPS_PER_S"]

THESIS_STEPS_PER_S = 16_000
"""Control steps per second of the thesis's Simbad simulator with its agent."""

TARGETS = {"dart_ratio": 0.7, "senses_ratio": 0.7, "kinematic_agent_cps": 16_000,
           "viewer_ratio": 0.5}
"""What the figures should reach: agent overhead on DART, what the senses may cost it, and the
thesis simulator's speed."""

_KEYS = ("dart_physics_cps", "dart_agent_cps", "dart_walled_agent_cps", "dart_senses_agent_cps",
         "kinematic_physics_cps", "kinematic_agent_cps")

WALLED = (
    "world.bounded=true",
    'world.home_look="white"',
    "world.targets=["
    '{at = [6.0, 6.0], value = -1.0, look = "red"}, '
    '{at = [-6.0, 6.0], value = 1.0, look = "blue"}, '
    '{at = [-6.0, -6.0], value = 1.0, look = "blue"}, '
    '{at = [6.0, -6.0], value = -1.0, look = "red"}, '
    '{at = [0.0, 8.0], value = 1.0, look = "blue"}]',
)
"""The thesis arena walled and with looks (examples/world-looks.toml)."""

SENSES = (
    'body.sensors=[{kind = "position"}, {kind = "range", rays = 16, max_range = 5.0}, '
    '{kind = "beacons", bins = 16, max_range = 20.0}]',
    *WALLED,
)
"""The thesis agent's position, 16 range rays and 16 beacon bins for each of three looks, in
the walled arena with looks."""


class _CommandRecorder(Observer):
    """Keeps the start pose and every motor command of a run."""

    def __init__(self) -> None:
        self.start = Pose(0.0, 0.0, 0.0)
        self.commands: list[tuple[float, ...]] = []

    def on_start(self, start: Start) -> None:
        self.start = start.pose
        self.commands = []

    def on_cycle(self, cycle: Cycle) -> None:
        self.commands.append(tuple(cycle.motor))


def _config(kind: str, cycles: int, seed: int, senses: tuple[str, ...] = ()) -> AgentConfig:
    overrides = [f'body.kind="{kind}"', f"run.max_cycles={cycles}", f"run.seed={seed}", *senses]
    return load_config(None, overrides)


def _agent_timer(config: AgentConfig, body: Any | None) -> Callable[[], float]:
    """Cycles per second of one full agent run of ``config`` on ``body`` (None: the body
    ``config`` declares, with its sensors, built afresh)."""

    def measure() -> float:
        runner = build_runner(config, body=body)
        result = runner.run(config.run.max_cycles)  # stops at the cycle cap
        return result.cycles / result.wall_s

    return measure


def _physics_timer(body: Any, seed: int, recorder: _CommandRecorder) -> Callable[[], float]:
    """Cycles per second of ``body`` alone replaying the recorded commands."""

    def measure() -> float:
        body.reset(seed, recorder.start)
        apply = body.apply
        started = time.perf_counter()
        for motor in recorder.commands:
            apply(motor)
        return len(recorder.commands) / (time.perf_counter() - started)

    return measure


def speed_benchmark(cycles: int = 10_000, repeats: int = 5, seed: int = 0) -> dict[str, Any]:
    """Median cycles/s of DART and kinematic bodies alone and under the agent, interleaved."""
    timers: dict[str, Callable[[], float]] = {}
    setup: dict[str, Any] = {}
    for kind in ("dart", "kinematic"):
        config = _config(kind, cycles, seed)
        body = build_body(kind, config.body_params)
        recorder = _CommandRecorder()
        build_runner(config, body=body, observers=[recorder]).run(cycles)
        timers[f"{kind}_physics_cps"] = _physics_timer(body, seed, recorder)
        timers[f"{kind}_agent_cps"] = _agent_timer(config, body)
        if kind == "dart":
            p = body.params  # type: ignore[attr-defined]  # the DART body's parameters
            setup = {"substeps": p.substeps, "time_step": p.time_step, "detector": p.detector}
            for key, extra in (("dart_walled_agent_cps", WALLED),
                               ("dart_senses_agent_cps", SENSES)):
                timers[key] = _agent_timer(_config(kind, cycles, seed, extra), None)
    rounds: dict[str, list[float]] = {key: [] for key in _KEYS}
    for r in range(repeats):
        order = _KEYS if r % 2 == 0 else _KEYS[::-1]
        for key in order:
            rounds[key].append(timers[key]())
    medians = {key: statistics.median(values) for key, values in rounds.items()}
    spread = {
        key: round((max(values) - min(values)) / medians[key], 3) for key, values in rounds.items()
    }
    report: dict[str, Any] = {key: round(medians[key]) for key in _KEYS}
    report["dart_ratio"] = round(medians["dart_agent_cps"] / medians["dart_physics_cps"], 3)
    report["senses_ratio"] = round(medians["dart_senses_agent_cps"] / medians["dart_agent_cps"], 3)
    report["walls_ratio"] = round(medians["dart_walled_agent_cps"] / medians["dart_agent_cps"], 3)
    report["kinematic_ratio"] = round(
        medians["kinematic_agent_cps"] / medians["kinematic_physics_cps"], 3
    )
    report["sim_s_per_wall_s"] = round(medians["dart_agent_cps"] * CYCLE_SECONDS, 1)
    report["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    report["noise"] = max(spread.values())
    report["spread"] = spread
    report["rounds"] = {key: [round(v) for v in values] for key, values in rounds.items()}
    report["cycles"] = cycles
    report["repeats"] = repeats
    report["dart"] = setup
    report["thesis_steps_per_s"] = THESIS_STEPS_PER_S
    from cogarch.bench.viewer import viewer_speed  # the only bench part that needs meshcat

    report.update(viewer_speed(max(cycles, 20_000), repeats))
    report["targets"] = dict(TARGETS)
    report["meets_targets"] = all(report[key] >= bound for key, bound in TARGETS.items())
    return report


def text_report(report: dict[str, Any]) -> str:
    """A few lines for a terminal."""
    d = report["dart"]
    lines = [
        f"{report['cycles']} cycles x {report['repeats']} interleaved rounds (medians); "
        f"DART {d['substeps']} x {d['time_step']} s per cycle, {d['detector']} detector",
        f"DART:      physics {report['dart_physics_cps']:>8,} cycles/s, "
        f"agent {report['dart_agent_cps']:>8,} cycles/s, ratio {report['dart_ratio']}",
        f"DART in the walled arena with looks: agent {report['dart_walled_agent_cps']:>8,} "
        f"cycles/s, ratio {report['walls_ratio']}; with 16 range rays and 16 beacon bins per "
        f"look too: {report['dart_senses_agent_cps']:>8,} cycles/s, ratio "
        f"{report['senses_ratio']} (both to the agent above)",
        f"kinematic: physics {report['kinematic_physics_cps']:>8,} cycles/s, "
        f"agent {report['kinematic_agent_cps']:>8,} cycles/s, ratio {report['kinematic_ratio']}",
        f"DART agent runs {report['sim_s_per_wall_s']} simulated s per wall s; "
        f"thesis simulator ~{report['thesis_steps_per_s']:,} steps/s",
        f"noise (largest spread between rounds / median): {report['noise']}; "
        f"peak RSS {report['peak_rss_mb']} MB",
        f"live viewer (no browser): agent {report['viewer_agent_cps']:,} cycles/s, "
        f"ratio {report['viewer_ratio']} to the same run without it",
        f"targets {report['targets']}: {'met' if report['meets_targets'] else 'NOT met'}",
    ]
    return "\n".join(lines)
