"""Running a sweep's points x seeds on a Dask cluster, one task per run, into ``results.csv``.

Each task gets the validated agent document (not a file path, so a worker on another
machine needs no copy of the files) and returns one row: ``status`` ok or failed, the
error, the worker and the figures of ``cogarch bench learning``. Rows are written as
runs finish; runs already in ``results.csv`` are skipped.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Any, TextIO

from cogarch.bench.learning import figures
from cogarch.compose.config import build_config
from cogarch.core.errors import CogarchError
from cogarch.experiments.design import Sweep
from cogarch.experiments.observing import keep_files, observed_run
from cogarch.experiments.results import ResultsFile

__all__ = ["SweepReport", "run_one", "run_sweep"]


@dataclass(frozen=True)
class SweepReport:
    """What a sweep did: the scheduler it ran on and one row per run of its design."""

    scheduler: str
    runs: list[dict[str, Any]]
    ran: int
    skipped: int


def run_one(raw: dict[str, Any], source: str, seed: int, iterations: int) -> dict[str, Any]:
    """One seed of one point (on a worker): its figures, or the error that stopped it."""
    try:
        config = build_config(raw, source)
        result, files = observed_run(config, seed, iterations)
    except Exception as exc:  # recorded as a failed run; the sweep goes on
        text = str(exc) if isinstance(exc, CogarchError) else f"{type(exc).__name__}: {exc}"
        return {"status": "failed", "error": " ".join(text.split()), "worker": _worker()}
    report = figures([result], iterations)
    row: dict[str, Any] = {"status": "ok", "error": None, "worker": _worker()}
    row.update({k: v for k, v in report.items() if k not in ("runs", "notes", "seeds_completed")})
    row.update(
        completed=result.completed, stopped=result.stopped, iterations_done=len(result.iterations),
        total_cycles=result.cycles, wall_s=round(result.wall_s, 3),
        note="; ".join(f"{k}: {v}" for k, v in report["notes"].items()) or None,
    )
    if files:
        row["files"] = files  # run_sweep puts them in the run's folder and names it here
    return row


def _worker() -> str:
    from distributed import get_worker

    try:
        return str(get_worker().address)
    except ValueError:  # not on a Dask worker
        return ""


def run_sweep(
    sweep: Sweep,
    results: ResultsFile,
    client: Any,
    scheduler: str,
    progress: TextIO | None = sys.stderr,
) -> SweepReport:
    """Run every point x seed of ``sweep`` not yet in ``results`` on ``client``.

    Each finished run is written at once; Ctrl-C cancels what is left and keeps the rows.
    """
    from distributed import as_completed

    plan, todo = [], {}
    for point, config in zip(sweep.points, sweep.configs, strict=True):
        for seed in sweep.seeds:
            run = sweep.run_key(point, seed)
            plan.append(run)
            if run not in results and run not in todo:
                todo[run] = (point, config, seed)
    bar = _Bar(len(plan), len(plan) - len(todo), progress)
    futures = {
        client.submit(run_one, config.raw, config.source, seed, sweep.iterations, pure=False): run
        for run, (_, config, seed) in todo.items()
    }
    try:
        for future in as_completed(futures):
            run = futures[future]
            point, _, seed = todo[run]
            try:
                outcome = future.result()
            except Exception as exc:  # the task never returned: its worker died, or was lost
                outcome = {"status": "failed", "worker": "",
                           "error": f"lost: {type(exc).__name__}: {' '.join(str(exc).split())}"}
            if "files" in outcome:
                keep_files(results.path.parent / "runs" / run, outcome["files"])
                outcome["files"] = f"runs/{run}"
            results.add({
                "run": run, "seed": seed, "agent": sweep.agent or "(embedded default)",
                "body": sweep.body or "(agent file's)", "iterations": sweep.iterations,
                **point.values, **outcome,
            })
            bar.step(outcome["status"] == "ok")
    except BaseException:
        client.cancel(list(futures))
        bar.close()
        raise
    bar.close()
    return SweepReport(scheduler, results.select(plan), len(todo), len(plan) - len(todo))


class _Bar:
    """Runs done out of all, failures and elapsed time, on one redrawn line of stderr.

    On a stream that is not a terminal, one line per finished run instead.
    """

    def __init__(self, total: int, skipped: int, stream: TextIO | None) -> None:
        self.total, self.done, self.failed, self.skipped = total, skipped, 0, skipped
        self.stream = stream
        self.t0 = time.perf_counter()
        self.tty = bool(stream is not None and stream.isatty())
        self._draw()

    def step(self, ok: bool) -> None:
        self.done += 1
        self.failed += not ok
        self._draw()

    def _draw(self) -> None:
        if self.stream is None:
            return
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        text = (
            f"sweep [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} runs"
            f" ({self.skipped} done before, {self.failed} failed), "
            f"{time.perf_counter() - self.t0:,.0f} s"
        )
        self.stream.write(f"\r{text}" if self.tty else f"{text}\n")
        self.stream.flush()

    def close(self) -> None:
        if self.stream is not None and self.tty:
            self.stream.write("\n")
            self.stream.flush()
