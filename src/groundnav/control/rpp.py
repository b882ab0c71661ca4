"""Regulated Pure Pursuit: follow a path at the speed its curvature and clearance allow.

S. Macenski, S. Singh, F. Martin, J. Gines, "Regulated pure pursuit for robot path tracking",
Autonomous Robots 47:685-700, 2023; the reference design is Nav2's
``nav2_regulated_pure_pursuit_controller`` (github.com/ros-navigation/navigation2). Each step:

1. **carrot**: the point of the path at the lookahead distance ``L`` from the robot
   (circle-segment intersection past the path point nearest the robot; the path end when the
   path is shorter). ``L = clip(|v| * lookahead_time, min_lookahead, max_lookahead)``
   (velocity-scaled lookahead), so a fast robot looks farther and cuts corners less sharply.
2. **rotate to heading**: when the carrot lies more than ``rotate_min_angle`` off the heading
   (at the start, or after a replan behind the robot) the robot brakes and turns in place,
   decelerating the turn so it stops at the heading; within ``goal_dist_tol`` of the path end
   it turns in place to the goal's yaw when the goal has one, else stops.
3. **pure pursuit**: curvature ``kappa = 2 y / L^2`` ((x, y) the carrot in the robot frame).
4. **regulation** of the desired speed (Nav2's ``applyConstraints``):
   curvature: ``v * R / curvature_min_radius`` when the turning radius ``R = 1/|kappa|`` is below
   ``curvature_min_radius``; proximity: ``v * cost_scaling_gain * c / cost_scaling_dist`` when the
   footprint clearance ``c`` is below ``cost_scaling_dist``; the smaller of the two, not below
   ``min_regulated_speed``; approach: ``* remaining / approach_dist`` within ``approach_dist`` of
   the path end (not below ``min_approach_speed``); then the yaw-rate limit (``|v kappa| <=
   max_yaw_rate``, keeping the curvature) and the acceleration limits.
5. **collision check** of the arc ahead (Nav2's ``isCollisionImminent``): the command held for
   ``min(collision_time, carrot distance / |v|)`` s and then stopped at the acceleration limits,
   and (groundnav's addition, so that braking stays possible at the next step) the command held
   for one ``dt`` and then stopped. Poses are sampled along the
   robot model's motion (turn, then straight, per ``dt``) no more than ``_STEP`` m apart and
   checked footprint-exact (circle or rectangle, :mod:`groundnav.control.obstacles`) with
   ``safety_margin`` plus half the sample spacing (clearance is 1-Lipschitz in the motion). A
   command that fails is replaced by the strongest deceleration, and the evaluation says
   ``stopped``.

Nav2's defaults are kept where they are robot independent (lookahead_time 1.5 s, lookahead
0.3-0.9 m, min radius 0.9 m, cost scaling 0.6 m, approach 0.6 m, rotate above 45 deg); the
desired speed defaults to the robot's ``max_speed`` and rotation speed to its ``max_yaw_rate``.
Reversing along the path is not implemented (the robot only pursues forward).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from groundnav.control.config import PredictionSettings, prediction_settings
from groundnav.control.dwa import _check_goal_path, _check_state
from groundnav.control.obstacles import MovingObstacles, as_obstacles
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist, wrap_angle
from groundnav.limits import MAX_DISTANCE, MAX_GAIN, MAX_SPEED, MAX_TIME
from groundnav.robot import RobotModel

__all__ = ["RPPConfig", "RPPEvaluation", "RPPPlanner", "carrot_point", "curvature_speed",
           "from_scenario", "lookahead_distance", "proximity_speed"]

#: Largest spacing (m) of the poses the arc check samples.
_STEP = 0.05
#: Longest stop the arc check follows (steps), far beyond any braking distance in range.
_MAX_BRAKE_STEPS = 2000

_M = (MAX_DISTANCE, "m")
#: Numeric fields: (lower bound, lower inclusive, upper bound, unit).
_RANGES: dict[str, tuple[float, bool, float, str]] = {
    "desired_speed": (0.0, False, MAX_SPEED, "m/s"),
    "lookahead_time": (0.0, False, MAX_TIME, "s"),
    "min_lookahead": (0.0, False, MAX_DISTANCE, "m"),
    "max_lookahead": (0.0, False, MAX_DISTANCE, "m"),
    "curvature_min_radius": (0.0, True, MAX_DISTANCE, "m"),
    "min_regulated_speed": (0.0, True, MAX_SPEED, "m/s"),
    "cost_scaling_dist": (0.0, True, MAX_DISTANCE, "m"),
    "cost_scaling_gain": (0.0, True, MAX_GAIN, ""),
    "approach_dist": (0.0, True, MAX_DISTANCE, "m"),
    "min_approach_speed": (0.0, True, MAX_SPEED, "m/s"),
    "rotate_min_angle": (0.0, False, math.pi, "rad"),
    "rotate_speed": (0.0, False, 100.0, "rad/s"),
    "goal_dist_tol": (0.0, True, MAX_DISTANCE, "m"),
    "collision_time": (0.0, True, MAX_TIME, "s"),
    "safety_margin": (0.0, True, MAX_DISTANCE, "m"),
    "dt": (1e-4, True, 10.0, "s"),
}
_FLAGS = ("velocity_scaled_lookahead", "rotate_to_heading")
#: Checked by :class:`~groundnav.control.config.PredictionSettings`, as for every controller.
_PREDICTION = tuple(f.name for f in dataclasses.fields(PredictionSettings))


def lookahead_distance(speed: float, lookahead_time: float, min_lookahead: float,
                       max_lookahead: float) -> float:
    """Velocity-scaled lookahead (m): ``clip(|speed| * lookahead_time, min, max)``.

    Examples
    --------
    >>> lookahead_distance(0.4, 1.5, 0.3, 0.9), lookahead_distance(-1.0, 1.5, 0.3, 0.9)
    (0.6000000000000001, 0.9)
    """
    return min(max(abs(speed) * lookahead_time, min_lookahead), max_lookahead)


def curvature_speed(speed: float, curvature: float, min_radius: float) -> float:
    """Curvature regulation: ``speed * R / min_radius`` when the turning radius ``R = 1/|k|``
    is below ``min_radius``, else ``speed``.

    Examples
    --------
    >>> curvature_speed(2.0, 2.5, 0.9)  # R = 0.4 m: 2 * 0.4 / 0.9
    0.888888888888889
    >>> curvature_speed(2.0, 0.5, 0.9)
    2.0
    """
    k = abs(curvature)
    if k <= 0.0 or 1.0 / k >= min_radius:
        return speed
    return speed * (1.0 / k) / min_radius


def proximity_speed(speed: float, clearance: float, scaling_dist: float, gain: float) -> float:
    """Proximity regulation: ``speed * gain * clearance / scaling_dist`` when the footprint
    clearance (m) is below ``scaling_dist``, else ``speed``.

    Examples
    --------
    >>> proximity_speed(2.0, 0.15, 0.6, 1.0), proximity_speed(2.0, 0.8, 0.6, 1.0)
    (0.5, 2.0)
    """
    if clearance >= scaling_dist:
        return speed
    return speed * gain * max(clearance, 0.0) / scaling_dist


def carrot_point(path: np.ndarray, xy: np.ndarray, lookahead: float) -> tuple[np.ndarray, float]:
    """The pursuit target on ``path`` ((N, 2) m) for a robot at ``xy`` and the distance (m) of
    the path end from the robot along the path (from the nearest point).

    The nearest point of the polyline is found first; walking on from there, the target is the
    first intersection of the path with the circle of radius ``lookahead`` around the robot
    (interpolated on its segment), or the path end when the whole rest lies inside the circle.

    Examples
    --------
    >>> path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    >>> c, rest = carrot_point(path, np.array([1.0, 0.5]), 1.5)
    >>> np.round(c, 4).tolist(), round(rest, 4)
    ([2.0, 1.618], 3.0)
    """
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) == 1:
        return p[0].copy(), float(np.hypot(*(p[0] - xy)))
    a, ab = p[:-1], np.diff(p, axis=0)
    seg2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", xy - a, ab) / np.maximum(seg2, 1e-18), 0.0, 1.0)
    foot = a + t[:, None] * ab
    k = int(np.argmin(np.hypot(*(foot - xy).T)))
    seg = np.sqrt(seg2)
    rest = float((1.0 - t[k]) * seg[k] + seg[k + 1:].sum())
    r2 = lookahead * lookahead
    start = foot[k]
    for j in range(k, len(ab)):
        s0 = start if j == k else p[j]
        d = p[j + 1] - s0
        f = s0 - xy
        qa, qb, qc = float(d @ d), 2.0 * float(f @ d), float(f @ f) - r2
        if qa <= 1e-18 or float(np.sum((p[j + 1] - xy) ** 2)) < r2:
            continue  # this segment ends inside the circle: the target lies farther on
        disc = max(qb * qb - 4.0 * qa * qc, 0.0)
        u = (-qb + math.sqrt(disc)) / (2.0 * qa)
        return s0 + min(max(u, 0.0), 1.0) * d, rest
    return p[-1].copy(), rest


@dataclass(frozen=True)
class RPPConfig:
    """Regulated Pure Pursuit settings (module docstring); ``None`` speeds default to the
    robot's limits. Every number is range-checked with an error naming the field."""

    robot: RobotModel = field(default_factory=RobotModel)
    dt: float = 0.1
    desired_speed: float | None = None
    velocity_scaled_lookahead: bool = True
    lookahead_time: float = 1.5
    min_lookahead: float = 0.3
    max_lookahead: float = 0.9
    curvature_min_radius: float = 0.9
    min_regulated_speed: float = 0.25
    cost_scaling_dist: float = 0.6
    cost_scaling_gain: float = 1.0
    approach_dist: float = 0.6
    min_approach_speed: float = 0.05
    rotate_to_heading: bool = True
    rotate_min_angle: float = math.pi / 4
    rotate_speed: float | None = None
    goal_dist_tol: float = 0.25
    collision_time: float = 1.0
    safety_margin: float = 0.0
    prediction: bool = True
    prediction_horizon: float = 3.0
    prediction_inflation_rate: float = 0.1

    def __post_init__(self) -> None:
        if not isinstance(self.robot, RobotModel):
            raise ConfigError(f"robot must be a RobotModel, got {type(self.robot).__name__}")
        lim = self.robot.limits
        if self.desired_speed is None:
            object.__setattr__(self, "desired_speed", lim.max_speed)
        if self.rotate_speed is None:
            object.__setattr__(self, "rotate_speed", lim.max_yaw_rate)
        for name in _FLAGS:
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"local_planner.params.{name} must be true or false, got "
                                  f"{getattr(self, name)!r}")
        for name, (lo, closed, hi, unit) in _RANGES.items():
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and (
                lo <= v <= hi if closed else lo < v <= hi)
            if not ok:
                low = f"{'>=' if closed else '>'} {lo:g}"
                raise ConfigError(f"local_planner.params.{name} must be a number {low} and <= "
                                  f"{hi:g} {unit}".rstrip() + f", got {v!r}")
            object.__setattr__(self, name, float(v))
        try:
            pred = prediction_settings(self)
        except ConfigError as err:
            raise ConfigError(f"local_planner.params.{err}") from None
        object.__setattr__(self, "prediction_horizon", pred.prediction_horizon)
        object.__setattr__(self, "prediction_inflation_rate", pred.prediction_inflation_rate)
        if self.min_lookahead > self.max_lookahead:
            raise ConfigError(f"local_planner.params.min_lookahead must be <= max_lookahead "
                              f"({self.max_lookahead:g} m), got {self.min_lookahead:g}")

    @property
    def motion_prediction(self) -> PredictionSettings:
        """The ``prediction*`` fields as the shared :class:`PredictionSettings`."""
        return prediction_settings(self)

    def replace(self, **changes: Any) -> RPPConfig:
        """A copy with ``changes`` applied (checked again)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class RPPEvaluation:
    """Why RPP commanded what it did (recorded in the trace).

    ``mode`` is ``"track"``, ``"rotate"`` (in place towards the carrot), ``"goal_rotate"`` or
    ``"goal_stop"``; ``stopped`` says the arc check failed and ``command`` brakes instead.
    Speeds are m/s (``speeds``: desired, curvature-, proximity-, approach-regulated and the
    result); ``best_trajectory`` is the checked arc ((M, 3) poses), ``clearance`` its minimum
    footprint clearance (m).
    """

    mode: str
    lookahead: float
    carrot: np.ndarray
    curvature: float
    speeds: dict[str, float]
    best_trajectory: np.ndarray
    clearance: float
    command: Twist
    stopped: bool = False
    reason: str = "tracking the path"


@dataclass
class RPPPlanner:
    """Regulated Pure Pursuit (a :class:`~groundnav.control.LocalPlanner` that needs a path).

    Examples
    --------
    >>> import groundnav as gn
    >>> rpp = RPPPlanner(RPPConfig(RobotModel(radius=0.3)))
    >>> path = np.array([[0.0, 0.0], [5.0, 0.0]])
    >>> cmd, ev = rpp.command(gn.Pose(0, 0, 0), gn.Twist(0.5, 0.0), (5.0, 0.0), [[3.0, 2.0]],
    ...                       path)
    >>> ev.mode, round(cmd.v, 2), cmd.omega
    ('track', 0.52, 0.0)
    """

    config: RPPConfig = field(default_factory=RPPConfig)
    #: The navigator plans a path for controllers that declare they need one.
    needs_path = True

    def __post_init__(self) -> None:
        if not isinstance(self.config, RPPConfig):
            raise ConfigError(f"config must be an RPPConfig, got {type(self.config).__name__}")
        self.robot = self.config.robot

    def reset(self) -> None:
        """RPP keeps no state between calls."""

    def command(
        self,
        pose: Pose,
        twist: Twist,
        goal: tuple[float, ...] | np.ndarray,
        obstacles: object,
        path: np.ndarray | None = None,
        *,
        stop_at_goal: bool = True,
        moving: MovingObstacles | None = None,
    ) -> tuple[Twist, RPPEvaluation]:
        """The command for the next ``dt`` and why (module docstring for the steps).

        ``goal`` is (x, y) or (x, y, yaw) (m, rad); ``path`` the (N, 2) path to follow (None:
        the straight line to the goal); ``stop_at_goal`` False when the path end is not where
        the robot stops (no approach slow-down, no rotation there). ``moving``: tracked moving
        discs; the arc ahead must also keep clear of everywhere each one may be within
        ``prediction_horizon`` s (its constant-velocity track swept into a capsule, the radius
        grown by ``prediction_inflation_rate`` per second), else RPP brakes and waits, as Nav2's
        RPP does for what its collision checker sees.
        """
        movers = moving if moving is not None and len(moving) else None
        _check_state(pose, twist)
        g, p = _check_goal_path(goal, path)
        cfg = self.config
        obs = as_obstacles(obstacles)
        xy = np.array([pose.x, pose.y])
        if p is None or len(p) == 0:
            p = np.vstack([xy, g])
        if cfg.velocity_scaled_lookahead:
            look = lookahead_distance(twist.v, cfg.lookahead_time, cfg.min_lookahead,
                                      cfg.max_lookahead)
        else:
            look = cfg.max_lookahead
        ev = self._attempt(pose, twist, _goal_yaw(goal), obs, p, look, stop_at_goal, movers)
        if ev.stopped and ev.mode == "track" and look > cfg.min_lookahead:
            # groundnav's addition: a nearer carrot follows the path more tightly, where
            # pursuing the far one would cut a corner into an obstacle
            tight = self._attempt(pose, twist, _goal_yaw(goal), obs, p, cfg.min_lookahead,
                                  stop_at_goal, movers)
            if not tight.stopped:
                ev = dataclasses.replace(tight, reason="tracking the path with the minimum "
                                         "lookahead: the far carrot's arc is blocked")
        return ev.command, ev

    def _attempt(self, pose: Pose, twist: Twist, goal_yaw: float | None, obs: Any,
                 path: np.ndarray, look: float, stop_at_goal: bool,
                 movers: MovingObstacles | None = None) -> RPPEvaluation:
        """One pass of steps 1-5 with lookahead ``look`` (m)."""
        cfg = self.config
        xy = np.array([pose.x, pose.y])
        carrot, rest = carrot_point(path, xy, look)
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        dx, dy = carrot - xy
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        l2 = lx * lx + ly * ly
        kappa = 2.0 * ly / l2 if l2 > 1e-12 else 0.0
        speeds: dict[str, float] = {}
        end_dist = float(np.hypot(*(path[-1] - xy)))
        if stop_at_goal and end_dist <= cfg.goal_dist_tol:
            if goal_yaw is not None and cfg.rotate_to_heading:
                mode, target = "goal_rotate", self._rotate(twist, wrap_angle(goal_yaw - pose.yaw))
            else:
                mode, target = "goal_stop", Twist(0.0, 0.0)
        elif cfg.rotate_to_heading and abs(math.atan2(ly, lx)) > cfg.rotate_min_angle:
            mode, target = "rotate", self._rotate(twist, math.atan2(ly, lx))
        else:
            mode = "track"
            clear = float(obs.clearance(pose.as_array()[None], self.robot,
                                        max(cfg.cost_scaling_dist, 1e-9))[0])
            v = self._regulated_speed(kappa, clear, rest if stop_at_goal else math.inf, speeds)
            target = Twist(v, v * kappa)
        cmd = self._limited(twist, target, kappa if mode == "track" else None)
        horizon = cfg.collision_time
        if abs(cmd.v) > 1e-9 and mode == "track":
            horizon = min(horizon, math.hypot(lx, ly) / abs(cmd.v))
        arc = self.arc(pose, cmd, horizon)
        if horizon > cfg.dt:  # the stop after one step of cmd: braking stays possible next step
            arc = np.vstack([arc, self.arc(pose, cmd, cfg.dt)])
        clear_arc = float(obs.clearance(arc, self.robot, cfg.safety_margin + _STEP + 1.0).min())
        if movers is not None:
            clear_arc = min(clear_arc, self._moving_clearance(arc, movers))
        reason = {"track": "tracking the path", "rotate": "rotating to the path",
                  "goal_rotate": "rotating to the goal heading",
                  "goal_stop": "at the path end"}[mode]
        if clear_arc > cfg.safety_margin + 0.5 * _STEP:
            return RPPEvaluation(mode, look, carrot, kappa, speeds, arc, clear_arc, cmd,
                                 False, reason)
        brake = self._limited(twist, Twist(0.0, 0.0), None)
        reason = (f"the arc of v={cmd.v:.3g} m/s, omega={cmd.omega:.3g} rad/s comes within "
                  f"{clear_arc:.3g} m of an obstacle: braking")
        return RPPEvaluation(mode, look, carrot, kappa, speeds, arc, clear_arc, brake, True,
                             reason)

    def _moving_clearance(self, arc: np.ndarray, mv: MovingObstacles) -> float:
        """Least clearance (m) of the arc's poses from the moving discs' swept predictions:
        the distance from each pose to each capsule (the segment from a disc's position now to
        where it is predicted ``prediction_horizon`` s on; a point without ``prediction``),
        less the grown disc radius and the footprint's circumscribed radius (conservative)."""
        cfg = self.config
        horizon = cfg.prediction_horizon if cfg.prediction else 0.0
        a = mv.positions
        d = mv.velocities * horizon
        p = arc[:, None, :2] - a[None, :, :]
        dd = np.maximum((d * d).sum(axis=1), 1e-18)
        t = np.clip((p * d[None]).sum(axis=2) / dd[None], 0.0, 1.0)
        gap = np.hypot(*(p - t[..., None] * d[None]).transpose(2, 0, 1))
        grown = mv.radii + (cfg.prediction_inflation_rate * horizon if cfg.prediction else 0.0)
        return float((gap - grown[None] - self.robot.footprint_radius).min())

    def _regulated_speed(self, kappa: float, clearance: float, rest: float,
                         speeds: dict[str, float]) -> float:
        """The desired speed after curvature, proximity and approach regulation (m/s)."""
        cfg = self.config
        v0 = float(cfg.desired_speed)
        v_curv = curvature_speed(v0, kappa, cfg.curvature_min_radius)
        v_prox = proximity_speed(v0, clearance, cfg.cost_scaling_dist, cfg.cost_scaling_gain)
        v = max(min(v_curv, v_prox), min(cfg.min_regulated_speed, v0))
        speeds.update(desired=v0, curvature=v_curv, proximity=v_prox)
        if rest < cfg.approach_dist and cfg.approach_dist > 0:
            v = max(v * rest / cfg.approach_dist, min(cfg.min_approach_speed, v))
            speeds["approach"] = v
        if abs(kappa) > 0 and v * abs(kappa) > self.robot.limits.max_yaw_rate:
            v = self.robot.limits.max_yaw_rate / abs(kappa)
        speeds["regulated"] = v
        return v

    def _rotate(self, twist: Twist, error: float) -> Twist:
        """Turn in place towards a heading ``error`` rad away, slowing so the turn stops there
        (``omega <= sqrt(2 max_delta_yaw_rate |error|)``)."""
        lim = self.robot.limits
        w = min(float(self.config.rotate_speed), lim.max_yaw_rate,
                math.sqrt(2.0 * lim.max_delta_yaw_rate * abs(error)))
        return Twist(0.0, math.copysign(w, error))

    def _limited(self, twist: Twist, target: Twist, kappa: float | None) -> Twist:
        """``target`` within one ``dt`` of the acceleration limits and the speed limits; when
        the yaw rate is clipped while tracking, the speed follows it to keep the curvature."""
        lim, dt = self.robot.limits, self.config.dt
        v_lo = max(twist.v - lim.max_accel * dt, min(lim.min_speed, twist.v))
        v_hi = min(twist.v + lim.max_accel * dt, max(lim.max_speed, twist.v))
        w_lo = max(twist.omega - lim.max_delta_yaw_rate * dt, -lim.max_yaw_rate)
        w_hi = min(twist.omega + lim.max_delta_yaw_rate * dt, lim.max_yaw_rate)
        v = min(max(target.v, v_lo), v_hi)
        w = min(max(target.omega if kappa is None else v * kappa, w_lo), w_hi)
        if kappa is not None and abs(kappa) > 1e-9 and abs(w - v * kappa) > 1e-12:
            v = min(max(w / kappa, v_lo), v_hi)
        return Twist(float(v), float(w))

    def arc(self, pose: Pose, cmd: Twist, horizon: float) -> np.ndarray:
        """(M, 3) poses along ``cmd`` held for ``horizon`` s (at least one ``dt``), then braking
        to a stop at the acceleration limits (as :meth:`_limited` towards zero), sampled along
        the robot model's motion (:func:`_arc_poses`)."""
        dt, lim, robot = self.config.dt, self.robot.limits, self.robot
        n_hold = max(1, math.ceil(horizon / dt - 1e-9))
        reach = robot.footprint_radius if robot.shape == "rectangle" else 0.0
        return _arc_poses(pose.x, pose.y, pose.yaw, cmd.v, cmd.omega, n_hold, dt,
                          lim.max_accel, lim.max_delta_yaw_rate, lim.min_speed, lim.max_speed,
                          lim.max_yaw_rate, reach, _STEP, _MAX_BRAKE_STEPS)


@njit(cache=True)
def _arc_poses(x, y, yaw, v, w, n_hold, dt, accel, yaw_accel, v_min, v_max, w_max, reach,
               step, max_brake):  # pragma: no cover - compiled
    """Poses along ``robot.step`` with (v, w) for ``n_hold`` steps, then the stop (each step
    the command moves towards zero by the acceleration limits, the formulas of
    ``RPPPlanner._limited``): per step the turn in place (for a footprint of circumradius
    ``reach`` > 0, yaw samples moving its farthest point <= ``step`` m) then the straight
    drive (<= ``step`` m apart); the start pose first."""
    cmds = np.empty((n_hold + max_brake, 2))
    n = 0
    for _ in range(n_hold):
        cmds[n, 0], cmds[n, 1] = v, w
        n += 1
    tv, tw = v, w
    for _ in range(max_brake):
        if tv == 0.0 and tw == 0.0:
            break
        v_lo = max(tv - accel * dt, min(v_min, tv))
        v_hi = min(tv + accel * dt, max(v_max, tv))
        w_lo = max(tw - yaw_accel * dt, -w_max)
        w_hi = min(tw + yaw_accel * dt, w_max)
        tv = min(max(0.0, v_lo), v_hi)
        tw = min(max(0.0, w_lo), w_hi)
        cmds[n, 0], cmds[n, 1] = tv, tw
        n += 1
    total = 1
    for i in range(n):
        if reach > 0.0 and cmds[i, 1] != 0.0:
            total += max(1, math.ceil(abs(cmds[i, 1] * dt) * reach / step))
        total += max(1, math.ceil(abs(cmds[i, 0] * dt) / step))
    out = np.empty((total, 3))
    out[0, 0], out[0, 1], out[0, 2] = x, y, yaw
    k = 1
    for i in range(n):
        yaw1 = yaw + cmds[i, 1] * dt
        if reach > 0.0 and cmds[i, 1] != 0.0:
            m = max(1, math.ceil(abs(cmds[i, 1] * dt) * reach / step))
            for j in range(1, m + 1):
                out[k, 0], out[k, 1] = x, y
                out[k, 2] = yaw1 if j == m else yaw + (yaw1 - yaw) * j / m
                k += 1
        d = cmds[i, 0] * dt
        c, s = math.cos(yaw1), math.sin(yaw1)
        m = max(1, math.ceil(abs(d) / step))
        for j in range(1, m + 1):
            f = j / m
            out[k, 0], out[k, 1], out[k, 2] = x + f * d * c, y + f * d * s, yaw1
            k += 1
        x, y, yaw = x + d * c, y + d * s, yaw1
    return out


def _goal_yaw(goal: object) -> float | None:
    """The yaw of an (x, y, yaw) goal, None for (x, y)."""
    g = np.asarray(goal, dtype=float).reshape(-1)
    return float(g[2]) if g.size >= 3 and math.isfinite(g[2]) else None


def rpp_config(scenario: Any) -> RPPConfig:
    """The RPP configuration a scenario describes: the robot and ``local_planner.dt``, with
    ``local_planner.params`` naming RPPConfig fields.

    Raises
    ------
    ConfigError
        For an unknown key in ``params`` (listing the valid ones) or a value out of range.
    """
    valid = sorted((set(_RANGES) - {"dt"}) | set(_FLAGS) | set(_PREDICTION))
    params = dict(scenario.local_planner.params)
    unknown = sorted(set(params) - set(valid))
    if unknown:
        raise ConfigError(f"local_planner.params has unknown key(s) {unknown} for rpp; valid "
                          f"keys: {valid}")
    return RPPConfig(robot=scenario.robot.model(), dt=scenario.local_planner.dt, **params)


def from_scenario(scenario: Any) -> RPPPlanner:
    """The ``"rpp"`` controller factory.

    Examples
    --------
    >>> import groundnav as gn
    >>> sc = gn.get_scenario("dwa-field").model_copy(deep=True)
    >>> from_scenario(sc).config.desired_speed
    1.0
    """
    return RPPPlanner(rpp_config(scenario))
