"""Independent re-check of a navigation trace, for ``soak.py``.

Nothing here imports groundnav: the motion between two recorded poses is rebuilt from the
poses themselves (the unicycle's Euler step: turn in place to the new yaw, then drive straight),
the footprint's clearance to the obstacle discs is computed with plain point-to-segment and
point-to-rectangle distances, and path existence is a breadth-first flood fill
(``scipy.ndimage.label``) over a fine grid of robot-centre positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class Footprint:
    """A circle of ``radius`` or a ``length`` x ``width`` rectangle centred on the pose."""

    shape: str
    radius: float = 0.0
    length: float = 0.0
    width: float = 0.0

    @property
    def outer(self) -> float:
        """Radius of the smallest centred disc holding the footprint (m)."""
        if self.shape == "circle":
            return self.radius
        return 0.5 * math.hypot(self.length, self.width)

    @property
    def inner(self) -> float:
        """Radius of the largest centred disc inside the footprint (m)."""
        if self.shape == "circle":
            return self.radius
        return 0.5 * min(self.length, self.width)


def _rect_signed(q: np.ndarray, poses: np.ndarray, length: float, width: float) -> np.ndarray:
    """(P, N) signed distance of points q (N, 2) to the rectangle at each of poses (P, 3)."""
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    dx, dy = q[None, :, 0] - poses[:, 0:1], q[None, :, 1] - poses[:, 1:2]
    u, v = c * dx + s * dy, c * dy - s * dx
    hl, hw = 0.5 * length, 0.5 * width
    nearest_u, nearest_v = np.clip(u, -hl, hl), np.clip(v, -hw, hw)
    outside = np.hypot(u - nearest_u, v - nearest_v)
    depth = np.minimum(hl - np.abs(u), hw - np.abs(v))
    return np.where(outside > 0.0, outside, -depth)


def _segment_point_distance(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distance of points q (N, 2) to the segment a-b."""
    d = b - a
    length2 = float(d @ d)
    t = np.zeros(len(q)) if length2 == 0.0 else np.clip((q - a) @ d / length2, 0.0, 1.0)
    return np.hypot(*(a + t[:, None] * d - q).T)


def _rect_step(a: np.ndarray, b: np.ndarray, q: np.ndarray, fp: Footprint, spacing: float
               ) -> float:
    """Smallest sampled signed clearance (before obstacle radius) of the turn-then-drive step."""
    turn = b[2] - a[2]
    n_turn = max(1, math.ceil(abs(turn) * fp.outer / spacing))
    n_move = max(1, math.ceil(math.hypot(*(b[:2] - a[:2])) / spacing))
    yaw = a[2] + turn * np.linspace(0.0, 1.0, n_turn + 1)
    t = np.linspace(0.0, 1.0, n_move + 1)[:, None]
    poses = np.vstack([
        np.column_stack([np.full(n_turn + 1, a[0]), np.full(n_turn + 1, a[1]), yaw]),
        np.column_stack([a[:2] + t * (b[:2] - a[:2]), np.full(n_move + 1, b[2])]),
    ])
    best = math.inf
    for i in range(0, len(poses), 4096):
        best = min(best, float(_rect_signed(q, poses[i:i + 4096], fp.length, fp.width).min()))
    return best


def step_clearances(poses: np.ndarray, obstacles: np.ndarray, obstacle_radius: float,
                    fp: Footprint, spacing: float = 1e-3, fine: float = 2e-6) -> np.ndarray:
    """Minimum footprint clearance (m) over each recorded step poses[k] -> poses[k+1].

    Circle: exact (the centre's segment against each disc). Rectangle: sampled every
    ``spacing`` of footprint travel, and every ``fine`` where the coarse minimum is within
    ``spacing`` of contact, so a value < 0 is a real penetration and a penetration deeper than
    ``fine`` / 2 is never missed. Steps with no obstacle within 1 m of the footprint give inf.
    """
    obstacles = np.asarray(obstacles, float).reshape(-1, 2)
    out = np.full(max(len(poses) - 1, 0), math.inf)
    if len(obstacles) == 0:
        return out
    tree = cKDTree(obstacles)
    for k in range(len(out)):
        a, b = poses[k], poses[k + 1]
        reach = math.hypot(*(b[:2] - a[:2])) + fp.outer + obstacle_radius + 1.0
        idx = tree.query_ball_point(a[:2], reach)
        if not idx:
            continue
        q = obstacles[idx]
        if fp.shape == "circle":
            d = float(_segment_point_distance(a[:2], b[:2], q).min()) - fp.radius
        else:
            d = _rect_step(a, b, q, fp, spacing)
            if d < spacing:
                d = min(d, _rect_step(a, b, q, fp, fine))
        out[k] = d - obstacle_radius
    return out


def euler_mismatch(poses: np.ndarray) -> float:
    """Largest sideways offset (m) of a recorded drive from the new heading: 0 when the trace
    follows the turn-then-drive model this checker rebuilds."""
    if len(poses) < 2:
        return 0.0
    d = np.diff(poses[:, :2], axis=0)
    yaw = poses[1:, 2]
    return float(np.abs(d[:, 1] * np.cos(yaw) - d[:, 0] * np.sin(yaw)).max())


def path_exists(bounds: tuple[float, float, float, float], obstacles: np.ndarray,
                clearance: float, start: tuple[float, float], goal: tuple[float, float],
                cell: float = 0.05) -> bool:
    """Whether the robot centre can go from start to goal keeping more than ``clearance`` from
    every obstacle point, on a 4-connected grid of ``cell`` (each centre is kept a further
    ``cell`` / 2 clear, so the straight moves between centres stay clear too)."""
    xmin, xmax, ymin, ymax = bounds
    cols, rows = math.ceil((xmax - xmin) / cell), math.ceil((ymax - ymin) / cell)
    xs = xmin + (np.arange(cols) + 0.5) * cell
    ys = ymin + (np.arange(rows) + 0.5) * cell
    gx, gy = np.meshgrid(xs, ys)
    centres = np.column_stack([gx.ravel(), gy.ravel()])
    obstacles = np.asarray(obstacles, float).reshape(-1, 2)
    if len(obstacles):
        d, _ = cKDTree(obstacles).query(centres, distance_upper_bound=clearance + cell)
        free = (d > clearance + 0.5 * cell).reshape(rows, cols)
    else:
        free = np.ones((rows, cols), dtype=bool)
    labels, _ = ndimage.label(free)  # 4-connected by default

    def label_at(p: tuple[float, float]) -> int:
        c = min(max(int((p[0] - xmin) / cell), 0), cols - 1)
        r = min(max(int((p[1] - ymin) / cell), 0), rows - 1)
        return int(labels[r, c])

    a, b = label_at(start), label_at(goal)
    return a != 0 and a == b
