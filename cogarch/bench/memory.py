"""Memory on long runs: RSS, replay size and output time of a long run with every ``--out`` file.

The default agent runs on the kinematic body up to a cycle cap, watched by the same
observers as ``cogarch run --out`` (the replay recorder and the pictures), and then
writes every output into a temporary folder. RSS is sampled every tenth of the run,
both as the process's maximum so far (``getrusage``) and as its current size
(``/proc/self/statm``), so growth with the run's length shows apart from start-up.
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.compose.session import summarise, write_outputs
from cogarch.run.observers import Observer
from cogarch.run.runner import motor_nodes_of
from cogarch.viz.outputs import run_outputs

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, End

__all__ = ["memory_benchmark", "text_report", "TARGETS"]

TARGETS = {"rss_growth_mb": 25.0, "replay_bytes": 20_000_000, "outputs_s": 30.0}
"""Upper bounds the figures should stay under (issue 12: memory on long runs)."""

_PAGE = os.sysconf("SC_PAGE_SIZE")


def max_rss_mb() -> float:
    """The process's largest resident set so far, in MB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def current_rss_mb() -> float:
    """The process's resident set now, in MB (``/proc/self/statm``; max RSS where absent)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * _PAGE / 2**20
    except OSError:
        return max_rss_mb()


class _RssSampler(Observer):
    """Samples max and current RSS every ``every`` cycles; notes when the run's end begins."""

    def __init__(self, every: int) -> None:
        self.every = every
        self.rows: list[dict[str, float]] = []
        self.ended_at = 0.0

    def on_cycle(self, cycle: Cycle) -> None:
        if cycle.cycle % self.every == 0:
            self._sample(cycle.cycle)

    def on_end(self, end: End) -> None:
        if not self.rows or self.rows[-1]["cycle"] != end.cycle:
            self._sample(end.cycle)
        self.ended_at = time.perf_counter()

    def _sample(self, cycle: int) -> None:
        self.rows.append({"cycle": cycle, "max_rss_mb": round(max_rss_mb(), 1),
                          "rss_mb": round(current_rss_mb(), 1)})


def memory_benchmark(cycles: int = 1_000_000, seed: int = 0) -> dict[str, Any]:
    """Run the default agent on the kinematic body for ``cycles`` cycles with every output."""
    overrides = ['body.kind="kinematic"', "run.iterations=1000000",
                 f"run.max_cycles={cycles}", f"run.seed={seed}"]
    config = load_config(None, overrides)
    every = max(1, cycles // 10)
    sampler = _RssSampler(every)
    start_rss = max_rss_mb()
    with tempfile.TemporaryDirectory(prefix="cogarch-bench-memory-") as tmp:
        out = Path(tmp)
        runner = build_runner(config, observers=[sampler, *run_outputs(out)])
        started = time.perf_counter()
        result = runner.run(config.run.iterations)
        summary = summarise(config, result, out, motor_nodes_of(runner.controller))
        write_outputs(out, result, summary)
        done = time.perf_counter()
        sizes = {p.name: p.stat().st_size for p in sorted(out.iterdir()) if p.is_file()}
    early, late = sampler.rows[0], sampler.rows[-1]
    report: dict[str, Any] = {
        "cycles": result.cycles,
        "iterations_done": len(result.iterations),
        "motor_nodes": summary.motor_nodes,
        "run_s": round(sampler.ended_at - started, 1),
        "outputs_s": round(done - sampler.ended_at, 2),
        "wall_s": round(done - started, 2),
        "rss_kind": "max RSS so far (getrusage ru_maxrss)",
        "early_cycle": early["cycle"],
        "rss_mb_100k": early["max_rss_mb"],
        "rss_mb_1m": late["max_rss_mb"],
        "rss_growth_mb": round(late["max_rss_mb"] - early["max_rss_mb"], 1),
        "current_rss_mb_100k": early["rss_mb"],
        "current_rss_mb_1m": late["rss_mb"],
        "start_rss_mb": round(start_rss, 1),
        "peak_rss_mb": round(max_rss_mb(), 1),
        "replay_bytes": sizes.get("replay.html", 0),
        "output_bytes": sizes,
        "rss_by_cycle": sampler.rows,
        "targets": dict(TARGETS),
    }
    report["meets_targets"] = all(report[k] <= bound for k, bound in TARGETS.items())
    return report


def text_report(report: dict[str, Any]) -> str:
    """A few lines for a terminal."""
    return "\n".join([
        f"{report['cycles']:,} cycles, {report['iterations_done']} iterations, "
        f"{report['motor_nodes']} motor nodes: run {report['run_s']} s, "
        f"outputs {report['outputs_s']} s",
        f"max RSS {report['rss_mb_100k']} MB at cycle {report['early_cycle']:,}, "
        f"{report['rss_mb_1m']} MB at the end (growth {report['rss_growth_mb']} MB); "
        f"current RSS {report['current_rss_mb_100k']} -> {report['current_rss_mb_1m']} MB; "
        f"peak with outputs {report['peak_rss_mb']} MB",
        f"replay.html {report['replay_bytes']:,} bytes",
        f"targets {report['targets']}: {'met' if report['meets_targets'] else 'NOT met'}",
    ])
