"""Static plots (``ax=None`` style; each function returns a Figure): grids and searches here,
runs in :mod:`groundnav.viz.runs`, building blocks in :mod:`groundnav.viz.figure`; this module
re-exports them all, so ``groundnav.viz.plot`` is the one place to import plots from."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from groundnav.errors import ConfigError
from groundnav.geometry import polyline_length
from groundnav.grid import OccupancyGrid
from groundnav.planning.path import Path
from groundnav.viz.figure import (
    LEGEND_FONTSIZE,
    OUTCOME_COLORS,
    TITLE_FONTSIZE,
    Inflation,
    close_figure,
    draw_grid,
    draw_table,
    draw_zone,
    figure_of,
    fit_to_content,
    grid_image,
    grid_legend_handles,
    known_extent,
    legend_outside,
    new_figure,
    resolve_inflation,
    save_figure,
)
from groundnav.viz.runs import (
    RunArtists,
    draw_run,
    footprint_polygon,
    heading_arrow,
    plot_panels,
    plot_run,
    plot_trajectories,
    run_bounds,
    run_title,
)

#: The columns of :func:`plot_compare`'s table.
TABLE_COLUMNS = ("planner", "cost", "length", "expanded", "time_ms")


def _cell_marker_size(ax: Axes, grid: OccupancyGrid) -> float:
    """Scatter marker area (points^2) that roughly fills one grid cell on ``ax``."""
    fig = figure_of(ax)
    width_in = fig.get_figwidth() * ax.get_position().width
    height_in = fig.get_figheight() * ax.get_position().height
    side = min(width_in * 72.0 / grid.cols, height_in * 72.0 / grid.rows)
    return max(side * 0.9, 0.5) ** 2


def search_title(path: Path) -> str:
    """'planner (w=weight): cost X m, expanded N' for a Path.

    Examples
    --------
    >>> import groundnav as gn
    >>> grid = gn.OccupancyGrid.from_ascii(["....", ".##.", "...."])
    >>> search_title(gn.plan(grid, (0.5, 0.5), (3.5, 2.5)))
    'astar (w=1): cost 5.00 m, expanded 7'
    """
    weight = "" if path.planner in ("dijkstra", "jps") else f" (w={path.weight:g})"
    return f"{path.planner}{weight}: {search_numbers(path)}"


def search_numbers(path: Path) -> str:
    """'cost X m, expanded N': the part of :func:`search_title` a panel label does not repeat."""
    return f"cost {path.cost:.2f} m, expanded {path.expanded}"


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

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    grid : OccupancyGrid
        The raw map the query ran on.
    path : Path
        The query's result.
    inflated : OccupancyGrid, float or None
        The inflated grid, or its radius in m, to shade the inflation zone; None: none shown.
    title : str or None
        Axes title; default :func:`search_title`.
    legend : bool
        Draw the legend right of the axes.

    Returns
    -------
    dict
        The artists by name (see above).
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
        label=f"path ({len(pts)} pts, {polyline_length(pts):.2f} m long)",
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

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map.
    path : Path
        The query's result.
    inflated : OccupancyGrid, float or None
        The inflated grid or its radius in m, to shade the inflation zone.
    ax : matplotlib.axes.Axes or None
        Draw there instead of on a new figure.
    title : str or None
        Title; default :func:`search_title`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is not None:
        draw_search(ax, grid, path, inflated, title)
        return figure_of(ax)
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
    table: Sequence[dict] | None = None,
) -> Figure:
    """Several queries on one grid side by side, one panel per Path (e.g. Dijkstra vs A*).

    Each panel is a subfigure with its own legend below it (its explored count and path length);
    what all panels share (start, goal, cell colours) is in one legend at the bottom. With
    ``table`` (one dict per path, e.g. ``PlanResult.rows()``) a table of their planner, cost,
    length, expanded and time_ms goes under the panels.

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map all queries ran on.
    paths : sequence of Path
        At least one.
    labels : sequence of str or None
        Panel titles, one per path; default :func:`search_title` of each.
    inflated : OccupancyGrid, float or None
        The inflated grid or its radius in m.
    table : sequence of dict or None
        Summary rows to tabulate (keys ``planner``, ``cost``, ``length``, ``expanded``,
        ``time_ms``; missing ones stay blank).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ConfigError
        If ``paths`` is empty, or ``labels`` or ``table`` has another length.
    """
    paths = list(paths)
    if not paths:
        raise ConfigError("plot_compare needs at least one Path, got none")
    if labels is not None and len(labels) != len(paths):
        raise ConfigError(f"labels must have one entry per path ({len(paths)}), got {len(labels)}")
    if table is not None and len(table) != len(paths):
        raise ConfigError(f"table must have one row per path ({len(paths)}), got {len(table)}")
    infl = resolve_inflation(grid, inflated)
    x0, x1, y0, y1 = known_extent(grid)
    panel = 4.4
    height = (panel - 0.7) * (y1 - y0) / (x1 - x0) + 1.9
    extra = 0.0 if table is None else 0.35 * (len(paths) + 1) + 0.3
    fig = new_figure(figsize=(panel * len(paths), height + extra))
    top = fig
    if table is not None:
        top, bottom = fig.subfigures(2, 1, height_ratios=[height, extra])
        draw_table(bottom.add_subplot(), TABLE_COLUMNS, table)
    subfigs = top.subfigures(1, len(paths), squeeze=False)[0]
    first: Axes | None = None
    shared: list[Artist] = []
    for i, (sub, path) in enumerate(zip(subfigs, paths, strict=True)):
        ax = sub.add_subplot()
        if first is None:
            first = ax
        else:
            ax.sharex(first)
            ax.sharey(first)
        title = search_title(path) if labels is None else f"{labels[i]}\n{search_numbers(path)}"
        artists = draw_search(ax, grid, path, infl, title, legend=False)
        own, shared = artists["handles"][:2], artists["handles"][2:]
        sub.legend(handles=own, loc="outside lower center", fontsize=LEGEND_FONTSIZE,
                   frameon=False)
    top.legend(handles=shared, loc="outside lower center", ncols=min(len(shared), 6),
               fontsize=LEGEND_FONTSIZE, frameon=False)
    return fit_to_content(fig)


# ----------------------------------------------------------------- benchmarks
def plot_movingai(rows: Sequence[dict]) -> Figure:
    """MovingAI benchmark figure: expanded nodes against optimal length, one colour per planner.

    ``rows`` are the benchmark's per-query dicts with ``planner``, ``optimal``, ``expanded``.

    Parameters
    ----------
    rows : sequence of dict
        ``optimal`` is the optimal path length (cells), ``expanded`` a node count.

    Returns
    -------
    matplotlib.figure.Figure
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
    legend_outside(ax, ax.get_legend_handles_labels()[0], markerscale=2.0)
    ax.grid(True, alpha=0.3)
    return fig


def plot_barn(totals: dict) -> Figure:
    """BARN summary: time per world (bars coloured by outcome, t_opt and 2 t_opt marked) above
    the score per world. ``totals`` is what the BARN benchmark returns.

    Parameters
    ----------
    totals : dict
        The BARN benchmark's result (per-world times in s, outcomes and scores).

    Returns
    -------
    matplotlib.figure.Figure
    """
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
    legend_outside(ax_t, handles + ax_t.get_legend_handles_labels()[0])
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
    "LEGEND_FONTSIZE",
    "OUTCOME_COLORS",
    "TABLE_COLUMNS",
    "TITLE_FONTSIZE",
    "Inflation",
    "RunArtists",
    "close_figure",
    "draw_grid",
    "draw_run",
    "draw_search",
    "draw_table",
    "draw_zone",
    "fit_to_content",
    "footprint_polygon",
    "grid_image",
    "grid_legend_handles",
    "heading_arrow",
    "known_extent",
    "legend_outside",
    "new_figure",
    "plot_barn",
    "plot_compare",
    "plot_movingai",
    "plot_panels",
    "plot_run",
    "plot_search",
    "plot_trajectories",
    "resolve_inflation",
    "run_bounds",
    "run_title",
    "save_figure",
    "search_title",
]


def plot_controller_comparison(rows: Sequence[dict]) -> Figure:
    """Mean BARN score per controller, one group of bars per robot, each bar labelled with the
    worlds reached. ``rows`` have ``robot``, ``controller``, ``reached`` ("n/m") and ``_score``.
    """
    robots = list(dict.fromkeys(r["robot"] for r in rows))
    names = list(dict.fromkeys(r["controller"] for r in rows))
    fig = new_figure((7.5, 4.2))
    ax = fig.add_subplot()
    width = 0.8 / max(len(robots), 1)
    colours = colormaps["tab10"]
    for j, robot in enumerate(robots):
        by = {r["controller"]: r for r in rows if r["robot"] == robot}
        xs = [i + (j - (len(robots) - 1) / 2) * width for i in range(len(names))]
        vals = [by[n]["_score"] if n in by else 0.0 for n in names]
        bars = ax.bar(xs, vals, width * 0.95, label=robot, color=colours(j))
        for b, n in zip(bars, names, strict=True):
            if n in by:
                ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 0.005, by[n]["reached"],
                        ha="center", va="bottom", fontsize=LEGEND_FONTSIZE - 1)
    ax.axhline(0.5, color="0.5", lw=0.8, ls="--")
    ax.set_xticks(range(len(names)), names)
    ax.set_ylim(0, 0.58)
    ax.set_ylabel("mean BARN score (0.5 at best)")
    ax.set_xlabel("controller (bar labels: worlds reached)")
    ax.set_title("Controllers on the BARN worlds", fontsize=TITLE_FONTSIZE)
    ax.legend(title="robot", fontsize=LEGEND_FONTSIZE, loc="lower right")
    return fig
