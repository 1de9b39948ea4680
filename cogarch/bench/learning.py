"""``cogarch bench learning``: the agent beside reference controllers, same world and seeds."""

from __future__ import annotations

import contextlib
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cogarch.bench.baselines import OracleController, RandomController, misfit
from cogarch.bench.level_watch import LevelWatch, purity
from cogarch.compose.build import build_agent, build_body, build_sensed_body
from cogarch.compose.config import AgentConfig, parse_override
from cogarch.compose.observer_config import build_observers
from cogarch.compose.session import prepare_config
from cogarch.core.errors import ConfigError, ValidationError
from cogarch.core.rng import RandomStream
from cogarch.run import metrics
from cogarch.run.metrics import THESIS_TABLE3
from cogarch.run.observers import Observer, RunSetup
from cogarch.run.runner import Runner, RunResult
from cogarch.worlds.facts import facts_of

__all__ = ["BASELINES", "THESIS_TABLE3", "learning_benchmark", "figures", "text_report"]

BASELINES = ("random", "frozen", "oracle")

_FITTED = {"random": RandomController, "oracle": OracleController}
"""Baselines that fit only some bodies (their ``drives``); the agent and frozen fit any."""


def _controller(kind: str, config: AgentConfig, rng: RandomStream, body: Any) -> Any:
    if kind == "agent":
        return build_agent(config, rng)
    if kind == "frozen":
        return build_agent(config, rng, frozen=True)
    if kind == "random":
        return RandomController(rng)
    if kind == "oracle":
        return OracleController(config.world, body)
    raise ValidationError(
        f"--baselines: unknown controller {kind!r} (known: {', '.join(BASELINES)})"
    )


def run_controller(
    kind: str, config: AgentConfig, seed: int, iterations: int, max_cycles: int | None = None,
    observers: Sequence[Observer] = (),
) -> RunResult:
    """One seed of one controller on ``config``'s world and body (cap: the file's, or given)."""
    rng = RandomStream(seed)
    body = build_sensed_body(config, rng, sensors=kind != "oracle")  # the oracle knows its pose
    controller = _controller(kind, config, rng, body)
    cap = config.run.max_cycles if max_cycles is None else max_cycles
    runner = Runner(controller, body, config.world, rng, observers, max_cycles=cap)
    return runner.run(iterations)


def level_figures(watches: Sequence[LevelWatch]) -> dict[str, Any]:
    """The agent's levels over seeds: which learn, sensor prototypes, contexts, their purity."""
    learns: dict[str, dict[str, Any]] = {}
    for w in watches:
        for row in w.levels:
            seen = learns.setdefault(row["name"], {**row, "learns": False})
            seen["learns"] = seen["learns"] or row["learns"]
    purities = [p for w in watches if (p := purity(w.pairs)) is not None]
    return {
        "levels": list(learns.values()),
        "evaluation_supplied": any(w.supplied for w in watches),
        "sensor_nodes_median": metrics.median([w.sensor_nodes for w in watches]),
        "contexts_median": metrics.median([w.contexts for w in watches]),
        "context_purity_last10": round(statistics.median(purities), 4) if purities else None,
    }


def figures(results: Sequence[RunResult], iterations: int) -> dict[str, Any]:
    """The benchmark's figures over seeds (docs/results.md; windows from cogarch.run.metrics)."""
    first_w, last_w, late_w = metrics.first10(iterations), metrics.last10(iterations), \
        metrics.late(iterations)
    assert first_w is not None and last_w is not None and late_w is not None  # iterations >= 1
    runs: list[dict[str, Any]] = []
    effs: list[float] = []
    totals: list[float] = []
    first: list[int] = []
    final: list[int] = []
    spikes: list[int] = []
    green: list[bool] = []
    for r in results:
        cycles = [it.cycles for it in r.iterations]
        optimal = [it.optimal_cycles for it in r.iterations]
        runs.append(
            {
                "seed": r.seed,
                "completed": r.completed,
                "iterations": len(cycles),
                "cycles": cycles,
                "optimal": [round(o, 2) for o in optimal],
                "total_cycles": r.cycles,
                "motor_nodes": r.iterations[-1].motor_nodes if r.iterations else 0,
                "wall_s": round(r.wall_s, 3),
            }
        )
        first += first_w.of(cycles)
        tail = last_w.of(r.iterations)
        final += [it.cycles for it in tail]
        spikes += late_w.of(cycles)
        green += [it.target_value > 0 for it in tail]
        effs.append(metrics.path_efficiency(r.iterations, last_w) or 0.0)
        totals.append(metrics.total_efficiency(r.iterations, r.cycles) or 0.0)
    f10, l10 = metrics.median(first), metrics.median(final)
    ratio, why = metrics.learning_ratio(f10, l10, iterations)
    wall = sum(r.wall_s for r in results)
    return {
        "runs": runs,
        "seeds_completed": sum(r.completed for r in results),
        "iteration1_median": metrics.median([run["cycles"][0] for run in runs if run["cycles"]]),
        "first10_median": f10,
        "last10_median": l10,
        "learning_ratio": ratio,
        "path_efficiency_last10": round(statistics.median(effs), 4),
        "spike_ratio": round(max(spikes) / statistics.median(spikes), 2) if spikes else None,
        "green_fraction_last10": round(sum(green) / len(green), 3) if green else 0.0,
        "total_efficiency": round(statistics.median(totals), 5),
        "motor_nodes_median": metrics.median([run["motor_nodes"] for run in runs]),
        "cycles_per_s": round(sum(r.cycles for r in results) / wall) if wall else None,
        "notes": {"learning_ratio": why} if why else {},
    }


def _refuse_seed(overrides: Sequence[str]) -> None:
    """A ``--set`` of ``run.seed``, which the benchmark's seeds 0..N-1 would silently replace."""
    for assignment in overrides:
        key, value = parse_override(assignment)
        if key == "run.seed" or (key == "run" and isinstance(value, dict) and "seed" in value):
            raise ConfigError(
                f"run.seed: the benchmark runs seeds 0..N-1 (--seeds), so --set "
                f"{assignment} would be ignored; leave it out"
            )


def learning_benchmark(
    agent_file: str | Path | None = None,
    *,
    body: str | None = None,
    overrides: Sequence[str] = (),
    seeds: int = 5,
    iterations: int = 50,
    world: str | Path | None = None,
    baselines: Sequence[str] = BASELINES,
    max_cycles: int | None = None,
    baseline_cycles: int | None = None,
    progress: bool = False,
) -> dict[str, Any]:
    """Run the agent and each baseline on seeds ``0..seeds-1``; return one report dict.

    Each run of the agent has the agent file's ``observers`` (the baselines, other
    controllers, have none); one that writes into a run folder is refused, as by
    ``cogarch run`` without ``--out``.

    Baselines are capped at ``baseline_cycles`` (default: the agent's cap). A baseline
    that does not fit the body (the oracle steers wheels) is skipped, and ``skipped``
    says why. With ``progress``, one line per controller and seed goes to stderr as
    each finishes.
    """
    _refuse_seed(overrides)
    config = prepare_config(
        agent_file, body=body, overrides=overrides, world=world, max_cycles=max_cycles,
        iterations=iterations,  # a --set run.iterations that disagrees is refused
    )
    for kind in baselines:
        if kind not in BASELINES:
            raise ValidationError(
                f"--baselines: unknown controller {kind!r} (known: {', '.join(BASELINES)})"
            )
    probe = build_body(config.body, config.body_params, config.sensor_offset)
    skipped = {
        kind: f"skipped: {why}"
        for kind in baselines
        if kind in _FITTED and (why := misfit(_FITTED[kind], probe)) is not None
    }
    for kind, note in skipped.items():
        _say(progress, f"{kind}: {note}")
    started = time.perf_counter()

    capped = config.run.max_cycles if baseline_cycles is None else baseline_cycles

    last = metrics.last10(iterations)
    assert last is not None  # iterations >= 1
    watches: list[LevelWatch] = []

    def run_all(kind: str) -> dict[str, Any]:
        results = []
        for seed in range(seeds):
            cap = None if kind == "agent" else capped
            seen = [LevelWatch((last.start, last.stop))] if kind == "agent" else []
            watches.extend(seen)
            with contextlib.ExitStack() as stack:
                chosen = _file_observers(config, iterations, stack) if kind == "agent" else []
                results.append(
                    r := run_controller(kind, config, seed, iterations, cap, [*seen, *chosen])
                )
            end = "" if r.completed else f", {r.stopped}"
            _say(
                progress,
                f"{kind} seed {seed}: {len(r.iterations)} iterations, {r.cycles:,} cycles, "
                f"{r.wall_s:.1f} s{end}",
            )
        return figures(results, iterations)

    report = {
        "source": config.source,
        "body": config.body,
        "seeds": seeds,
        "iterations": iterations,
        "max_cycles": config.run.max_cycles,
        "baseline_max_cycles": capped,
        "windows": _windows(iterations),
        "task_visible": facts_of(config.world).task_visible,
        **run_all("agent"),
        **level_figures(watches),
        "baselines": {kind: run_all(kind) for kind in baselines if kind not in skipped},
        "skipped": skipped,
        "thesis_table3": THESIS_TABLE3,
    }
    report["wall_s"] = round(time.perf_counter() - started, 1)
    return report


def _file_observers(
    config: AgentConfig, iterations: int, stack: contextlib.ExitStack
) -> list[Observer]:
    """The agent file's ``observers``, built for one run as ``cogarch run`` without ``--out``."""
    try:
        return build_observers(config.observers, RunSetup(iterations), stack)
    except ConfigError as exc:  # one that writes into the run folder: the benchmark has none
        raise ConfigError(f"{exc} (bench learning writes no run folder; use cogarch run "
                          "--out DIR)") from None


def _windows(iterations: int) -> dict[str, str]:
    """Which iterations the ``first10``, ``last10`` and spike figures cover."""
    spans = (metrics.first10(iterations), metrics.last10(iterations), metrics.late(iterations))
    return {
        name: w.span for name, w in zip(("first10", "last10", "spike"), spans, strict=True) if w
    }


def _say(progress: bool, text: str) -> None:
    if progress:
        print(text, file=sys.stderr, flush=True)


def text_report(report: dict[str, Any]) -> str:
    """A short table of the headline figures, agent and baselines."""
    keys = (
        "seeds_completed",
        "iteration1_median",
        "first10_median",
        "last10_median",
        "learning_ratio",
        "path_efficiency_last10",
        "total_efficiency",
        "spike_ratio",
        "green_fraction_last10",
        "motor_nodes_median",
        "cycles_per_s",
    )
    columns = {"agent": report, **report["baselines"]}
    lines = [
        f"{report['source']}, body {report['body']}, {report['seeds']} seeds x "
        f"{report['iterations']} iterations ({report['wall_s']} s)"
    ]
    lines.append(f"{'':24s}" + "".join(f"{name:>12s}" for name in columns))
    for key in keys:
        lines.append(f"{key:24s}" + "".join(f"{_fmt(c.get(key)):>12s}" for c in columns.values()))
    w = report["windows"]
    lines.append(
        f"first10 = iterations {w['first10']}, last10 = iterations {w['last10']}, "
        f"spike_ratio over {w['spike']}"
    )
    for name, column in columns.items():
        lines += [f"{name} {key}: {why}" for key, why in column["notes"].items()]
    lines += [f"{name}: {note}" for name, note in report["skipped"].items()]
    if report.get("levels"):
        stack = ", ".join(
            f"{lv['name']} ({lv['kind']}{', learns' if lv['learns'] else ''})"
            for lv in report["levels"]
        )
        lines.append(f"levels: {stack}")
        lines.append(
            f"task {'visible' if report['task_visible'] else 'hidden'}, evaluation "
            f"{'supplied' if report['evaluation_supplied'] else 'learned'}; sensor prototypes "
            f"{_fmt(report['sensor_nodes_median'])}, contexts {_fmt(report['contexts_median'])}, "
            f"context purity 41-50 {_fmt(report['context_purity_last10'])} (medians)"
        )
    t = report["thesis_table3"]
    lines.append(
        f"thesis Table 3: first iteration mean {t['first_iteration_mean']}, "
        f"median 1-10 {t['first10_median']}, median 41-50 {t['last10_median']}"
    )
    return "\n".join(lines)


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
