"""MPPI's critics: each scores all K rolled-out control sequences at once (lower is better).

The critic set follows the design of Nav2's ``nav2_mppi_controller`` critics (S. Macenski et
al., ros-navigation/navigation2, ``nav2_mppi_controller/src/critics``: ObstaclesCritic /
CostCritic, PathFollowCritic, PathAlignCritic, GoalCritic, GoalAngleCritic, PreferForwardCritic,
ConstraintCritic), re-implemented from their documented behaviour, not copied; where groundnav's
data differs (goals without a yaw, point obstacles next to grids) the critic says how.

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

from groundnav.control.mppi_rollout import polyline_distance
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
        n_t = trajectories.shape[1]
        rep = np.maximum(0.0, 1.0 - np.maximum(ctx.clearance, 0.0) / self.repulsion_distance)
        out = rep.mean(axis=1)
        late = (n_t - ctx.hit) / n_t
        out += np.where(ctx.hit < n_t, self.collision_cost * late * late, 0.0)
        out[ctx.hit == 0] = np.inf
        return out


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
            c = np.maximum(ctx.clearance, 0.0)
            cost = np.where(c <= span, np.exp(-self.cost_scaling_factor * c), 0.0)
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
        xy = trajectories[:, :, :2]
        return np.hypot(xy[:, :, 0] - self.target[0], xy[:, :, 1] - self.target[1]).mean(axis=1)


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
        g = ctx.goal
        return np.hypot(trajectories[:, :, 0] - g[0], trajectories[:, :, 1] - g[1]).mean(axis=1)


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
        return np.maximum(-ctx.controls[:, :, 0], 0.0).sum(axis=1) * ctx.dt


class ConstraintCritic(MPPICritic):
    """How far the sampled sequence lies outside the feasible set: sum over steps of
    (|v_raw - v| + |omega_raw - omega|) dt, where (v, omega) is the sequence clipped to the
    speed, yaw-rate and acceleration limits (Nav2's ConstraintCritic penalises the part of a
    sample beyond the limits). It keeps the optimum from pressing against the limits, where
    clipping would hide the difference between samples."""

    name = "constraint"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.ctx
        return np.abs(ctx.raw - ctx.controls).sum(axis=(1, 2)) * ctx.dt
