"""MPPI's critics: each scores all K rolled-out control sequences at once (lower is better).

The critic set follows the design of Nav2's ``nav2_mppi_controller`` critics (S. Macenski et
al., ros-navigation/navigation2, ``nav2_mppi_controller/src/critics``: ObstaclesCritic /
CostCritic, PathFollowCritic, PathAlignCritic, GoalCritic, GoalAngleCritic, PreferForwardCritic,
ConstraintCritic), re-implemented from their documented behaviour, not copied; where groundnav's
data differs (goals without a yaw, point obstacles next to grids) the critic says how.

The per-pose arithmetic of the critics that run every step is compiled (numba), one pass over
(K, T) without temporaries; the sums reproduce NumPy's pairwise summation
(:mod:`groundnav.control.mppi_sums`), so the scores are the same numbers NumPy's ``mean`` /
``sum`` gives (the cost critic's ``exp`` stays in NumPy: its SIMD ``exp`` differs from libm's in
the last bit; distances are ``sqrt(dx^2 + dy^2)``, within an ulp of ``hypot``). The obstacle,
prefer-forward and constraint critics read the sums the rollout pass already made
(``MPPIContext.sums``) when the planner provides them, the same numbers without another pass.

Lifecycle as DWA's critics (:mod:`groundnav.control.critics`): ``prepare(context)`` once per
control step, ``score(trajectories) -> (K,)`` unweighted, ``inf`` = inadmissible, ``debrief``
after the choice and ``reset()`` between runs. The controller multiplies by ``weight`` (an
infinite score stays infinite whatever the weight) and never branches on a critic's name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit

from groundnav.control.mppi_rollout import polyline_distance
from groundnav.control.mppi_sums import maximum as _maximum
from groundnav.control.mppi_sums import pairwise_sum as _pairwise_sum
from groundnav.control.window import kernel_array
from groundnav.costmap import INSCRIBED, MAX_NON_LETHAL, Costmap
from groundnav.robot import RobotModel

__all__ = [
    "ConstraintCritic",
    "CostCritic",
    "GoalAngleCritic",
    "GoalCritic",
    "MPPIContext",
    "MPPICritic",
    "ObstacleCritic",
    "PathAlignCritic",
    "PathFollowCritic",
    "PreferForwardCritic",
    "local_path",
]


@njit(cache=True)
def _repulsion_means(clear, repulsion):  # pragma: no cover - compiled
    k_n, n_t = clear.shape
    out = np.empty(k_n)
    row = np.empty(n_t)
    for k in range(k_n):
        for t in range(n_t):
            row[t] = _maximum(0.0, 1.0 - _maximum(clear[k, t], 0.0) / repulsion)
        out[k] = _pairwise_sum(row, 0, n_t) / n_t
    return out


@njit(cache=True)
def _with_collisions(means, hit, n_t, collision):  # pragma: no cover - compiled
    """The obstacle score from the mean repulsion: + collision ((T - hit) / T)^2, inf at 0."""
    out = np.empty(means.size)
    for k in range(means.size):
        m = means[k]
        if hit[k] < n_t:
            late = (n_t - hit[k]) / n_t
            m += collision * late * late
        out[k] = np.inf if hit[k] == 0 else m
    return out


@njit(cache=True)
def _cost_arguments(clear, span, scale):  # pragma: no cover - compiled
    """Flat indices of the poses with clearance <= span and their exp arguments."""
    flat = clear.ravel()
    idx = np.empty(flat.size, dtype=np.int64)
    arg = np.empty(flat.size)
    n = 0
    for i in range(flat.size):
        c = _maximum(flat[i], 0.0)
        if c <= span:
            idx[n] = i
            arg[n] = -scale * c
            n += 1
    return idx[:n], arg[:n]


@njit(cache=True)
def _scatter_means(shape_k, n_t, idx, val):  # pragma: no cover - compiled
    """Row means of a (K, T) array that is ``val`` at the flat ``idx`` and 0 elsewhere."""
    full = np.zeros(shape_k * n_t)
    for i in range(idx.size):
        full[idx[i]] = val[i]
    out = np.empty(shape_k)
    for k in range(shape_k):
        out[k] = _pairwise_sum(full, k * n_t, n_t) / n_t
    return out


@njit(cache=True)
def _point_distance_means(traj, tx, ty):  # pragma: no cover - compiled
    k_n, n_t = traj.shape[0], traj.shape[1]
    out = np.empty(k_n)
    row = np.empty(n_t)
    for k in range(k_n):
        for t in range(n_t):
            dx, dy = traj[k, t, 0] - tx, traj[k, t, 1] - ty
            row[t] = math.sqrt(dx * dx + dy * dy)  # libm's hypot costs 4x, for no gain here
        out[k] = _pairwise_sum(row, 0, n_t) / n_t
    return out


@njit(cache=True)
def _reverse_sums(controls, dt):  # pragma: no cover - compiled
    k_n, n_t = controls.shape[0], controls.shape[1]
    out = np.empty(k_n)
    row = np.empty(n_t)
    for k in range(k_n):
        for t in range(n_t):
            row[t] = _maximum(-controls[k, t, 0], 0.0)
        out[k] = _pairwise_sum(row, 0, n_t) * dt
    return out


@njit(cache=True)
def _excess_sums(raw, controls, dt):  # pragma: no cover - compiled
    k_n, n = raw.shape[0], raw.shape[1] * raw.shape[2]
    out = np.empty(k_n)
    row = np.empty(n)
    for k in range(k_n):
        for t in range(raw.shape[1]):
            for j in range(raw.shape[2]):
                row[t * raw.shape[2] + j] = abs(raw[k, t, j] - controls[k, t, j])
        out[k] = _pairwise_sum(row, 0, n) * dt
    return out


@dataclass
class MPPIContext:
    """What one MPPI step knows; handed to every critic's ``prepare``.

    Attributes
    ----------
    pose : (3,)
        Robot pose (x, y, yaw).
    goal : (2,)
        The final goal of the path (m): the path's last point, or the goal when there is none.
    path : (M, 2)
        The path ahead, starting at the robot's position (m).
    raw, controls : (K, T, 2)
        Sampled and clipped (v, omega) sequences.
    clearance : (K, T)
        Footprint clearance of each predicted pose (m, capped).
    slack : (K,)
        Clearance minus its requirement, minimised over the rollout (> 0 collision-free).
    hit : (K,) int
        Index of the first step whose motion comes within the safety margin (T: none).
    robot : RobotModel
        Footprint and limits.
    dt : float
        Step (s).
    costmap : Costmap or None
        The graded costmap when the obstacles are a grid.
    sums : (K, 3) or None
        What the compiled pass summed on the way (:func:`mppi_rollout.sample_evaluate`): per
        sample the mean repulsion ``max(0, 1 - max(clearance, 0) / sums_repulsion)``, the sum
        of ``max(-v, 0)`` and the sum of ``|raw - controls|`` over (v, omega); NumPy's
        pairwise order, so they equal what the critics would compute from the arrays. None:
        the critics compute them.
    sums_repulsion : float
        The repulsion distance (m) column 0 of ``sums`` was made with.
    """

    pose: np.ndarray
    goal: np.ndarray
    path: np.ndarray
    raw: np.ndarray
    controls: np.ndarray
    clearance: np.ndarray
    slack: np.ndarray
    hit: np.ndarray
    robot: RobotModel
    dt: float
    costmap: Costmap | None = None
    sums: np.ndarray | None = None
    sums_repulsion: float = math.nan

    @property
    def goal_distance(self) -> float:
        """Distance (m) from the robot to the final goal."""
        return float(math.hypot(self.goal[0] - self.pose[0], self.goal[1] - self.pose[1]))


class MPPICritic:
    """Base: a name, a weight, and the lifecycle hooks (no-ops by default)."""

    name: ClassVar[str] = "critic"

    def __init__(self, weight: float = 1.0) -> None:
        self.weight = float(weight)
        self.ctx: MPPIContext | None = None

    def prepare(self, ctx: MPPIContext) -> None:
        """Keep the step's context (subclasses add shared work)."""
        self.ctx = ctx

    def score(self, trajectories: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """(K,) cost of each (T, 3) trajectory."""
        raise NotImplementedError

    def debrief(self, chosen: Any) -> None:
        """Told the executed command (unused by the stateless critics here)."""

    def reset(self) -> None:
        """Forget the step's context."""
        self.ctx = None

    def __repr__(self) -> str:
        return f"{type(self).__name__}(weight={self.weight:g})"


class ObstacleCritic(MPPICritic):
    """Collision and repulsion (Nav2's ObstaclesCritic: a collision cost plus a repulsion
    inside the inflation distance).

    The mean repulsion ``max(0, 1 - clearance / repulsion_distance)`` over the poses, plus
    ``collision_cost * ((T - hit) / T)^2`` for a rollout whose footprint comes within the safety
    margin at step ``hit`` (exact for circle and rectangle, see :mod:`mppi_rollout`): the sooner
    the collision, the dearer; one at the horizon's end costs next to nothing. A collision in
    the first step is ``inf``. A later one is finite on purpose: the controller replans every
    step and executes a first step only if braking from it stays clear, so a sample that is
    fast now and would have to turn or brake later is not thrown away (otherwise only crawling
    samples survive a cluttered horizon).
    """

    name = "obstacle"

    def __init__(self, weight: float = 1.0, repulsion_distance: float = 0.5,
                 collision_cost: float = 20.0) -> None:
        super().__init__(weight)
        self.repulsion_distance = float(repulsion_distance)
        self.collision_cost = float(collision_cost)

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.ctx
        if ctx.sums is not None and ctx.sums_repulsion == self.repulsion_distance:
            means = kernel_array(ctx.sums[:, 0])
        else:
            means = _repulsion_means(kernel_array(ctx.clearance), self.repulsion_distance)
        return _with_collisions(means, kernel_array(ctx.hit, np.int64), ctx.clearance.shape[1],
                                self.collision_cost)


class CostCritic(MPPICritic):
    """Mean graded cost (0..1 = ROS cost / 252) along the rollout (Nav2's CostCritic).

    With a grid the cost is read from the :class:`~groundnav.costmap.Costmap` the planners use
    (lethal, inscribed and unknown cells count 1); with point obstacles it is the same inflation
    formula on the exact footprint clearance c: ``exp(-k c)`` for 0 <= c <= inflation_radius -
    inscribed_radius, 0 beyond (c = d - r_inscribed for a disc robot).
    """

    name = "cost"

    def __init__(self, weight: float = 1.0, inflation_radius: float = 0.55,
                 cost_scaling_factor: float = 3.0) -> None:
        super().__init__(weight)
        self.inflation_radius = float(inflation_radius)
        self.cost_scaling_factor = float(cost_scaling_factor)

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.ctx
        if ctx.costmap is not None:
            c = ctx.costmap.cost_at(trajectories[:, :, 0], trajectories[:, :, 1]).astype(float)
            cost = np.where(c >= INSCRIBED, 1.0, c / MAX_NON_LETHAL)
        else:
            span = self.inflation_radius - ctx.robot.inscribed_radius
            clear = kernel_array(ctx.clearance)
            idx, arg = _cost_arguments(clear, span, self.cost_scaling_factor)
            return _scatter_means(clear.shape[0], clear.shape[1], idx, np.exp(arg))
        return cost.mean(axis=1)


def local_path(path: np.ndarray, length: float, segments: int = 0) -> np.ndarray:
    """The first ``length`` m of the (M, 2) polyline (the last point interpolated); with
    ``segments`` > 0, resampled at equal arc length into that many segments (a dense grid path
    costs the path-align critic time, not accuracy)."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return p
    seg = np.hypot(*np.diff(p, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] > length:
        j = int(np.searchsorted(s, length))  # s[j-1] < length <= s[j]
        f = (length - s[j - 1]) / seg[j - 1] if seg[j - 1] > 0 else 0.0
        end = p[j - 1] + f * (p[j] - p[j - 1])
        p, s = np.vstack([p[:j], end]), np.concatenate([s[:j], [length]])
    if segments > 0 and len(p) > segments + 1 and s[-1] > 0:
        q = np.linspace(0.0, s[-1], segments + 1)
        p = np.column_stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1])])
    return p


class PathFollowCritic(MPPICritic):
    """Mean distance (m) from the predicted poses to the path point ``lookahead`` m ahead of
    the robot along the path (Nav2's PathFollowCritic pulls the final pose towards a point
    beyond the furthest reached one; the mean over all poses also rewards getting there sooner,
    so a plan that always "starts next step" loses to one that starts now). With
    ``lookahead`` = max_speed x horizon the fastest progress along the path scores best: this
    is what drives MPPI at the robot's real speed. Off within ``goal_threshold`` of the goal,
    where the goal critics take over."""

    name = "path_follow"

    def __init__(self, weight: float = 1.0, lookahead: float = 3.0,
                 goal_threshold: float = 1.0) -> None:
        super().__init__(weight)
        self.lookahead = float(lookahead)
        self.goal_threshold = float(goal_threshold)
        self.target: np.ndarray | None = None

    def prepare(self, ctx: MPPIContext) -> None:
        super().prepare(ctx)
        self.target = local_path(ctx.path, self.lookahead)[-1]

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        if self.ctx.goal_distance <= self.goal_threshold:
            return np.zeros(len(trajectories))
        return _point_distance_means(kernel_array(trajectories), float(self.target[0]),
                                     float(self.target[1]))


class PathAlignCritic(MPPICritic):
    """Mean distance (m) of every ``stride``-th predicted pose to the path (Nav2's
    PathAlignCritic, with its trajectory point step), over the first ``length`` m of path
    resampled into ``segments`` equal pieces (0 = as given).
    Off within ``goal_threshold`` of the goal."""

    name = "path_align"

    def __init__(self, weight: float = 1.0, length: float = 4.0, stride: int = 3,
                 goal_threshold: float = 1.0, segments: int = 16) -> None:
        super().__init__(weight)
        self.length = float(length)
        self.segments = int(segments)
        self.stride = int(stride)
        self.goal_threshold = float(goal_threshold)
        self.polyline: np.ndarray | None = None

    def prepare(self, ctx: MPPIContext) -> None:
        super().prepare(ctx)
        self.polyline = local_path(ctx.path, self.length, self.segments)

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        if self.ctx.goal_distance <= self.goal_threshold:
            return np.zeros(len(trajectories))
        return polyline_distance(trajectories, self.polyline, self.stride).mean(axis=1)


class GoalCritic(MPPICritic):
    """Within ``threshold`` m of the goal: mean distance (m) of the predicted poses to it
    (Nav2's GoalCritic, power 1); 0 farther away."""

    name = "goal"

    def __init__(self, weight: float = 1.0, threshold: float = 1.0) -> None:
        super().__init__(weight)
        self.threshold = float(threshold)

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.ctx
        if ctx.goal_distance > self.threshold:
            return np.zeros(len(trajectories))
        return _point_distance_means(kernel_array(trajectories), float(ctx.goal[0]),
                                     float(ctx.goal[1]))


class GoalAngleCritic(MPPICritic):
    """Within ``threshold`` m of the goal: mean |heading error| (rad) towards the goal over the
    predicted poses still farther than ``arrival`` m from it. Nav2's GoalAngleCritic aligns with
    the goal's yaw; groundnav goals have none, so this one keeps the robot pointing at the goal
    (no orbiting a goal it reaches too fast)."""

    name = "goal_angle"

    def __init__(self, weight: float = 1.0, threshold: float = 1.0,
                 arrival: float = 0.25) -> None:
        super().__init__(weight)
        self.threshold = float(threshold)
        self.arrival = float(arrival)

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.ctx
        if ctx.goal_distance > self.threshold:
            return np.zeros(len(trajectories))
        dx = ctx.goal[0] - trajectories[:, :, 0]
        dy = ctx.goal[1] - trajectories[:, :, 1]
        err = np.abs(np.remainder(np.arctan2(dy, dx) - trajectories[:, :, 2] + math.pi,
                                  2.0 * math.pi) - math.pi)
        far = np.hypot(dx, dy) > self.arrival
        n = far.sum(axis=1)
        return np.where(n > 0, (err * far).sum(axis=1) / np.maximum(n, 1), 0.0)


class PreferForwardCritic(MPPICritic):
    """Reverse distance (m): sum of max(-v, 0) dt over the sequence (Nav2's
    PreferForwardCritic)."""

    name = "prefer_forward"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.ctx
        if ctx.sums is not None:
            return ctx.sums[:, 1] * float(ctx.dt)
        return _reverse_sums(kernel_array(ctx.controls), float(ctx.dt))


class ConstraintCritic(MPPICritic):
    """How far the sampled sequence lies outside the feasible set: sum over steps of
    (|v_raw - v| + |omega_raw - omega|) dt, where (v, omega) is the sequence clipped to the
    speed, yaw-rate and acceleration limits (Nav2's ConstraintCritic penalises the part of a
    sample beyond the limits). It keeps the optimum from pressing against the limits, where
    clipping would hide the difference between samples."""

    name = "constraint"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.ctx
        if ctx.sums is not None:
            return ctx.sums[:, 2] * float(ctx.dt)
        return _excess_sums(kernel_array(ctx.raw), kernel_array(ctx.controls), float(ctx.dt))
