"""Lower bounds on a footprint's clearance over a motion sampled at poses.

The navigator checks a recovery motion (and the braking after it) against what the robot knows
before it bypasses the controller. It samples the motion at poses a few millimetres apart and
needs a bound that holds *between* the samples too, so that a motion reported clear never
touches an obstacle. Three bounds, from cheap to tight:

- :func:`between_bound`: clearance is 1-Lipschitz in how far any footprint point moves (any
  footprint);
- :func:`chord_bound`: a disc whose centre moves on a chord or an arc (turning costs a disc
  nothing);
- :func:`box_sweep_bound`: a rectangle against point obstacles, in closed form on each sampled
  piece. It is what frees a rectangle braked against a wall: the Lipschitz bound charges every
  motion half its length, so at a clearance of a tenth of a millimetre it refuses even the
  straight drive along the wall that never comes closer.

This is the robot's own check, against the obstacles it knows; the world's collision check
(:meth:`groundnav.sim.world.World.motion_clearance`) is the independent oracle and shares no
code with it.
"""

from __future__ import annotations

import math

import numpy as np

from groundnav.control.obstacles import Obstacles, PointObstacles
from groundnav.geometry import wrap_angle
from groundnav.robot import RobotModel

#: A recovery motion of a robot inside its safety margin may come this much (m) closer to an
#: obstacle than it is now (rounding of the swept-pose clearance), and no more.
ESCAPE_TOLERANCE = 1e-6
#: :func:`box_sweep_bound` looks at the points that could come this close (m), or closer; the
#: bound it returns is capped there, where the cheap bounds are tight enough.
SWEEP_REACH = 0.5
#: A sampled piece that both turns and moves this much (rad, m) is not one of the Euler model's
#: pieces (a turn in place or a straight drive); it gets the Lipschitz bound.
PIECE_TOLERANCE = 1e-12


def motion_bound(poses: np.ndarray, clear: np.ndarray, robot: RobotModel,
                 obstacles: Obstacles | None = None, enough: float = math.inf) -> float:
    """Lower bound (m) on the footprint's clearance over a motion sampled at ``poses`` (M, 3)
    with clearances ``clear`` (M,) there, against ``obstacles`` (what the clearances were
    measured against).

    A disc: :func:`chord_bound`. A rectangle: the larger of :func:`between_bound` and, against
    point obstacles, :func:`box_sweep_bound` (both are lower bounds, so their maximum is one).
    A caller that only asks whether the bound exceeds ``enough`` (the safety margin) saves the
    closed form when the cheap bound already does.
    """
    if robot.shape == "circle":
        return chord_bound(poses, clear, robot.radius)
    low = min(float(clear.min()), between_bound(poses, clear, robot.footprint_radius))
    cap = min(float(clear.min()), SWEEP_REACH)
    if isinstance(obstacles, PointObstacles) and len(obstacles) and low < cap \
            and not low > enough:
        low = max(low, box_sweep_bound(poses, clear, obstacles, robot, cap))
    return low


def between_bound(poses: np.ndarray, clear: np.ndarray, radius: float) -> float:
    """Lower bound (m) on the clearance between consecutive sampled poses (M, 3) whose
    clearances are ``clear`` (M,): clearance is 1-Lipschitz in how far any footprint point
    moves, at most the translation plus ``radius`` (the circumradius) times the turn, so
    between two samples it is at least the mean of the two ends less half of that. A corner of
    a rectangle turning in place can dip between two clear headings; this catches it."""
    if len(clear) < 2:
        return math.inf
    return float(_pair_lipschitz(poses, clear, radius).min())


def _pair_lipschitz(poses: np.ndarray, clear: np.ndarray, radius: float) -> np.ndarray:
    step = np.diff(poses, axis=0)
    moved = np.hypot(step[:, 0], step[:, 1]) + radius * np.abs(wrap_angle(step[:, 2]))
    return 0.5 * (clear[:-1] + clear[1:] - moved)


def chord_bound(poses: np.ndarray, clear: np.ndarray, radius: float) -> float:
    """A lower bound (m) on the clearance of a disc of ``radius`` whose centre moves along a
    circular arc (or straight) between consecutive ``poses`` (M, 3) with clearances ``clear``
    (M,) there.

    Every obstacle point is at least r + c from both ends of a chord of length L (c the
    smaller end clearance), so at least sqrt((r + c)^2 - (L/2)^2) from all of it; an arc that
    turns by dθ strays at most its sagitta (L/2) tan(|dθ|/4) from its chord. The samples alone
    miss a graze between them (a braking turn past a point at 0.3 m/s).
    """
    if len(clear) < 2:
        return float(clear.min()) if clear.size else math.inf
    step = np.diff(poses, axis=0)
    half = 0.5 * np.hypot(step[:, 0], step[:, 1])
    sagitta = half * np.tan(0.25 * np.abs(wrap_angle(step[:, 2])))
    reach = radius + np.minimum(clear[:-1], clear[1:])
    inside = np.sqrt(np.maximum(reach * reach - half * half, 0.0))
    return float(np.min(np.where(reach > half, inside - sagitta, 0.0)) - radius)


def box_sweep_bound(poses: np.ndarray, clear: np.ndarray, obstacles: PointObstacles,
                    robot: RobotModel, cap: float = SWEEP_REACH) -> float:
    """Lower bound (m), at most ``cap``, on the clearance of a rectangle moved through
    ``poses`` (M, 3) against the discs of ``obstacles``; ``clear`` (M,) are the clearances at
    the poses.

    In the robot's frame a fixed point moves while the robot does: on a straight segment while
    the robot drives straight (exact: the distance from that segment to the box), on an arc
    about the centre while it turns in place (the segment between the arc's ends, less the
    arc's sagitta |q| (1 - cos(dθ/2)), a point at |q| from the centre turned by dθ). The
    distance from a segment to a box that it does not meet is attained at a vertex of one of
    them (an end point of the segment or a corner of the box), and a segment that meets the box
    counts as a contact. A piece that both turns and moves gets the Lipschitz bound.
    """
    if len(poses) < 2:
        return float(clear.min()) if clear.size else math.inf
    hl, hw = 0.5 * robot.length, 0.5 * robot.width
    lo, hi = poses[:, :2].min(axis=0), poses[:, :2].max(axis=0)
    centre = 0.5 * (lo + hi)
    reach = 0.5 * float(np.hypot(*(hi - lo))) + robot.footprint_radius + obstacles.radius + cap
    near = obstacles.within(centre, reach)
    if not len(near):
        return cap
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    dx, dy = near[None, :, 0] - poses[:, :1], near[None, :, 1] - poses[:, 1:2]
    u, v = c * dx + s * dy, -s * dx + c * dy  # (M, N): each point in each pose's frame
    d = segment_box_distance(u[:-1], v[:-1], u[1:], v[1:], hl, hw)
    step = np.diff(poses, axis=0)
    turn = np.abs(wrap_angle(step[:, 2]))
    shift = np.hypot(step[:, 0], step[:, 1])
    d = d - np.hypot(u[:-1], v[:-1]) * (1.0 - np.cos(0.5 * turn))[:, None]
    pair = d.min(axis=1) - obstacles.radius
    mixed = (turn > PIECE_TOLERANCE) & (shift > PIECE_TOLERANCE)
    if mixed.any():
        pair = np.where(mixed, _pair_lipschitz(poses, clear, robot.footprint_radius), pair)
    return float(min(pair.min(), cap))


def segment_box_distance(ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray,
                         hl: float, hw: float) -> np.ndarray:
    """Distance (m) from each segment (ax, ay)-(bx, by) to the box |x| <= hl, |y| <= hw; 0
    where they meet (Liang-Barsky clipping decides that)."""
    ex, ey = bx - ax, by - ay
    t0, t1 = np.zeros_like(ax), np.ones_like(ax)
    meets = np.ones(ax.shape, bool)
    for p, q in ((-ex, ax + hl), (ex, hl - ax), (-ey, ay + hw), (ey, hw - ay)):
        flat = p == 0.0
        meets &= ~(flat & (q < 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(flat, 0.0, q / np.where(flat, 1.0, p))
        t0 = np.where(~flat & (p < 0.0), np.maximum(t0, r), t0)
        t1 = np.where(~flat & (p > 0.0), np.minimum(t1, r), t1)
    meets &= t0 <= t1
    best = np.minimum(_box_outside(ax, ay, hl, hw), _box_outside(bx, by, hl, hw))
    length2 = ex * ex + ey * ey
    for cx, cy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(length2 > 0.0, ((cx - ax) * ex + (cy - ay) * ey) / length2, 0.0)
        t = np.clip(t, 0.0, 1.0)
        best = np.minimum(best, np.hypot(ax + t * ex - cx, ay + t * ey - cy))
    return np.where(meets, 0.0, best)


def _box_outside(x: np.ndarray, y: np.ndarray, hl: float, hw: float) -> np.ndarray:
    """Distance (m) from points to the box |x| <= hl, |y| <= hw (0 inside)."""
    return np.hypot(np.maximum(np.abs(x) - hl, 0.0), np.maximum(np.abs(y) - hw, 0.0))


def escapes(clear: np.ndarray, bound: float) -> bool:
    """Whether a motion whose sampled footprint clearances are ``clear`` (M,) and whose
    clearance between samples is at least ``bound`` (:func:`motion_bound`) never comes
    closer to an obstacle than its first pose, and never touches one in between."""
    if not clear.size:
        return False
    return bool(clear.min() >= clear[0] - ESCAPE_TOLERANCE and bound > 0.0)
