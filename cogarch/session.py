"""One ``cogarch run``: load the agent file, run it, write the curve and summary atomically."""

from __future__ import annotations

import csv
import io
import json
import os
import statistics
import tempfile
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from cogarch.build import build_runner
from cogarch.config import AgentConfig, load_config
from cogarch.observers import Observer
from cogarch.progress import ProgressBar
from cogarch.runner import RunResult

__all__ = ["Summary", "prepare_config", "run_session", "write_atomic", "CURVE_FIELDS"]

CURVE_FIELDS = ("iteration", "cycles", "optimal_cycles", "target", "target_value", "motor_nodes")


@dataclass(frozen=True)
class Summary:
    """The end-of-run figures written to ``summary.json`` and printed."""

    source: str
    body: str
    seed: int
    iterations_done: int
    iterations_asked: int
    completed: bool
    cycles: int
    wall_s: float
    first10_median: float | None
    last10_median: float | None
    path_efficiency_last10: float | None
    motor_nodes: int
    out: str | None

    def text(self) -> str:
        """A short human summary."""
        state = "completed" if self.completed else "stopped at the cycle cap"
        lines = [
            f"{self.source}, body {self.body}, seed {self.seed}: {state}, "
            f"{self.iterations_done}/{self.iterations_asked} iterations in {self.cycles} cycles "
            f"({self.wall_s:.1f} s, {self.cycles / max(self.wall_s, 1e-9):,.0f} cycles/s)",
            f"median cycles per iteration: first 10 {self.first10_median}, "
            f"last 10 {self.last10_median}",
            f"path efficiency of the last 10: {self.path_efficiency_last10}; "
            f"motor prototypes: {self.motor_nodes}",
        ]
        if self.out:
            lines.append(f"written: {self.out}")
        return "\n".join(lines)


def prepare_config(
    path: str | Path | None,
    *,
    body: str | None = None,
    overrides: Sequence[str] = (),
    iterations: int | None = None,
    seed: int | None = None,
    world: str | Path | None = None,
    max_cycles: int | None = None,
) -> AgentConfig:
    """Load an agent file with the CLI's shortcuts applied as overrides (validated alike)."""
    extra = list(overrides)
    if body is not None:
        extra.insert(0, f'body.kind="{body}"')
    for key, value in (("iterations", iterations), ("seed", seed), ("max_cycles", max_cycles)):
        if value is not None:
            extra.append(f"run.{key}={value}")
    return load_config(path, extra, world=world)


def run_session(
    path: str | Path | None,
    *,
    body: str | None = None,
    overrides: Sequence[str] = (),
    iterations: int | None = None,
    seed: int | None = None,
    out: Path | None = None,
    progress: bool = True,
    observers: Sequence[Observer] = (),
) -> Summary:
    """Run an agent file; write ``curve.csv`` and ``summary.json`` to ``out`` if it ran cleanly."""
    config = prepare_config(path, body=body, overrides=overrides, iterations=iterations, seed=seed)
    watchers = list(observers)
    if progress:
        watchers.append(ProgressBar(config.run.iterations))
    runner = build_runner(config, observers=watchers)
    result = runner.run(config.run.iterations)
    summary = summarise(config, result, out, int(getattr(runner.controller, "motor_nodes", 0)))
    if out is not None:
        write_outputs(out, result, summary)
    return summary


def summarise(
    config: AgentConfig, result: RunResult, out: Path | None, motor_nodes: int
) -> Summary:
    """Figures of one run."""
    cycles = [r.cycles for r in result.iterations]
    last = result.iterations[40:50] if len(result.iterations) >= 50 else result.iterations[-10:]
    eff = sum(r.optimal_cycles for r in last) / sum(r.cycles for r in last) if last else None
    return Summary(
        source=config.source,
        body=config.body,
        seed=result.seed,
        iterations_done=len(result.iterations),
        iterations_asked=config.run.iterations,
        completed=result.completed,
        cycles=result.cycles,
        wall_s=round(result.wall_s, 3),
        first10_median=statistics.median(cycles[:10]) if cycles else None,
        last10_median=statistics.median(r.cycles for r in last) if last else None,
        path_efficiency_last10=round(eff, 4) if eff is not None else None,
        motor_nodes=motor_nodes,
        out=str(out) if out else None,
    )


def write_outputs(out: Path, result: RunResult, summary: Summary) -> None:
    """Write the curve and the summary, each atomically (a temp file renamed into place)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CURVE_FIELDS)
    for r in result.iterations:
        writer.writerow(
            [
                getattr(r, f) if f != "optimal_cycles" else round(r.optimal_cycles, 2)
                for f in CURVE_FIELDS
            ]
        )
    write_atomic(out / "curve.csv", buf.getvalue())
    write_atomic(out / "summary.json", json.dumps(asdict(summary), indent=2) + "\n")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write ``path`` so that it is either the old file or the complete new one, never half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    data = text.encode("utf-8") if isinstance(text, str) else text
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # the mode an ordinary open() would give
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
