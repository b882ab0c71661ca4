"""Static plots of grids, searches and runs (``ax=None`` style; each function returns a Figure).

Figures are built with :class:`matplotlib.figure.Figure` directly rather than through pyplot, so
nothing is kept in pyplot's figure registry and no figure leaks (see the Matplotlib gallery page
"Embed in a web application server", https://matplotlib.org/stable/gallery/user_interfaces/
web_application_server_sgskip.html). Layout uses the constrained layout engine (Matplotlib's
"Constrained layout guide"); grids are shown with ``imshow(origin="lower", extent=...)`` so that
the axes are in metres and row 0 is at the bottom (Matplotlib's "Positioning and orientation of
imshow images").
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning.path import Path
from groundnav.sim.trace import Outcome, Trace
from groundnav.viz.labels import short_numbers
from groundnav.viz.zone import obstacle_distance

FREE_RGBA = (1.0, 1.0, 1.0, 1.0)
OCCUPIED_RGBA = (0.0, 0.0, 0.0, 1.0)
INFLATED_RGBA = (0.62, 0.62, 0.62, 1.0)
UNKNOWN_RGBA = (0.55, 0.70, 0.90, 1.0)

KNOWN_COLOR = "0.15"
UNKNOWN_COLOR = "tab:red"
UNSENSED_ALPHA = 0.18
PATH_COLOR = "tab:blue"
TRACE_COLOR = "tab:orange"
PREDICTED_COLOR = "tab:green"
SUBGOAL_COLOR = "tab:purple"
GOAL_COLOR = "tab:red"
ROBOT_COLOR = "tab:orange"
ZONE_COLOR = "0.35"
ZONE_STYLE = "--"
ZONE_OUTLINE_CELLS = 3.0

LEGEND_FONTSIZE = 9
TITLE_FONTSIZE = 10

OUTCOME_COLORS = {
    Outcome.REACHED: "tab:green",
    Outcome.COLLISION: "tab:red",
    Outcome.TIMEOUT: "tab:orange",
    Outcome.STUCK: "tab:brown",
    Outcome.NO_PATH: "tab:gray",
}

_CIRCLE_VERTICES = 32


# ----------------------------------------------------------------- helpers
def new_figure(figsize: tuple[float, float] = (6.0, 5.0), dpi: float = 100.0) -> Figure:
    """A pyplot-free Figure with the constrained layout engine."""
    return Figure(figsize=figsize, dpi=dpi, layout="constrained")


def _figure_of(ax: Axes) -> Figure:
    """The top-level Figure an Axes belongs to."""
    fig = ax.figure
    while getattr(fig, "figure", fig) is not fig:
        fig = fig.figure
    return fig  # type: ignore[return-value]


def save_figure(fig: Figure, path: str | FsPath, dpi: float | None = None) -> FsPath:
    """Save ``fig`` to ``path`` (creating its folder) and close it, so batch scripts do not leak."""
    out = FsPath(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi if dpi is not None else "figure")
    close_figure(fig)
    return out


def close_figure(fig: Figure) -> None:
    """Release ``fig``: drop it from pyplot's registry if pyplot knows it, and clear it."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)
    fig.clear()


def fit_to_content(fig: Figure, pad: float = 0.1, passes: int = 4) -> Figure:
    """Resize ``fig`` so everything it draws fits inside with ``pad`` inches to spare.

    The constrained layout fills a given size, but a fixed-aspect map cannot stretch, so a guessed
    size leaves bands of white or pushes titles and labels off the canvas. Here the layout is run,
    the drawn content measured (``Figure.get_tightbbox``) and the size set to it, a few times
    until it settles: the figure is as large as its content, never smaller.
    """
    canvas = FigureCanvasAgg(fig) if not isinstance(fig.canvas, FigureCanvasAgg) else fig.canvas
    for _ in range(passes):
        fig.draw_without_rendering()
        box = fig.get_tightbbox(canvas.get_renderer())
        width, height = fig.get_size_inches()
        inside = box.x0 >= 0 and box.y0 >= 0 and box.x1 <= width and box.y1 <= height
        target = (box.width + 2 * pad, box.height + 2 * pad)
        if inside and abs(target[0] - width) < 0.05 and abs(target[1] - height) < 0.05:
            break
        fig.set_size_inches(*target)
    return fig


def legend_outside(ax: Axes, handles: Sequence[Artist], **kw: Any) -> Legend:
    """An Axes legend just right of ``ax`` (outside the map, so it hides nothing); the
    constrained layout makes room for it."""
    opts: dict[str, Any] = {
        "loc": "upper left",
        "bbox_to_anchor": (1.02, 1.0),
        "borderaxespad": 0.0,
        "fontsize": LEGEND_FONTSIZE,
        "frameon": False,
    }
    return ax.legend(handles=list(handles), **(opts | kw))


@dataclass(frozen=True)
class Inflation:
    """What a plot knows of the robot-radius zone: the planner's inflated grid (cells whose
    centre is within the radius of an occupied centre) and, when given, the radius itself."""

    grid: OccupancyGrid | None = None
    radius: float | None = None


def resolve_inflation(
    grid: OccupancyGrid, inflated: OccupancyGrid | float | Inflation | None
) -> Inflation:
    """``inflated`` (None, an inflated grid of the same shape, or a robot radius in m) as an
    :class:`Inflation`; a radius is inflated here, once."""
    if inflated is None:
        return Inflation()
    if isinstance(inflated, Inflation):
        return inflated
    if isinstance(inflated, OccupancyGrid):
        if inflated.shape != grid.shape:
            raise ConfigError(
                f"inflated grid shape {inflated.shape} must equal the grid shape {grid.shape}"
            )
        return Inflation(grid=inflated)
    try:
        radius = float(inflated)
    except (TypeError, ValueError):
        radius = math.nan
    if isinstance(inflated, bool) or not math.isfinite(radius) or radius < 0:
        raise ConfigError(
            f"inflated must be None, an OccupancyGrid or a robot radius in m >= 0, "
            f"got {inflated!r}"
        )
    return Inflation(grid=grid.inflated(radius), radius=radius)


def grid_image(
    grid: OccupancyGrid, inflated: OccupancyGrid | float | Inflation | None = None
) -> np.ndarray:
    """RGBA image (rows, cols, 4), row 0 = bottom: free white, inflation grey, obstacles black,
    unknown cells light blue."""
    img = np.empty((*grid.shape, 4))
    img[:] = FREE_RGBA
    infl = resolve_inflation(grid, inflated).grid
    if infl is not None:
        img[infl.occupied & ~grid.occupied] = INFLATED_RGBA
    img[grid.occupied] = OCCUPIED_RGBA
    if grid.unknown is not None:
        img[grid.unknown] = UNKNOWN_RGBA
    return img


def grid_legend_handles(
    grid: OccupancyGrid, inflated: OccupancyGrid | float | Inflation | None = None
) -> list[Artist]:
    """Legend proxies for the cell colours that :func:`draw_grid` actually shows, and for the
    robot-radius outline when the radius is known: an entry only for what is drawn."""
    handles: list[Artist] = []
    if (grid.occupied & ~_unknown(grid)).any():
        handles.append(Patch(facecolor=OCCUPIED_RGBA, label="obstacle cell"))
    infl = resolve_inflation(grid, inflated)
    if infl.grid is not None and (infl.grid.occupied & ~grid.occupied).any():
        handles.append(Patch(facecolor=INFLATED_RGBA, label="inflated cell"))
    if _outline_zone(grid, infl):
        handles.append(
            Line2D([], [], color=ZONE_COLOR, ls=ZONE_STYLE, lw=1.2,
                   label=f"robot radius ({infl.radius:.3g} m) from obstacles")
        )
    if _unknown(grid).any():
        handles.append(Patch(facecolor=UNKNOWN_RGBA, label="unknown cell"))
    return handles


def _outline_zone(grid: OccupancyGrid, infl: Inflation) -> bool:
    """Whether to outline the true robot-radius zone: when the radius is known and under
    :data:`ZONE_OUTLINE_CELLS` cells, where inflated cells show it badly or not at all (1 m on
    2 m cells inflates nothing); at finer resolutions the grey cells already show it."""
    return (
        infl.radius is not None
        and 0 < infl.radius < ZONE_OUTLINE_CELLS * grid.resolution
        and bool(grid.occupied.any())
    )


def _unknown(grid: OccupancyGrid) -> np.ndarray:
    return grid.unknown if grid.unknown is not None else np.zeros(grid.shape, dtype=bool)


def known_extent(grid: OccupancyGrid, pad_cells: int = 4) -> tuple[float, float, float, float]:
    """The grid's extent cropped to its known (not unknown) cells plus a few cells: a ROS map is
    often mostly unknown, and the part worth looking at is small."""
    xmin, xmax, ymin, ymax = grid.extent
    if grid.unknown is None or not grid.unknown.any() or grid.unknown.all():
        return xmin, xmax, ymin, ymax
    rows = np.flatnonzero((~grid.unknown).any(axis=1))
    cols = np.flatnonzero((~grid.unknown).any(axis=0))
    res = grid.resolution
    ox, oy = grid.origin
    return (
        max(xmin, ox + (cols[0] - pad_cells) * res),
        min(xmax, ox + (cols[-1] + 1 + pad_cells) * res),
        max(ymin, oy + (rows[0] - pad_cells) * res),
        min(ymax, oy + (rows[-1] + 1 + pad_cells) * res),
    )


def draw_grid(
    ax: Axes, grid: OccupancyGrid, inflated: OccupancyGrid | float | Inflation | None = None
):
    """Draw ``grid`` on ``ax`` in metres over its true extent with equal aspect.

    Obstacles are black, cells occupied only after inflation grey, unknown cells light blue.
    ``inflated`` is an inflated grid of the same shape or a robot radius in metres; with a radius
    the true zone (every point within the radius of an obstacle cell) is outlined too, since at
    a coarse resolution no cell centre may fall inside it (1 m on 2 m cells). Returns the
    AxesImage.
    """
    infl = resolve_inflation(grid, inflated)
    xmin, xmax, ymin, ymax = grid.extent
    image = ax.imshow(
        grid_image(grid, infl),
        origin="lower",
        extent=(xmin, xmax, ymin, ymax),
        interpolation="nearest",
        zorder=0,
    )
    window = known_extent(grid)
    if _outline_zone(grid, infl):
        draw_zone(ax, grid, infl.radius, window)
    ax.set_xlim(window[0], window[1])
    ax.set_ylim(window[2], window[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return image


def draw_zone(
    ax: Axes,
    grid: OccupancyGrid,
    radius: float,
    window: tuple[float, float, float, float] | None = None,
):
    """Outline, dashed, every point within ``radius`` m of an obstacle cell (the set the robot's
    centre must stay out of); see :func:`groundnav.viz.zone.obstacle_distance`. Returns the
    contour set, or None when there is nothing to outline."""
    field = obstacle_distance(grid, radius, window)
    if field is None or radius <= 0:
        return None
    xs, ys, dist = field
    if not (dist.min() < radius < dist.max()):
        return None
    contour = ax.contour(
        xs, ys, dist, levels=[radius], colors=[ZONE_COLOR], linestyles=[ZONE_STYLE],
        linewidths=1.0, zorder=2,
    )
    contour.set_in_layout(False)  # it reaches past the view limits; the layout must not see that
    return contour


def _cell_marker_size(ax: Axes, grid: OccupancyGrid) -> float:
    """Scatter marker area (points^2) that roughly fills one grid cell on ``ax``."""
    fig = _figure_of(ax)
    width_in = fig.get_figwidth() * ax.get_position().width
    height_in = fig.get_figheight() * ax.get_position().height
    side = min(width_in * 72.0 / grid.cols, height_in * 72.0 / grid.rows)
    return max(side * 0.9, 0.5) ** 2


def search_title(path: Path) -> str:
    """'planner (w=weight): cost X m, expanded N' for a Path."""
    weight = "" if path.planner == "dijkstra" else f" (w={path.weight:g})"
    return f"{path.planner}{weight}: cost {path.cost:.2f} m, expanded {path.expanded}"


def _explored_proxy(n: int) -> Line2D:
    """Legend entry for the explored cells (a readable square, whatever the cell size)."""
    return Line2D([], [], ls="", marker="s", ms=8, mew=0, alpha=0.8,
                  color=colormaps["viridis"](0.5), label=f"explored ({n}, dark = early)")


def draw_search(
    ax: Axes,
    grid: OccupancyGrid,
    path: Path,
    inflated: OccupancyGrid | float | Inflation | None = None,
    title: str | None = None,
    legend: bool = True,
) -> dict[str, Any]:
    """Draw grid, explored cells (coloured by expansion order), path, start and goal on ``ax``.

    With ``legend`` the legend goes right of the axes, outside the map. Returns the artists by
    name: ``image``, ``explored`` (PathCollection), ``path`` (Line2D), ``start``, ``goal`` and
    ``handles`` (the legend entries: this search's own counts first, then the grid's).
    """
    infl = resolve_inflation(grid, inflated)
    image = draw_grid(ax, grid, infl)
    explored = np.asarray(path.explored, dtype=np.int64).reshape(-1, 2)
    ex, ey = grid.cell_to_world(explored[:, 0], explored[:, 1])
    scatter = ax.scatter(
        np.atleast_1d(ex),
        np.atleast_1d(ey),
        c=np.arange(len(explored)),
        cmap="viridis",
        marker="s",
        s=_cell_marker_size(ax, grid),
        alpha=0.55,
        linewidths=0,
        zorder=1,
    )
    pts = np.asarray(path.points, dtype=float)
    (line,) = ax.plot(
        pts[:, 0], pts[:, 1], color="tab:red", lw=2.0, zorder=3,
        label=f"path ({len(pts)} pts, {path.cost:.2f} m)",
    )
    (start,) = ax.plot(*pts[0], "o", color="tab:green", ms=8, zorder=4, label="start")
    (goal,) = ax.plot(*pts[-1], "*", color="gold", mec="k", ms=13, zorder=4, label="goal")
    ax.set_title(search_title(path) if title is None else title, fontsize=TITLE_FONTSIZE)
    handles = [_explored_proxy(len(explored)), line, start, goal, *grid_legend_handles(grid, infl)]
    if legend:
        legend_outside(ax, handles)
    return {"image": image, "explored": scatter, "path": line, "start": start, "goal": goal,
            "handles": handles}


# ----------------------------------------------------------------- searches
def plot_search(
    grid: OccupancyGrid,
    path: Path,
    inflated: OccupancyGrid | float | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """One planning query: explored cells by expansion order, the path, start and goal.

    The default title names the planner, weight, cost and number of expanded nodes; the legend
    sits right of the map.
    """
    if ax is not None:
        draw_search(ax, grid, path, inflated, title)
        return _figure_of(ax)
    x0, x1, y0, y1 = known_extent(grid)
    fig = new_figure(figsize=(8.5, max(3.5, 5.0 * (y1 - y0) / (x1 - x0) + 0.9)))
    artists = draw_search(fig.add_subplot(), grid, path, inflated, title, legend=False)
    fig.legend(handles=artists["handles"], loc="outside right upper", fontsize=LEGEND_FONTSIZE,
               frameon=False)
    return fit_to_content(fig)


def plot_compare(
    grid: OccupancyGrid,
    paths: Sequence[Path],
    labels: Sequence[str] | None = None,
    inflated: OccupancyGrid | float | None = None,
) -> Figure:
    """Several queries on one grid side by side, one panel per Path (e.g. Dijkstra vs A*).

    Each panel is a subfigure with its own legend below it (its explored count and path length);
    what all panels share (start, goal, cell colours) is in one legend at the bottom.
    """
    paths = list(paths)
    if not paths:
        raise ConfigError("plot_compare needs at least one Path, got none")
    if labels is not None and len(labels) != len(paths):
        raise ConfigError(f"labels must have one entry per path ({len(paths)}), got {len(labels)}")
    infl = resolve_inflation(grid, inflated)
    x0, x1, y0, y1 = known_extent(grid)
    panel = 4.4
    fig = new_figure(figsize=(panel * len(paths), (panel - 0.7) * (y1 - y0) / (x1 - x0) + 1.9))
    subfigs = fig.subfigures(1, len(paths), squeeze=False)[0]
    first: Axes | None = None
    shared: list[Artist] = []
    for i, (sub, path) in enumerate(zip(subfigs, paths, strict=True)):
        ax = sub.add_subplot()
        if first is None:
            first = ax
        else:
            ax.sharex(first)
            ax.sharey(first)
        title = search_title(path) if labels is None else f"{labels[i]}\n{search_title(path)}"
        artists = draw_search(ax, grid, path, infl, title, legend=False)
        own, shared = artists["handles"][:2], artists["handles"][2:]
        sub.legend(handles=own, loc="outside lower center", fontsize=LEGEND_FONTSIZE,
                   frameon=False)
    fig.legend(handles=shared, loc="outside lower center", ncols=min(len(shared), 6),
               fontsize=LEGEND_FONTSIZE, frameon=False)
    return fit_to_content(fig)


# ----------------------------------------------------------------- runs
def _at(seq: Sequence[Any] | np.ndarray, k: int) -> Any:
    """``seq[k]`` clipped to the last entry; None when ``seq`` is empty."""
    if seq is None or len(seq) == 0:
        return None
    return seq[min(max(k, 0), len(seq) - 1)]


def _latest_path(trace: Trace, step: int) -> np.ndarray | None:
    """Points of the latest global (re)plan made at or before ``step``."""
    latest = None
    for s, pts in trace.global_paths:
        if s <= step or latest is None:
            latest = pts
    return None if latest is None else np.asarray(latest, dtype=float).reshape(-1, 2)


def footprint_polygon(trace: Trace, pose: np.ndarray) -> np.ndarray:
    """(V, 2) outline of the robot footprint at ``pose`` (circle, or rectangle if robot_rect)."""
    x, y, yaw = (float(v) for v in pose[:3])
    if trace.robot_rect is not None:
        length, width = trace.robot_rect
        body = np.array(
            [
                [length / 2, width / 2],
                [-length / 2, width / 2],
                [-length / 2, -width / 2],
                [length / 2, -width / 2],
            ]
        )
    else:
        a = np.linspace(0.0, 2.0 * math.pi, _CIRCLE_VERTICES, endpoint=False)
        r = max(trace.robot_radius, 1e-3)
        body = np.column_stack([r * np.cos(a), r * np.sin(a)])
    c, s = math.cos(yaw), math.sin(yaw)
    return body @ np.array([[c, s], [-s, c]]) + (x, y)


def heading_arrow(trace: Trace, pose: np.ndarray) -> np.ndarray:
    """(7, 2) outline of an arrow from the robot centre along its heading."""
    x, y, yaw = (float(v) for v in pose[:3])
    size = trace.robot_rect[0] / 2 if trace.robot_rect is not None else trace.robot_radius
    size = max(size, 0.1)
    shaft, head, w = 0.75 * size, 1.3 * size, 0.12 * size
    body = np.array(
        [[0, w], [shaft, w], [shaft, 3 * w], [head, 0], [shaft, -3 * w], [shaft, -w], [0, -w]]
    )
    c, s = math.cos(yaw), math.sin(yaw)
    return body @ np.array([[c, s], [-s, c]]) + (x, y)


def _circle(center: Sequence[float], radius: float) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * math.pi, 64)
    return np.column_stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)])


def run_bounds(trace: Trace) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) to show a run: the grid extent, else all drawn points padded."""
    if isinstance(trace.grid, OccupancyGrid):
        kx0, kx1, ky0, ky1 = known_extent(trace.grid)
        xy = np.asarray(trace.poses, dtype=float).reshape(-1, 3)[:, :2]
        if len(xy):
            pad = trace.robot_radius + trace.grid.resolution
            kx0, kx1 = min(kx0, xy[:, 0].min() - pad), max(kx1, xy[:, 0].max() + pad)
            ky0, ky1 = min(ky0, xy[:, 1].min() - pad), max(ky1, xy[:, 1].max() + pad)
        return kx0, kx1, ky0, ky1
    pts = [
        np.asarray(trace.poses, dtype=float).reshape(-1, 3)[:, :2],
        np.asarray(trace.known_obstacles, dtype=float).reshape(-1, 2),
        np.asarray(trace.unknown_obstacles, dtype=float).reshape(-1, 2),
        np.array([trace.start[:2], trace.goal[:2]], dtype=float),
    ]
    allp = np.vstack(pts)
    pad = max(trace.robot_radius, trace.obstacle_radius, trace.goal_tolerance, 0.5) + 0.5
    return (
        float(allp[:, 0].min() - pad),
        float(allp[:, 0].max() + pad),
        float(allp[:, 1].min() - pad),
        float(allp[:, 1].max() + pad),
    )


def _obstacles(ax: Axes, pts: np.ndarray, radius: float, **kw: Any):
    """Point obstacles as discs of ``radius`` m (EllipseCollection in data units) or markers."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    if radius > 0:
        d = np.full(len(pts), 2.0 * radius)
        coll = EllipseCollection(
            d, d, np.zeros(len(pts)), units="xy", offsets=pts, offset_transform=ax.transData, **kw
        )
        ax.add_collection(coll, autolim=False)
        return coll
    return ax.scatter(pts[:, 0], pts[:, 1], s=12, marker="s", linewidths=0, **kw)


class RunArtists:
    """The artists :func:`draw_run` created, with :meth:`update` to show another step.

    Static parts (grid, known obstacles, start, goal) are drawn once; ``update`` moves the rest
    (listed in ``dynamic``, in drawing order), which is what the animations call per frame.
    """

    def __init__(self, ax: Axes, trace: Trace, show_samples: bool = False, legend: bool = True):
        self.ax = ax
        self.trace = trace
        self.show_samples = show_samples
        self.unknown_sensed = np.asarray(trace.unknown_sensed_step, dtype=int).reshape(-1)
        self.poses = np.asarray(trace.poses, dtype=float).reshape(-1, 3)
        xmin, xmax, ymin, ymax = run_bounds(trace)
        if isinstance(trace.grid, OccupancyGrid):
            draw_grid(ax, trace.grid)
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")

        known = np.asarray(trace.known_obstacles, dtype=float).reshape(-1, 2)
        self.known = None
        if len(known):
            self.known = _obstacles(
                ax, known, trace.obstacle_radius, facecolors=KNOWN_COLOR, zorder=2
            )
        unknown = np.asarray(trace.unknown_obstacles, dtype=float).reshape(-1, 2)
        self.unknown = None
        if len(unknown):
            self.unknown = _obstacles(
                ax,
                unknown,
                trace.obstacle_radius,
                facecolors=UNKNOWN_COLOR,
                edgecolors=UNKNOWN_COLOR,
                zorder=2,
            )
        self.samples = None
        if show_samples:
            cmap = colormaps["plasma_r"].with_extremes(bad=(0.6, 0.6, 0.6, 0.4))
            self.samples = LineCollection(
                [], cmap=cmap, lw=0.6, alpha=0.5, zorder=2.5, label="DWA samples (by cost)"
            )
            ax.add_collection(self.samples, autolim=False)

        self.initial_path = None
        if len(trace.global_paths) > 1:
            p0 = np.asarray(trace.global_paths[0][1], dtype=float).reshape(-1, 2)
            (self.initial_path,) = ax.plot(
                p0[:, 0],
                p0[:, 1],
                "--",
                color=PATH_COLOR,
                lw=1.0,
                alpha=0.4,
                zorder=3,
                label="initial plan",
            )
        (self.path,) = ax.plot([], [], "-", color=PATH_COLOR, lw=1.6, zorder=3, label="global path")
        (self.queue,) = ax.plot(
            [], [], ".", color=SUBGOAL_COLOR, ms=5, alpha=0.6, zorder=4, label="sub-goal queue"
        )
        (self.subgoal,) = ax.plot(
            [], [], "D", color=SUBGOAL_COLOR, ms=7, mec="k", zorder=5, label="sub-goal"
        )
        (self.predicted,) = ax.plot(
            [], [], "-", color=PREDICTED_COLOR, lw=2.0, zorder=5, label="DWA prediction"
        )
        (self.driven,) = ax.plot([], [], "-", color=TRACE_COLOR, lw=1.8, zorder=6, label="driven")
        gx, gy = float(trace.goal[0]), float(trace.goal[1])
        tol = _circle((gx, gy), max(trace.goal_tolerance, 0.0))
        (self.goal_tol,) = ax.plot(
            tol[:, 0], tol[:, 1], ":", color=GOAL_COLOR, lw=1.0, zorder=4, label="goal tolerance"
        )
        (self.goal,) = ax.plot(gx, gy, "*", color="gold", mec="k", ms=13, zorder=7, label="goal")
        sx, sy = float(trace.start[0]), float(trace.start[1])
        (self.start,) = ax.plot(sx, sy, "o", color="tab:green", ms=6, zorder=7, label="start")
        self.sensor = None
        if trace.sensor_range:
            (self.sensor,) = ax.plot(
                [], [], "--", color="tab:cyan", lw=0.9, zorder=4, label="sensor range"
            )
        self.robot = Polygon(
            np.zeros((3, 2)),
            closed=True,
            fc=ROBOT_COLOR,
            ec="k",
            alpha=0.6,
            zorder=8,
            label="robot",
        )
        ax.add_patch(self.robot)
        self.arrow = Polygon(np.zeros((3, 2)), closed=True, fc="k", ec="k", lw=0.5, zorder=9)
        ax.add_patch(self.arrow)
        moving = (
            self.unknown,
            self.samples,
            self.path,
            self.queue,
            self.subgoal,
            self.predicted,
            self.driven,
            self.sensor,
            self.robot,
            self.arrow,
        )
        self.dynamic = sorted((a for a in moving if a is not None), key=lambda a: a.get_zorder())
        if not trace.global_paths:  # DWA alone: no global path, the sub-goal is the goal
            for artist in (self.path, self.queue, self.subgoal):
                artist.set_label("_nolegend_")
        if legend:
            legend_outside(ax, self.legend_handles())

    def legend_handles(self, step: int | None = None) -> list[Artist]:
        """Legend entries for what is drawn at ``step`` (None: at any step, as an animation
        shows): the run's artists that have data, then obstacles and map cells."""
        drawn = [
            self.initial_path, self.path, self.queue, self.subgoal, self.samples,
            self.predicted, self.driven, self.robot, self.sensor, self.start, self.goal,
            self.goal_tol,
        ]
        handles: list[Artist] = [
            a for a in drawn
            if a is not None and not a.get_label().startswith("_")
            and (step is None or _has_data(a))
        ]
        marker = "o" if self.trace.obstacle_radius > 0 else "s"

        def obstacle(color: str, label: str, alpha: float = 1.0) -> Line2D:
            return Line2D([], [], ls="", marker=marker, ms=7, mew=0, color=color, alpha=alpha,
                          label=label)

        if self.known is not None:
            handles.append(obstacle(KNOWN_COLOR, "known obstacle"))
        if self.unknown is not None:
            seen = self.unknown_sensed
            sensed = seen >= 0 if step is None else (seen >= 0) & (seen <= step)
            unsensed = seen != 0 if step is None else ~sensed
            if sensed.any():
                handles.append(obstacle(UNKNOWN_COLOR, "unknown obstacle, sensed"))
            if unsensed.any():
                handles.append(
                    obstacle(UNKNOWN_COLOR, "unknown obstacle, not yet sensed", UNSENSED_ALPHA)
                )
        if isinstance(self.trace.grid, OccupancyGrid):
            handles += grid_legend_handles(self.trace.grid)
        return handles

    @property
    def last_step(self) -> int:
        return max(len(self.poses) - 1, 0)

    def update(self, step: int | None = None) -> None:
        """Show the state at ``step`` (default: the final step)."""
        trace = self.trace
        k = self.last_step if step is None else int(np.clip(step, 0, self.last_step))
        if self.unknown is not None:
            n = len(self.unknown_sensed)
            sensed = (self.unknown_sensed >= 0) & (self.unknown_sensed <= k)
            alpha = np.where(sensed, 1.0, UNSENSED_ALPHA)
            rgba = np.tile(np.array([0.84, 0.15, 0.16, 1.0]), (n, 1))
            rgba[:, 3] = alpha
            self.unknown.set_facecolor(rgba)
            self.unknown.set_edgecolor(rgba)
        pts = _latest_path(trace, k)
        self.path.set_data(*(pts.T if pts is not None else ([], [])))
        queue = _at(trace.subgoal_queue, k)
        q = np.asarray(queue, dtype=float).reshape(-1, 2) if queue is not None else np.zeros((0, 2))
        self.queue.set_data(q[:, 0], q[:, 1])
        sg = _at(trace.subgoals, k)
        self.subgoal.set_data(*(([sg[0]], [sg[1]]) if sg is not None else ([], [])))
        pred = _at(trace.predicted, k)
        if pred is not None and len(pred):
            pred = np.asarray(pred, dtype=float)
            self.predicted.set_data(pred[:, 0], pred[:, 1])
        else:
            self.predicted.set_data([], [])
        if self.samples is not None:
            self._update_samples(_at(trace.samples, k))
        if len(self.poses):
            pose = self.poses[k]
            self.driven.set_data(self.poses[: k + 1, 0], self.poses[: k + 1, 1])
            self.robot.set_xy(footprint_polygon(trace, pose))
            self.arrow.set_xy(heading_arrow(trace, pose))
            if self.sensor is not None:
                ring = _circle(pose[:2], float(trace.sensor_range))
                self.sensor.set_data(ring[:, 0], ring[:, 1])

    def _update_samples(self, sample: tuple[np.ndarray, np.ndarray] | None) -> None:
        """Sampled DWA trajectories coloured by total cost (inadmissible ones grey)."""
        if sample is None:
            self.samples.set_segments([])
            return
        trajs, cost = sample
        trajs = np.asarray(trajs, dtype=float)
        cost = np.asarray(cost, dtype=float).reshape(-1)
        self.samples.set_segments(list(trajs[:, :, :2]))
        finite = np.isfinite(cost)
        if finite.any():
            lo, hi = float(cost[finite].min()), float(cost[finite].max())
            self.samples.set_clim(lo, hi if hi > lo else lo + 1.0)
        self.samples.set_array(np.where(finite, cost, np.nan))


def _has_data(artist: Artist) -> bool:
    """Whether a run artist shows anything (a line with points, samples with segments)."""
    if isinstance(artist, Line2D):
        return len(artist.get_xdata()) > 0
    if isinstance(artist, LineCollection):
        return len(artist.get_segments()) > 0
    return True


def draw_run(
    ax: Axes,
    trace: Trace,
    step: int | None = None,
    show_samples: bool = False,
    legend: bool = True,
) -> RunArtists:
    """Draw a run's map state at ``step`` (default: final) on ``ax``.

    Known obstacles solid; unknown ones faint until sensed, solid after; the latest global path;
    the current sub-goal and remaining queue; DWA's chosen prediction (and all samples coloured by
    cost if ``show_samples``); the sensor range; the robot footprint with a heading arrow; the
    driven trace; the goal with its tolerance circle. With ``legend`` the legend (entries for
    what this step shows) goes right of the axes. Returns the :class:`RunArtists`.
    """
    artists = RunArtists(ax, trace, show_samples=show_samples, legend=False)
    artists.update(step)
    if legend:
        legend_outside(ax, artists.legend_handles(artists.last_step if step is None else step))
    return artists


def run_title(trace: Trace, step: int | None = None) -> str:
    """'name: outcome at t = X s (reason)' or, for a step, 'name: t = X s'."""
    times = np.asarray(trace.times, dtype=float)
    if step is not None:
        t = float(_at(times, step)) if len(times) else 0.0
        return f"{trace.name}: t = {t:.1f} s"
    t = float(times[-1]) if len(times) else 0.0
    reason = f" ({trace.reason})" if trace.reason else ""
    return f"{trace.name}: {trace.outcome.value} at t = {t:.1f} s{reason}"


def plot_run(trace: Trace) -> Figure:
    """A run's final state (map panel) plus speed and yaw rate over time; title with the outcome."""
    fig = new_figure(figsize=(10.0, 5.5))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.6, 1.0))
    ax_map = fig.add_subplot(grid[:, 0])
    ax_v = fig.add_subplot(grid[0, 1])
    ax_w = fig.add_subplot(grid[1, 1], sharex=ax_v)
    artists = draw_run(ax_map, trace, legend=False)
    fig.legend(handles=artists.legend_handles(artists.last_step), loc="outside lower center",
               ncols=4, fontsize=LEGEND_FONTSIZE, frameon=False)
    twists = np.asarray(trace.twists, dtype=float).reshape(-1, 2)
    t = np.asarray(trace.times, dtype=float)[: len(twists)]
    ax_v.plot(t, twists[: len(t), 0], color="tab:blue")
    ax_v.set_ylabel("speed v [m/s]")
    ax_v.grid(True, alpha=0.3)
    ax_w.plot(t, twists[: len(t), 1], color="tab:purple")
    ax_w.set_ylabel("yaw rate ω [rad/s]")
    ax_w.set_xlabel("time [s]")
    ax_w.grid(True, alpha=0.3)
    fig.suptitle(run_title(trace), color=OUTCOME_COLORS.get(trace.outcome, "k"))
    return fit_to_content(fig)


def _union_bounds(traces: Sequence[Trace]) -> tuple[float, float, float, float]:
    """The smallest (xmin, xmax, ymin, ymax) holding every run's :func:`run_bounds`."""
    boxes = np.array([run_bounds(tr) for tr in traces])
    return (float(boxes[:, 0].min()), float(boxes[:, 1].max()),
            float(boxes[:, 2].min()), float(boxes[:, 3].max()))


def _map_aspect(bounds: tuple[float, float, float, float]) -> float:
    xmin, xmax, ymin, ymax = bounds
    return (ymax - ymin) / max(xmax - xmin, 1e-9)


MAX_LISTED_RUNS = 10


def plot_trajectories(
    traces: Sequence[Trace],
    labels: Sequence[str] | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Overlay several runs' driven trajectories on the first run's map; outcomes in the legend.

    Up to :data:`MAX_LISTED_RUNS` runs each get a colour and a legend line (label, outcome,
    time); more are coloured along a colour bar in run order, with one legend entry per outcome
    (final positions: o reached, x otherwise), so a 100-run sweep stays readable.
    """
    traces = list(traces)
    if not traces:
        raise ConfigError("plot_trajectories needs at least one Trace, got none")
    if labels is not None and len(labels) != len(traces):
        raise ConfigError(
            f"labels must have one entry per trace ({len(traces)}), got {len(labels)}"
        )
    names = short_numbers(labels if labels is not None else [tr.name for tr in traces])
    bounds = _union_bounds(traces)
    own = ax is None
    if ax is None:
        ax = new_figure(figsize=(7.0, 5.0 * _map_aspect(bounds) + 1.0)).add_subplot()
    base = traces[0]
    if isinstance(base.grid, OccupancyGrid):
        draw_grid(ax, base.grid)
    handles: list[Artist] = []
    marker = "o" if base.obstacle_radius > 0 else "s"
    for pts, color, label in (
        (base.known_obstacles, KNOWN_COLOR, "known obstacle"),
        (base.unknown_obstacles, UNKNOWN_COLOR, "unknown obstacle"),
    ):
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        if len(pts):
            _obstacles(ax, pts, base.obstacle_radius, facecolors=color, zorder=2)
            handles.append(Line2D([], [], ls="", marker=marker, ms=7, mew=0, color=color,
                                  label=label))
    many = len(traces) > MAX_LISTED_RUNS
    cmap = colormaps["viridis"].resampled(len(traces))
    colors = [cmap(i) if many else f"C{i}" for i in range(len(traces))]
    runs: list[Artist] = []
    for i, tr in enumerate(traces):
        poses = np.asarray(tr.poses, dtype=float).reshape(-1, 3)
        t = float(tr.times[-1]) if len(tr.times) else 0.0
        (line,) = ax.plot(poses[:, 0], poses[:, 1], "-", color=colors[i], lw=1.2 if many else 1.6,
                          zorder=3, label=f"{names[i]}: {tr.outcome.value}, {t:.1f} s")
        runs.append(line)
        if len(poses):
            end = "o" if tr.outcome == Outcome.REACHED else "x"
            ax.plot(*poses[-1, :2], end, color=colors[i], ms=7, zorder=4)
    if many:
        outcomes = [tr.outcome for tr in traces]
        runs = [
            Line2D([], [], ls="", marker="o" if o == Outcome.REACHED else "x", ms=7,
                   color="0.35", label=f"end: {o.value} ({_runs(outcomes.count(o))})")
            for o in dict.fromkeys(outcomes)
        ]
        _run_colorbar(ax, cmap, names)
    gx, gy = float(base.goal[0]), float(base.goal[1])
    (goal,) = ax.plot(gx, gy, "*", color="gold", mec="k", ms=13, zorder=5, label="goal")
    (start,) = ax.plot(base.start[0], base.start[1], "o", color="tab:green", ms=6, zorder=5,
                       label="start")
    ax.set_xlim(bounds[0], bounds[1])
    ax.set_ylim(bounds[2], bounds[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    grid_handles = grid_legend_handles(base.grid) if isinstance(base.grid, OccupancyGrid) else []
    legend_outside(ax, [*runs, start, goal, *handles, *grid_handles])
    return fit_to_content(_figure_of(ax)) if own else _figure_of(ax)


def _runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def _run_colorbar(ax: Axes, cmap: Any, names: Sequence[str]) -> None:
    """A colour bar under ``ax`` mapping colour to run, a few runs named on it."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import BoundaryNorm

    n = len(names)
    norm = BoundaryNorm(np.arange(n + 1) - 0.5, n)
    bar = _figure_of(ax).colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax,
                                  location="bottom", shrink=0.9, aspect=40, pad=0.02)
    ticks = np.unique(np.linspace(0, n - 1, min(n, 5)).round().astype(int))
    bar.set_ticks(ticks, labels=[names[i] for i in ticks], fontsize=LEGEND_FONTSIZE - 1)
    bar.minorticks_off()
    bar.set_label("run (colour of its trajectory)", fontsize=LEGEND_FONTSIZE)


def plot_panels(
    traces: Sequence[Trace],
    titles: Sequence[str] | None = None,
    ncols: int | None = None,
) -> Figure:
    """A grid of small panels, one per run (final state), titled with ``titles`` or the outcome.

    All panels share one view (the union of the runs' bounds), so they compare at one scale;
    axis labels and ticks are on the outer panels, one legend below the grid. Numbers in the
    titles are shortened (see :func:`groundnav.viz.labels.short_numbers`).
    """
    traces = list(traces)
    if not traces:
        raise ConfigError("plot_panels needs at least one Trace, got none")
    if titles is not None and len(titles) != len(traces):
        raise ConfigError(
            f"titles must have one entry per trace ({len(traces)}), got {len(titles)}"
        )
    n = len(traces)
    if ncols is None:
        ncols = math.ceil(math.sqrt(n))
    if isinstance(ncols, bool) or not isinstance(ncols, int) or ncols < 1:
        raise ConfigError(f"ncols must be a positive integer or None, got {ncols!r}")
    names = short_numbers(titles if titles is not None else [tr.name for tr in traces])
    ncols = min(ncols, n)
    nrows = math.ceil(n / ncols)
    bounds = _union_bounds(traces)
    side = 3.0 if n <= 16 else 2.4
    fig = new_figure(figsize=(side * ncols + 0.6, (side * _map_aspect(bounds) + 0.5) * nrows + 1.2))
    fig.set_layout_engine("compressed")  # equal-aspect panels: no white bands between rows
    # one view set on every panel, not sharex/sharey: sharing links all panels (quadratic cost)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    legend: dict[str, Artist] = {}
    for i, ax in enumerate(axes.ravel()):
        if i >= n:
            ax.remove()
            continue
        tr = traces[i]
        artists = draw_run(ax, tr, legend=False)
        for h in artists.legend_handles(artists.last_step):
            legend.setdefault(h.get_label(), h)
        t = float(tr.times[-1]) if len(tr.times) else 0.0
        ax.set_title(f"{names[i]}\n{tr.outcome.value}, {t:.1f} s", fontsize=LEGEND_FONTSIZE - 1,
                     color=OUTCOME_COLORS.get(tr.outcome, "k"))
        ax.set_xlim(bounds[0], bounds[1])
        ax.set_ylim(bounds[2], bounds[3])
        ax.tick_params(labelsize=LEGEND_FONTSIZE - 2)
        row, col = divmod(i, ncols)
        last_in_column = i + ncols >= n
        ax.set_xlabel("x [m]" if last_in_column else "", fontsize=LEGEND_FONTSIZE)
        ax.set_ylabel("y [m]" if col == 0 else "", fontsize=LEGEND_FONTSIZE)
        ax.tick_params(labelbottom=last_in_column, labelleft=col == 0)
    fig.legend(handles=list(legend.values()), loc="outside lower center",
               ncols=min(len(legend), max(3, ncols)), fontsize=LEGEND_FONTSIZE, frameon=False)
    return fig


def plot_movingai(rows: Sequence[dict]) -> Figure:
    """MovingAI benchmark figure: expanded nodes against optimal length, one colour per planner.

    ``rows`` are the benchmark's per-query dicts with ``planner``, ``optimal``, ``expanded``.
    """
    fig = new_figure(figsize=(6.5, 4.5))
    ax = fig.add_subplot()
    for i, lab in enumerate(dict.fromkeys(r["planner"] for r in rows)):
        sel = [r for r in rows if r["planner"] == lab]
        ax.scatter([r["optimal"] for r in sel], [max(r["expanded"], 1) for r in sel], s=8,
                   alpha=0.6, color=f"C{i}", label=lab)
    ax.set_yscale("log")
    ax.set_xlabel("optimal path length [cells]")
    ax.set_ylabel("expanded nodes")
    ax.set_title("MovingAI: expanded nodes vs path length")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    return fig


def plot_barn(totals: dict) -> Figure:
    """BARN summary: time per world (bars coloured by outcome, t_opt and 2 t_opt marked) above
    the score per world. ``totals`` is what the BARN benchmark returns."""
    per = totals["per_world"]
    x = list(range(len(per)))
    colors = [OUTCOME_COLORS.get(r["outcome"], "k") for r in per]
    fig = new_figure(figsize=(max(6.5, 0.06 * len(per) + 3.0), 6.0))
    ax_t, ax_s = fig.subplots(2, 1, sharex=True)
    times = [r["time"] if math.isfinite(r["time"]) else 0.0 for r in per]
    ax_t.bar(x, times, color=colors, width=0.8)
    ax_t.plot(x, [r["t_opt"] for r in per], "_", color="k", ms=6, label="t_opt")
    ax_t.plot(x, [2 * r["t_opt"] for r in per], "_", color="0.5", ms=6, label="2 t_opt")
    ax_t.set_ylabel("time [s]")
    ax_t.set_title(
        f"BARN ({totals['robot']}, {totals['objective']}): {totals['successes']}/"
        f"{totals['worlds']} reached, mean score {totals['mean_score']:.3f}"
    )
    outcomes = list(dict.fromkeys(r["outcome"] for r in per))
    handles = [Patch(color=OUTCOME_COLORS.get(o, "k"), label=o) for o in outcomes]
    ax_t.legend(handles=handles + ax_t.get_legend_handles_labels()[0], fontsize=7, ncol=3)
    ax_t.grid(True, axis="y", alpha=0.3)
    ax_s.bar(x, [r["score"] for r in per], color=colors, width=0.8)
    ax_s.axhline(0.5, color="0.5", lw=0.8, ls=":")
    ax_s.set_ylim(0, 0.55)
    ax_s.set_ylabel("score")
    ax_s.set_xlabel("world")
    ticks = x[:: max(1, len(x) // 15)]
    ax_s.set_xticks(ticks, [str(per[i]["world"]) for i in ticks])
    ax_s.grid(True, axis="y", alpha=0.3)
    return fig


__all__ = [
    "RunArtists",
    "close_figure",
    "draw_grid",
    "draw_run",
    "draw_search",
    "grid_image",
    "new_figure",
    "plot_barn",
    "plot_compare",
    "plot_movingai",
    "plot_panels",
    "plot_run",
    "plot_search",
    "plot_trajectories",
    "save_figure",
]
