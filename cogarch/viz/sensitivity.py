"""``sensitivity.png`` of a sweep: each swept parameter against path and total efficiency.

One panel per numeric parameter; at each point, the median over seeds with a bar from the
lowest to the highest seed. Runs that failed are left out (results.csv lists them).
"""

from __future__ import annotations

import math
import statistics
import textwrap
from collections import defaultdict
from collections.abc import Collection, Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from cogarch.viz.plots import save_png

__all__ = ["DPI", "FIGURES", "plot_sensitivity", "sensitivity_figure"]

FIGURES = (("path_efficiency_last10", "path efficiency (last 10)", "tab:blue"),
           ("total_efficiency", "total efficiency", "tab:orange"))
DPI = 100
_PANEL_IN = (3.2, 2.6)
"""Width and height of one panel, inches."""
_MIN_WIDTH_IN = 6.4
"""The figure's least width, inches: room for the title and the legend beside one panel."""
_TITLE_PT = 10


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def plot_sensitivity(
    rows: Sequence[Mapping[str, Any]],
    keys: Sequence[str],
    path: Path,
    log_keys: Collection[str] | None = None,
    title: str = "",
) -> None:
    """Write :func:`sensitivity_figure` of ``rows`` to ``path`` (PNG, atomically)."""
    save_png(sensitivity_figure(rows, keys, log_keys, title), path, dpi=DPI)


def sensitivity_figure(
    rows: Sequence[Mapping[str, Any]],
    keys: Sequence[str],
    log_keys: Collection[str] | None = None,
    title: str = "",
) -> Figure:
    """Every numeric key of ``keys`` against the two efficiencies of the ok ``rows``.

    ``log_keys`` are the keys to draw on a log axis; ``None``: those whose values spread
    over decades (a listed design, whose spacing the file does not name). The title is
    on top, the legend under the panels, each clear of the other and of the axes.
    """
    ok = [r for r in rows if r.get("status") == "ok"]
    numeric = [k for k in keys if any(_number(r.get(k)) for r in ok)] or list(keys[:1])
    cols = min(4, max(1, len(numeric)))
    nrows = math.ceil(len(numeric) / cols) or 1
    width = max(_MIN_WIDTH_IN, _PANEL_IN[0] * cols)
    fig = Figure(figsize=(width, _PANEL_IN[1] * nrows + 1.2), layout="constrained")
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
            ax.errorbar(xs, med, yerr=[lo, hi], fmt="o", ms=4, lw=0.8, capsize=0,
                        color=colour, label=label if i == 0 else None)
        if scale == "symlog":
            ax.set_xscale("symlog", linthresh=zero)
        elif scale == "log":
            ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylim(0.0, 1.0)
        ax.set_title(key.removeprefix("levels."), fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(True, alpha=0.25)
    if numeric and fig.axes and fig.axes[0].get_legend_handles_labels()[0]:
        fig.legend(loc="outside lower center", fontsize=8, ncol=2, frameon=False)
    text = title or "sensitivity: median over seeds, bar from lowest to highest seed"
    chars = int(width * 72 / (_TITLE_PT * 0.6))  # a conservative line length at this size
    fig.suptitle(textwrap.fill(text, chars, break_on_hyphens=False), fontsize=_TITLE_PT)
    return fig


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
