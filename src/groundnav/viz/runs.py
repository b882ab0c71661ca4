"""Figures of navigation runs: the map state at a step (what the animations redraw per frame),
a run with its speed and yaw rate, many runs overlaid, and a grid of small panels for sweeps."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.sim.trace import Outcome, Trace
from groundnav.viz.figure import (
    GOAL_COLOR,
    KNOWN_COLOR,
    LEGEND_FONTSIZE,
    OUTCOME_COLORS,
    PATH_COLOR,
    PREDICTED_COLOR,
    ROBOT_COLOR,
    SUBGOAL_COLOR,
    TRACE_COLOR,
    UNKNOWN_COLOR,
    UNSENSED_ALPHA,
    draw_grid,
    figure_of,
    fit_to_content,
    grid_legend_handles,
    known_extent,
    legend_outside,
    new_figure,
)
from groundnav.viz.labels import short_numbers

_CIRCLE_VERTICES = 32
#: Moving obstacles: the true discs, the tracks the controller had and their predictions.
MOVER_COLOR = "tab:purple"
TRACK_COLOR = "tab:pink"
#: How far ahead (s) the drawn track predictions reach (constant velocity).
TRACK_PREDICTION_TIME = 2.0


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
    """(V, 2) outline of the robot footprint at ``pose`` (circle, or rectangle if robot_rect).

    Parameters
    ----------
    trace : Trace
        Supplies ``robot_rect`` (length, width) or ``robot_radius``, in m.
    pose : numpy.ndarray
        (x, y, yaw) in m and rad.

    Returns
    -------
    numpy.ndarray
        Vertices in m, counter-clockwise.

    Examples
    --------
    >>> import numpy as np
    >>> from groundnav.sim.trace import Outcome
    >>> tr = Trace("demo", Outcome.REACHED, "", 0.1, (0.0, 0.0, 0.0), (2.0, 1.0), 0.2, 0.3,
    ...            robot_rect=(0.4, 0.2))
    >>> footprint_polygon(tr, np.array([1.0, 2.0, 0.0])).round(3).tolist()
    [[1.2, 2.1], [0.8, 2.1], [0.8, 1.9], [1.2, 1.9]]
    """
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
    """(7, 2) outline of an arrow from the robot centre along its heading.

    Parameters
    ----------
    trace : Trace
        Supplies the robot size (m) that scales the arrow.
    pose : numpy.ndarray
        (x, y, yaw) in m and rad.

    Returns
    -------
    numpy.ndarray
        Vertices in m.
    """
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
    """(xmin, xmax, ymin, ymax) to show a run: the grid extent, else all drawn points padded.

    Parameters
    ----------
    trace : Trace
        The run.

    Returns
    -------
    tuple of float
        Bounds in m.

    Examples
    --------
    >>> from groundnav.sim.trace import Outcome
    >>> tr = Trace("demo", Outcome.REACHED, "", 0.1, (0.0, 0.0, 0.0), (2.0, 1.0), 0.2, 0.3)
    >>> run_bounds(tr)  # start and goal padded by 1 m
    (-1.0, 3.0, -1.0, 2.0)
    """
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
        radii = np.asarray(getattr(trace, "mover_radii", np.zeros(0)), dtype=float).reshape(-1)
        self.mover_positions = np.asarray(getattr(trace, "mover_positions", np.zeros((0, 0, 2))),
                                          dtype=float)
        self.movers = self.tracks = self.track_lines = self.track_ends = None
        if len(radii) and self.mover_positions.size:
            d = 2.0 * radii
            self.movers = EllipseCollection(
                d, d, np.zeros(len(d)), units="xy", offsets=self.mover_positions[0],
                offset_transform=ax.transData, facecolors=MOVER_COLOR, edgecolors="k",
                linewidths=0.5, alpha=0.85, zorder=6.5, label="moving obstacle")
            ax.add_collection(self.movers, autolim=False)
            (self.tracks,) = ax.plot([], [], "+", color=TRACK_COLOR, ms=9, mew=1.6, zorder=6.6,
                                     label="track")
            self.track_lines = LineCollection([], colors=TRACK_COLOR, lw=1.0, linestyles=":",
                                              zorder=6.6)
            ax.add_collection(self.track_lines, autolim=False)
            (self.track_ends,) = ax.plot(
                [], [], "o", mfc="none", mec=TRACK_COLOR, ms=7, zorder=6.6,
                label=f"track predicted {TRACK_PREDICTION_TIME:g} s ahead")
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
            self.movers,
            self.tracks,
            self.track_lines,
            self.track_ends,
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
            self.goal_tol, self.tracks, self.track_ends,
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
        if self.movers is not None:
            handles.append(Line2D([], [], ls="", marker="o", ms=7, mec="k", mew=0.5,
                                  color=MOVER_COLOR, label="moving obstacle"))
        if isinstance(self.trace.grid, OccupancyGrid):
            handles += grid_legend_handles(self.trace.grid)
        return handles

    @property
    def last_step(self) -> int:
        """The run's final step index."""
        return max(len(self.poses) - 1, 0)

    def update(self, step: int | None = None) -> None:
        """Show the state at ``step`` (default: the final step).

        Parameters
        ----------
        step : int or None
            Step index (clipped to the run); None: the final step.
        """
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
        if self.movers is not None:
            self._update_movers(k)
        if len(self.poses):
            pose = self.poses[k]
            self.driven.set_data(self.poses[: k + 1, 0], self.poses[: k + 1, 1])
            self.robot.set_xy(footprint_polygon(trace, pose))
            self.arrow.set_xy(heading_arrow(trace, pose))
            if self.sensor is not None:
                ring = _circle(pose[:2], float(trace.sensor_range))
                self.sensor.set_data(ring[:, 0], ring[:, 1])

    def _update_movers(self, k: int) -> None:
        """True mover discs at step ``k``, the tracks the controller had then and where they
        predicted each would be :data:`TRACK_PREDICTION_TIME` s later."""
        pos = self.mover_positions
        self.movers.set_offsets(pos[min(k, len(pos) - 1)])
        steps = self.trace.track_rows[:, 0]
        # the final state follows the last control step: show the tracks that steered it
        rows = self.trace.tracks_at(min(k, int(steps.max()))) if len(steps) else np.zeros((0, 6))
        xy, ahead = rows[:, 1:3], rows[:, 1:3] + TRACK_PREDICTION_TIME * rows[:, 3:5]
        self.tracks.set_data(xy[:, 0], xy[:, 1])
        self.track_lines.set_segments(list(np.stack([xy, ahead], axis=1)))
        self.track_ends.set_data(ahead[:, 0], ahead[:, 1])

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

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    trace : Trace
        The run.
    step : int or None
        Step to show; None: the final one.
    show_samples : bool
        Draw every sampled DWA trajectory coloured by cost (when the trace recorded them).
    legend : bool
        Draw the legend right of the axes.

    Returns
    -------
    RunArtists
    """
    artists = RunArtists(ax, trace, show_samples=show_samples, legend=False)
    artists.update(step)
    if legend:
        legend_outside(ax, artists.legend_handles(artists.last_step if step is None else step))
    return artists


def run_title(trace: Trace, step: int | None = None) -> str:
    """'name: outcome at t = X s (reason)' or, for a step, 'name: t = X s'.

    Examples
    --------
    >>> import numpy as np
    >>> from groundnav.sim.trace import Outcome
    >>> tr = Trace("demo", Outcome.REACHED, "goal reached", 0.1, (0.0, 0.0, 0.0), (2.0, 1.0),
    ...            0.2, 0.3, times=np.array([0.0, 0.1, 0.2]))
    >>> run_title(tr), run_title(tr, step=1)
    ('demo: reached at t = 0.2 s (goal reached)', 'demo: t = 0.1 s')
    """
    times = np.asarray(trace.times, dtype=float)
    if step is not None:
        t = float(_at(times, step)) if len(times) else 0.0
        return f"{trace.name}: t = {t:.1f} s"
    t = float(times[-1]) if len(times) else 0.0
    reason = f" ({trace.reason})" if trace.reason else ""
    return f"{trace.name}: {trace.outcome.value} at t = {t:.1f} s{reason}"


def plot_run(trace: Trace) -> Figure:
    """A run's final state (map panel) plus speed and yaw rate over time; title with the outcome.

    Parameters
    ----------
    trace : Trace
        The run (speeds in m/s, yaw rates in rad/s).

    Returns
    -------
    matplotlib.figure.Figure
    """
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

    Parameters
    ----------
    traces : sequence of Trace
        At least one; the first one's map is drawn.
    labels : sequence of str or None
        One per trace; default the traces' names.
    ax : matplotlib.axes.Axes or None
        Draw there instead of on a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ConfigError
        If ``traces`` is empty or ``labels`` has another length.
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
    return fit_to_content(figure_of(ax)) if own else figure_of(ax)


def _runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def _run_colorbar(ax: Axes, cmap: Any, names: Sequence[str]) -> None:
    """A colour bar under ``ax`` mapping colour to run, a few runs named on it."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import BoundaryNorm

    n = len(names)
    norm = BoundaryNorm(np.arange(n + 1) - 0.5, n)
    bar = figure_of(ax).colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax,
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

    Parameters
    ----------
    traces : sequence of Trace
        At least one.
    titles : sequence of str or None
        One per trace; default the traces' names.
    ncols : int or None
        Panels per row; default about the square root of the number of runs.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ConfigError
        If ``traces`` is empty, ``titles`` has another length or ``ncols`` is not >= 1.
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
    fig = new_figure(figsize=(side * ncols + 0.6, (side * _map_aspect(bounds) + 0.4) * nrows + 1.0))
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


__all__ = [
    "MAX_LISTED_RUNS",
    "RunArtists",
    "draw_run",
    "footprint_polygon",
    "heading_arrow",
    "plot_panels",
    "plot_run",
    "plot_trajectories",
    "run_bounds",
    "run_title",
]
