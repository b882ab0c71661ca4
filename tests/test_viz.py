"""Tests for groundnav.viz under the Agg backend: figures, artists, GIF/MP4 files, errors, and
whether each figure reads truthfully (legend entries per panel and per drawn thing, labels present,
text inside the canvas, legends off the maps and clear of the x labels, the robot-radius zone)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PathCollection
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.patches import Polygon
from PIL import Image

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning.path import Path
from groundnav.sim.trace import Outcome, Trace
from groundnav.viz import (
    animate_run,
    animate_search,
    draw_grid,
    draw_run,
    plot_compare,
    plot_panels,
    plot_run,
    plot_search,
    plot_trajectories,
    save_figure,
)
from groundnav.viz.animate import MP4_EXTRA_MESSAGE, frame_steps

MAP = """
..........
..####....
.....#....
.....#....
..........
"""


@pytest.fixture
def grid() -> OccupancyGrid:
    return OccupancyGrid.from_ascii(MAP, resolution=0.5, origin=(1.0, -2.0))


def make_path(grid: OccupancyGrid, planner: str = "astar", n_explored: int = 30) -> Path:
    """A hand-built Path along the bottom row (independent of the planners' implementation)."""
    free = np.argwhere(~grid.occupied)
    explored = free[:n_explored]
    cells = np.array([[0, c] for c in range(grid.cols)])
    x, y = grid.cell_to_world(cells[:, 0], cells[:, 1])
    return Path(
        points=np.column_stack([x, y]),
        cells=cells,
        cost=(grid.cols - 1) * grid.resolution,
        expanded=len(explored),
        explored=explored,
        planner=planner,
        weight=0.0 if planner == "dijkstra" else 1.0,
    )


def make_trace(
    steps: int = 40, rect: tuple[float, float] | None = None, samples: bool = True
) -> Trace:
    """A synthetic run: a quarter circle from (1, 1) towards (8, 8) with DWA-like records."""
    th = np.linspace(0.0, np.pi / 2, steps + 1)
    poses = np.column_stack([1 + 7 * np.sin(th), 1 + 7 * (1 - np.cos(th)), th])
    path0 = np.column_stack([np.linspace(1, 8, 15), np.linspace(1, 8, 15)])
    k_samples, horizon = 6, 8
    sample_list, predicted = [], []
    for k in range(steps):
        a = poses[k, 2] + np.linspace(-0.4, 0.4, k_samples)[:, None] * np.ones(horizon)
        trajs = np.zeros((k_samples, horizon, 3))
        trajs[:, :, 0] = poses[k, 0] + np.cumsum(0.1 * np.cos(a), axis=1)
        trajs[:, :, 1] = poses[k, 1] + np.cumsum(0.1 * np.sin(a), axis=1)
        cost = np.linspace(0.0, 1.0, k_samples)
        cost[0] = np.inf
        sample_list.append((trajs, cost) if samples else None)
        predicted.append(trajs[2])
    return Trace(
        name="synthetic",
        outcome=Outcome.REACHED,
        reason="goal reached",
        dt=0.1,
        start=(1.0, 1.0, 0.0),
        goal=(8.0, 8.0),
        goal_tolerance=0.5,
        robot_radius=0.4,
        robot_rect=rect,
        times=np.arange(steps + 1) * 0.1,
        poses=poses,
        twists=np.column_stack([np.full(steps, 0.8), np.full(steps, 0.2)]),
        clearances=np.ones(steps + 1),
        known_obstacles=np.array([[5.0, 5.0], [5.0, 6.0]]),
        unknown_obstacles=np.array([[3.0, 3.0], [7.0, 7.0], [2.0, 9.0]]),
        obstacle_radius=0.3,
        unknown_sensed_step=np.array([5, -1, 20]),
        sensor_range=3.0,
        grid=OccupancyGrid.from_points([5, 5], [5, 6], 1.0, bounds=(0, 10, 0, 10)),
        global_paths=[(0, path0), (steps // 2, path0 + [0.3, -0.3])],
        subgoals=np.tile([8.0, 8.0], (steps, 1)),
        subgoal_queue=[path0[3:] for _ in range(steps)],
        predicted=predicted,
        samples=sample_list,
    )


def legend_texts(legend: Legend) -> list[str]:
    return [t.get_text() for t in legend.get_texts()]


def assert_readable(fig: Figure, min_fontsize: float = 8.0) -> None:
    """Lay ``fig`` out and check what a reader needs: every title, axis label, tick label and
    legend text inside the canvas (renderer extents); every legend clear of every map and of every
    x label; legend text at least ``min_fontsize`` points."""
    canvas = FigureCanvasAgg(fig)
    fig.draw_without_rendering()
    renderer = canvas.get_renderer()
    width, height = fig.bbox.width, fig.bbox.height
    legends = fig.findobj(Legend)
    texts = [t for lg in legends for t in lg.get_texts()]
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label]
        box = ax.get_tightbbox(renderer)  # the axes with its drawn tick labels
        assert box.x0 >= -0.5 and box.y0 >= -0.5, f"{ax} leaves the canvas: {box}"
        assert box.x1 <= width + 0.5 and box.y1 <= height + 0.5, f"{ax} leaves the canvas: {box}"
    if fig.get_suptitle():
        texts.append(fig._suptitle)
    for text in texts:
        if not text.get_visible() or not text.get_text():
            continue
        box = text.get_window_extent(renderer)
        assert box.x0 >= -0.5 and box.y0 >= -0.5, f"{text.get_text()!r} leaves the canvas: {box}"
        assert box.x1 <= width + 0.5 and box.y1 <= height + 0.5, (
            f"{text.get_text()!r} leaves the canvas: {box} vs {width}x{height}"
        )
    for lg in legends:
        box = lg.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), "legend covers a plot"
            if ax.xaxis.label.get_text():
                assert not box.overlaps(ax.xaxis.label.get_window_extent(renderer)), (
                    f"legend covers the x label {ax.xaxis.label.get_text()!r}"
                )
        assert min(t.get_fontsize() for t in lg.get_texts()) >= min_fontsize


def gif_frames(path) -> int:
    with Image.open(path) as im:
        assert im.format == "GIF"
        return im.n_frames


# ----------------------------------------------------------------- static plots
def test_draw_grid_extent_and_colours(grid: OccupancyGrid) -> None:
    fig = Figure()
    ax = fig.add_subplot()
    unknown = np.zeros(grid.shape, dtype=bool)
    unknown[4, 0] = True
    g = OccupancyGrid(grid.occupied, grid.resolution, grid.origin, unknown)
    image = draw_grid(ax, g, inflated=0.5)
    assert tuple(image.get_extent()) == pytest.approx(grid.extent)
    assert ax.get_xlim() == pytest.approx(grid.extent[:2])
    assert ax.get_ylim() == pytest.approx(grid.extent[2:])
    assert ax.get_aspect() == 1.0
    rgba = image.get_array()
    r, c = np.argwhere(grid.occupied)[0]
    assert tuple(rgba[r, c, :3]) == (0.0, 0.0, 0.0)
    inflated_only = grid.inflated(0.5).occupied & ~grid.occupied
    r, c = np.argwhere(inflated_only)[0]
    assert 0.0 < rgba[r, c, 0] < 1.0 and rgba[r, c, 0] == rgba[r, c, 2]
    assert tuple(rgba[4, 0, :3]) not in {(0.0, 0.0, 0.0), (1.0, 1.0, 1.0), tuple(rgba[r, c, :3])}
    assert tuple(rgba[0, 0, :3]) == (1.0, 1.0, 1.0)


def test_draw_grid_rejects_mismatched_inflated(grid: OccupancyGrid) -> None:
    other = OccupancyGrid(np.zeros((2, 2), dtype=bool))
    with pytest.raises(ConfigError, match="shape"):
        draw_grid(Figure().add_subplot(), grid, inflated=other)


def test_plot_search_artists(grid: OccupancyGrid) -> None:
    path = make_path(grid)
    fig = plot_search(grid, path, inflated=0.5)
    assert isinstance(fig, Figure)
    (ax,) = fig.axes
    scatters = [c for c in ax.collections if isinstance(c, PathCollection)]
    assert len(scatters) == 1 and len(scatters[0].get_offsets()) == path.expanded
    np.testing.assert_allclose(scatters[0].get_array(), np.arange(path.expanded))
    np.testing.assert_allclose(ax.lines[0].get_xydata(), path.points)
    (legend,) = fig.legends
    texts = legend_texts(legend)
    assert texts[:2] == ["explored (30, dark = early)", "path (10 pts, 4.50 m long)"]
    assert {"start", "goal", "obstacle cell", "inflated cell"} <= set(texts)
    assert_readable(fig)
    title = ax.get_title()
    assert "astar" in title and "w=1" in title and "expanded 30" in title and "cost" in title


def test_plot_search_on_given_axes_and_real_plan(grid: OccupancyGrid) -> None:
    from groundnav.planning import plan

    path = plan(grid, (1.25, -1.75), (5.75, 0.25), "dijkstra", record_explored=True)
    fig = Figure()
    ax = fig.add_subplot()
    assert plot_search(grid, path, ax=ax, title="custom") is fig
    assert ax.get_title() == "custom"
    scatter = next(c for c in ax.collections if isinstance(c, PathCollection))
    assert len(scatter.get_offsets()) == path.expanded


def test_plot_compare_one_panel_per_path(grid: OccupancyGrid) -> None:
    paths = [make_path(grid, "dijkstra", 40), make_path(grid, "astar", 12), make_path(grid)]
    fig = plot_compare(grid, paths, labels=["a", "b", "c"], inflated=0.5)
    assert len(fig.axes) == 3
    for ax, path, label in zip(fig.axes, paths, "abc", strict=True):
        np.testing.assert_allclose(ax.lines[0].get_xydata(), path.points)
        assert ax.get_title().startswith(label)
    # each panel's own legend names its own explored count, not the last panel's
    panel_legends = [sub.legends for sub in fig.subfigs]
    assert [len(lg) for lg in panel_legends] == [1, 1, 1]
    for (legend,), n in zip(panel_legends, (40, 12, 30), strict=True):
        assert legend_texts(legend)[0] == f"explored ({n}, dark = early)"
    (shared,) = fig.legends
    assert {"start", "goal", "obstacle cell"} <= set(legend_texts(shared))
    assert not any("explored" in t for t in legend_texts(shared))
    assert_readable(fig)
    with pytest.raises(ConfigError, match="labels"):
        plot_compare(grid, paths, labels=["only one"])
    with pytest.raises(ConfigError, match="at least one"):
        plot_compare(grid, [])


def _polygon_centre(poly: Polygon) -> np.ndarray:
    return poly.get_xy()[:-1].mean(axis=0)


def test_draw_run_step_state() -> None:
    trace = make_trace()
    ax = Figure().add_subplot()
    artists = draw_run(ax, trace, step=10, show_samples=True)
    np.testing.assert_allclose(artists.driven.get_xydata(), trace.poses[:11, :2])
    np.testing.assert_allclose(_polygon_centre(artists.robot), trace.poses[10, :2], atol=1e-9)
    np.testing.assert_allclose(artists.path.get_xydata(), trace.global_paths[0][1])
    np.testing.assert_allclose(artists.predicted.get_xydata(), trace.predicted[10][:, :2])
    np.testing.assert_allclose(artists.queue.get_xydata(), trace.subgoal_queue[10])
    alphas = artists.unknown.get_facecolor()[:, 3]
    np.testing.assert_allclose(alphas, [1.0, 0.18, 0.18])
    assert isinstance(artists.samples, LineCollection)
    assert len(artists.samples.get_segments()) == 6
    artists.update(None)
    np.testing.assert_allclose(artists.path.get_xydata(), trace.global_paths[1][1])
    np.testing.assert_allclose(artists.unknown.get_facecolor()[:, 3], [1.0, 0.18, 1.0])


def test_rectangle_footprint_is_oriented() -> None:
    trace = make_trace(rect=(1.0, 0.5))
    artists = draw_run(Figure().add_subplot(), trace, step=0)
    xy = artists.robot.get_xy()[:-1]
    assert len(xy) == 4
    np.testing.assert_allclose(np.ptp(xy, axis=0), [1.0, 0.5])


def test_plot_run_axes_and_title() -> None:
    trace = make_trace()
    fig = plot_run(trace)
    assert len(fig.axes) == 3
    ax_map, ax_v, ax_w = fig.axes
    np.testing.assert_allclose(ax_v.lines[0].get_ydata(), trace.twists[:, 0])
    np.testing.assert_allclose(ax_w.lines[0].get_ydata(), trace.twists[:, 1])
    title = fig.get_suptitle()
    assert "reached" in title and "4.0 s" in title
    assert any(isinstance(p, Polygon) for p in ax_map.patches)


def test_plot_trajectories_and_panels(tmp_path) -> None:
    runs = [make_trace(), make_trace(steps=20, rect=(0.8, 0.5))]
    runs[1].outcome = Outcome.COLLISION
    fig = plot_trajectories(runs, ["first", "second"])
    (ax,) = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("first" in s and "reached" in s for s in labels)
    assert any("second" in s and "collision" in s for s in labels)

    fig = plot_panels(runs * 2 + runs[:1], ["a", "b", "c", "d", "e"])
    assert len(fig.axes) == 5
    assert "collision" in fig.axes[1].get_title()
    assert len(plot_panels(runs, ["x", "y"], ncols=1).axes) == 2
    with pytest.raises(ConfigError, match="ncols"):
        plot_panels(runs, ncols=0)

    out = save_figure(fig, tmp_path / "deep" / "panels.png")
    assert out.is_file() and out.stat().st_size > 0


# ----------------------------------------------------------------- animations
def test_frame_steps_subsamples() -> None:
    np.testing.assert_array_equal(frame_steps(5, 10), np.arange(6))
    steps = frame_steps(1000, 300)
    assert len(steps) <= 300 and steps[0] == 0 and steps[-1] == 1000


def test_animate_search_gif(grid: OccupancyGrid, tmp_path) -> None:
    path = make_path(grid, n_explored=30)
    out = animate_search(grid, path, tmp_path / "sub" / "search.gif", inflated=0.5, max_frames=10)
    assert out.is_file()
    assert 1 < gif_frames(out) <= 10


def test_animate_run_gif_with_samples(tmp_path) -> None:
    trace = make_trace(steps=40)
    out = animate_run(trace, tmp_path / "run.gif", show_samples=True, max_frames=25)
    assert 1 < gif_frames(out) <= 25


def test_animate_run_gif_rectangle_all_steps(tmp_path) -> None:
    trace = make_trace(steps=12, rect=(0.8, 0.5), samples=False)
    out = animate_run(trace, tmp_path / "rect.gif", fps=5)
    assert gif_frames(out) == 13


def test_animate_run_mp4(tmp_path) -> None:
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    out = animate_run(make_trace(steps=20), tmp_path / "run.mp4", fps=10)
    assert out.is_file() and out.stat().st_size > 0
    n_frames, _ = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert n_frames == 21


def test_mp4_without_extra_names_it(monkeypatch, grid: OccupancyGrid, tmp_path) -> None:
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(ConfigError) as info:
        animate_run(make_trace(steps=5), tmp_path / "run.mp4")
    assert str(info.value) == MP4_EXTRA_MESSAGE
    with pytest.raises(ConfigError, match=r"groundnav\[video\]"):
        animate_search(grid, make_path(grid), tmp_path / "s.mp4")
    assert not (tmp_path / "run.mp4").exists()


@pytest.mark.parametrize("name", ["run.avi", "run", "run.GIFF"])
def test_bad_suffix(tmp_path, name: str) -> None:
    with pytest.raises(ConfigError, match=r"\.gif, \.mp4") as info:
        animate_run(make_trace(steps=3), tmp_path / name)
    suffix = name.partition(".")[2]
    assert (suffix.lower() if suffix else "(none)") in str(info.value)


def test_bad_frame_options(grid: OccupancyGrid, tmp_path) -> None:
    with pytest.raises(ConfigError, match="max_frames"):
        animate_search(grid, make_path(grid), tmp_path / "s.gif", max_frames=1)
    with pytest.raises(ConfigError, match="fps"):
        animate_run(make_trace(steps=3), tmp_path / "r.gif", fps=0)


def test_no_figures_leak_into_pyplot(grid: OccupancyGrid) -> None:
    import matplotlib.pyplot as plt

    before = set(plt.get_fignums())
    plot_search(grid, make_path(grid))
    plot_run(make_trace(steps=5))
    assert set(plt.get_fignums()) == before


def test_core_modules_do_not_import_matplotlib() -> None:
    code = (
        "import sys\n"
        "import groundnav.planning, groundnav.grid, groundnav.sim.trace, groundnav.viz\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib'))\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert res.stdout.strip() == "[]"


def test_known_extent_crops_unknown_border() -> None:
    from groundnav.viz.plot import known_extent

    occ = np.zeros((40, 50), dtype=bool)
    unknown = np.ones_like(occ)
    unknown[10:20, 5:15] = False  # known block: rows 10..19, cols 5..14
    grid = OccupancyGrid(occ, 0.5, (-3.0, 2.0), unknown)
    x0, x1, y0, y1 = known_extent(grid, pad_cells=2)
    assert (x0, x1) == pytest.approx((-3.0 + 3 * 0.5, -3.0 + 17 * 0.5))
    assert (y0, y1) == pytest.approx((2.0 + 8 * 0.5, 2.0 + 22 * 0.5))
    full = OccupancyGrid(occ, 0.5, (-3.0, 2.0))
    assert known_extent(full) == full.extent


# ----------------------------------------------------------------- truthful figures
TWO_WALLS = """
##############
#............#
#...#........#
#...#....#...#
#...#....#...#
#...#....#...#
#........#...#
##############
"""


def _square_distance(points: np.ndarray, grid: OccupancyGrid) -> np.ndarray:
    """Distance from each point to the nearest occupied cell square (closed form, per square)."""
    centres = grid.occupied_points()
    half = grid.resolution / 2
    dx = np.maximum(np.abs(points[:, None, 0] - centres[None, :, 0]) - half, 0.0)
    dy = np.maximum(np.abs(points[:, None, 1] - centres[None, :, 1]) - half, 0.0)
    return np.hypot(dx, dy).min(axis=1)


def test_robot_radius_zone_is_drawn_where_no_cell_is_inflated() -> None:
    """1 m radius on 2 m cells: no cell centre is within 1 m of an occupied centre, so the grid
    has no inflated cells; the figure must not claim any, and must still show the zone."""
    from groundnav.viz.plot import draw_zone
    from groundnav.viz.zone import supersampling

    grid = OccupancyGrid.from_ascii(TWO_WALLS, resolution=2.0, origin=(-11.0, -11.0))
    assert not (grid.inflated(1.0).occupied & ~grid.occupied).any()
    free = np.argwhere(~grid.occupied)[[0, -1]]
    cells = np.array([free[0], free[-1]])
    x, y = grid.cell_to_world(cells[:, 0], cells[:, 1])
    path = Path(points=np.column_stack([x, y]), cells=cells, cost=1.0, expanded=0,
                explored=np.zeros((0, 2), dtype=int), planner="dijkstra", weight=0.0)
    fig = plot_search(grid, path, inflated=1.0)
    texts = legend_texts(fig.legends[0])
    assert "inflated cell" not in texts
    assert "robot radius (1 m) from obstacles" in texts
    ax = fig.axes[0]
    contour = draw_zone(ax, grid, 1.0)
    vertices = np.vstack([p.vertices for p in contour.get_paths()])
    assert len(vertices) > 50
    h = grid.resolution / supersampling(grid, 1.0, grid.occupied.size)
    err = np.abs(_square_distance(vertices, grid) - 1.0)
    assert err.max() <= 0.25 * h, err.max()  # the documented 0.21 h plus interpolation slack
    assert_readable(fig)


def test_zone_outline_only_with_a_known_small_radius(grid: OccupancyGrid) -> None:
    big = plot_search(grid, make_path(grid), inflated=2.0)  # 4 cells: grey cells show it
    assert not any("robot radius" in t for t in legend_texts(big.legends[0]))
    assert "inflated cell" in legend_texts(big.legends[0])
    as_grid = plot_search(grid, make_path(grid), inflated=grid.inflated(0.5))  # radius unknown
    assert not any("robot radius" in t for t in legend_texts(as_grid.legends[0]))
    with pytest.raises(ConfigError, match="robot radius in m >= 0"):
        plot_search(grid, make_path(grid), inflated=float("nan"))


def test_compare_on_willow_keeps_titles_and_labels_clear(shared_data) -> None:
    """The ROS Willow Garage map (mostly unknown border, 0.05 m cells): per-panel counts, title
    inside the canvas, legends off the maps and the x labels."""
    from groundnav import maps

    grid = maps.load(shared_data / "rosmaps/willow_garage/willow-full-0.05.yaml")
    free = np.argwhere(~grid.inflated(0.3).occupied)
    paths = []
    for n, planner in ((900, "dijkstra"), (400, "astar"), (100, "astar")):
        cells = free[:: len(free) // 40][:40]
        x, y = grid.cell_to_world(cells[:, 0], cells[:, 1])
        paths.append(Path(points=np.column_stack([x, y]), cells=cells, cost=50.0, expanded=n,
                          explored=free[:n], planner=planner, weight=0.0 if n == 900 else 1.0))
    fig = plot_compare(grid, paths, labels=["dijkstra", "astar w=1", "astar w=3"], inflated=0.3)
    for sub, n in zip(fig.subfigs, (900, 400, 100), strict=True):
        assert legend_texts(sub.legends[0])[0] == f"explored ({n}, dark = early)"
    assert {"unknown cell", "inflated cell"} <= set(legend_texts(fig.legends[0]))
    assert_readable(fig)


def test_run_legend_names_obstacles_as_drawn() -> None:
    trace = make_trace()  # unknown obstacles sensed at steps 5, never, 20
    fig = Figure()
    artists = draw_run(fig.add_subplot(), trace, step=2)
    texts = legend_texts(fig.axes[0].get_legend())
    assert {"known obstacle", "unknown obstacle, not yet sensed", "obstacle cell"} <= set(texts)
    assert "unknown obstacle, sensed" not in texts  # nothing sensed by step 2
    assert {"global path", "robot", "goal", "start", "sensor range"} <= set(texts)
    final = [h.get_label() for h in artists.legend_handles(artists.last_step)]
    assert "unknown obstacle, sensed" in final and "unknown obstacle, not yet sensed" in final
    trace.unknown_sensed_step = np.array([5, 10, 20])
    everything_seen = draw_run(Figure().add_subplot(), trace)
    final = [h.get_label() for h in everything_seen.legend_handles(everything_seen.last_step)]
    assert "unknown obstacle, not yet sensed" not in final
    assert "unknown obstacle, not yet sensed" in [h.get_label()
                                                 for h in everything_seen.legend_handles()]


def test_plot_run_legend_outside_and_dwa_alone() -> None:
    trace = make_trace()
    trace.global_paths, trace.grid = [], None  # DWA alone: no plan, no map
    fig = plot_run(trace)
    (legend,) = fig.legends
    texts = legend_texts(legend)
    assert "known obstacle" in texts and "unknown obstacle, sensed" in texts
    assert not {"global path", "sub-goal", "obstacle cell"} & set(texts)
    assert_readable(fig)
    assert_readable(plot_run(make_trace()))


def test_short_numbers_keeps_labels_distinct() -> None:
    from groundnav.viz.labels import short_numbers

    values = np.linspace(1.0, 3.0, 100)
    short = short_numbers([f"predict_time={float(v)!r}, seed=12345" for v in values])
    assert short[25] == "predict_time=1.505, seed=12345"
    assert len(set(short)) == 100
    assert short_numbers(["a=1.000001", "a=1.000002"]) == ["a=1.000001", "a=1.000002"]
    assert short_numbers(["w=2", "v=0.1", "x=1e-07", "run2.5"]) == ["w=2", "v=0.1", "x=1e-07",
                                                                  "run2.5"]


def test_sweep_panel_grid_reads_well() -> None:
    """The sweep's grid.png: axis labels on the outer panels (also over a short last row),
    short titles, one legend naming the obstacles, no layout warning (warnings are errors)."""
    values = np.linspace(1.0, 3.0, 23)  # 5 columns, the last row has 3 panels
    runs = [make_trace(steps=4, samples=False) for _ in values]
    fig = plot_panels(runs, [f"predict_time={float(v)!r}" for v in values])
    assert len(fig.axes) == 23
    assert fig.axes[1].get_title().splitlines()[0] == "predict_time=1.091"
    with_x = [i for i, ax in enumerate(fig.axes) if ax.get_xlabel() == "x [m]"]
    assert with_x == [18, 19, 20, 21, 22]
    assert [i for i, ax in enumerate(fig.axes) if ax.get_ylabel() == "y [m]"] == [0, 5, 10, 15, 20]
    (legend,) = fig.legends
    assert {"known obstacle", "driven", "robot"} <= set(legend_texts(legend))
    assert_readable(fig)


def test_hundred_run_overlay_lays_out() -> None:
    """A 100-run sweep's overlay.png used to list 100 legend lines, which collapsed the layout
    (a warning, an error here): now a colour bar and one legend line per outcome."""
    values = np.linspace(1.0, 3.0, 100)
    runs = [make_trace(steps=4, samples=False) for _ in values]
    runs[3].outcome = Outcome.COLLISION
    fig = plot_trajectories(runs, [f"predict_time={float(v)!r}" for v in values])
    texts = legend_texts(fig.axes[0].get_legend())
    assert "end: reached (99 runs)" in texts and "end: collision (1 run)" in texts
    assert len(fig.axes) == 2  # the map and its run colour bar
    bar_labels = [t.get_text() for t in fig.axes[1].get_xticklabels()]
    assert bar_labels[0] == "predict_time=1" and "predict_time=1.505" in bar_labels
    assert_readable(fig)


def test_benchmark_figures_keep_legends_off_the_data() -> None:
    from groundnav.viz.plot import plot_barn, plot_movingai

    rows = [{"planner": p, "optimal": 10.0 * k, "expanded": 50 * k * (i + 1)}
            for i, p in enumerate(("dijkstra", "astar")) for k in range(1, 20)]
    fig = plot_movingai(rows)
    assert legend_texts(fig.axes[0].get_legend()) == ["dijkstra", "astar"]
    assert_readable(fig)
    per = [{"world": w, "outcome": "reached" if w % 7 else "collision", "time": 8.0 + w % 3,
            "t_opt": 5.0, "score": 0.3 if w % 7 else 0.0} for w in range(40)]
    totals = {"per_world": per, "robot": "jackal", "objective": "ros", "successes": 34,
              "worlds": 40, "mean_score": 0.255}
    fig = plot_barn(totals)
    texts = legend_texts(fig.axes[0].get_legend())
    assert texts == ["collision", "reached", "t_opt", "2 t_opt"]  # outcomes in world order
    assert_readable(fig)


def _edge_is_blank(frame: np.ndarray, width: int = 2) -> bool:
    """Whether a frame's outer ``width`` pixels are all white: nothing drawn is cut off."""
    edges = [frame[:width], frame[-width:], frame[:, :width], frame[:, -width:]]
    return all((e >= 250).all() for e in edges)


def test_animation_frames_hold_their_legend_and_title(grid: OccupancyGrid, tmp_path) -> None:
    dwa_alone = make_trace(steps=6, samples=False)  # laid out like dwa-field, which clipped
    dwa_alone.global_paths, dwa_alone.grid, dwa_alone.obstacle_radius = [], None, 0.0
    dwa_alone.known_obstacles = np.array([[-1.0, -1.0], [5.0, 4.0], [9.0, 11.0], [15.0, 15.0]])
    dwa_alone.unknown_obstacles = np.zeros((0, 2))
    dwa_alone.unknown_sensed_step = np.zeros(0, dtype=int)
    dwa_alone.robot_radius, dwa_alone.sensor_range, dwa_alone.goal_tolerance = 1.0, 5.0, 1.0
    outs = [
        animate_run(make_trace(steps=6, samples=False), tmp_path / "run.gif", max_frames=3),
        animate_run(dwa_alone, tmp_path / "dwa.gif", max_frames=3),
        animate_search(grid, make_path(grid), tmp_path / "search.gif", inflated=0.5, max_frames=3),
    ]
    for out in outs:
        with Image.open(out) as im:
            assert im.size[0] % 2 == 0 and im.size[1] % 2 == 0
            im.seek(im.n_frames - 1)
            assert _edge_is_blank(np.asarray(im.convert("RGB")))


def test_controller_comparison_figure_labels_every_bar() -> None:
    from groundnav.viz.plot import plot_controller_comparison

    rows = [{"robot": r, "controller": c, "reached": f"{n}/30", "_score": s}
            for r, c, n, s in [("circle", "dwa (ros)", 30, 0.47), ("circle", "mppi", 30, 0.5),
                               ("rectangle", "dwa (ros)", 30, 0.49),
                               ("rectangle", "mppi", 29, 0.45)]]
    fig = plot_controller_comparison(rows)
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["dwa (ros)", "mppi"]
    assert sorted(t.get_text() for t in ax.texts) == ["29/30", "30/30", "30/30", "30/30"]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["circle", "rectangle"]
    heights = sorted(round(p.get_height(), 2) for p in ax.patches)
    assert heights == [0.45, 0.47, 0.49, 0.5]
    assert ax.get_ylabel() and ax.get_xlabel()
