"""Plots: the learning curve beside Table 3 and the motor maps, checked by their pixels."""

from itertools import pairwise
from pathlib import Path

import numpy as np
from click.testing import CliRunner
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

from cogarch.cli import cli
from cogarch.levels.motor import MotorMap, MotorSettings
from cogarch.levels.snapshot import MapView, map_view
from cogarch.viz.plots import map_figure, plot_curve, plot_learning_report, plot_maps


def view(level: MotorMap) -> MapView:
    """The level's map as a snapshot shows it, content included."""
    return map_view(level.map, "motor", level.active, with_content=True)

RED, GREEN, GOLD = (214, 39, 40), (44, 160, 44), (255, 215, 0)  # tab:red, tab:green, gold


def _count(img: Image.Image, rgb: tuple[int, int, int], tol: int = 30) -> int:
    return sum(
        1 for p in img.convert("RGB").get_flattened_data()
        if all(abs(a - b) <= tol for a, b in zip(p, rgb, strict=True))
    )


def test_curve_shows_the_thesis_medians(tmp_path: Path):
    out = tmp_path / "curve.png"
    plot_curve([(0, [900, 700, 500] * 17), (1, [800, 600, 400] * 17)], out, "two seeds")
    img = Image.open(out)
    assert img.size == (880, 528)  # 8 x 4.8 inches at 110 dpi
    assert _count(img, RED) > 50 and _count(img, GREEN) > 50  # Table 3's two medians


def test_report_plot_and_empty_runs(tmp_path: Path):
    report = {"source": "x", "body": "kinematic", "runs": [{"seed": 0, "cycles": []}]}
    plot_learning_report(report, tmp_path / "empty.png")  # a seed that finished nothing
    assert Image.open(tmp_path / "empty.png").size == (880, 528)


def test_map_picture_marks_the_firing_node(tmp_path: Path):
    level = MotorMap(MotorSettings())
    second = level.map.add_node([0.8, 0.9])
    level.map.transition(level.active, second)
    level.active = second
    plot_maps([view(level), view(MotorMap(MotorSettings()))], tmp_path / "map.png")
    img = Image.open(tmp_path / "map.png")
    assert img.size == (924, 462)  # two panels of 4.2 inches
    assert _count(img, GOLD) > 20


def test_bench_learning_plot_option(tmp_path: Path):
    out = tmp_path / "bench.png"
    result = CliRunner().invoke(cli, [
        "bench", "learning", "--body", "kinematic", "--seeds", "1", "--iterations", "2",
        "--baselines", "", "--plot", str(out),
    ])
    assert result.exit_code == 0, result.output
    assert Image.open(out).size == (880, 528)


def _artists(level: MotorMap) -> int:
    ax = map_figure([view(level)]).axes[0]
    return len(ax.get_children())


def test_map_picture_draws_the_same_few_artists_for_any_number_of_edges():
    small, large = MotorMap(MotorSettings()), MotorMap(MotorSettings())
    for level, n in ((small, 3), (large, 60)):
        nodes = [level.active] + [level.map.add_node([0.9 * (i % 2) - 0.45, 0.01 * i])
                                  for i in range(1, n)]
        for u, v in pairwise(nodes):
            level.map.transition(u, v)
            level.map.transition(v, u)
    assert small.map.graph.number_of_edges() == 4
    assert large.map.graph.number_of_edges() == 118
    assert _artists(small) == _artists(large)


def _bluish(img: Image.Image) -> int:
    """Pixels of the edges' blue (0.2, 0.3, 0.5) at any opacity over white: blue well above red."""
    return sum(1 for r, _, b in img.convert("RGB").get_flattened_data() if b - r > 25)


def test_map_picture_draws_its_edges(tmp_path: Path):
    bare, linked = MotorMap(MotorSettings()), MotorMap(MotorSettings())
    for level in (bare, linked):
        level.map.add_node([0.9, 0.9])
    first, second = list(linked.map.vectors()[0])
    for _ in range(20):
        linked.map.transition(first, second)
    plot_maps([view(bare)], tmp_path / "bare.png")
    plot_maps([view(linked)], tmp_path / "linked.png")
    assert _bluish(Image.open(tmp_path / "bare.png")) == 0
    assert _bluish(Image.open(tmp_path / "linked.png")) > 100  # a line across a third of the axes


def test_maps_of_places_share_the_first_plane_each_in_its_own_colour():
    a = MapView("explore.sensor", "world", 2, 1, ((0, (0.0, 0.0)), (1, (4.0, 3.0))), ((0, 1, 0.8),))
    b = MapView("retreat.sensor", "world", 2, None, ((0, (-2.0, 1.0)),), ())
    motor = MapView("m", "motor", 2, 0, ((0, (0.5, 0.5)),), ())
    fig = map_figure([motor], [a, b])
    first, second = fig.axes[:2]
    assert first.get_title() == "maps of places in the world"
    labels = [t.get_text() for t in first.get_legend().get_texts()]
    assert labels == ["explore.sensor (2)", "retreat.sensor (1)"]
    # each map's nodes in its own colour
    scatters = {c.get_label(): c for c in first.collections if c.get_label() in labels}
    faces = {tuple(c.get_facecolors()[0][:3]) for c in scatters.values()}
    assert len(scatters) == 2 and len(faces) == 2
    assert second.get_title().startswith("m: 1 nodes")
    assert len(map_figure([motor]).axes) == 1  # without maps of places, no such plane


def test_of_many_maps_those_with_the_most_nodes_are_drawn_and_the_rest_counted():
    from cogarch.viz.plots import MAX_MAPS

    def motor(name: str, nodes: int) -> MapView:
        return MapView(name, "motor", 2, None,
                       tuple((i, (0.1 * i, 0.0)) for i in range(nodes)), ())

    maps = [motor(f"s{k}", 1 + (k % 3 == 0)) for k in range(MAX_MAPS + 5)]
    fig = map_figure(maps)
    titles = [ax.get_title() for ax in fig.axes]
    assert len(titles) == MAX_MAPS
    # the 18 maps of 2 nodes (k = 0, 3, ..., 51) all drawn, and the first maps of 1 node
    assert all(f"s{k}: 2 nodes" in " ".join(titles) for k in range(0, MAX_MAPS + 5, 3))
    assert fig._suptitle.get_text() == "5 more maps not drawn (those with the fewest nodes)"
    assert titles[0].startswith("s0:") and titles[1].startswith("s1:")


def test_the_legend_of_the_places_covers_no_node_nor_another_panel():
    # nodes over the whole plane (three maps in columns, as a learned sensor map's contexts
    # lie): no place inside the axes is free for a legend
    columns = [MapView(f"all.sensor c{k}", "world", 2, None,
                       tuple((i, (float(x), float(y))) for i, (x, y) in enumerate(
                           (x, y) for x in range(-10 + 7 * k, -3 + 7 * k) for y in range(-10, 11))),
                       ()) for k in range(3)]
    motors = [MapView(f"m{k}", "motor", 2, 0, ((0, (0.5, 0.5)),), ()) for k in range(5)]
    fig = map_figure(motors, columns)
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    places = fig.axes[0]
    box = places.get_legend().get_window_extent(renderer)
    radius = np.sqrt(28) / 2 * fig.dpi / 72  # a node's marker (s=28 points squared), in pixels
    nodes = np.concatenate([places.transData.transform(c.get_offsets())
                            for c in places.collections if c.get_label().startswith("all.")])
    assert len(nodes) == 3 * 7 * 21
    inside = ((nodes[:, 0] > box.x0 - radius) & (nodes[:, 0] < box.x1 + radius)
              & (nodes[:, 1] > box.y0 - radius) & (nodes[:, 1] < box.y1 + radius))
    assert not inside.any(), f"the legend {box} covers {int(inside.sum())} nodes"
    others = [*fig.axes[1:], *(ax.title for ax in fig.axes), places.xaxis.label]
    for other in others:
        assert not box.overlaps(other.get_window_extent(renderer)), other
