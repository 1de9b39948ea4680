"""Path efficiency per block of ten iterations, from ``cogarch bench learning --json`` reports.

Each series is the agent's runs of one report, or a baseline's runs in it (``FILE:oracle``);
a block's figure is the median over seeds of sum(optimal) / sum(cycles) over its
iterations, 0 for a seed that did not reach the block's end (as ``path_efficiency_last10``).
Figures measured elsewhere (a peer's, say) join the plot as single points.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cogarch.core.errors import ValidationError, shown
from cogarch.core.inputs import REPORT_LIMIT, read_input
from cogarch.core.params import CYCLE_LIMIT

__all__ = ["BLOCK", "Point", "Series", "block_efficiency", "plot_blocks", "read_point",
           "read_series", "table"]

BLOCK = 10
"""Iterations per block: the windows of the thesis's Table 3 are ten iterations long."""

EFFICIENCY_MAX = 10.0
"""Largest path efficiency a figure may show: optimal cycles are an estimate, so a path
may beat them, but not by ten times."""

MAX_ITERATIONS = 1_000_000
"""Most iterations a report may claim a seed, as ``bench learning --iterations``."""


@dataclass(frozen=True)
class Series:
    """A labelled list of figures, one per block (block 1: iterations 1-10)."""

    label: str
    figures: tuple[float, ...]


@dataclass(frozen=True)
class Point:
    """One figure measured elsewhere, for one block."""

    label: str
    block: int
    value: float


def block_efficiency(runs: Sequence[Mapping[str, Any]], blocks: int) -> tuple[float, ...]:
    """Median over runs of each block's sum(optimal) / sum(cycles); 0 for an unfinished block."""
    out = []
    for b in range(blocks):
        lo, hi = b * BLOCK, (b + 1) * BLOCK
        per_seed = []
        for run in runs:
            cycles, optimal = run["cycles"], run["optimal"]
            done = len(cycles) >= hi and sum(cycles[lo:hi]) > 0
            per_seed.append(sum(optimal[lo:hi]) / sum(cycles[lo:hi]) if done else 0.0)
        out.append(statistics.median(per_seed) if per_seed else 0.0)
    return tuple(out)


def _label(spec: str, what: str) -> tuple[str, str]:
    label, sep, rest = spec.partition("=")
    if not sep or not label or not rest:
        raise ValidationError(f"{what} {spec!r}: expected LABEL=...")
    return label, rest


def read_series(spec: str) -> Series:
    """``LABEL=FILE`` (the agent's runs) or ``LABEL=FILE:BASELINE`` (that baseline's runs)."""
    label, rest = _label(spec, "--report")
    name, _, baseline = rest.partition(":")
    path = Path(name)
    data = read_input(path, REPORT_LIMIT, lambda why: ValidationError(
        f"--report {spec!r}: cannot read {path}: {why}"))
    try:
        report = json.loads(data.decode("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValidationError(f"--report {spec!r}: {path} is not JSON ({exc})") from None
    if not isinstance(report, dict) or not isinstance(report.get("runs"), list):
        raise ValidationError(f"--report {spec!r}: {path} is not a `cogarch bench learning "
                              "--json` report (no runs)")
    source = report
    if baseline:
        found = (report.get("baselines") or {}).get(baseline)
        if not isinstance(found, dict) or not isinstance(found.get("runs"), list):
            have = ", ".join(sorted(report.get("baselines") or {})) or "none"
            raise ValidationError(f"--report {spec!r}: {path} has no runs of baseline "
                                  f"{baseline!r} (baselines with runs: {have})")
        source = found
    iterations = report.get("iterations", 50)
    if not _whole(iterations, 1, MAX_ITERATIONS):
        raise ValidationError(f"--report {spec!r}: {path} iterations: must be a whole number "
                              f"from 1 to {MAX_ITERATIONS:,} (got {shown(iterations)})")
    blocks = int(iterations) // BLOCK
    if blocks < 1:
        raise ValidationError(f"--report {spec!r}: {path} has fewer than {BLOCK} iterations a seed")
    runs = f"baselines.{baseline}.runs" if baseline else "runs"
    _check_runs(source["runs"], f"--report {spec!r}: {path} {runs}")
    return Series(label, block_efficiency(source["runs"], blocks))


def _whole(value: Any, lo: int, hi: int) -> bool:
    """A whole number (an int, or a float without fraction) from ``lo`` to ``hi``; no bool."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    return lo <= value <= hi and float(value).is_integer()


def _check_runs(runs: Sequence[Any], where: str) -> None:
    """Refuse a report's run whose figures cannot be: per iteration a whole number of cycles
    from 1 to the cycle cap, and optimal cycles giving a path efficiency in [0, 10]."""
    for i, run in enumerate(runs):
        at = f"{where}[{i}]"
        if not isinstance(run, Mapping) or not all(
            isinstance(run.get(key), list) for key in ("cycles", "optimal")
        ):
            raise ValidationError(f"{at}: has no cycles and optimal lists")
        cycles, optimal = run["cycles"], run["optimal"]
        if len(optimal) != len(cycles):
            raise ValidationError(f"{at}.optimal: must give one value per iteration (got "
                                  f"{len(optimal)} for {len(cycles)} iterations)")
        for j, (c, o) in enumerate(zip(cycles, optimal, strict=True)):
            if not _whole(c, 1, CYCLE_LIMIT):
                raise ValidationError(f"{at}.cycles[{j}]: must be a whole number of cycles from "
                                      f"1 to {CYCLE_LIMIT:,} (got {shown(c)})")
            if isinstance(o, bool) or not isinstance(o, (int, float)) or not (
                0.0 <= o <= EFFICIENCY_MAX * c
            ):
                raise ValidationError(
                    f"{at}.optimal[{j}]: must give a path efficiency optimal / cycles in "
                    f"[0, {EFFICIENCY_MAX:g}] (got {shown(o)} for {c} cycles)"
                )


def read_point(spec: str) -> Point:
    """``LABEL=BLOCK:VALUE``, e.g. ``PPO=5:0.546`` (block 5: iterations 41-50)."""
    label, rest = _label(spec, "--point")
    block, sep, value = rest.partition(":")
    try:
        point = Point(label, int(block), float(value))
    except ValueError:
        point = None
    if not sep or point is None or point.block < 1 or not 0.0 <= point.value <= EFFICIENCY_MAX:
        raise ValidationError(f"--point {spec!r}: expected LABEL=BLOCK:VALUE with BLOCK >= 1 "
                              f"and a path efficiency VALUE in [0, {EFFICIENCY_MAX:g}]")
    return point


def table(series: Sequence[Series], points: Sequence[Point]) -> str:
    """A markdown table: one row per series or point label, one column per block."""
    blocks = max([len(s.figures) for s in series] + [p.block for p in points] + [1])
    head = [f"{b * BLOCK + 1}-{(b + 1) * BLOCK}" for b in range(blocks)]
    rows = ["| iterations | " + " | ".join(head) + " |", "|---" * (blocks + 1) + "|"]
    for s in series:
        cells = [f"{x:.3f}" for x in s.figures] + ["-"] * (blocks - len(s.figures))
        rows.append(f"| {s.label} | " + " | ".join(cells) + " |")
    for label in dict.fromkeys(p.label for p in points):
        cells = ["-"] * blocks
        for p in points:
            if p.label == label:
                cells[p.block - 1] = f"{p.value:.3f}"
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def plot_blocks(series: Sequence[Series], points: Sequence[Point], path: Path,
                title: str = "") -> None:
    """Lines for the series, markers for the points, blocks of ten iterations on the x axis."""
    from matplotlib.figure import Figure

    from cogarch.viz.plots import save_png

    fig = Figure(figsize=(7, 4.2))
    ax = fig.add_subplot()
    for s in series:
        ax.plot(range(1, len(s.figures) + 1), s.figures, marker="o", label=s.label)
    for label in dict.fromkeys(p.label for p in points):
        mine = [p for p in points if p.label == label]
        ax.plot([p.block for p in mine], [p.value for p in mine], linestyle="none",
                marker="*", markersize=12, label=label)
    blocks = max([len(s.figures) for s in series] + [p.block for p in points] + [1])
    ax.set_xticks(range(1, blocks + 1),
                  [f"{b * BLOCK + 1}-{(b + 1) * BLOCK}" for b in range(blocks)])
    ax.set_xlabel("iterations")
    ax.set_ylabel("path efficiency (median over seeds)")
    ax.set_ylim(0.0, 1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    save_png(fig, path)
