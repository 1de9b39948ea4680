"""``sensitivity.png`` of a sweep: each swept parameter against path and total efficiency.

One panel per numeric parameter; at each point, the median over seeds with a bar from the
lowest to the highest seed. Runs that failed are left out (results.csv lists them).
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Collection, Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from cogarch.viz.plots import save_png

__all__ = ["FIGURES", "plot_sensitivity"]

FIGURES = (("path_efficiency_last10", "path efficiency (last 10)", "tab:blue"),
           ("total_efficiency", "total efficiency", "tab:orange"))


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def plot_sensitivity(
    rows: Sequence[Mapping[str, Any]],
    keys: Sequence[str],
    path: Path,
    log_keys: Collection[str] | None = None,
    title: str = "",
) -> None:
    """Draw every numeric key of ``keys`` against the two efficiencies of the ok ``rows``.

    ``log_keys`` are the keys to draw on a log axis; ``None``: those whose values spread
    over decades (a listed design, whose spacing the file does not name).
    """
    ok = [r for r in rows if r.get("status") == "ok"]
    numeric = [k for k in keys if any(_number(r.get(k)) for r in ok)] or list(keys[:1])
    cols = min(4, max(1, len(numeric)))
    nrows = math.ceil(len(numeric) / cols) or 1
    fig = Figure(figsize=(3.0 * cols, 2.3 * nrows + 0.4))
    for i, key in enumerate(numeric):
        ax = fig.add_subplot(nrows, cols, i + 1)
        values = [float(r[key]) for r in ok if _number(r.get(key))]
        scale, zero = _scale(values, log_keys is not None and key in log_keys,
                             guess=log_keys is None)
        by_point: dict[tuple[Any, ...], list[Mapping[str, Any]]] = defaultdict(list)
        for r in ok:
            if _number(r.get(key)):
                by_point[tuple((k, r.get(k)) for k in keys)].append(r)
        for shift, (fig_key, label, colour) in zip((-0.012, 0.012), FIGURES, strict=True):
            xs, med, lo, hi = [], [], [], []
            for group in by_point.values():
                values = [float(g[fig_key]) for g in group if _number(g.get(fig_key))]
                if values:
                    xs.append(float(group[0][key]))
                    m = statistics.median(values)
                    med.append(m)
                    lo.append(m - min(values))
                    hi.append(max(values) - m)
            if not xs:
                continue
            if scale != "linear":
                xs = [x * math.exp(shift * 4) for x in xs]
            else:
                span = (max(xs) - min(xs)) or 1.0
                xs = [x + shift * span for x in xs]
            ax.errorbar(xs, med, yerr=[lo, hi], fmt="o", ms=3, lw=0.7, capsize=0,
                        color=colour, label=label if i == 0 else None)
        if scale == "symlog":
            ax.set_xscale("symlog", linthresh=zero)
        elif scale == "log":
            ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylim(0.0, 1.0)
        ax.set_title(key.removeprefix("levels."), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.25)
    if numeric:
        fig.legend(loc="upper right", fontsize=7, ncol=2)
    fig.suptitle(title or "sensitivity: median over seeds, bar from lowest to highest seed",
                 fontsize=9, x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save_png(fig, path, dpi=90)


_DECADES = 1.5
"""Positive values spanning this many decades or more are drawn on a log axis."""


def _scale(values: Sequence[float], log: bool, guess: bool = True) -> tuple[str, float]:
    """``log`` for log-drawn (or, with ``guess``, widely spread) positive values; ``symlog``
    if 0 is among them.

    The second item is the linear span around 0 of a ``symlog`` axis: the least positive value.
    """
    positive = [v for v in values if v > 0]
    if not positive or min(values) < 0:
        return "linear", 0.0
    if not log and (not guess or math.log10(max(positive) / min(positive)) < _DECADES):
        return "linear", 0.0
    return ("symlog" if len(positive) < len(values) else "log"), min(positive)
