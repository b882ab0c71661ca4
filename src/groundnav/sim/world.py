"""World: the true obstacles and an independent, closed-form footprint clearance check.

The planners read obstacles through ``groundnav.control.obstacles``; the world keeps its own
geometry (nothing here comes from ``control/``) so a planner bug cannot hide a collision.

Obstacles are boxes: a point obstacle is a zero-size box thickened by ``obstacle_radius`` (a
disc), an occupied cell of ``grid`` is its square, a wall segment a box of zero width. The
clearance of a footprint to an obstacle is the smallest signed distance from the footprint to
any point of the obstacle (negative inside the footprint), minus the thickening; the clearance
of a pose is the minimum over obstacles; zero or less is a collision.

Motion is checked in closed form. ``robot.step`` (see ``groundnav.robot``) turns in place by
``omega * dt`` and then drives straight, so every body point moves on a circular arc about the
centre and then on a segment. The minimum over an arc or a segment of the signed distance to an
axis-aligned box is found exactly by evaluating it at a finite set of candidates (the end points,
the crossings of the lines where the distance function changes form, and the critical points of
each piece), see :func:`segment_box_min` and :func:`arc_box_min`. The kernels are compiled
with numba and loop over the obstacles near the motion (a distance bound prunes the rest).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist, require_positive
from groundnav.grid import OccupancyGrid
from groundnav.robot import RobotModel
from groundnav.sim.movers import Movers

_BUDGET = 1 << 21  # array elements per chunk of the static check
_TAU = 2.0 * math.pi


def box_sdist(x: np.ndarray, y: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed distance (m) from (x, y) to the box |x| <= a, |y| <= b (negative inside)."""
    qx = np.abs(x) - a
    qy = np.abs(y) - b
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    return outside + np.minimum(np.maximum(qx, qy), 0.0)


@njit(cache=True)
def _sdist(x: float, y: float, a: float, b: float) -> float:  # pragma: no cover - compiled
    """:func:`box_sdist` for one point."""
    qx = abs(x) - a
    qy = abs(y) - b
    if qx > 0.0 or qy > 0.0:
        return math.hypot(max(qx, 0.0), max(qy, 0.0))
    return max(qx, qy)


@njit(cache=True)
def _seg_at(x0, y0, dx, dy, t, a, b, best):  # pragma: no cover - compiled
    """``best`` lowered by the distance at parameter ``t`` (clamped to [0, 1])."""
    t = min(max(t, 0.0), 1.0)
    return min(best, _sdist(x0 + t * dx, y0 + t * dy, a, b))


@njit(cache=True)
def _segment_min(x0, y0, x1, y1, a, b):  # pragma: no cover - compiled
    dx, dy = x1 - x0, y1 - y0
    best = min(_sdist(x0, y0, a, b), _sdist(x1, y1, a, b))
    length2 = dx * dx + dy * dy
    for k in (-1.0, 0.0, 1.0):
        if dx != 0.0:
            best = _seg_at(x0, y0, dx, dy, (k * a - x0) / dx, a, b, best)
        if dy != 0.0:
            best = _seg_at(x0, y0, dx, dy, (k * b - y0) / dy, a, b, best)
    for sx in (1.0, -1.0):
        for sy in (1.0, -1.0):
            den = sx * dx - sy * dy  # the diagonal sx*x - sy*y = a - b
            if den != 0.0:
                best = _seg_at(x0, y0, dx, dy, (a - b - sx * x0 + sy * y0) / den, a, b, best)
            if length2 > 0.0:  # the projection of the corner (sx*a, sy*b)
                t = ((sx * a - x0) * dx + (sy * b - y0) * dy) / length2
                best = _seg_at(x0, y0, dx, dy, t, a, b, best)
    return best


@njit(cache=True)
def _arc_at(cx, cy, r, phi, phi0, sweep, a, b, best):  # pragma: no cover - compiled
    """``best`` lowered by the distance at angle ``phi`` if ``phi`` lies on the arc."""
    span = abs(sweep)
    if span < _TAU:
        along = ((phi - phi0) if sweep >= 0.0 else (phi0 - phi)) % _TAU
        if along > span + 1e-12:
            return best
    return min(best, _sdist(cx + r * math.cos(phi), cy + r * math.sin(phi), a, b))


@njit(cache=True)
def _arc_min(cx, cy, r, phi0, sweep, a, b):  # pragma: no cover - compiled
    end = phi0 + sweep
    best = min(_sdist(cx + r * math.cos(phi0), cy + r * math.sin(phi0), a, b),
               _sdist(cx + r * math.cos(end), cy + r * math.sin(end), a, b))
    if r <= 0.0:
        return best
    for k in range(4):
        best = _arc_at(cx, cy, r, 0.5 * math.pi * k, phi0, sweep, a, b, best)
    for k in (-1.0, 0.0, 1.0):
        u = (k * a - cx) / r  # cos(phi) where the circle crosses x = k*a
        if abs(u) <= 1.0 + 1e-12:
            base = math.acos(min(max(u, -1.0), 1.0))
            best = _arc_at(cx, cy, r, base, phi0, sweep, a, b, best)
            best = _arc_at(cx, cy, r, -base, phi0, sweep, a, b, best)
        u = (k * b - cy) / r  # sin(phi) where it crosses y = k*b
        if abs(u) <= 1.0 + 1e-12:
            base = math.asin(min(max(u, -1.0), 1.0))
            best = _arc_at(cx, cy, r, base, phi0, sweep, a, b, best)
            best = _arc_at(cx, cy, r, math.pi - base, phi0, sweep, a, b, best)
    for sx in (1.0, -1.0):
        for sy in (1.0, -1.0):
            phi = math.atan2(sy * b - cy, sx * a - cx)  # towards the corner (sx*a, sy*b)
            best = _arc_at(cx, cy, r, phi, phi0, sweep, a, b, best)
            # the diagonal sx*x - sy*y = a - b: sx cos(phi) - sy sin(phi) = sqrt2 cos(phi - delta)
            w = (a - b - sx * cx + sy * cy) / (r * math.sqrt(2.0))
            if abs(w) <= 1.0 + 1e-12:
                base = math.acos(min(max(w, -1.0), 1.0))
                delta = math.atan2(-sy, sx)
                best = _arc_at(cx, cy, r, delta + base, phi0, sweep, a, b, best)
                best = _arc_at(cx, cy, r, delta - base, phi0, sweep, a, b, best)
    return best


@njit(cache=True)
def _segment_min_many(x0, y0, x1, y1, a, b):  # pragma: no cover - compiled
    out = np.empty(x0.shape[0])
    for i in range(x0.shape[0]):
        out[i] = _segment_min(x0[i], y0[i], x1[i], y1[i], a[i], b[i])
    return out


@njit(cache=True)
def _arc_min_many(cx, cy, r, phi0, sweep, a, b):  # pragma: no cover - compiled
    out = np.empty(cx.shape[0])
    for i in range(cx.shape[0]):
        out[i] = _arc_min(cx[i], cy[i], r[i], phi0[i], sweep[i], a[i], b[i])
    return out


@njit(cache=True)
def _site(qx, qy, x0, y0, yaw0, x1, y1, yaw1, hl, hw):  # pragma: no cover - compiled
    """Minimum signed distance of the fixed point q to the footprint over the turn at
    (x0, y0) from yaw0 to yaw1 (q turns on an arc in the robot frame) and the drive."""
    dx, dy = qx - x0, qy - y0
    turning = _arc_min(0.0, 0.0, math.hypot(dx, dy), math.atan2(dy, dx) - yaw0, yaw0 - yaw1,
                       hl, hw)
    c, s = math.cos(yaw1), math.sin(yaw1)
    ex, ey = qx - x1, qy - y1
    driving = _segment_min(c * dx + s * dy, c * dy - s * dx, c * ex + s * ey, c * ey - s * ex,
                           hl, hw)
    return min(turning, driving)


@njit(cache=True)
def _circle_motion(px, py, bx, by, bc, bs, ba, bb, x0, y0, x1, y1):  # pragma: no cover
    """(smallest distance from the segment (x0, y0)-(x1, y1) to the points, to the boxes);
    0 when the segment touches a box."""
    best_pts = np.inf
    for i in range(px.shape[0]):
        best_pts = min(best_pts, _segment_min(x0 - px[i], y0 - py[i], x1 - px[i], y1 - py[i],
                                              0.0, 0.0))
    best = np.inf
    for j in range(bx.shape[0]):
        u0, v0 = x0 - bx[j], y0 - by[j]
        u1, v1 = x1 - bx[j], y1 - by[j]
        d = _segment_min(bc[j] * u0 + bs[j] * v0, bc[j] * v0 - bs[j] * u0,
                         bc[j] * u1 + bs[j] * v1, bc[j] * v1 - bs[j] * u1, ba[j], bb[j])
        best = min(best, max(d, 0.0))
    return best_pts, best


@njit(cache=True)
def _rectangle_motion(px, py, bx, by, bc, bs, ba, bb, corners, x0, y0, yaw0, x1, y1, yaw1,
                      hl, hw):  # pragma: no cover - compiled
    """(smallest clearance to the points, to the boxes) of the rectangle's turn and drive;
    a box in contact gives -min(hl, hw) (see ``World.motion_clearance``)."""
    best_pts = np.inf
    for i in range(px.shape[0]):
        best_pts = min(best_pts, _site(px[i], py[i], x0, y0, yaw0, x1, y1, yaw1, hl, hw))
    best_box = np.inf
    c0, s0, c1, s1 = math.cos(yaw0), math.sin(yaw0), math.cos(yaw1), math.sin(yaw1)
    radius = math.hypot(hl, hw)
    for j in range(bx.shape[0]):
        val = np.inf
        for k in range(4):  # the obstacle's corners against the footprint
            val = min(val, _site(corners[j, k, 0], corners[j, k, 1], x0, y0, yaw0, x1, y1, yaw1,
                                 hl, hw))
        c, s = bc[j], bs[j]
        for sx in (1.0, -1.0):  # the robot's corners against the obstacle, in its frame
            for sy in (1.0, -1.0):
                lx, ly = sx * hl, sy * hw
                u, v = x0 - bx[j], y0 - by[j]
                phi = yaw0 + math.atan2(ly, lx) - math.atan2(s, c)
                val = min(val, _arc_min(c * u + s * v, c * v - s * u, radius, phi, yaw1 - yaw0,
                                        ba[j], bb[j]))
                kx, ky = c1 * lx - s1 * ly, s1 * lx + c1 * ly
                u0, v0 = x0 + kx - bx[j], y0 + ky - by[j]
                u1, v1 = x1 + kx - bx[j], y1 + ky - by[j]
                val = min(val, _segment_min(c * u0 + s * v0, c * v0 - s * u0,
                                            c * u1 + s * v1, c * v1 - s * u1, ba[j], bb[j]))
        touch = val <= 0.0
        if not touch:  # separating axes at the start: overlap (touching included) is contact
            dx, dy = bx[j] - x0, by[j] - y0
            touch = True
            for nx, ny in ((c0, s0), (-s0, c0), (c, s), (-s, c)):
                reach = (hl * abs(c0 * nx + s0 * ny) + hw * abs(c0 * ny - s0 * nx)
                         + ba[j] * abs(c * nx + s * ny) + bb[j] * abs(c * ny - s * nx))
                if abs(dx * nx + dy * ny) > reach:
                    touch = False
        best_box = min(best_box, -min(hl, hw) if touch else val)
    return best_pts, best_box


def _flat_call(kernel, *values) -> np.ndarray:
    """Broadcast ``values``, run the element-wise ``kernel`` on them flat, restore the shape."""
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in values))
    flat = [np.ascontiguousarray(v).ravel() for v in arrays]
    return kernel(*flat).reshape(arrays[0].shape)[()]


def segment_box_min(x0, y0, x1, y1, a, b) -> np.ndarray:
    """Minimum over the segment (x0, y0)-(x1, y1) of :func:`box_sdist` (arrays broadcast).

    Along a segment the signed distance is continuous and, piece by piece, either linear (an
    edge region outside, or the nearest edge inside) or the distance to one corner (minimal at
    that corner's projection). Pieces change where the segment crosses x = +-a, y = +-b (outside
    regions), x = 0, y = 0 or a diagonal |x| - a = |y| - b (inside, the box's medial axis). The
    minimum is at an end, a crossing or a corner projection: 16 candidates, all evaluated.
    """
    return _flat_call(_segment_min_many, x0, y0, x1, y1, a, b)


def arc_box_min(cx, cy, radius, phi0, sweep, a, b) -> np.ndarray:
    """Minimum of :func:`box_sdist` over the arc ``c + radius (cos phi, sin phi)``, phi from
    ``phi0`` to ``phi0 + sweep`` (rad, either sign; arrays broadcast).

    The same pieces as :func:`segment_box_min`: on a linear piece (x - a, y - b, ...) the
    extremes are where x or y is extremal on the circle (phi = 0, pi/2, pi, 3pi/2), on a corner
    piece at the direction from the arc centre to that corner; pieces change where the circle
    crosses the lines x = -a, 0, a, y = -b, 0, b and the four diagonals. With the two end points
    that is 30 candidates; those off the arc are skipped.
    """
    return _flat_call(_arc_min_many, cx, cy, radius, phi0, sweep, a, b)


def _to_frame(x, y, ox, oy, c, s):
    """World (x, y) in the frame at (ox, oy) with heading (cos, sin) = (c, s)."""
    dx, dy = x - ox, y - oy
    return c * dx + s * dy, c * dy - s * dx


class World:
    """True obstacles: points (discs of ``obstacle_radius``), the occupied cells of ``grid``
    (squares), wall ``segments`` (rows x0, y0, x1, y1) and moving discs ``movers`` (checked in
    space-time by :meth:`moving_clearance`; the static methods ignore them)."""

    def __init__(
        self,
        points: np.ndarray | list,
        obstacle_radius: float = 0.0,
        grid: OccupancyGrid | None = None,
        segments: np.ndarray | list | None = None,
        movers: Movers | None = None,
    ) -> None:
        if movers is not None and not isinstance(movers, Movers):
            raise ConfigError(f"movers must be Movers or None, got {type(movers).__name__}")
        self.movers = movers if movers is not None and len(movers) else None
        self.points = _finite_rows("world points", points, 2)
        self.obstacle_radius = require_positive("obstacle_radius", obstacle_radius, True)
        if grid is not None and not isinstance(grid, OccupancyGrid):
            raise ConfigError(f"grid must be an OccupancyGrid or None, got {type(grid).__name__}")
        self.grid = grid
        self.segments = _finite_rows("world segments", [] if segments is None else segments, 4)
        centres, half, yaw = [np.zeros((0, 2))], [np.zeros((0, 2))], [np.zeros(0)]
        if grid is not None:
            cells = grid.occupied_points()
            centres.append(cells)
            half.append(np.full((len(cells), 2), 0.5 * grid.resolution))
            yaw.append(np.zeros(len(cells)))
        if len(self.segments):
            s = self.segments
            centres.append(0.5 * (s[:, :2] + s[:, 2:]))
            d = s[:, 2:] - s[:, :2]
            half.append(np.column_stack([0.5 * np.hypot(d[:, 0], d[:, 1]), np.zeros(len(s))]))
            yaw.append(np.arctan2(d[:, 1], d[:, 0]))
        self._box_c = np.vstack(centres)
        self._box_h = np.vstack(half)
        yaws = np.concatenate(yaw)
        self._box_cos, self._box_sin = np.cos(yaws), np.sin(yaws)
        corners = []
        for sa, sb in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            lx, ly = sa * self._box_h[:, 0], sb * self._box_h[:, 1]
            corners.append(np.column_stack([
                self._box_c[:, 0] + self._box_cos * lx - self._box_sin * ly,
                self._box_c[:, 1] + self._box_sin * lx + self._box_cos * ly,
            ]))
        self._box_corners = np.stack(corners, axis=1)  # (G, 4, 2)

    # ------------------------------------------------------------------ static poses
    def clearance(self, poses: np.ndarray, robot: RobotModel) -> np.ndarray:
        """Footprint clearance (m) of (M, 3) poses; <= 0 is a collision, inf if empty.

        Exact, except a rectangle touching a cell or a wall, which reports minus its inscribed
        radius (the deepest any obstacle point can reach; see :meth:`motion_clearance`).
        """
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        out = np.full(len(p), np.inf)
        n = len(self.points) + 4 * len(self._box_c)
        if n == 0:
            return out
        chunk = max(1, _BUDGET // (4 * n))
        for start in range(0, len(p), chunk):
            q = p[start:start + chunk]
            out[start:start + chunk] = self._static(q[:, 0:1], q[:, 1:2], q[:, 2:3], robot)
        return out

    def _static(self, x, y, yaw, robot: RobotModel) -> np.ndarray:
        """Clearance of poses given as (M, 1) columns against every obstacle."""
        best = np.full(len(x), np.inf)
        pts, bc, bh = self.points, self._box_c, self._box_h
        cb, sb = self._box_cos, self._box_sin
        if robot.shape == "circle":
            if len(pts):
                d = np.hypot(pts[:, 0] - x, pts[:, 1] - y)
                best = np.minimum(best, d.min(axis=1) - robot.radius - self.obstacle_radius)
            if len(bc):
                u, v = _to_frame(x, y, bc[:, 0], bc[:, 1], cb, sb)
                d = np.maximum(box_sdist(u, v, bh[:, 0], bh[:, 1]), 0.0)
                best = np.minimum(best, d.min(axis=1) - robot.radius)
            return best
        hl, hw = 0.5 * robot.length, 0.5 * robot.width
        c, s = np.cos(yaw), np.sin(yaw)
        if len(pts):
            u, v = _to_frame(pts[:, 0], pts[:, 1], x, y, c, s)
            best = np.minimum(best, box_sdist(u, v, hl, hw).min(axis=1) - self.obstacle_radius)
        if len(bc):
            k = self._box_corners  # obstacle corners in the robot frame
            u, v = _to_frame(k[..., 0], k[..., 1], x[..., None], y[..., None], c[..., None],
                             s[..., None])
            val = box_sdist(u, v, hl, hw).min(axis=2)
            for lx, ly in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)):  # robot corners
                wx, wy = x + c * lx - s * ly, y + s * lx + c * ly
                u, v = _to_frame(wx, wy, bc[:, 0], bc[:, 1], cb, sb)
                val = np.minimum(val, box_sdist(u, v, bh[:, 0], bh[:, 1]))
            touch = (val <= 0.0) | self._overlap(x, y, c, s, hl, hw, np.arange(len(bc)))
            val = np.where(touch, -min(hl, hw), val)
            best = np.minimum(best, val.min(axis=1))
        return best

    def _overlap(self, x, y, c, s, hl, hw, idx: np.ndarray) -> np.ndarray:
        """Separating-axis test: does the rectangle (centre x, y; heading c, s) meet boxes
        ``idx``? Touching counts."""
        dx, dy = self._box_c[idx, 0] - x, self._box_c[idx, 1] - y
        cb, sb = self._box_cos[idx], self._box_sin[idx]
        a, b = self._box_h[idx, 0], self._box_h[idx, 1]
        inside = np.ones(np.broadcast(dx, c).shape, dtype=bool)
        for nx, ny in ((c, s), (-s, c), (cb, sb), (-sb, cb)):
            reach = (hl * np.abs(c * nx + s * ny) + hw * np.abs(c * ny - s * nx)
                     + a * np.abs(cb * nx + sb * ny) + b * np.abs(cb * ny - sb * nx))
            inside &= np.abs(dx * nx + dy * ny) <= reach
        return inside

    def collides(self, pose: Pose, robot: RobotModel) -> bool:
        """True when the footprint at ``pose`` touches an obstacle."""
        return bool(self.clearance(pose.as_array(), robot)[0] <= 0.0)

    # ------------------------------------------------------------------ motion
    def motion_poses(self, pose: Pose, twist: Twist, dt: float, robot: RobotModel,
                     spacing: float | None = None, max_turn: float = 0.25) -> np.ndarray:
        """Poses sampled along one ``robot.step``: the turn in place, then the straight drive
        (the Euler model of ``robot.py``), spaced <= ``spacing`` m (default footprint_radius /
        4) and, for a rectangle, yaw steps <= ``max_turn`` rad. For callers that want poses
        (the navigator's braking check); :meth:`motion_clearance` does not sample."""
        dt = require_positive("dt", dt)
        end = robot.step(pose, twist, dt)
        spacing = robot.footprint_radius / 4.0 if spacing is None else require_positive(
            "spacing", spacing)
        max_turn = require_positive("max_turn", max_turn)
        parts = []
        if robot.shape == "rectangle":
            n_turn = max(1, math.ceil(abs(end.yaw - pose.yaw) / max_turn))
            yaws = np.linspace(pose.yaw, end.yaw, n_turn + 1)
            parts.append(np.column_stack([np.full_like(yaws, pose.x), np.full_like(yaws, pose.y),
                                          yaws]))
        dist = math.hypot(end.x - pose.x, end.y - pose.y)
        n_move = max(1, math.ceil(dist / spacing))
        t = np.linspace(0.0, 1.0, n_move + 1)
        parts.append(np.column_stack([pose.x + t * (end.x - pose.x), pose.y + t * (end.y - pose.y),
                                      np.full_like(t, end.yaw)]))
        return np.vstack(parts)

    def motion_clearance(self, pose: Pose, twist: Twist, dt: float, robot: RobotModel) -> float:
        """Minimum footprint clearance (m) over one ``robot.step(pose, twist, dt)``, in closed
        form: the turn in place from ``pose.yaw`` to the end yaw, then the straight drive.

        Circle: the centre moves on a segment; the clearance to each obstacle is the exact
        distance from that segment to the obstacle minus the radii.

        Rectangle: exact against points. In the robot's frame a point turns on an arc about the
        centre and then slides on a segment, so its clearance is :func:`arc_box_min` and
        :func:`segment_box_min` against the footprint. Against a cell or a wall (convex
        polygons) the distance between two disjoint convex polygons is attained at a vertex of
        one of them, so the minimum over the motion of the distance is the minimum over the
        obstacle's corners (moving in the robot frame) and the robot's corners (moving in the
        obstacle's frame: an arc about the robot centre, then a segment) of their signed
        distances to the other polygon. That is exact while positive. Contact happens either at
        the start (a separating-axis test) or, later, first at a vertex (the value reaches 0),
        and then the value reported is minus the inscribed radius, the deepest any obstacle
        point can be inside the footprint: never larger than the true clearance.
        """
        dt = require_positive("dt", dt)
        end = robot.step(pose, twist, dt)
        reach = math.hypot(end.x - pose.x, end.y - pose.y) + robot.footprint_radius
        rho = self.obstacle_radius
        pts, bc, bh = self.points, self._box_c, self._box_h
        d_pts = np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y)
        d_box = np.hypot(bc[:, 0] - pose.x, bc[:, 1] - pose.y)
        upper = min(d_pts.min(initial=np.inf) - rho, d_box.min(initial=np.inf))
        if not math.isfinite(upper):
            return math.inf
        # a swept footprint point is within ``reach`` of the start: obstacles whose lower bound
        # exceeds an achieved value (or 0, for contacts) cannot give the minimum
        cut = max(upper, 0.0)
        pts = pts[d_pts - reach - rho <= cut]
        keep = np.flatnonzero(d_box - reach - np.hypot(bh[:, 0], bh[:, 1]) <= cut)
        px, py = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])
        bx, by = np.ascontiguousarray(bc[keep, 0]), np.ascontiguousarray(bc[keep, 1])
        boxes = (bx, by, self._box_cos[keep], self._box_sin[keep],
                 np.ascontiguousarray(bh[keep, 0]), np.ascontiguousarray(bh[keep, 1]))
        if robot.shape == "circle":
            to_pts, to_boxes = _circle_motion(px, py, *boxes, pose.x, pose.y, end.x, end.y)
            return min(to_pts - rho, to_boxes) - robot.radius
        to_pts, to_boxes = _rectangle_motion(
            px, py, *boxes, self._box_corners[keep], pose.x, pose.y, pose.yaw, end.x, end.y,
            end.yaw, 0.5 * robot.length, 0.5 * robot.width)
        return min(to_pts - rho, to_boxes)


    # ------------------------------------------------------------------ moving discs
    def moving_pose_clearance(self, pose: Pose, robot: RobotModel, t: float) -> float:
        """Footprint clearance (m) at ``pose`` against the movers at time ``t`` (s); inf
        without movers. Exact (the signed distance from each centre to the footprint minus
        its radius)."""
        if self.movers is None:
            return math.inf
        q = self.movers.positions(t)[0]
        if robot.shape == "circle":
            d = np.hypot(q[:, 0] - pose.x, q[:, 1] - pose.y) - robot.radius
        else:
            c, s = math.cos(pose.yaw), math.sin(pose.yaw)
            u, v = _to_frame(q[:, 0], q[:, 1], pose.x, pose.y, c, s)
            d = box_sdist(u, v, 0.5 * robot.length, 0.5 * robot.width)
        return float((d - self.movers.radii).min())

    def moving_clearance(self, pose: Pose, twist: Twist, dt: float, robot: RobotModel,
                         t: float) -> float:
        """Least footprint clearance (m) against the movers over ``robot.step(pose, twist,
        dt)`` taken from time ``t`` to ``t + dt``, in closed form; inf without movers.

        The step's timing is ``robot.step``'s model: the turn in place happens at ``t`` (with
        every mover where it is at ``t``), then the centre drives straight at constant speed
        until ``t + dt``. The step is split where a mover passes a waypoint
        (:meth:`Movers.breaks`), so on each piece both the robot and every disc move in a
        straight line at constant velocity and the disc centre's motion relative to the
        (non-turning) footprint is a segment. Circle: the exact distance from that segment to
        the robot centre (:func:`segment_box_min` with a zero box). Rectangle: the turn is
        :func:`arc_box_min` of the disc centre about the robot centre, the drive
        :func:`segment_box_min` of the relative segment in the robot frame against the
        footprint box. Both are exact (the signed distance of a centre to the footprint minus
        the disc's radius is the disc's clearance).
        """
        if self.movers is None:
            return math.inf
        dt = require_positive("dt", dt)
        end = robot.step(pose, twist, dt)
        cuts = np.concatenate([[t], self.movers.breaks(t, t + dt), [t + dt]])
        q = self.movers.positions(cuts)                               # (S+1, M, 2)
        frac = ((cuts - t) / dt)[:, None]
        c = np.array([pose.x, pose.y]) + frac * np.array([end.x - pose.x, end.y - pose.y])
        rel = q - c[:, None, :]                                       # centre -> disc
        radii = self.movers.radii
        if robot.shape == "circle":
            d = segment_box_min(rel[:-1, :, 0], rel[:-1, :, 1], rel[1:, :, 0], rel[1:, :, 1],
                                0.0, 0.0)
            return float((np.min(d, axis=0) - robot.radius - radii).min())
        hl, hw = 0.5 * robot.length, 0.5 * robot.width
        d0 = rel[0]
        turning = arc_box_min(0.0, 0.0, np.hypot(d0[:, 0], d0[:, 1]),
                              np.arctan2(d0[:, 1], d0[:, 0]) - pose.yaw, pose.yaw - end.yaw,
                              hl, hw)
        cy, sy = math.cos(end.yaw), math.sin(end.yaw)
        u = cy * rel[..., 0] + sy * rel[..., 1]
        v = cy * rel[..., 1] - sy * rel[..., 0]
        driving = segment_box_min(u[:-1], v[:-1], u[1:], v[1:], hl, hw).min(axis=0)
        return float((np.minimum(turning, driving) - radii).min())


def _finite_rows(name: str, values: np.ndarray | list, width: int) -> np.ndarray:
    """``values`` as a finite float array of shape (N, width)."""
    arr = np.asarray(values, dtype=float)
    if arr.size == 0:
        return np.zeros((0, width))
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ConfigError(f"{name} must have shape (N, {width}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be finite (found NaN or inf)")
    return arr
