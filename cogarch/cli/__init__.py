"""The ``cogarch`` command line: run agents, benchmark them, inspect components."""

from __future__ import annotations

from cogarch.cli.benchmarks import (
    MEMORY_MAX_CYCLES,
    MEMORY_MIN_CYCLES,
    SPEED_MIN_CYCLES,
    SPEED_MIN_REPEATS,
    bench,
    bench_blocks,
    bench_learning,
    bench_levels,
    bench_memory,
    bench_speed,
)
from cogarch.cli.components import describe, plugins
from cogarch.cli.group import cli
from cogarch.cli.replay_command import replay
from cogarch.cli.run_command import run
from cogarch.cli.sweep_command import sweep

__all__ = ["MEMORY_MAX_CYCLES", "MEMORY_MIN_CYCLES", "SPEED_MIN_CYCLES", "SPEED_MIN_REPEATS",
           "bench", "bench_blocks", "bench_learning", "bench_levels", "bench_memory",
           "bench_speed", "cli", "describe", "main", "plugins", "replay", "run", "sweep"]


def main() -> None:
    """Console-script entry point."""
    cli(prog_name="cogarch")
