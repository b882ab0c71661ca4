"""Figure building blocks shared by the static plots and the animations: pyplot-free figures
sized to their content, legends outside the maps, colours, and the grid image with its inflation.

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
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.sim.trace import Outcome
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


# ----------------------------------------------------------------- helpers
def new_figure(figsize: tuple[float, float] = (6.0, 5.0), dpi: float = 100.0) -> Figure:
    """A pyplot-free Figure with the constrained layout engine."""
    return Figure(figsize=figsize, dpi=dpi, layout="constrained")


def figure_of(ax: Axes) -> Figure:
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


def draw_table(ax: Axes, columns: Sequence[str], rows: Sequence[dict]) -> Any:
    """A table of ``rows`` (dicts) under ``columns`` filling ``ax`` (axes hidden): numbers to 4
    significant digits. Returns the matplotlib Table."""

    def cell(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.0f}"
        return "" if v is None else str(v)

    ax.set_axis_off()
    table = ax.table(cellText=[[cell(r.get(c)) for c in columns] for r in rows],
                     colLabels=list(columns), loc="center", cellLoc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(LEGEND_FONTSIZE)
    table.scale(1.0, 1.3)
    return table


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


__all__ = [
    "LEGEND_FONTSIZE",
    "OUTCOME_COLORS",
    "TITLE_FONTSIZE",
    "Inflation",
    "close_figure",
    "draw_grid",
    "draw_zone",
    "figure_of",
    "fit_to_content",
    "grid_image",
    "grid_legend_handles",
    "known_extent",
    "legend_outside",
    "new_figure",
    "resolve_inflation",
    "save_figure",
]
