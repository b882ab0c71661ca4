"""Dynamic Window Approach local planner: window -> rollout -> weighted critics -> argmin.

Objectives (``DWAConfig.objective``), each documented against its source:

``"pythonrobotics"``
    A. Sakai et al., PythonRobotics ``PathPlanning/DynamicWindowApproach/
    dynamic_window_approach.py``: cost = to_goal_cost_gain * |angle between the final heading and
    the direction to the goal| + speed_cost_gain * (max_speed - v) + obstacle_cost_gain /
    (minimum clearance + footprint radius) (= 1 / min centre distance for a circle), inf on
    collision. Same defaults (v_resolution 0.01 m/s, yaw-rate
    resolution 0.1 deg/s, dt 0.1 s, predict_time 3 s). The "stuck" fix is kept: when the best
    v and the current v are both below ``stuck_speed`` the robot turns in place towards
    ``-max_delta_yaw_rate``. PythonRobotics sets that yaw rate outright; groundnav clips it to
    the dynamic window (the most negative reachable yaw rate) so acceleration limits hold, and
    only if that turn is admissible.
``"fox1997"``
    D. Fox, W. Burgard, S. Thrun, "The Dynamic Window Approach to Collision Avoidance", IEEE
    Robotics & Automation Magazine 4(1):23-33, 1997: maximise alpha heading + beta dist +
    gamma vel over the admissible velocities (v <= sqrt(2 dist vb), omega <= sqrt(2 dist wb))
    inside the dynamic window, each term normalised to [0, 1]. Here it is minimised as
    heading_gain |goal angle|/pi + distance_gain (1 - min(dist, cap)/cap) + velocity_gain
    (max_speed - v)/(max_speed - min_speed): each term is normalised by its fixed range, not by
    its spread inside the (tiny) window, which would blow up sub-milliradian differences.
    Admissibility uses the paper's dist(v, omega), the free distance along the sample's
    curvature (:func:`free_arc_distance`), so the robot can always brake before the obstacle
    it is heading for; the dist term of the objective uses the minimum footprint clearance
    along the rollout (the free distance would let it graze what it drives past). Rollouts that
    collide within predict_time are rejected as for every objective. The default gains
    (0.15, 0.2, 1.0) are groundnav's, balanced like PythonRobotics'; heading-dominated gains
    stall in front of the dwa-field wall. The paper's smoothing of the objective over the
    velocity space is not implemented.
``"ros"``
    ROS ``dwa_local_planner`` (wiki.ros.org/dwa_local_planner, base_local_planner's
    MapGridCostFunction / ObstacleCostFunction / OscillationCostFunction): path_distance_bias *
    endpoint-to-path distance + goal_distance_bias * endpoint-to-goal distance + occdist_scale *
    maximum obstacle cost, plus the forward-point (``forward_point_distance``) alignment and
    goal-front terms and oscillation suppression (``oscillation_reset_dist`` /
    ``oscillation_reset_angle``). Distances are Euclidean metres, not costmap BFS cells; the
    path defaults to the straight line robot -> goal.

Every objective rejects trajectories whose footprint clearance drops to ``safety_margin`` or
below. When nothing is admissible the planner commands the safest stop and says so.

Two additions for goals nearer than the horizon's reach, both off in the plain classic setup
(``goal_radius=0``, ``stop_at_goal=False``): with ``goal_radius > 0`` a trajectory that passes
within that radius of the goal gets zero heading cost (it arrives; where it points afterwards
does not matter), and ``command(..., stop_at_goal=True)`` (the navigator uses it for the final
goal, where the run ends) judges clearance only up to the arrival and prefers the "arrive"
speed (:func:`arrive_speed`: braking and turning limits) over max_speed. Without them DWA
orbits a close goal it reaches too fast, or rejects a goal near a wall because the rollout
would continue into the wall.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from groundnav.control.critics import (
    AlignmentCritic,
    Critic,
    CriticContext,
    FoxAdmissibilityCritic,
    FoxDistanceCritic,
    FoxHeadingCritic,
    FoxVelocityCritic,
    GoalDistanceCritic,
    GoalFrontCritic,
    ObstacleCritic,
    OccDistCritic,
    OscillationCritic,
    OscillationState,
    PathDistanceCritic,
    SpeedCritic,
    ToGoalHeadingCritic,
)
from groundnav.control.obstacles import as_obstacles, trajectory_clearance
from groundnav.control.window import dynamic_window, n_steps, rollout, sample_window
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist, require_finite, require_positive
from groundnav.robot import KinematicLimits, RobotModel
from groundnav.scenarios.scenario import Scenario

OBJECTIVES = ("pythonrobotics", "fox1997", "ros")
MAX_SAMPLES = 1_000_000
#: Largest (samples x steps) rollout per control step: beyond it one step takes seconds.
MAX_ROLLOUT_POSES = 5_000_000

_POSITIVE = (
    "max_speed", "max_yaw_rate", "max_accel", "max_delta_yaw_rate", "v_resolution",
    "yaw_rate_resolution", "dt", "predict_time", "robot_radius", "robot_length", "robot_width",
    "stuck_speed", "obstacle_range", "distance_cap", "cost_scaling_factor",
)
_NON_NEGATIVE = (
    "to_goal_cost_gain", "speed_cost_gain", "obstacle_cost_gain", "heading_gain",
    "distance_gain", "velocity_gain", "path_distance_bias", "goal_distance_bias",
    "occdist_scale", "forward_point_distance", "oscillation_reset_dist",
    "oscillation_reset_angle", "inflation_clearance", "safety_margin", "goal_radius",
)


@njit(cache=True)
def _arrival_steps(traj, gx, gy, r2):  # pragma: no cover - compiled
    """Poses up to and including the first within sqrt(r2) of (gx, gy) (all when none is)."""
    k, n_t = traj.shape[0], traj.shape[1]
    out = np.full(k, n_t, dtype=np.int64)
    for i in range(k):
        for t in range(n_t):
            dx = traj[i, t, 0] - gx
            dy = traj[i, t, 1] - gy
            if dx * dx + dy * dy <= r2:
                out[i] = t + 1
                break
    return out


@njit(cache=True)
def _add_weighted(cost, score, weight):  # pragma: no cover - compiled
    """cost += weight * score, where an infinite score (either sign) adds +inf."""
    for i in range(cost.shape[0]):
        cost[i] += np.inf if math.isinf(score[i]) else weight * score[i]


def free_arc_distance(
    pose: np.ndarray,
    samples: np.ndarray,
    obstacles: Any,
    robot: RobotModel,
    cap: float,
    margin: float = 0.0,
    max_range: float = math.inf,
) -> np.ndarray:
    """Fox et al.'s dist(v, omega) for every (K, 2) sample: how far (m) the footprint can move
    along the sample's circular arc (curvature omega / v, backwards for v < 0) before its
    clearance drops to ``margin``, capped at ``cap``.

    The arc is sampled every footprint_radius / 4 m (the spacing the simulator checks at), the
    distance is that of the last free sample (conservative). A pure rotation (v = 0) does not
    translate: its distance is ``cap`` (the rollout check still rejects a turning rectangle that
    would hit something).
    """
    ds = max(robot.footprint_radius / 4.0, 1e-3)
    m = max(int(math.ceil(cap / ds)), 1)
    s = ds * np.arange(1, m + 1)[None, :]  # (1, M) arc length
    v, w = samples[:, 0:1], samples[:, 1:2]
    sign = np.where(v < 0, -1.0, 1.0)
    kappa = np.where(np.abs(v) > 1e-12, w / np.where(np.abs(v) > 1e-12, np.abs(v), 1.0), 0.0)
    x0, y0, th0 = pose[0], pose[1], pose[2]
    phi = kappa * s  # heading change along the arc (per unit of forward travel)
    straight = np.abs(kappa) < 1e-9
    safe_k = np.where(straight, 1.0, kappa)
    dx = np.where(straight, s * np.cos(th0), (np.sin(th0 + phi) - np.sin(th0)) / safe_k)
    dy = np.where(straight, s * np.sin(th0), -(np.cos(th0 + phi) - np.cos(th0)) / safe_k)
    th = th0 + sign * phi
    poses = np.stack([x0 + sign * dx, y0 + sign * dy, th], axis=-1)  # (K, M, 3)
    clear = obstacles.clearance(poses.reshape(-1, 3), robot, max_range).reshape(len(samples), m)
    hit = clear <= margin
    first = np.where(hit.any(axis=1), hit.argmax(axis=1), m)  # index of first colliding sample
    dist = np.minimum(first * ds, cap)
    return np.where(np.abs(samples[:, 0]) > 1e-12, dist, cap)


def arrive_speed(
    pose: np.ndarray, goal: np.ndarray, max_speed: float, max_accel: float, max_yaw_rate: float
) -> float:
    """Fastest speed from which the robot can still arrive at ``goal`` and stop there.

    Two limits: braking, sqrt(2 max_accel d); and turning: the circle through the goal tangent
    to the current heading has radius R = d / (2 |sin(bearing error)|), and a robot faster than
    max_yaw_rate * R cannot turn tightly enough to pass through the goal, so it would orbit it.
    """
    dx, dy = goal[0] - pose[0], goal[1] - pose[1]
    d = math.hypot(dx, dy)
    v = min(max_speed, math.sqrt(2.0 * max_accel * d))
    s = abs(math.sin(math.atan2(dy, dx) - pose[2]))
    if s > 1e-9:
        v = min(v, max_yaw_rate * d / (2.0 * s))
    return v


@dataclass(frozen=True)
class DWAConfig:
    """DWA parameters (SI units); defaults are PythonRobotics', Fox 1997's and ROS's."""

    max_speed: float = 1.0
    min_speed: float = -0.5
    max_yaw_rate: float = math.radians(40.0)
    max_accel: float = 0.2
    max_delta_yaw_rate: float = math.radians(40.0)
    v_resolution: float = 0.01
    yaw_rate_resolution: float = math.radians(0.1)
    dt: float = 0.1
    predict_time: float = 3.0
    to_goal_cost_gain: float = 0.15
    speed_cost_gain: float = 1.0
    obstacle_cost_gain: float = 1.0
    robot_type: str = "circle"
    robot_radius: float = 1.0
    robot_length: float = 1.2
    robot_width: float = 0.5
    objective: str = "pythonrobotics"
    stuck_speed: float = 0.001
    goal_radius: float = 0.0
    safety_margin: float = 0.0
    obstacle_range: float = 5.0
    heading_gain: float = 0.15
    distance_gain: float = 0.2
    velocity_gain: float = 1.0
    distance_cap: float = 3.0
    brake_decel: float | None = None
    brake_yaw_decel: float | None = None
    path_distance_bias: float = 32.0
    goal_distance_bias: float = 24.0
    occdist_scale: float = 0.01
    forward_point_distance: float = 0.325
    oscillation_reset_dist: float = 0.05
    oscillation_reset_angle: float = 0.2
    cost_scaling_factor: float = 10.0
    inflation_clearance: float = 0.55

    def __post_init__(self) -> None:
        for name in _POSITIVE:
            object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        for name in _NON_NEGATIVE:
            object.__setattr__(
                self, name, require_positive(name, getattr(self, name), allow_zero=True)
            )
        object.__setattr__(self, "min_speed", require_finite("min_speed", self.min_speed))
        for name in ("brake_decel", "brake_yaw_decel"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        if self.min_speed > self.max_speed:
            raise ConfigError(
                f"min_speed must be <= max_speed ({self.max_speed!r}), got {self.min_speed!r}"
            )
        if self.robot_type not in ("circle", "rectangle"):
            raise ConfigError(
                f"robot_type must be 'circle' or 'rectangle', got {self.robot_type!r}"
            )
        if self.objective not in OBJECTIVES:
            raise ConfigError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.predict_time < self.dt:
            raise ConfigError(
                f"predict_time must be >= dt ({self.dt!r}), got {self.predict_time!r}"
            )
        v_span = 2.0 * self.max_accel * self.dt
        w_span = 2.0 * self.max_delta_yaw_rate * self.dt
        if self.v_resolution > v_span:
            raise ConfigError(
                f"v_resolution must be <= 2*max_accel*dt = {v_span:g} so the dynamic window "
                f"holds a sample per step, got {self.v_resolution!r}"
            )
        if self.yaw_rate_resolution > w_span:
            raise ConfigError(
                f"yaw_rate_resolution must be <= 2*max_delta_yaw_rate*dt = {w_span:g} so the "
                f"dynamic window holds a sample per step, got {self.yaw_rate_resolution!r}"
            )
        k = (v_span / self.v_resolution + 2) * (w_span / self.yaw_rate_resolution + 2)
        if k > MAX_SAMPLES:
            raise ConfigError(
                f"v_resolution={self.v_resolution!r} and yaw_rate_resolution="
                f"{self.yaw_rate_resolution!r} give ~{int(k):,} samples; at most "
                f"{MAX_SAMPLES:,} are allowed"
            )
        steps = math.ceil(self.predict_time / self.dt - 1e-9)
        if k * steps > MAX_ROLLOUT_POSES:
            raise ConfigError(
                f"predict_time={self.predict_time!r} s at dt={self.dt!r} s ({steps:,} steps) "
                f"with ~{int(k):,} samples rolls out ~{int(k * steps):,} poses per control step; "
                f"at most {MAX_ROLLOUT_POSES:,} are allowed (shorten predict_time or coarsen "
                "the resolutions)"
            )
        RobotModel(self.limits(), self.robot_type, self.robot_radius, self.robot_length,
                   self.robot_width)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> DWAConfig:
        """Config from a mapping; unknown keys raise ConfigError naming them."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ConfigError(f"unknown DWAConfig field(s) {unknown}; valid: {sorted(names)}")
        return cls(**dict(values))

    def replace(self, **changes: Any) -> DWAConfig:
        """Copy with some fields changed (validated again)."""
        return DWAConfig.from_dict({**dataclasses.asdict(self), **changes})

    def limits(self) -> KinematicLimits:
        return KinematicLimits(self.max_speed, self.min_speed, self.max_yaw_rate,
                               self.max_accel, self.max_delta_yaw_rate)

    def robot(self) -> RobotModel:
        """The RobotModel these parameters describe."""
        return RobotModel(self.limits(), self.robot_type, self.robot_radius, self.robot_length,
                          self.robot_width)

    def critics(self) -> list[Critic]:
        """The critic set of ``objective`` with this config's weights."""
        m = self.safety_margin
        if self.objective == "pythonrobotics":
            return [
                ToGoalHeadingCritic(self.to_goal_cost_gain, self.goal_radius),
                SpeedCritic(self.speed_cost_gain),
                ObstacleCritic(self.obstacle_cost_gain, m, self.robot().footprint_radius),
            ]
        if self.objective == "fox1997":
            vb = self.max_accel if self.brake_decel is None else self.brake_decel
            wb = self.max_delta_yaw_rate if self.brake_yaw_decel is None else self.brake_yaw_decel
            return [
                FoxAdmissibilityCritic(vb, wb, m),
                FoxHeadingCritic(self.heading_gain, self.goal_radius),
                FoxDistanceCritic(self.distance_gain, self.distance_cap),
                FoxVelocityCritic(self.velocity_gain, self.min_speed),
            ]
        fpd = self.forward_point_distance
        return [
            OccDistCritic(self.occdist_scale, self.cost_scaling_factor,
                          self.inflation_clearance, m),
            OscillationCritic(),
            PathDistanceCritic(self.path_distance_bias),
            GoalDistanceCritic(self.goal_distance_bias),
            AlignmentCritic(self.path_distance_bias, fpd),
            GoalFrontCritic(self.goal_distance_bias, fpd),
        ]


@dataclass(frozen=True)
class Evaluation:
    """Why the planner chose what it chose: every sample, trajectory and score."""

    samples: np.ndarray
    trajectories: np.ndarray
    scores: dict[str, np.ndarray]
    cost: np.ndarray
    admissible: np.ndarray
    min_clearance: np.ndarray
    chosen: int
    window: tuple[float, float, float, float]
    stopped: bool = False
    reason: str = "best admissible trajectory"

    @property
    def command(self) -> Twist:
        v, w = self.samples[self.chosen]
        return Twist(float(v), float(w))

    @property
    def best_trajectory(self) -> np.ndarray:
        return self.trajectories[self.chosen]


@dataclass
class DWAPlanner:
    """Local planner. ``command`` is pure except for the ROS oscillation flags (``reset``)."""

    config: DWAConfig = field(default_factory=DWAConfig)

    def __post_init__(self) -> None:
        if not isinstance(self.config, DWAConfig):
            raise ConfigError(f"config must be a DWAConfig, got {type(self.config).__name__}")
        self.robot = self.config.robot()
        self._critics = self.config.critics()
        self._steps = n_steps(self.config.predict_time, self.config.dt)
        self._oscillation = OscillationState()

    def reset(self) -> None:
        """Forget state kept between calls (oscillation flags)."""
        self._oscillation = OscillationState()

    def command(
        self,
        pose: Pose,
        twist: Twist,
        goal: tuple[float, float] | np.ndarray,
        obstacles: object,
        path: np.ndarray | None = None,
        *,
        stop_at_goal: bool = False,
    ) -> tuple[Twist, Evaluation]:
        """Best velocity command inside the dynamic window and the evaluation behind it.

        ``stop_at_goal`` (for the final goal, where the run ends): clearance is judged only up
        to the first predicted pose within ``goal_radius`` of the goal, so a goal close to a
        wall is not rejected because the rollout would carry on into the wall after arriving.
        """
        cfg = self.config
        obs = as_obstacles(obstacles)
        g = np.asarray(goal, dtype=float).reshape(-1)[:2]
        if g.shape != (2,) or not (math.isfinite(g[0]) and math.isfinite(g[1])):
            raise ConfigError(f"goal must be a finite (x, y), got {goal!r}")
        p = np.asarray(path, dtype=float).reshape(-1, 2) if path is not None else None
        if p is not None and not np.all(np.isfinite(p)):
            raise ConfigError("path must contain finite (x, y) points")
        state = pose.as_array()
        window = dynamic_window(self.robot.limits, twist.v, twist.omega, cfg.dt)
        samples = sample_window(window, cfg.v_resolution, cfg.yaw_rate_resolution)
        traj = rollout(state, samples, cfg.dt, self._steps)
        steps = None
        if stop_at_goal and cfg.goal_radius > 0:
            steps = _arrival_steps(traj, float(g[0]), float(g[1]), cfg.goal_radius**2)
        min_clear = trajectory_clearance(obs, traj, self.robot, cfg.obstacle_range, steps)
        k = len(samples)
        target = None
        if stop_at_goal:
            target = arrive_speed(state, g, cfg.max_speed, cfg.max_accel, cfg.max_yaw_rate)

        free = None
        if cfg.objective == "fox1997":
            free = free_arc_distance(state, samples, obs, self.robot, cfg.distance_cap,
                                     cfg.safety_margin, cfg.obstacle_range)
        ctx = CriticContext(state, g, samples, min_clear, cfg.max_speed, p,
                            oscillation=self._oscillation, target_speed=target,
                            free_distance=free)

        scores: dict[str, np.ndarray] = {}
        for c in self._critics:
            if c.hard:
                scores[c.name] = c.score(traj, ctx)
        feasible = np.ones(k, dtype=bool)
        for s in scores.values():
            feasible &= np.isfinite(s)
        if not feasible.any() and "oscillation" in scores:
            self._oscillation = OscillationState()
            ctx.oscillation = self._oscillation
            scores["oscillation"] = np.zeros(k)
            feasible = np.all([np.isfinite(s) for s in scores.values()], axis=0)
        ctx.feasible = feasible
        for c in self._critics:
            if not c.hard:
                scores[c.name] = c.score(traj, ctx)

        cost = np.zeros(k)
        for c in self._critics:
            _add_weighted(cost, scores[c.name], float(c.weight))
        admissible = np.isfinite(cost)

        stopped = False
        reason = "best admissible trajectory"
        if admissible.any():
            chosen = int(np.argmin(cost))
            if cfg.objective == "pythonrobotics":
                chosen, reason = self._stuck_fix(samples, admissible, chosen, twist, reason)
        else:
            stopped = True
            # strongest deceleration of both v and omega: the sample from which the robot stops
            # soonest (a fast turn in place sweeps a rectangle's corners into obstacles too)
            stop_time = np.maximum(np.abs(samples[:, 0]) / cfg.max_accel,
                                   np.abs(samples[:, 1]) / cfg.max_delta_yaw_rate)
            slowest = np.flatnonzero(stop_time <= stop_time.min() + 1e-9)
            chosen = int(slowest[np.argmax(min_clear[slowest])])
            reason = (
                "no admissible trajectory: commanding the strongest deceleration "
                f"(v={samples[chosen, 0]:.3g} m/s, omega={samples[chosen, 1]:.3g} rad/s) with "
                f"the most clearance ({min_clear[chosen]:.3g} m)"
            )
        v, w = samples[chosen]
        if cfg.objective == "ros":
            self._oscillation.update(state, float(v), float(w), cfg.oscillation_reset_dist,
                                     cfg.oscillation_reset_angle)
        evaluation = Evaluation(samples, traj, scores, cost, admissible, min_clear, chosen,
                                window, stopped, reason)
        return Twist(float(v), float(w)), evaluation

    def _stuck_fix(
        self, samples: np.ndarray, admissible: np.ndarray, chosen: int, twist: Twist, reason: str
    ) -> tuple[int, str]:
        """PythonRobotics: if best v and current v are ~0, turn in place (clockwise)."""
        eps = self.config.stuck_speed
        v_best = samples[chosen, 0]
        if abs(v_best) >= eps or abs(twist.v) >= eps:
            return chosen, reason
        same_v = np.flatnonzero(np.abs(samples[:, 0] - v_best) <= 1e-12)
        target = -self.config.max_delta_yaw_rate
        turn = same_v[np.argmin(np.abs(samples[same_v, 1] - target))]
        if admissible[turn]:
            return int(turn), "stuck (v ~ 0): turning in place clockwise"
        return chosen, reason


def dwa_config(scenario: Scenario) -> DWAConfig:
    """The DWA configuration a scenario describes (limits from ``robot``, the rest from
    ``local_planner``; ``local_planner.params`` passes further DWAConfig fields)."""
    r, lp = scenario.robot, scenario.local_planner
    kwargs = dict(
        max_speed=r.max_speed,
        min_speed=r.min_speed,
        max_yaw_rate=math.radians(r.max_yaw_rate_deg),
        max_accel=r.max_accel,
        max_delta_yaw_rate=math.radians(r.max_delta_yaw_rate_deg),
        v_resolution=lp.v_resolution,
        yaw_rate_resolution=math.radians(lp.yaw_rate_resolution_deg),
        dt=lp.dt,
        predict_time=lp.predict_time,
        to_goal_cost_gain=lp.to_goal_cost_gain,
        speed_cost_gain=lp.speed_cost_gain,
        obstacle_cost_gain=lp.obstacle_cost_gain,
        robot_type=r.shape,
        robot_radius=r.radius,
        robot_length=r.length,
        robot_width=r.width,
        objective=lp.objective,
        # a trajectory through the (sub-)goal counts as aiming at it (see critics._heading_cost)
        goal_radius=min(scenario.navigation.subgoal_tolerance, scenario.navigation.goal_tolerance),
    )
    unknown = sorted(set(lp.params) - set(DWAConfig.__dataclass_fields__))
    if unknown:
        raise ConfigError(
            f"local_planner.params has unknown key(s) {unknown}; valid keys are the DWAConfig "
            f"fields: {sorted(DWAConfig.__dataclass_fields__)}"
        )
    kwargs.update(lp.params)
    return DWAConfig(**kwargs)


def from_scenario(scenario: Scenario) -> DWAPlanner:
    """The DWA local planner a scenario describes (the ``"dwa"`` controller factory)."""
    return DWAPlanner(dwa_config(scenario))
