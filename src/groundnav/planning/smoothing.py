"""Footprint-safe path smoothing: shortcutting, then a constrained smoothing pass.

A grid path zig-zags; smoothing that ignores the robot's size cuts corners into obstacles (the
bug class of PythonRobotics #1230). Here every segment the smoother creates keeps at least
``clearance`` metres (robot radius + margin) from every obstacle, checked exactly, and the
result is never longer than the input.

Obstacle model: the occupied cells' closed squares, which hold every obstacle a grid stands for
(a map cell, or obstacle points anywhere inside their cell). A segment is safe when it meets no
occupied square and its exact Euclidean distance to each is >= clearance. The distance field
(between cell centres) bounds that distance from below for most segments: a square is at least
its centre's distance minus half a cell diagonal away, and a point p at least field(cell of p)
- |p - that cell's centre|, the segment's points at most half its length from an end point.
Only the segments that bound does not settle are checked square by square (exactly: a segment
and a square that do not meet are closest at a vertex of one of them).

1. Shortcutting (string pulling): from each kept point, extend the segment to the farthest
   following point while the segment stays safe. By the triangle inequality never longer.
2. Smoothing: the path is densified to points ``spacing`` apart and each interior point moves
   towards the midpoint of its neighbours (Laplacian smoothing, Gauss-Seidel sweeps, step halved
   when the move would be unsafe). |p - a| + |p - b| is convex in p and minimal on the segment
   a-b, which holds the midpoint, so every accepted move shortens the path.

Segments of the input that are themselves closer than ``clearance`` (the planners inflate between
cell centres, so a grid path can pass nearer to an obstacle's square) are kept, never made worse:
the output's clearance is at least min(clearance, the input's clearance).

Complexity: each safety test is O(1) when the distance field settles it, else O((L + 2c)(2c) /
resolution^2) cells for a segment of length L and clearance c; shortcutting makes O(N) tests for
N input points and smoothing O(M) per sweep for M densified points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numba import njit

from groundnav.errors import ConfigError
from groundnav.geometry import require_positive
from groundnav.grid import OccupancyGrid
from groundnav.planning.path import Path

_HALF_DIAGONAL = math.sqrt(0.5)  # half a cell diagonal, in cells


@njit(cache=True, nogil=True, inline="always")
def _point_segment2(px, py, ax, ay, dx, dy, den):  # pragma: no cover - compiled
    """Squared distance from point (px, py) to the segment from (ax, ay) along (dx, dy)."""
    t = 0.0
    if den > 0.0:
        t = min(max(((px - ax) * dx + (py - ay) * dy) / den, 0.0), 1.0)
    ex = ax + t * dx - px
    ey = ay + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True, nogil=True, inline="always")
def _crosses_box(ax, ay, dx, dy, x0, y0, x1, y1):  # pragma: no cover - compiled
    """Whether the segment from (ax, ay) along (dx, dy) meets the closed box [x0,x1]x[y0,y1]
    (Liang-Barsky clipping)."""
    lo = 0.0
    hi = 1.0
    for p, q0, q1 in ((dx, x0 - ax, x1 - ax), (dy, y0 - ay, y1 - ay)):
        if p == 0.0:
            if q0 > 0.0 or q1 < 0.0:
                return False
        else:
            t0 = q0 / p
            t1 = q1 / p
            lo = max(lo, min(t0, t1))
            hi = min(hi, max(t0, t1))
    return lo <= hi


@njit(cache=True, nogil=True)
def _segment_safe(occ, field, res, ox, oy, ax, ay, bx, by, d):  # pragma: no cover - compiled
    """Whether segment (ax, ay)-(bx, by) (m) misses every occupied cell's closed square and
    keeps >= d m from each. A square is at least its centre's distance minus half a cell
    diagonal away, so the distance field settles most segments without a scan; otherwise the
    exact distance to each nearby square: zero if the segment meets it, else the least of its
    end points' distances to the square and the square's corners' distances to the segment
    (two disjoint convex polygons are closest at a vertex of one of them)."""
    rows, cols = occ.shape
    dx = bx - ax
    dy = by - ay
    length = math.hypot(dx, dy)
    lower = np.inf
    for px, py in ((ax, ay), (bx, by)):
        c = int(math.floor((px - ox) / res))
        r = int(math.floor((py - oy) / res))
        if r < 0 or r >= rows or c < 0 or c >= cols:
            return False
        off = math.hypot(px - (ox + (c + 0.5) * res), py - (oy + (r + 0.5) * res))
        lower = min(lower, field[r, c] - off)
    if lower - 0.5 * length - res * _HALF_DIAGONAL > d:
        return True
    c0 = max(int(math.floor((min(ax, bx) - d - ox) / res)) - 1, 0)
    c1 = min(int(math.floor((max(ax, bx) + d - ox) / res)) + 1, cols - 1)
    r0 = max(int(math.floor((min(ay, by) - d - oy) / res)) - 1, 0)
    r1 = min(int(math.floor((max(ay, by) + d - oy) / res)) + 1, rows - 1)
    den = dx * dx + dy * dy
    d2 = d * d
    for r in range(r0, r1 + 1):
        y0 = oy + r * res
        y1 = y0 + res
        for c in range(c0, c1 + 1):
            if not occ[r, c]:
                continue
            x0 = ox + c * res
            x1 = x0 + res
            if _crosses_box(ax, ay, dx, dy, x0, y0, x1, y1):
                return False
            for px, py in ((ax, ay), (bx, by)):
                ex = max(x0 - px, 0.0, px - x1)
                ey = max(y0 - py, 0.0, py - y1)
                if ex * ex + ey * ey < d2:
                    return False
            for qx, qy in ((x0, y0), (x1, y0), (x0, y1), (x1, y1)):
                if _point_segment2(qx, qy, ax, ay, dx, dy, den) < d2:
                    return False
    return True


@njit(cache=True, nogil=True)
def _shortcut(occ, field, res, ox, oy, pts, d):  # pragma: no cover - compiled
    """Indices of the points kept by forward string pulling (first and last always kept)."""
    n = pts.shape[0]
    keep = np.empty(n, dtype=np.int64)
    keep[0] = 0
    k = 1
    i = 0
    while i < n - 1:
        j = i + 1
        while j + 1 < n and _segment_safe(occ, field, res, ox, oy, pts[i, 0], pts[i, 1],
                                          pts[j + 1, 0], pts[j + 1, 1], d):
            j += 1
        keep[k] = j
        k += 1
        i = j
    return keep[:k].copy()


@njit(cache=True, nogil=True)
def _relax(occ, field, res, ox, oy, pts, d, sweeps, step):  # pragma: no cover - compiled
    """Laplacian smoothing in place: each interior point moves ``step`` of the way to its
    neighbours' midpoint (halved up to three times) when both new segments stay safe."""
    n = pts.shape[0]
    for _ in range(sweeps):
        moved = 0.0
        for k in range(1, n - 1):
            mx = 0.5 * (pts[k - 1, 0] + pts[k + 1, 0])
            my = 0.5 * (pts[k - 1, 1] + pts[k + 1, 1])
            a = step
            for _try in range(4):
                nx = pts[k, 0] + a * (mx - pts[k, 0])
                ny = pts[k, 1] + a * (my - pts[k, 1])
                if _segment_safe(occ, field, res, ox, oy, pts[k - 1, 0], pts[k - 1, 1], nx, ny,
                                 d) and _segment_safe(occ, field, res, ox, oy, nx, ny,
                                                      pts[k + 1, 0], pts[k + 1, 1], d):
                    moved = max(moved, math.hypot(nx - pts[k, 0], ny - pts[k, 1]))
                    pts[k, 0] = nx
                    pts[k, 1] = ny
                    break
                a *= 0.5
        if moved < 1e-6 * res:
            break


@njit(cache=True, nogil=True)
def _drop_straight(occ, field, res, ox, oy, pts, d):  # pragma: no cover - compiled
    """Indices of the points left after dropping those on a straight line between their kept
    neighbours (turn below 1e-9 rad), each merged segment re-checked for safety."""
    n = pts.shape[0]
    keep = np.empty(n, dtype=np.int64)
    keep[0] = 0
    k = 1
    for i in range(1, n - 1):
        a = keep[k - 1]
        ux = pts[i, 0] - pts[a, 0]
        uy = pts[i, 1] - pts[a, 1]
        vx = pts[i + 1, 0] - pts[i, 0]
        vy = pts[i + 1, 1] - pts[i, 1]
        turn = abs(math.atan2(ux * vy - uy * vx, ux * vx + uy * vy))
        if turn < 1e-9 and _segment_safe(occ, field, res, ox, oy, pts[a, 0], pts[a, 1],
                                         pts[i + 1, 0], pts[i + 1, 1], d):
            continue
        keep[k] = i
        k += 1
    keep[k] = n - 1
    return keep[:k + 1].copy()


def _length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0


def _densify(points: np.ndarray, spacing: float) -> np.ndarray:
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:], strict=True):
        k = max(int(math.ceil(math.hypot(*(b - a)) / spacing)), 1)
        out.append(a + (b - a) * (np.arange(1, k + 1) / k)[:, None])
    return np.vstack(out)


def smooth_path(grid: OccupancyGrid, path: Path, clearance: float, *,
                spacing: float | None = None, sweeps: int = 100) -> Path:
    """Shortcut and smooth ``path`` keeping ``clearance`` m from the occupied cells.

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map the path was planned on (not inflated).
    path : Path
        Any planner's result.
    clearance : float
        Required distance (m) from the occupied cells' squares: robot radius + margin; >= 0.
    spacing : float or None
        Point spacing (m) of the smoothing pass; default the grid resolution.
    sweeps : int
        Maximum number of smoothing sweeps, >= 0 (0: shortcutting only).

    Returns
    -------
    Path
        Same end points, ``points`` the smoothed polyline, ``cells`` the points' cells (not
        neighbours), ``cost`` its length (m, never more than the input's), a note saying what
        changed; ``expanded`` and ``explored`` are the input's.

    Raises
    ------
    ConfigError
        If ``clearance``, ``spacing`` or ``sweeps`` is out of range.

    Examples
    --------
    >>> from groundnav.grid import OccupancyGrid
    >>> from groundnav.planning import AStar
    >>> grid = OccupancyGrid.from_ascii(["........", "........", "........"])
    >>> raw = AStar().plan_cells(grid, (0, 0), (2, 7))
    >>> smooth = smooth_path(grid, raw, clearance=0.0)
    >>> len(raw.points), len(smooth.points), round(smooth.cost, 4)  # one straight segment
    (8, 2, 7.2801)
    """
    d = require_positive("clearance", clearance, allow_zero=True)
    step = grid.resolution if spacing is None else require_positive("spacing", spacing)
    if isinstance(sweeps, bool) or not isinstance(sweeps, int | np.integer) or sweeps < 0:
        raise ConfigError(f"sweeps must be an int >= 0, got {sweeps!r}")
    pts = np.asarray(path.points, dtype=float).reshape(-1, 2)
    if len(pts) < 3:
        return path
    occ = grid.occupied.view(np.uint8)
    field = np.minimum(grid.distance_field(), 1e300)
    args = (occ, field, float(grid.resolution), float(grid.origin[0]), float(grid.origin[1]))
    short = pts[_shortcut(*args, pts, d)]
    dense = _densify(short, step)
    if sweeps > 0 and len(dense) > 2:
        _relax(*args, dense, d, int(sweeps), 0.5)
    dense = dense[_drop_straight(*args, dense, d)]
    if _length(dense) > _length(short):  # rounding only: every accepted move shortens
        dense = short
    before, after = _length(pts), _length(dense)
    if after > before:  # rounding only: shortcuts obey the triangle inequality
        return path
    dense.setflags(write=False)
    cells = np.column_stack(grid.world_to_cell(dense[:, 0], dense[:, 1])).astype(np.int64)
    cells.setflags(write=False)
    note = (f"smoothed at clearance {d:g} m: {len(pts)} -> {len(dense)} points, length "
            f"{before:.4f} -> {after:.4f} m")
    return replace(path, points=dense, cells=cells, cost=after, notes=(*path.notes, note))


@dataclass(frozen=True)
class Smoothed:
    """Any global planner followed by :func:`smooth_path` (``global_planner.smooth: true``).

    Parameters
    ----------
    planner : GlobalPlanner
        The planner whose paths are smoothed.
    clearance : float
        Required distance (m) from the occupied cells' squares, >= 0.
    sweeps : int
        Maximum smoothing sweeps.

    Examples
    --------
    >>> from groundnav.grid import OccupancyGrid
    >>> from groundnav.planning import AStar
    >>> grid = OccupancyGrid.from_ascii(["#.......", "........", "........"])
    >>> Smoothed(AStar(), clearance=1.0).plan(grid, (1.5, 0.5), (7.5, 2.5)).notes[-1][:32]
    'smoothed at clearance 1 m: 7 -> '
    """

    planner: Any
    clearance: float
    sweeps: int = 100

    def __post_init__(self) -> None:
        object.__setattr__(self, "clearance",
                           require_positive("clearance", self.clearance, allow_zero=True))

    @property
    def name(self) -> str:
        """The wrapped planner's name."""
        return self.planner.name

    def plan(self, grid: OccupancyGrid, start: Any, goal: Any) -> Path:
        """The wrapped planner's path from ``start`` to ``goal`` (m), smoothed.

        Raises
        ------
        ConfigError, OutOfBounds, StartOccupied, GoalOccupied, NoPathFound
            From the wrapped planner.
        """
        path = self.planner.plan(grid, start, goal)
        return smooth_path(grid, path, self.clearance, sweeps=self.sweeps)
