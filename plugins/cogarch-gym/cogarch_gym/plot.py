"""The picture of sample efficiency: iterations completed against cycles spent, per run."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from cogarch.viz.plots import save_png

__all__ = ["plot_peers"]


def plot_peers(report: Mapping[str, Any], path: Path) -> None:
    """One step line per controller and seed of a ``cogarch bench peers`` report, to ``path``."""
    fig = Figure(figsize=(8, 4.8))
    ax = fig.add_subplot()
    steps = int(report["steps"])
    colours = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
    for colour, (name, row) in zip(colours, report["rows"].items(), strict=False):
        for k, run in enumerate(row["seeds"]):
            ends = list(run["iteration_ends"])
            xs = [0, *ends, steps]
            ys = [0, *range(1, len(ends) + 1), len(ends)]
            ax.step(xs, ys, where="post", color=colour, lw=1.0, alpha=0.75,
                    label=name if k == 0 else None)
    ax.axhline(50, color="grey", lw=0.8, ls="--", label="50 iterations")
    ax.set_xlim(0, steps)
    ax.set_xlabel("cycles spent (env steps)")
    ax.set_ylabel("iterations completed")
    ax.set_title(f"body {report['body']}, RL reward {report['reward']}, observation "
                 f"{report['observation']}: {report['seeds']} seeds per controller")
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    save_png(fig, path)
