"""Obstacle sets for the local planner and the footprint clearance of many poses at once.

Clearance is the distance between the robot footprint and the nearest obstacle; zero or negative
means collision. Point obstacles are discs of ``radius`` (0 = plain points) stored in a
``scipy.spatial.cKDTree``; a grid's occupied cells are the discs circumscribing them.
"""

from __future__ import annotations

import math
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from groundnav.control.window import kernel_array
from groundnav.errors import ConfigError
from groundnav.geometry import require_positive
from groundnav.grid import OccupancyGrid
from groundnav.robot import RobotModel


@runtime_checkable
class Obstacles(Protocol):
    """Anything that gives the footprint clearance (m) of an (M, 3) array of poses."""

    def clearance(
        self, poses: np.ndarray, robot: RobotModel, max_range: float = math.inf
    ) -> np.ndarray: ...


@njit(cache=True)
def _circle_min_dist(px, py, ox, oy):  # pragma: no cover - compiled
    m = px.shape[0]
    out = np.empty(m)
    for i in range(m):
        best = np.inf
        for j in range(ox.shape[0]):
            dx = ox[j] - px[i]
            dy = oy[j] - py[i]
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
        out[i] = math.sqrt(best)
    return out


@njit(cache=True, inline="always")
def _box_distance(dx, dy, c, s, hl, hw):  # pragma: no cover - compiled
    """Signed distance (m) from the box (half sizes hl, hw, heading (c, s)) at the origin to
    the point (dx, dy)."""
    lx = abs(c * dx + s * dy) - hl
    ly = abs(-s * dx + c * dy) - hw
    if lx > 0.0 or ly > 0.0:
        return math.sqrt(max(lx, 0.0) ** 2 + max(ly, 0.0) ** 2)
    return max(lx, ly)


@njit(cache=True)
def _rect_brute(x, y, yaw, ox, oy, hl, hw, circ):  # pragma: no cover - compiled
    """One pose against every point, skipping those farther than best + circumradius."""
    c = math.cos(yaw)
    s = math.sin(yaw)
    best = np.inf
    for j in range(ox.shape[0]):
        dx = ox[j] - x
        dy = oy[j] - y
        d2 = dx * dx + dy * dy
        if best < np.inf:
            lim = best + circ
            if lim > 0.0 and d2 > lim * lim:
                continue
        d = _box_distance(dx, dy, c, s, hl, hw)
        if d < best:
            best = d
    return best


@njit(cache=True)
def _rect_min_dist(px, py, pyaw, ox, oy, hl, hw):  # pragma: no cover - compiled
    """Each pose's exact rectangle distance to the nearest point.

    The points are bucketed once in a grid of cells of side h (about one point per cell, at
    least twice the circumradius R); each pose visits the rings of cells around its own, the
    nearest first, and stops before ring r when (r - 1) h exceeds its best distance + R (+
    1e-9 against rounding): every point in that ring or beyond is farther than (r - 1) h from
    the pose, so its box distance exceeds the best. The result is the minimum of the same
    numbers as a pass over every point (non-finite poses take that pass).
    """
    m = px.shape[0]
    n = ox.shape[0]
    out = np.full(m, np.inf)
    if n == 0:
        return out
    circ = math.sqrt(hl * hl + hw * hw)
    x0, x1, y0, y1 = ox.min(), ox.max(), oy.min(), oy.max()
    h = max(2.0 * circ, math.sqrt(max((x1 - x0) * (y1 - y0), 1e-12) / n), 1e-6)
    h = max(h, (x1 - x0) / 2048.0, (y1 - y0) / 2048.0)
    inv = 1.0 / h
    nx = int((x1 - x0) * inv) + 1
    ny = int((y1 - y0) * inv) + 1
    key = np.empty(n, dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for j in range(n):
        cx = min(int((ox[j] - x0) * inv), nx - 1)
        cy = min(int((oy[j] - y0) * inv), ny - 1)
        key[j] = cy * nx + cx
        start[key[j] + 1] += 1
    for q in range(nx * ny):
        start[q + 1] += start[q]
    fill = start[:-1].copy()
    sx = np.empty(n)
    sy = np.empty(n)
    for j in range(n):
        q = fill[key[j]]
        sx[q], sy[q] = ox[j], oy[j]
        fill[key[j]] += 1
    for i in range(m):
        x, y = px[i], py[i]
        if not (math.isfinite(x) and math.isfinite(y)):
            out[i] = _rect_brute(x, y, pyaw[i], ox, oy, hl, hw, circ)
            continue
        cx = int(math.floor((x - x0) * inv))
        cy = int(math.floor((y - y0) * inv))
        r0 = max(0, -cx, cx - (nx - 1), -cy, cy - (ny - 1))  # rings before it miss the grid
        r1 = max(cx, nx - 1 - cx, cy, ny - 1 - cy)  # rings after it miss the grid
        c = math.cos(pyaw[i])
        s = math.sin(pyaw[i])
        best = np.inf
        for r in range(r0, r1 + 1):
            if (r - 1) * h > best + circ + 1e-9:
                break
            lim = best + circ + 1e-9
            lim2 = lim * lim
            for yy in range(max(cy - r, 0), min(cy + r, ny - 1) + 1):
                edge = yy == cy - r or yy == cy + r
                for side in range(2 if (not edge and r > 0) else 1):
                    if edge:
                        xa, xb = max(cx - r, 0), min(cx + r, nx - 1)
                    else:
                        xa = xb = cx - r if side == 0 else cx + r
                        if xa < 0 or xa > nx - 1:
                            continue
                    if xa > xb:
                        continue
                    for j in range(start[yy * nx + xa], start[yy * nx + xb + 1]):
                        dx = sx[j] - x
                        dy = sy[j] - y
                        if best < np.inf and dx * dx + dy * dy > lim2:
                            continue
                        d = _box_distance(dx, dy, c, s, hl, hw)
                        if d < best:
                            best = d
                            lim = best + circ + 1e-9
                            lim2 = lim * lim
        out[i] = best
    return out


@njit(cache=True)
def _gather_xy(traj, steps):  # pragma: no cover - compiled
    """(2, T, K) x and y of every pose (+inf past ``steps[i]``) and the bounds
    (x_lo, y_lo, x_hi, y_hi) of all poses. Plain loops and comparisons: NumPy reductions and
    slice copies here compiled slower and ran no faster (the pass is memory bound)."""
    k, n_t = traj.shape[0], traj.shape[1]
    xy = np.empty((2, n_t, k))
    x_lo = x_hi = traj[0, 0, 0]
    y_lo = y_hi = traj[0, 0, 1]
    for t in range(n_t):
        for i in range(k):
            x = traj[i, t, 0]
            y = traj[i, t, 1]
            xy[0, t, i] = x
            xy[1, t, i] = y
            if x < x_lo:
                x_lo = x
            if x > x_hi:
                x_hi = x
            if y < y_lo:
                y_lo = y
            if y > y_hi:
                y_hi = y
    for i in range(k):
        for t in range(steps[i], n_t):
            xy[0, t, i] = np.inf
            xy[1, t, i] = np.inf
    bounds = np.empty(4)
    bounds[0], bounds[1], bounds[2], bounds[3] = x_lo, y_lo, x_hi, y_hi
    return xy, bounds


@njit(cache=True)
def _circle_min_d2(xs, ys, ox, oy):  # pragma: no cover - compiled
    """Per column of the (T, K) positions, the minimum squared distance to the points."""
    n_t, k = xs.shape
    n = ox.shape[0]
    best = np.empty(k)
    for i in range(k):
        best[i] = np.inf
    for t in range(n_t):
        px, py = xs[t], ys[t]
        for j0 in range(0, n, 4):  # four points per pass over the contiguous positions
            j1, j2, j3 = min(j0 + 1, n - 1), min(j0 + 2, n - 1), min(j0 + 3, n - 1)
            ax, ay, bx, by = ox[j0], oy[j0], ox[j1], oy[j1]
            cx, cy, dx, dy = ox[j2], oy[j2], ox[j3], oy[j3]
            for i in range(k):
                x, y = px[i], py[i]
                da = (ax - x) * (ax - x) + (ay - y) * (ay - y)
                db = (bx - x) * (bx - x) + (by - y) * (by - y)
                dc = (cx - x) * (cx - x) + (cy - y) * (cy - y)
                dd = (dx - x) * (dx - x) + (dy - y) * (dy - y)
                m = min(min(da, db), min(dc, dd))
                b = best[i]
                best[i] = m if m < b else b
    return best


@njit(cache=True)
def _row_min(d, steps):  # pragma: no cover - compiled
    out = np.empty(d.shape[0])
    for i in range(d.shape[0]):
        out[i] = np.inf
        for t in range(steps[i]):
            if d[i, t] < out[i]:
                out[i] = d[i, t]
    return out


@njit(cache=True)
def _bucket(ox, oy, x0, y0, size, nx, ny):  # pragma: no cover - compiled
    """The points in a grid of nx x ny square buckets of ``size`` m from (x0, y0), CSR style:
    bucket b holds order[start[b]:start[b + 1]]; points outside the grid are left out."""
    n = ox.shape[0]
    cell = np.empty(n, dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for j in range(n):
        ix = int(math.floor((ox[j] - x0) / size))
        iy = int(math.floor((oy[j] - y0) / size))
        if 0 <= ix < nx and 0 <= iy < ny:
            cell[j] = iy * nx + ix
            start[cell[j] + 1] += 1
        else:
            cell[j] = -1
    for b in range(nx * ny):
        start[b + 1] += start[b]
    fill = start[:-1].copy()
    order = np.empty(start[nx * ny], dtype=np.int64)
    for j in range(n):
        if cell[j] >= 0:
            order[fill[cell[j]]] = j
            fill[cell[j]] += 1
    return start, order


@njit(cache=True)
def _first_hits(xs, ys, ox, oy, x0, y0, size, nx, ny, r, ro, margin, max_range):
    # pragma: no cover - compiled
    """Per row of the (K, M) positions, the index of the first one where a disc of radius r
    has clearance (sqrt(d2) - r) - ro <= margin (and < max_range) to a point; M if none.
    Only the 3 x 3 buckets around a position can hold such a point (bucket size >= r + ro +
    margin), and each row stops at its first hit."""
    start, order = _bucket(ox, oy, x0, y0, size, nx, ny)
    k, m = xs.shape
    out = np.empty(k, dtype=np.int64)
    for i in range(k):
        out[i] = m
        for t in range(m):
            x, y = xs[i, t], ys[i, t]
            ix = int(math.floor((x - x0) / size))
            iy = int(math.floor((y - y0) / size))
            hit = False
            for cy in range(max(iy - 1, 0), min(iy + 2, ny)):
                for cx in range(max(ix - 1, 0), min(ix + 2, nx)):
                    b = cy * nx + cx
                    for q in range(start[b], start[b + 1]):
                        j = order[q]
                        dx = ox[j] - x
                        dy = oy[j] - y
                        d = math.sqrt(dx * dx + dy * dy) - r
                        d -= ro
                        if d <= margin and d < max_range:
                            hit = True
                            break
                    if hit:
                        break
                if hit:
                    break
            if hit:
                out[i] = t
                break
    return out


def point_rectangle_distance(
    points: np.ndarray, pose: np.ndarray, length: float, width: float
) -> np.ndarray:
    """Signed distance from (N, 2) points to the oriented rectangle at ``pose`` (< 0 inside)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    x, y, yaw = (float(c) for c in pose)
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = p[:, 0] - x, p[:, 1] - y
    qx = np.abs(c * dx + s * dy) - 0.5 * length
    qy = np.abs(-s * dx + c * dy) - 0.5 * width
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    return np.where((qx > 0) | (qy > 0), outside, np.maximum(qx, qy))


def _as_poses(poses: np.ndarray) -> np.ndarray:
    p = np.asarray(poses, dtype=float)
    if p.ndim == 1:
        p = p.reshape(1, -1)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ConfigError(f"poses must have shape (M, 3), got {np.shape(poses)}")
    return p


def _padded(reach: float) -> float:
    """A cull radius (m) widened for rounding (monotone, so it commutes with min)."""
    return reach * (1.0 + 1e-9) + 1e-9


class PointObstacles:
    """Point obstacles (discs of ``radius`` m) in a KD-tree; empty means infinite clearance."""

    def __init__(self, points: np.ndarray | list, radius: float = 0.0) -> None:
        pts = np.asarray(points, dtype=float)
        if pts.size == 0:
            pts = np.zeros((0, 2))
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ConfigError(f"obstacle points must have shape (N, 2), got {pts.shape}")
        if not np.all(np.isfinite(pts)):
            bad = int(np.argmax(~np.all(np.isfinite(pts), axis=1)))
            raise ConfigError(
                f"obstacle points must be finite, got {pts[bad].tolist()} at index {bad}"
            )
        pts = pts.copy()
        pts.setflags(write=False)
        self.points = pts
        self.radius = require_positive("obstacle_radius", radius, allow_zero=True)
        self._tree = cKDTree(pts) if len(pts) else None
        # private writable copies: the kernels see one array type (a read-only view of a single
        # point would compile a second specialisation)
        self._ox = pts[:, 0].copy()
        self._oy = pts[:, 1].copy()

    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        return f"PointObstacles({len(self)} points, radius={self.radius:g})"

    def within(self, centre: np.ndarray | tuple[float, float], reach: float) -> np.ndarray:
        """The points (K, 2) within ``reach`` m of ``centre`` (a KD-tree ball query)."""
        if self._tree is None:
            return self.points
        idx = self._tree.query_ball_point(np.asarray(centre, dtype=float), float(reach))
        return self.points[np.asarray(idx, dtype=np.intp)]

    def _nearest_reach(self, centre: Any, half: float, robot: RobotModel) -> float:
        """Distance (m) from ``centre`` beyond which no point can be the nearest of any pose
        within ``half`` m of it: such a pose's clearance is at most half + (distance of the
        centre's nearest point) - inscribed radius, and a point farther than that plus half +
        circumradius from the centre is farther from every such pose than that bound. Padded
        for rounding."""
        nearest = float(self._tree.query(centre)[0])
        return _padded(nearest + 2.0 * half + robot.footprint_radius - robot.inscribed_radius)

    def _culled(self, centre: Any, reach: float) -> tuple[np.ndarray, np.ndarray] | None:
        """The kernels' coordinate arrays of the points within ``reach`` m of ``centre`` (one
        KD-tree ball query; all of them uncopied when none is left out), None when none is."""
        idx = self._tree.query_ball_point(centre, reach)
        if not idx:
            return None
        if len(idx) == len(self._ox):
            return self._ox, self._oy
        idx = np.asarray(idx)
        return self._ox[idx], self._oy[idx]

    def clearance(
        self, poses: np.ndarray, robot: RobotModel, max_range: float = math.inf
    ) -> np.ndarray:
        """Footprint clearance (m) of each of (M, 3) poses.

        Exact wherever it is below ``max_range``; larger clearances are reported as ``inf``.
        Obstacles that cannot be any pose's nearest (or are farther than ``max_range`` +
        footprint radius from every pose) are pruned with a single KD-tree ball query before
        the exact compiled distance pass.
        """
        p = _as_poses(poses)
        out = np.full(len(p), np.inf)
        if self._tree is None or len(p) == 0:
            return out
        px, py = kernel_array(p[:, 0]), kernel_array(p[:, 1])
        lo = np.array([px.min(), py.min()])
        hi = np.array([px.max(), py.max()])
        centre = 0.5 * (lo + hi)
        half = 0.5 * float(np.hypot(*(hi - lo)))
        if math.isfinite(max_range):
            reach = half + robot.footprint_radius + self.radius + max_range
        else:
            reach = self._nearest_reach(centre, half, robot)
        near = self._culled(centre, reach)
        if near is None:
            return out
        ox, oy = near
        if robot.shape == "circle":
            d = _circle_min_dist(px, py, ox, oy) - robot.radius
        else:
            yaw = kernel_array(p[:, 2])
            d = _rect_min_dist(px, py, yaw, ox, oy, 0.5 * robot.length, 0.5 * robot.width)
        d -= self.radius
        if math.isfinite(max_range):
            d[d >= max_range] = np.inf
        return d

    def min_clearance(
        self,
        trajectories: np.ndarray,
        robot: RobotModel,
        max_range: float = math.inf,
        steps: np.ndarray | None = None,
    ) -> np.ndarray:
        """(K,) minimum footprint clearance of each of (K, T, 3) trajectories over its first
        ``steps[i]`` poses (all T when None): ``clearance`` of every pose, then the row minimum,
        in one compiled pass for a circle. Obstacles are pruned with the KD-tree as there."""
        traj = kernel_array(trajectories)
        if traj.ndim != 3 or traj.shape[2] != 3:
            raise ConfigError(f"trajectories must have shape (K, T, 3), got {traj.shape}")
        k, n_t = traj.shape[:2]
        steps = np.full(k, n_t, np.int64) if steps is None else kernel_array(steps, np.int64)
        out = np.full(k, np.inf)
        if self._tree is None or k == 0 or n_t == 0:
            return out
        xy, bounds = _gather_xy(traj, steps)
        x_lo, y_lo, x_hi, y_hi = (float(b) for b in bounds)
        centre = (0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi))
        half = 0.5 * math.hypot(x_hi - x_lo, y_hi - y_lo)
        reach = self._nearest_reach(centre, half, robot)  # exact cull, once per step
        if math.isfinite(max_range):
            reach = min(reach, _padded(half + robot.footprint_radius + self.radius + max_range))
        near = self._culled(centre, reach)
        if near is None:
            return out
        ox, oy = near
        if robot.shape == "circle":
            d = np.sqrt(_circle_min_d2(xy[0], xy[1], ox, oy)) - robot.radius
        else:
            p = traj.reshape(-1, 3)
            d = _rect_min_dist(p[:, 0].copy(), p[:, 1].copy(), p[:, 2].copy(), ox, oy,
                               0.5 * robot.length, 0.5 * robot.width)
            d = _row_min(d.reshape(k, n_t), steps)
        d -= self.radius
        if math.isfinite(max_range):
            d[d >= max_range] = np.inf
        return d

    def first_hits(self, xs: np.ndarray, ys: np.ndarray, robot: RobotModel, margin: float,
                   max_range: float = math.inf) -> np.ndarray | None:
        """(K,) index of the first of each row of (K, M) disc positions whose clearance is at
        most ``margin`` (M when none): the same test as ``clearance(...) <= margin`` pose by
        pose, with obstacles bucketed once and each row stopping at its first hit. None when
        it does not apply (a rectangle, or a bucket grid that would be too large)."""
        xs, ys = kernel_array(xs), kernel_array(ys)
        k, m = xs.shape
        if robot.shape != "circle" or self._tree is None or k == 0 or m == 0:
            return None if robot.shape != "circle" else np.full(k, m, np.int64)
        size = (robot.radius + self.radius + max(margin, 0.0)) * (1.0 + 1e-9) + 1e-9
        x0, y0 = float(xs.min()) - size, float(ys.min()) - size
        nx = int((float(xs.max()) - x0) // size) + 2
        ny = int((float(ys.max()) - y0) // size) + 2
        if nx * ny > 4_000_000:
            return None
        return _first_hits(xs, ys, self._ox, self._oy, x0, y0, size, nx, ny, robot.radius,
                           self.radius, float(margin), float(max_range))


def trajectory_clearance(
    obstacles: Obstacles,
    trajectories: np.ndarray,
    robot: RobotModel,
    max_range: float = math.inf,
    steps: np.ndarray | None = None,
) -> np.ndarray:
    """(K,) minimum footprint clearance of each (K, T, 3) trajectory over its first ``steps[i]``
    poses (all when None); any ``Obstacles``, with a compiled fast path for PointObstacles."""
    if isinstance(obstacles, PointObstacles):
        return obstacles.min_clearance(trajectories, robot, max_range, steps)
    k, n_t = trajectories.shape[:2]
    clear = obstacles.clearance(trajectories.reshape(-1, 3), robot, max_range).reshape(k, n_t)
    if steps is not None:
        clear = np.where(np.arange(n_t)[None, :] >= steps[:, None], np.inf, clear)
    return clear.min(axis=1)


class GridObstacles(PointObstacles):
    """Occupied cells of a grid, each taken as the disc circumscribing the cell.

    The discs are point obstacles of radius half a cell diagonal, so clearance is exact against
    them (continuous and 1-Lipschitz, like any :class:`PointObstacles`) and at most 0.21 of a
    cell below the clearance against the square cells. Only cells on the boundary of the
    occupied set are kept: a segment from outside to an interior cell's disc (which lies inside
    its eight occupied neighbours) crosses a boundary cell first. A pose whose centre is off the
    map (unknown is treated as occupied) or in an occupied cell has clearance ``-inf``; any
    other pose that overlaps a cell overlaps a boundary disc, since its footprint is convex.

    Why not the distance field at the cell under the pose: it is piecewise constant and must
    give up a cell diagonal for the offsets, so a DWA braking beside a wall could stop where its
    own model read contact, and every motion away from the wall was refused.
    """

    def __init__(self, grid: OccupancyGrid) -> None:
        if not isinstance(grid, OccupancyGrid):
            raise ConfigError(f"GridObstacles needs an OccupancyGrid, got {type(grid).__name__}")
        from scipy import ndimage  # as in grid.py: importing the module stays cheap

        occ = grid.occupied
        edge = occ & ~ndimage.binary_erosion(occ, np.ones((3, 3), bool), border_value=0)
        rows, cols = np.nonzero(edge)
        xs, ys = grid.cell_to_world(rows, cols)
        pts = np.column_stack([np.atleast_1d(xs), np.atleast_1d(ys)]).astype(float)
        super().__init__(pts.reshape(-1, 2), radius=0.5 * math.sqrt(2.0) * grid.resolution)
        self.grid = grid

    def __repr__(self) -> str:
        return f"GridObstacles({self.grid!r})"

    def _blocked(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Positions off the map or inside an occupied cell (there the boundary discs alone
        would read a pose deep inside a large block as clear)."""
        g = self.grid
        r, c = g.world_to_cell(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        r, c = np.asarray(r), np.asarray(c)
        ok = g.in_bounds(r, c)
        out = ~ok
        out[ok] = g.occupied[r[ok], c[ok]]
        return out

    def clearance(
        self, poses: np.ndarray, robot: RobotModel, max_range: float = math.inf
    ) -> np.ndarray:
        """Footprint clearance (m) of each of (M, 3) poses against the cell discs; ``-inf``
        off the map or centred in a cell (see class doc)."""
        p = _as_poses(poses)
        out = super().clearance(p, robot, max_range)
        out[self._blocked(p[:, 0], p[:, 1])] = -np.inf
        return out

    def min_clearance(
        self,
        trajectories: np.ndarray,
        robot: RobotModel,
        max_range: float = math.inf,
        steps: np.ndarray | None = None,
    ) -> np.ndarray:
        """(K,) minimum clearance of each trajectory (:meth:`PointObstacles.min_clearance`),
        ``-inf`` for one with a pose off the map or centred in a cell within its first
        ``steps[i]`` poses."""
        out = super().min_clearance(trajectories, robot, max_range, steps)
        traj = np.asarray(trajectories, dtype=float)
        off = self._blocked(traj[..., 0], traj[..., 1])
        if steps is not None:
            off &= np.arange(traj.shape[1])[None, :] < np.asarray(steps)[:, None]
        out[off.any(axis=1)] = -np.inf
        return out

    def first_hits(self, xs: np.ndarray, ys: np.ndarray, robot: RobotModel, margin: float,
                   max_range: float = math.inf) -> np.ndarray | None:
        """:meth:`PointObstacles.first_hits`, with a position off the map or in a cell a hit."""
        first = super().first_hits(xs, ys, robot, margin, max_range)
        if first is None:
            return None
        off = self._blocked(np.asarray(xs), np.asarray(ys))
        m = off.shape[1]
        return np.minimum(first, np.where(off.any(axis=1), off.argmax(axis=1), m))


def as_obstacles(obstacles: object) -> PointObstacles | GridObstacles | Obstacles:
    """Obstacles from an (N, 2) array or list, an OccupancyGrid, None (no obstacles) or an
    object that already has ``clearance``."""
    if obstacles is None:
        return PointObstacles(np.zeros((0, 2)))
    if isinstance(obstacles, (PointObstacles, GridObstacles)):
        return obstacles
    if isinstance(obstacles, OccupancyGrid):
        return GridObstacles(obstacles)
    if isinstance(obstacles, Obstacles) and not isinstance(obstacles, (np.ndarray, list, tuple)):
        return obstacles
    try:
        return PointObstacles(obstacles)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(
            "obstacles must be an (N, 2) array/list, an OccupancyGrid, PointObstacles or "
            f"GridObstacles, got {type(obstacles).__name__}"
        ) from None


class MovingObstacles:
    """Discs moving at constant velocity, as a controller sees them: the tracker's estimates
    (or ground truth) stamped at ``time``.

    This is the one interface every controller reads moving obstacles through. The navigator
    passes it as ``command(..., moving=MovingObstacles)`` to controllers whose ``command``
    takes a ``moving`` keyword; it is never stamped into the static obstacles or the map.

    Parameters
    ----------
    positions : (M, 2) array
        Centres (m) at ``time``.
    velocities : (M, 2) array
        Velocities (m/s), held constant for prediction.
    radii : (M,) array or float
        Disc radii (m), >= 0.
    time : float
        When the estimate holds (s, the navigator's sim time); informational.
    ids : (M,) int array, optional
        Track ids (default 0..M-1), for plots and traces.

    Examples
    --------
    >>> mo = MovingObstacles([[0.0, 0.0]], [[1.0, 0.5]], 0.2)
    >>> mo.positions_at([0.0, 2.0]).tolist()
    [[[0.0, 0.0]], [[2.0, 1.0]]]
    >>> len(MovingObstacles.empty()), bool(MovingObstacles.empty())
    (0, False)
    """

    def __init__(self, positions: np.ndarray | list, velocities: np.ndarray | list,
                 radii: np.ndarray | list | float, time: float = 0.0,
                 ids: np.ndarray | list | None = None) -> None:
        pos = np.asarray(positions, dtype=float).reshape(-1, 2)
        vel = np.asarray(velocities, dtype=float).reshape(-1, 2)
        rad = np.broadcast_to(np.asarray(radii, dtype=float), (len(pos),)).copy()
        if vel.shape != pos.shape:
            raise ConfigError(f"moving obstacles: velocities must have shape {pos.shape}, "
                              f"got {vel.shape}")
        for name, arr in (("positions", pos), ("velocities", vel), ("radii", rad)):
            if not np.all(np.isfinite(arr)):
                raise ConfigError(f"moving obstacles: {name} must be finite, got "
                                  f"{arr.tolist()!r:.120}")
        if len(rad) and rad.min() < 0:
            raise ConfigError(f"moving obstacles: radii must be >= 0, got {rad.tolist()!r:.120}")
        self.positions, self.velocities, self.radii = pos, vel, rad
        self.time = float(time)
        self.ids = (np.arange(len(pos)) if ids is None
                    else np.asarray(ids, dtype=np.int64).reshape(len(pos)))

    @classmethod
    def empty(cls) -> MovingObstacles:
        """No moving obstacles."""
        return cls(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))

    def __len__(self) -> int:
        return len(self.positions)

    def __repr__(self) -> str:
        return f"MovingObstacles({len(self)} discs at t={self.time:g} s)"

    def positions_at(self, times: np.ndarray | list | float) -> np.ndarray:
        """(T, M, 2) predicted centres (m) ``times`` seconds after :attr:`time`."""
        t = np.atleast_1d(np.asarray(times, dtype=float))
        return self.positions[None] + t[:, None, None] * self.velocities[None]


def _box_sd(rel: np.ndarray, yaw: np.ndarray, hl: float, hw: float) -> np.ndarray:
    """Signed distance of the points ``rel`` (..., 2), relative to the robot centre, to the
    footprint box |x| <= hl, |y| <= hw of heading ``yaw`` (broadcast over the last axis)."""
    c, s = np.cos(yaw), np.sin(yaw)
    lx = np.abs(c * rel[..., 0] + s * rel[..., 1]) - hl
    ly = np.abs(c * rel[..., 1] - s * rel[..., 0]) - hw
    return np.where((lx > 0) | (ly > 0),
                    np.hypot(np.maximum(lx, 0.0), np.maximum(ly, 0.0)), np.maximum(lx, ly))


def predicted_clearance(
    moving: MovingObstacles,
    pose: np.ndarray,
    trajectories: np.ndarray,
    robot: RobotModel,
    dt: float,
    horizon: float,
    inflation_rate: float = 0.0,
    steps: np.ndarray | None = None,
    predict: bool = True,
) -> np.ndarray:
    """(K,) least footprint clearance (m) of each (K, T, 3) rollout from ``pose`` against the
    moving discs' constant-velocity predictions, each step checked at its own time
    (``predict=False``: against a snapshot of them standing still where they are now, radii not
    grown).

    Pose ``t`` of a rollout is reached ``(t + 1) dt`` s from now. Every piece between two
    consecutive poses (the first from ``pose`` now) whose start lies within ``horizon`` s is
    checked against the discs over that piece, each disc's radius grown by
    ``inflation_rate * (t + 1) dt`` (prediction grows less certain). Circle: the relative motion
    of the two centres over a piece is taken as a segment and its exact distance to the origin
    is used. Rectangle (``robot.step``'s model: turn at the piece's start, then drive): the
    signed distance of the disc centre to the footprint is 1-Lipschitz in the centre's
    position in the body frame, so over the turn (an arc of length rho |dyaw|, rho its distance
    from the robot centre; never below rho minus the circumscribed radius) and over the drive
    (a segment) it is at least the smaller end value minus half the path length: a lower
    bound.
    Poses past ``steps[i]`` are ignored; with no discs every clearance is ``inf``.
    """
    traj = np.asarray(trajectories, dtype=float)
    k, n_t = traj.shape[:2]
    out = np.full(k, np.inf)
    if len(moving) == 0 or k == 0 or n_t == 0:
        return out
    if not predict:
        moving = MovingObstacles(moving.positions, np.zeros_like(moving.velocities),
                                 moving.radii, moving.time, moving.ids)
        inflation_rate = 0.0
    n_h = int(min(n_t, math.ceil(horizon / dt - 1e-9)))  # pieces starting before the horizon
    if n_h <= 0:
        return out
    p0 = np.asarray(pose, dtype=float).reshape(3)
    full = np.concatenate([np.broadcast_to(p0, (k, 1, 3)), traj[:, :n_h]], axis=1)
    times = dt * np.arange(n_h + 1)
    obs = moving.positions_at(times)                            # (n_h+1, M, 2)
    rel = full[:, :, None, :2] - obs[None]                      # (K, n_h+1, M, 2)
    radius = moving.radii[None, :] + inflation_rate * times[1:, None]   # (n_h, M)
    a, b = rel[:, :-1], rel[:, 1:]
    if robot.shape == "circle":
        d = b - a
        length2 = np.einsum("ktmi,ktmi->ktm", d, d)
        u = np.clip(-np.einsum("ktmi,ktmi->ktm", a, d) / np.maximum(length2, 1e-300), 0.0, 1.0)
        near = a + u[..., None] * d
        dist = np.hypot(near[..., 0], near[..., 1]) - robot.radius
    else:
        hl, hw = 0.5 * robot.length, 0.5 * robot.width
        yaw = full[:, :, 2][:, :, None]
        y0, y1 = yaw[:, :-1], yaw[:, 1:]
        sd_a0 = _box_sd(a, y0, hl, hw)          # piece start, before the turn
        sd_a1 = _box_sd(a, y1, hl, hw)          # piece start, after the turn
        sd_b = _box_sd(b, y1, hl, hw)           # piece end
        rho = np.hypot(a[..., 0], a[..., 1])
        arc = rho * np.abs(y1 - y0)             # how far the disc centre moves in the body frame
        turning = np.maximum(np.minimum(sd_a0, sd_a1) - 0.5 * arc, rho - robot.footprint_radius)
        driving = np.minimum(sd_a1, sd_b) - 0.5 * np.hypot(*(b - a).transpose(3, 0, 1, 2))
        dist = np.minimum(turning, driving)
    clear = (dist - radius[None]).min(axis=2)                   # (K, n_h)
    if steps is not None:
        clear = np.where(np.arange(n_h)[None, :] >= np.asarray(steps)[:, None], np.inf, clear)
    return clear.min(axis=1)
