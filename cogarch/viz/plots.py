"""Pictures of a run: the learning curve against the thesis's Table 3, the learned maps, and the
robot's paths in the arena.

Drawn with matplotlib's object API on the Agg canvas (no pyplot, no display needed)
and written atomically.
"""

from __future__ import annotations

import io
import math
import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle

from cogarch.compose.rundir import write_atomic
from cogarch.levels.snapshot import MapView
from cogarch.run.metrics import THESIS_TABLE3
from cogarch.viz.paths import IterationPath
from cogarch.worlds.base import World
from cogarch.worlds.facts import facts_of
from cogarch.worlds.geometry import Box
from cogarch.worlds.obstacles import obstacles_of

__all__ = ["map_figure", "paths_figure", "plot_curve", "plot_learning_report", "plot_maps",
           "plot_paths", "save_png"]


def save_png(fig: Figure, path: Path, dpi: int = 110) -> None:
    """Render ``fig`` on the Agg canvas and write it to ``path`` as a PNG, atomically."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    write_atomic(Path(path), buf.getvalue())


def plot_curve(runs: Sequence[tuple[int, Sequence[int]]], path: Path, title: str = "") -> None:
    """Cycles per iteration of each ``(seed, cycles)`` run and their median (log scale)."""
    fig = Figure(figsize=(8, 4.8))
    ax = fig.add_subplot()
    longest = max((len(c) for _, c in runs), default=0)
    for seed, cycles in runs:
        if cycles:
            ax.plot(range(1, len(cycles) + 1), cycles, lw=0.8, alpha=0.45, label=f"seed {seed}")
    if len(runs) > 1 and longest:
        median = [statistics.median(c[i] for _, c in runs if len(c) > i) for i in range(longest)]
        ax.plot(range(1, longest + 1), median, color="black", lw=2.2, label="median over seeds")
    t3 = THESIS_TABLE3
    ax.hlines(t3["first10_median"], 1, 10, colors="tab:red", lw=2.5, linestyles="--",
              label=f"thesis median, iterations 1-10: {t3['first10_median']:,}")
    ax.hlines(t3["last10_median"], 41, 50, colors="tab:green", lw=2.5, linestyles="--",
              label=f"thesis median, iterations 41-50: {t3['last10_median']:,}")
    ax.plot([1], [t3["first_iteration_mean"]], marker="*", ms=13, color="tab:purple",
            linestyle="none", label=f"thesis mean, iteration 1: {t3['first_iteration_mean']:,}")
    ax.set_yscale("log")
    ax.set_xlim(0.5, max(50, longest) + 0.5)
    ax.set_xlabel("iteration (explore + retreat)")
    ax.set_ylabel("cycles per iteration")
    ax.set_title(title or "learning curve")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    fig.tight_layout()
    save_png(fig, path)


def plot_learning_report(report: Mapping[str, Any], path: Path) -> None:
    """The curve of a ``cogarch bench learning`` report (its ``runs``), to ``path``."""
    runs = [(int(r["seed"]), list(r["cycles"])) for r in report.get("runs", [])]
    title = f"{report.get('source', 'agent')}, body {report.get('body', '?')}: {len(runs)} seeds"
    plot_curve(runs, path, title)


def plot_maps(maps: Sequence[MapView], path: Path, places: Sequence[MapView] = (),
              obstacles: Sequence[Box] = ()) -> None:
    """Each map (with its content) as the thesis drew the motor maps, to ``path``; maps of
    places (space ``world``) first, together on one plane among ``obstacles``, each in its
    own colour."""
    save_png(map_figure(maps, places, obstacles), path)


_AXES = {"motor": ("left wheel", "right wheel")}


def map_figure(maps: Sequence[MapView], places: Sequence[MapView] = (),
               obstacles: Sequence[Box] = ()) -> Figure:
    """Each map: nodes at their vectors, edges as thick as reliable, arrowheads to the target.

    Maps hold their content (``nodes``, ``edges``); a map in space ``motor`` is drawn
    over the wheels' range, any other over its own. Of more than ``MAX_MAPS`` maps, those
    with the most nodes are drawn, and the figure says how many were left out. A map's edges are one
    LineCollection and their heads one quiver, so drawing costs the same few artists
    whatever the number of edges.
    """
    maps, left_out = _most(maps, MAX_MAPS)
    first = 1 if places else 0
    n = max(1, len(maps) + first)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(4.2 * cols, 4.2 * rows))
    if places:
        ax = fig.add_subplot(rows, cols, 1)
        _obstacles(ax, obstacles)
        _places(ax, places)
    for k, view in enumerate(maps):
        ax = fig.add_subplot(rows, cols, k + 1 + first)
        at = {i: (v[0], v[1] if len(v) > 1 else 0.0) for i, v in view.nodes or ()}
        edges = [(at[u], at[v], rel) for u, v, rel in view.edges or ()]
        if edges:
            _draw_edges(ax, edges)
        if at:
            xs, ys = zip(*at.values(), strict=True)
            ax.scatter(xs, ys, s=28, color="white", edgecolors="black", zorder=3)
        if view.firing in at:
            ax.scatter(*at[view.firing], s=70, color="gold", edgecolors="black", zorder=4)
        ax.axhline(0, color="grey", lw=0.5)
        ax.axvline(0, color="grey", lw=0.5)
        if view.space == "motor":
            ax.set_xlim(-1.15, 1.15)
            ax.set_ylim(-1.15, 1.15)
        ax.set_aspect("equal")
        x_label, y_label = _AXES.get(view.space, ("component 1", "component 2"))
        ax.set_xlabel(x_label)
        ax.set_ylabel(y_label)
        ax.set_title(f"{view.name}: {len(at)} nodes, {len(edges)} edges", fontsize=9)
    if left_out:
        fig.suptitle(f"{left_out} more maps not drawn (those with the fewest nodes)",
                     fontsize=10)
    fig.tight_layout()
    return fig


MAX_MAPS = 47
"""Maps drawn in one ``map.png`` beside the plane of places (16 rows of 3): an agent whose
sensor prototypes each own a motor map can hold hundreds."""


def _most(maps: Sequence[MapView], limit: int) -> tuple[list[MapView], int]:
    """At most ``limit`` of ``maps``, those with the most nodes, in their order; how many go."""
    if len(maps) <= limit:
        return list(maps), 0
    ranked = sorted(range(len(maps)), key=lambda k: (-len(maps[k].nodes or ()), k))
    keep = sorted(ranked[:limit])
    return [maps[k] for k in keep], len(maps) - limit


def _obstacles(ax: Any, boxes: Sequence[Box]) -> None:
    """Each obstacle as a filled box turned by its angle (``gid`` ``obstacle-<index>``)."""
    for k, b in enumerate(boxes):
        ax.add_patch(Rectangle((b.x - b.w / 2, b.y - b.h / 2), b.w, b.h, angle=b.angle,
                               rotation_point="center", facecolor="#8c7359",
                               edgecolor="#4a3c2e", lw=0.8, zorder=1, gid=f"obstacle-{k}"))


def _places(ax: Any, maps: Sequence[MapView]) -> None:
    """Maps of places on one plane: each map's nodes and edges in its own colour."""
    colors = colormaps["tab10"].colors  # type: ignore[attr-defined]
    for k, view in enumerate(maps):
        color = colors[k % len(colors)]
        at = {i: (v[0], v[1]) for i, v in view.nodes or ()}
        edges = [(at[u], at[v], rel) for u, v, rel in view.edges or ()]
        if edges:
            _draw_edges(ax, edges, color=color)
        if at:
            xs, ys = zip(*at.values(), strict=True)
            ax.scatter(xs, ys, s=28, color=color, edgecolors="black", zorder=3,
                       label=f"{view.name} ({len(at)})")
        if view.firing in at:
            ax.scatter(*at[view.firing], s=70, color="gold", edgecolors="black", zorder=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    # below the axes, where it covers no node (tight_layout makes room for it)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2,
              frameon=False)
    ax.set_title("maps of places in the world", fontsize=9)


_HEAD = 0.07
"""Length of an edge's arrowhead in wheel units (shorter on short edges)."""


def _draw_edges(ax: Any, edges: Sequence[tuple[tuple[float, float], tuple[float, float], float]],
                color: Sequence[float] = (0.2, 0.3, 0.5)) -> None:
    """All edges of one map as one LineCollection, their heads near the target as one quiver."""
    start = np.array([a for a, _, _ in edges])
    end = np.array([b for _, b, _ in edges])
    rel = np.array([r for _, _, r in edges])
    colors = np.column_stack([np.tile(list(color)[:3], (len(edges), 1)), 0.15 + 0.5 * rel])
    segments = list(np.stack([start, end], axis=1))  # one (2, 2) array per edge
    ax.add_collection(LineCollection(segments, linewidths=0.2 + 2.2 * rel, colors=colors,
                                     zorder=2))
    span = end - start
    length = np.hypot(span[:, 0], span[:, 1])
    shown = length > 0
    unit = span[shown] / length[shown, None]
    head = np.minimum(_HEAD, 0.5 * length[shown])[:, None] * unit
    tip = start[shown] + 0.8 * span[shown]
    ax.quiver(tip[:, 0], tip[:, 1], head[:, 0], head[:, 1], color=colors[shown], pivot="tip",
              angles="xy", scale_units="xy", scale=1, width=0.006, headwidth=5,
              headlength=5, headaxislength=4.5, zorder=2)


def plot_paths(world: World, paths: Sequence[tuple[IterationPath, str]], path: Path) -> None:
    """The arena with each ``(path, caption)`` in a panel of its own, to ``path``."""
    save_png(paths_figure(world, paths), path)


_PATH_COLORS = ("tab:orange", "tab:blue")
"""The first iteration's path, and the last one's."""


def paths_figure(world: World, paths: Sequence[tuple[IterationPath, str]]) -> Figure:
    """The arena (home, targets coloured by value, walls if bounded) under each path.

    Each path is one line (its ``gid`` ``path-<iteration>``) from a circle at its start;
    a cross marks where each task ended (a target reached, home again). The panels share
    their axes: the arena's square, widened to hold every path.
    """
    fig = Figure(figsize=(4.6 * max(1, len(paths)) + 1.0, 5.2), layout="constrained")
    half = facts_of(world).size / 2.0
    xs = [x for p, _ in paths for x, _ in p.points]
    ys = [y for p, _ in paths for _, y in p.points]
    pad = 0.03 * 2 * half
    lo_x, hi_x = min([-half, *xs]) - pad, max([half, *xs]) + pad
    lo_y, hi_y = min([-half, *ys]) - pad, max([half, *ys]) + pad
    values = [t.value for t in world.targets]
    reach = max([abs(v) for v in values] + [1e-12])
    norm, cmap = Normalize(-reach, reach), colormaps["RdYlGn"]
    axes = [fig.add_subplot(1, max(1, len(paths)), k + 1) for k in range(max(1, len(paths)))]
    for k, ax in enumerate(axes):
        _arena(ax, world, half, norm, cmap)
        if k < len(paths):
            trail, caption = paths[k]
            color = _PATH_COLORS[min(k, 1)] if len(paths) > 1 else _PATH_COLORS[1]
            px, py = zip(*trail.points, strict=True)
            ax.plot(px, py, color=color, lw=1.1, zorder=4, gid=f"path-{trail.iteration}")
            ax.scatter([px[0]], [py[0]], s=40, color=color, edgecolors="black", zorder=5)
            ends = [trail.points[i] for i, c in enumerate(trail.at) if c in set(trail.reached)]
            if ends:
                ex, ey = zip(*ends, strict=True)
                ax.scatter(ex, ey, s=60, marker="X", color=color, edgecolors="black", zorder=5)
            ax.set_title(caption, fontsize=9)
        ax.set_xlim(lo_x, hi_x)
        ax.set_ylim(lo_y, hi_y)
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.8)
    bar.set_label("target value")
    marks = [Line2D([], [], marker="o", color="grey", markeredgecolor="black", ls="none",
                    label="start"),
             Line2D([], [], marker="X", color="grey", markeredgecolor="black", ls="none",
                    label="a task ended (target reached, home again)")]
    fig.legend(handles=marks, loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    return fig


def _arena(ax: Any, world: World, half: float, norm: Normalize, cmap: Any) -> None:
    """The arena's floor, walls (when bounded), obstacles, home and targets (each within its
    radius)."""
    walled = facts_of(world).bounded
    ax.add_patch(Rectangle((-half, -half), 2 * half, 2 * half, facecolor="#f2f3f5",
                           edgecolor="#2b2f38" if walled else "none", lw=3 if walled else 0,
                           zorder=0))
    _obstacles(ax, obstacles_of(world))
    for k, t in enumerate(world.targets):
        ax.add_patch(Circle((t.x, t.y), world.radius, facecolor=cmap(norm(t.value)),
                            edgecolor="black", lw=0.6, alpha=0.85, zorder=2))
        ax.annotate(f"target {k}: {t.value:+g}", (t.x, t.y - world.radius), ha="center",
                    va="top", fontsize=7, zorder=3, xytext=(0, -2), textcoords="offset points")
    hx, hy = world.home
    ax.add_patch(Circle((hx, hy), world.radius, facecolor="white", edgecolor="#2060ff", lw=1.4,
                        zorder=2))
    ax.annotate("home", (hx, hy - world.radius), ha="center", va="top", fontsize=7,
                color="#2060ff", zorder=3, xytext=(0, -2), textcoords="offset points")
