"""Dynamic Window Approach local planner: window -> rollout -> weighted critics -> argmin.

Each control step samples the dynamic window, rolls every sample out, hands a
:class:`~groundnav.control.critics.CriticContext` to every critic's ``prepare``, scores hard
critics first (relaxing the relaxable ones when nothing is admissible), then the others, sums the
weighted scores, takes the argmin, lets the selectors revise it and debriefs every critic with the
chosen command. The critics and selectors come from the objective's preset
(:mod:`groundnav.control.presets`, looked up in :data:`groundnav.registry.OBJECTIVES`): the
planner never branches on an objective's name.

Built-in objectives (``DWAConfig.objective``), each documented against its source:

``"pythonrobotics"``
    A. Sakai et al., PythonRobotics ``PathPlanning/DynamicWindowApproach/
    dynamic_window_approach.py``: cost = to_goal_cost_gain * |angle between the final heading and
    the direction to the goal| + speed_cost_gain * (max_speed - v) + obstacle_cost_gain /
    (minimum clearance + footprint radius) (= 1 / min centre distance for a circle), inf on
    collision. Same defaults (v_resolution 0.01 m/s, yaw-rate resolution 0.1 deg/s, dt 0.1 s,
    predict_time 3 s). The "stuck" fix is kept (a selector): when the best v and the current v
    are both below ``stuck_speed`` the robot turns in place towards ``-max_delta_yaw_rate``.
    PythonRobotics sets that yaw rate outright; groundnav clips it to the dynamic window (the
    most negative reachable yaw rate) so acceleration limits hold, and only if that turn is
    admissible.
``"fox1997"``
    D. Fox, W. Burgard, S. Thrun, "The Dynamic Window Approach to Collision Avoidance", IEEE
    Robotics & Automation Magazine 4(1):23-33, 1997: maximise alpha heading + beta dist +
    gamma vel over the admissible velocities (v <= sqrt(2 dist vb), omega <= sqrt(2 dist wb))
    inside the dynamic window, each term normalised to [0, 1]. Here it is minimised as
    heading_gain |goal angle|/pi + distance_gain (1 - min(dist, cap)/cap) + velocity_gain
    (max_speed - v)/(max_speed - min_speed): each term is normalised by its fixed range, not by
    its spread inside the (tiny) window, which would blow up sub-milliradian differences.
    Admissibility uses the paper's dist(v, omega), the free distance along the sample's
    curvature (:func:`~groundnav.control.critics.free_arc_distance`, computed in the
    admissibility critic's ``prepare``), so the robot can always brake before the obstacle
    it is heading for; the dist term of the objective uses the minimum footprint clearance
    along the rollout (the free distance would let it graze what it drives past). Rollouts that
    collide within predict_time are rejected as for every objective. The default gains
    (0.15, 0.2, 1.0) are groundnav's, balanced like PythonRobotics'; heading-dominated gains
    stall in front of the dwa-field wall. The paper's smoothing of the objective over the
    velocity space is not implemented. The paper steers to one goal; for an intermediate
    sub-goal of a global path a trajectory through it is scored by its final angle to the path
    point ``max_speed * predict_time`` m further on, not 0
    (:class:`~groundnav.control.critics.FoxHeadingCritic`).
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

import math
import reprlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from groundnav.control.config import (
    FLAT_NAMES,
    MAX_YAW_RATE,
    DWAConfig,
    FoxGains,
    PythonRoboticsGains,
    RosGains,
    WindowSettings,
)
from groundnav.control.critics import Critic, CriticContext, Selector, free_arc_distance
from groundnav.control.obstacles import (
    MovingObstacles,
    PointObstacles,
    as_obstacles,
    predicted_clearance,
    trajectory_clearance,
)
from groundnav.control.presets import make_preset
from groundnav.control.window import (
    arrival_steps,
    braking_tail,
    dynamic_window,
    n_steps,
    rollout,
    sample_window,
)
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.limits import MAX_COORD, MAX_SPEED
from groundnav.robot import RobotModel
from groundnav.scenarios.scenario import Scenario

__all__ = [
    "DWAConfig",
    "DWAPlanner",
    "Evaluation",
    "FoxGains",
    "PythonRoboticsGains",
    "RosGains",
    "WindowSettings",
    "arrive_speed",
    "dwa_config",
    "free_arc_distance",
    "from_scenario",
    "pass_speed",
]


@njit(cache=True)
def _add_weighted(cost, score, weight):  # pragma: no cover - compiled
    """cost += weight * score, where an infinite score (either sign) adds +inf."""
    for i in range(cost.shape[0]):
        cost[i] += np.inf if math.isinf(score[i]) else weight * score[i]


#: Headings (and drive points) at which a rectangle's next step is checked.
FIRST_STEP_SUBSTEPS = 8
#: Headings at which each turn of a rectangle's braking to a stop is checked (``stop_check``).
STOP_TURN_SUBSTEPS = 4
#: Samples whose stop is checked per vectorised call (``stop_check`` checks cheapest first).
STOP_BATCH = 16


def chord_shortfall(speeds: np.ndarray, dt: float, robot: RobotModel) -> np.ndarray | float:
    """Most clearance (m) a footprint can lose between two rollout poses ``dt`` s apart, per
    sample speed (m/s): what the clearance at the poses must be lowered by to bound the
    clearance of the whole motion.

    Rollouts are checked at their poses. Between two of them the robot turns, then drives
    straight (:meth:`groundnav.robot.RobotModel.step`), so a disc's centre moves along a chord
    of length L = |v| dt. An obstacle point at distance >= r + c from both ends of the chord
    (clearance c at both poses, r the disc radius) is at distance >= sqrt((r + c)^2 - (L/2)^2)
    from all of it, and that clearance falls short of c by at most
    r - sqrt(r^2 - (L/2)^2), the value at c = 0 (the shortfall shrinks as c grows). Slow samples
    lose next to nothing, so creeping along a wall stays possible. For a rectangle (whose
    corners this bound does not cover) it is 0: its next step is checked densely instead
    (:meth:`DWAPlanner._first_step_clearance`).

    Examples
    --------
    >>> disc = RobotModel(radius=1.0)
    >>> [round(float(x) * 1000, 3) for x in chord_shortfall(np.array([0.0, 1.0]), 0.1, disc)]
    [0.0, 1.251]
    """
    if robot.shape != "circle":
        return 0.0
    half = 0.5 * np.abs(speeds) * dt
    r = robot.radius
    return np.where(half < r, r - np.sqrt(np.maximum(r * r - half * half, 0.0)), half)


def arrive_speed(
    pose: np.ndarray, goal: np.ndarray, max_speed: float, max_accel: float, max_yaw_rate: float
) -> float:
    """Fastest speed from which the robot can still arrive at ``goal`` and stop there.

    Two limits: braking, sqrt(2 max_accel d); and turning: the circle through the goal tangent
    to the current heading has radius R = d / (2 |sin(bearing error)|), and a robot faster than
    max_yaw_rate * R cannot turn tightly enough to pass through the goal, so it would orbit it.

    Parameters
    ----------
    pose : ndarray, shape (3,)
        Robot pose (x m, y m, yaw rad).
    goal : ndarray, shape (2,)
        Goal (m).
    max_speed, max_accel, max_yaw_rate : float
        Limits (m/s, m/s^2, rad/s).

    Returns
    -------
    float
        The speed (m/s), at most ``max_speed``.

    Examples
    --------
    >>> import numpy as np
    >>> round(arrive_speed(np.zeros(3), np.array([2.0, 0.0]), 1.0, 0.2, 0.7), 4)  # sqrt(0.8)
    0.8944
    """
    d = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
    return min(math.sqrt(2.0 * max_accel * d), pass_speed(pose, goal, max_speed, max_yaw_rate))


def pass_speed(pose: np.ndarray, goal: np.ndarray, max_speed: float,
               max_yaw_rate: float) -> float:
    """Fastest speed from which the robot can still pass through ``goal`` (not stop there).

    The turning limit of :func:`arrive_speed` alone: faster than ``max_yaw_rate * R``, R the
    radius of the circle through the goal tangent to the current heading, the robot cannot
    turn tightly enough and would orbit the goal. The preferred speed towards an intermediate
    sub-goal (a robot rewarded for max_speed whatever its heading circles sub-goals that lie
    to its side).

    Examples
    --------
    >>> import numpy as np, math
    >>> round(pass_speed(np.zeros(3), np.array([0.0, 1.0]), 1.0, 0.7), 4)  # R = 0.5 m
    0.35
    >>> pass_speed(np.zeros(3), np.array([5.0, 0.0]), 1.0, 0.7)  # straight ahead
    1.0
    """
    dx, dy = goal[0] - pose[0], goal[1] - pose[1]
    s = abs(math.sin(math.atan2(dy, dx) - pose[2]))
    if s <= 1e-9:
        return max_speed
    return min(max_speed, max_yaw_rate * math.hypot(dx, dy) / (2.0 * s))


@dataclass(frozen=True)
class Evaluation:
    """Why the planner chose what it chose: every sample, trajectory and score.

    Attributes
    ----------
    samples : ndarray, shape (K, 2)
        The sampled commands (v m/s, omega rad/s).
    trajectories : ndarray, shape (K, T, 3)
        Their rollouts (x m, y m, yaw rad).
    scores : dict of str to ndarray
        Each critic's unweighted (K,) score, by critic name.
    cost : ndarray, shape (K,)
        The weighted sum (inf inadmissible).
    admissible : ndarray of bool, shape (K,)
        Finite cost.
    min_clearance : ndarray, shape (K,)
        Minimum footprint clearance along each rollout (m).
    chosen : int
        Index of the chosen sample.
    window : tuple of float
        (v_lo, v_hi, omega_lo, omega_hi) of the dynamic window.
    stopped : bool
        True when nothing was admissible and the planner brakes.
    reason : str
        Why the chosen sample won.
    """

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


@dataclass
class DWAPlanner:
    """The Dynamic Window Approach local planner (a :class:`~groundnav.control.LocalPlanner`).

    The critics and selectors are built once from the objective's preset
    (``OBJECTIVES.get(config.objective)(config)``); ``command`` is pure except for the
    critics' memory (the ROS oscillation flags), which ``reset`` clears.

    Parameters
    ----------
    config : DWAConfig
        Robot model, window settings, objective and gains.

    Attributes
    ----------
    robot : RobotModel
        ``config.robot_model``.
    critics : tuple of Critic
        The preset's critics, in scoring order.
    selectors : tuple of Selector
        The preset's selectors.

    Raises
    ------
    ConfigError
        When ``config`` is not a DWAConfig or the objective's factory returns no valid preset.

    Examples
    --------
    >>> import groundnav as gn
    >>> planner = gn.DWAPlanner(gn.DWAConfig(v_resolution=0.02, yaw_rate_resolution=0.02))
    >>> [c.name for c in planner.critics], [s.name for s in planner.selectors]
    (['to_goal', 'speed', 'obstacle'], ['stuck_turn'])
    >>> twist, ev = planner.command(gn.Pose(0, 0, 0), gn.Twist(0.5, 0.0), (5.0, 0.0),
    ...                             [[2.0, 3.0]])
    >>> ev.trajectories.shape, round(twist.v, 2), ev.reason
    ((24, 30, 3), 0.52, 'best admissible trajectory')
    """

    config: DWAConfig = field(default_factory=DWAConfig)

    def __post_init__(self) -> None:
        if not isinstance(self.config, DWAConfig):
            raise ConfigError(f"config must be a DWAConfig, got {type(self.config).__name__}")
        preset = make_preset(self.config)
        self.robot = self.config.robot_model
        self.critics: tuple[Critic, ...] = tuple(preset.critics)
        self.selectors: tuple[Selector, ...] = tuple(preset.selectors)
        self._steps = n_steps(self.config.window.predict_time, self.config.window.dt)

    def reset(self) -> None:
        """Forget state kept between calls: every critic's ``reset()``."""
        for c in self.critics:
            c.reset()

    def command(
        self,
        pose: Pose,
        twist: Twist,
        goal: tuple[float, float] | np.ndarray,
        obstacles: object,
        path: np.ndarray | None = None,
        *,
        stop_at_goal: bool = False,
        stop_ahead: float | None = None,
        moving: MovingObstacles | None = None,
    ) -> tuple[Twist, Evaluation]:
        """Best velocity command inside the dynamic window and the evaluation behind it.

        Parameters
        ----------
        pose : Pose
            Current pose.
        twist : Twist
            Current velocity (the window is centred on it).
        goal : (x, y)
            The (sub-)goal (m).
        obstacles : PointObstacles, GridObstacles, OccupancyGrid or (N, 2) points
            What the robot knows (converted with
            :func:`~groundnav.control.obstacles.as_obstacles`).
        path : ndarray, shape (N, 2), optional
            The rest of the global path (m), for path-following critics.
        stop_at_goal : bool
            For the final goal, where the run ends: clearance is judged only up to the first
            predicted pose within ``goal_radius`` of the goal (so a goal close to a wall is not
            rejected because the rollout would carry on into the wall after arriving), and the
            "arrive" speed (:func:`arrive_speed`) is preferred.
        stop_ahead : float, optional
            For an intermediate sub-goal: how far beyond it (m, along the path) the robot must
            stop (the final goal). The preferred speed is then also capped by the braking
            limit sqrt(2 max_accel (distance to the sub-goal + stop_ahead)), so the robot
            slows before the final goal comes within reach instead of arriving at full speed
            and orbiting it. None: no stop ahead is known (the classic behaviour).
        moving : MovingObstacles, optional
            Tracked moving discs. Each rollout step is checked against their predicted
            positions at that step's time (:func:`~groundnav.control.obstacles.
            predicted_clearance`, settings ``config.motion_prediction``), and the clearance
            every critic reads is the smaller of the static and the predicted one. With
            ``prediction`` off they are held where they are now. None or empty changes
            nothing.

        Returns
        -------
        (Twist, Evaluation)
            The command and why it was chosen. With nothing admissible the command is the
            strongest deceleration whose stop (that step, then braking at the limits) keeps
            clear (any strongest deceleration when none does), the one whose stop keeps the
            most clearance among ties, and ``evaluation.stopped`` is True.

        Raises
        ------
        ConfigError
            When the pose, twist, goal or path is not finite or out of range (coordinates
            within +-:data:`~groundnav.control.config.MAX_COORD` m, speed within +-MAX_SPEED,
            yaw rate within +-MAX_YAW_RATE), checked before any work.
        """
        _check_state(pose, twist)
        g, p = _check_goal_path(goal, path)
        if stop_ahead is not None and not 0.0 <= stop_ahead <= 4.0 * MAX_COORD:
            raise ConfigError(f"stop_ahead must be a finite distance >= 0 m (or None), "
                              f"got {stop_ahead!r}")
        win, lim = self.config.window, self.robot.limits
        obs = as_obstacles(obstacles)
        state = pose.as_array()
        window = dynamic_window(lim, twist.v, twist.omega, win.dt)
        samples = sample_window(window, win.v_resolution, win.yaw_rate_resolution)
        traj = rollout(state, samples, win.dt, self._steps)
        steps = None
        if stop_at_goal and win.goal_radius > 0:
            steps = arrival_steps(traj, g, win.goal_radius)
        min_clear = trajectory_clearance(obs, traj, self.robot, win.obstacle_range, steps)
        if win.brake_check:
            min_clear = self._braking_clearance(obs, traj, samples, steps, min_clear)
        if self.robot.shape == "rectangle":
            min_clear = np.minimum(min_clear, self._first_step_clearance(obs, state, samples))
        min_clear = min_clear - chord_shortfall(samples[:, 0], win.dt, self.robot)
        min_clear = self._leaving_clearance(obs, state, traj, samples, min_clear)
        static_clear = min_clear
        if moving is not None and len(moving):
            min_clear = np.minimum(min_clear, self._predicted(moving, state, traj, steps))
        if stop_at_goal:
            target = arrive_speed(state, g, lim.max_speed, lim.max_accel, lim.max_yaw_rate)
        else:
            target = pass_speed(state, g, lim.max_speed, lim.max_yaw_rate)
            if stop_ahead is not None:
                to_stop = math.hypot(g[0] - state[0], g[1] - state[1]) + stop_ahead
                target = min(target, math.sqrt(2.0 * lim.max_accel * to_stop))
        ctx = CriticContext(state, g, samples, min_clear, twist=twist, robot=self.robot,
                            obstacles=obs, obstacle_range=win.obstacle_range, path=p,
                            target_speed=target)
        scores = self._score(ctx, traj)
        cost = np.zeros(len(samples))
        for c in self.critics:
            _add_weighted(cost, scores[c.name], float(c.weight))
        admissible = np.isfinite(cost)

        stopped = False
        chosen, reason = -1, "best admissible trajectory"
        if admissible.any():
            chosen, reason = self._select(ctx, cost)
            if win.stop_check:
                chosen, reason = self._first_safe_stop(ctx, obs, traj, steps, cost,
                                                       chosen, reason)
                admissible = np.isfinite(cost)
        if not admissible.any():
            stopped = True
            chosen, reason = self._nothing_admissible(obs, state, traj, samples, steps,
                                                      min_clear, static_clear)
        v, w = samples[chosen]
        cmd = Twist(float(v), float(w))
        for c in self.critics:
            c.debrief(cmd)
        evaluation = Evaluation(samples, traj, scores, cost, admissible, min_clear, chosen,
                                window, stopped, reason)
        return cmd, evaluation

    def _first_step_clearance(self, obs: Any, state: np.ndarray,
                              samples: np.ndarray) -> np.ndarray:
        """(K,) clearance bound of a rectangle over the step it will drive next.

        Rollouts are checked at their poses, and a rectangle's corners sweep outside both ends
        of a step while it turns. Over the next step (turn by omega dt in place, then drive
        |v| dt along the new heading: :meth:`~groundnav.robot.RobotModel.step`) the footprint is
        checked at ``FIRST_STEP_SUBSTEPS`` headings of the turn and as many points of the drive,
        less 2 R sin(|omega| dt / (4 m)) (R the circumradius: no corner moves farther than that
        from the nearest checked heading). The drive needs nothing more: a rectangle moved along
        its own axis by no more than its length sweeps exactly the union of its two ends.
        """
        m = FIRST_STEP_SUBSTEPS
        dt = self.config.window.dt
        x0, y0, yaw0 = (float(c) for c in state[:3])
        frac = np.arange(1, m + 1) / m
        yaw = yaw0 + samples[:, 1:2] * dt * frac[None, :]  # (K, m) headings of the turn
        end = yaw[:, -1:]
        d = samples[:, 0:1] * dt * frac[None, :]  # (K, m) distances along the new heading
        turn = np.stack([np.full_like(yaw, x0), np.full_like(yaw, y0), yaw], axis=-1)
        drive = np.stack([x0 + d * np.cos(end), y0 + d * np.sin(end),
                          np.broadcast_to(end, d.shape)], axis=-1)
        poses = np.concatenate([turn, drive], axis=1)
        clear = trajectory_clearance(obs, poses, self.robot, self.config.window.obstacle_range)
        sweep = 2.0 * self.robot.footprint_radius * np.sin(np.abs(samples[:, 1]) * dt / (4 * m))
        return clear - sweep

    def _leaving_clearance(self, obs: Any, state: np.ndarray, traj: np.ndarray,
                           samples: np.ndarray, min_clear: np.ndarray) -> np.ndarray:
        """``min_clear`` lowered for the samples whose next step touches an obstacle the disc
        robot is already almost touching.

        The rollout's clearance is taken at its poses, the first a step ahead, and the bound
        for the motion in between (:func:`chord_shortfall`) assumes that clearance at both
        ends of the chord; the start of the first chord is the current pose, which the rollout
        does not contain. Within the shortfall of a point (a graze at ``safety_margin`` 0) a
        step whose end is clear can pass through it. For those samples (and only those: the
        cheap test is that the current clearance is within the shortfall) the step is checked
        exactly, the disc's centre moving along the chord (turn, then drive straight), and a
        sample that touches is made inadmissible. Nothing else changes.
        """
        if self.robot.shape != "circle" or not isinstance(obs, PointObstacles) or not len(obs):
            return min_clear
        win, r = self.config.window, self.robot.radius
        gap = chord_shortfall(samples[:, 0], win.dt, self.robot)
        here = float(obs.clearance(state[None, :3], self.robot, win.obstacle_range)[0])
        near = np.flatnonzero(here - gap <= 0)
        if near.size == 0:
            return min_clear
        a = state[:2]
        reach = here + r + obs.radius + float(np.abs(samples[near, 0]).max()) * win.dt + 1e-6
        pts = obs.points[np.hypot(*(obs.points - a).T) <= reach]
        if len(pts) == 0:
            return min_clear
        ab = traj[near, 0, :2] - a  # (n, 2) chords
        ap = pts - a  # (m, 2)
        t = np.clip((ab @ ap.T) / np.maximum((ab * ab).sum(1), 1e-300)[:, None], 0.0, 1.0)
        foot = a + t[:, :, None] * ab[:, None, :]  # (n, m, 2) nearest chord points
        exact = np.hypot(*(pts[None] - foot).transpose(2, 0, 1)).min(axis=1) - r - obs.radius
        out = min_clear.copy()
        touch = exact <= 0
        out[near[touch]] = np.minimum(out[near[touch]], exact[touch])
        return out

    def _braking_clearance(self, obs: Any, traj: np.ndarray, samples: np.ndarray,
                           steps: np.ndarray | None, min_clear: np.ndarray) -> np.ndarray:
        """``min_clear`` lowered to the clearance of braking to a stop after each rollout
        (``WindowSettings.brake_check``); rollouts that arrive at the final goal stop there."""
        lim = self.robot.limits
        tail = braking_tail(traj, samples, self.config.window.dt, lim.max_accel,
                            lim.max_delta_yaw_rate)
        tail_clear = trajectory_clearance(obs, tail, self.robot, self.config.window.obstacle_range)
        if steps is not None:
            tail_clear = np.where(steps < traj.shape[1], np.inf, tail_clear)
        return np.minimum(min_clear, tail_clear)
    def _nothing_admissible(self, obs: Any, state: np.ndarray, traj: np.ndarray,
                            samples: np.ndarray, steps: np.ndarray | None,
                            min_clear: np.ndarray, static_clear: np.ndarray) -> tuple[int, str]:
        """The sample to command when none is admissible, and why: an evasion when only the
        moving obstacles' predictions rule everything out, else the safest stop."""
        margin = self.config.window.safety_margin
        if static_clear is not min_clear and (free := static_clear > margin).any():
            # braking in the movers' way lets them run into the robot: take the statically
            # safe motion that keeps the most predicted clearance (evasion)
            chosen = int(np.flatnonzero(free)[np.argmax(min_clear[free])])
            return chosen, (
                "no admissible trajectory against the predicted moving obstacles: evading "
                f"(v={samples[chosen, 0]:.3g} m/s, omega={samples[chosen, 1]:.3g} rad/s, "
                f"predicted clearance {min_clear[chosen]:.3g} m)")
        stop_clear = self._stop_clearance(obs, state, traj, samples, steps)
        if np.isfinite(stop_clear).any():
            # the stop itself, not the held arc, is what must keep clear
            chosen = self._safest_stop(samples, stop_clear, margin)
        else:
            chosen = self._safest_stop(samples, min_clear)
        return chosen, (
            "no admissible trajectory: commanding the strongest deceleration "
            f"(v={samples[chosen, 0]:.3g} m/s, omega={samples[chosen, 1]:.3g} rad/s) with "
            f"the most clearance ({min_clear[chosen]:.3g} m)")

    def _select(self, ctx: CriticContext, cost: np.ndarray) -> tuple[int, str]:
        """The argmin of ``cost`` as the selectors revise it, and why."""
        chosen, reason = int(np.argmin(cost)), "best admissible trajectory"
        for s in self.selectors:
            revised = s.select(ctx, cost, chosen)
            if revised is not None:
                chosen, reason = revised
        return chosen, reason

    def _first_safe_stop(self, ctx: CriticContext, obs: Any, traj: np.ndarray,
                         steps: np.ndarray | None, cost: np.ndarray, chosen: int,
                         reason: str) -> tuple[int, str]:
        """The choice once every sample whose stop would not keep clear
        (``WindowSettings.stop_check``) is inadmissible; ``cost`` is set to inf for those.

        Checked lazily, cheapest first: the choice and the next :data:`STOP_BATCH` by cost in
        one vectorised call, again after dropping the unsafe ones, until the selectors' choice
        is a checked safe stop or nothing admissible is left. The result is that of checking
        every sample (the stop check only removes samples), at the cost of a few.
        """
        state, samples, margin = ctx.pose, ctx.samples, self.config.window.safety_margin
        safe = np.zeros(len(samples), dtype=bool)
        while np.isfinite(cost[chosen]):
            if safe[chosen]:
                return chosen, reason
            order = np.argsort(cost, kind="stable")
            todo = order[np.isfinite(cost[order]) & ~safe[order]][:STOP_BATCH]
            todo = np.union1d(todo, [chosen])
            part = None if steps is None else steps[todo]
            clear = self._stop_clearance(obs, state, traj[todo], samples[todo], part)
            ok = clear > margin
            safe[todo[ok]] = True
            cost[todo[~ok]] = np.inf
            if not np.isfinite(cost).any():
                break
            chosen, reason = self._select(ctx, cost)
        return chosen, reason

    def _stop_clearance(self, obs: Any, state: np.ndarray, traj: np.ndarray,
                        samples: np.ndarray, steps: np.ndarray | None = None) -> np.ndarray:
        """(K,) clearance of stopping from each sample: its first step (as checked in
        ``min_clear``) and then braking to a standstill, the better of two ways: along its
        arc, speed and yaw rate falling by one factor as fast as the tighter limit allows (Fox
        et al. 1997 brake along the curvature; it stays on the rollout's arc), or each at its
        own limit (the path straightens as the turn stops first;
        :func:`~groundnav.control.window.braking_tail`). The sample that continues either is
        in the next window, so the fallback of a robot that ran out of admissible motions can
        follow a stop already checked.
        A rollout that arrives at the final goal (``steps``, as for ``brake_check``) needs no
        stop: the run ends there, and its clear arc up to the arrival is the way out.

        Skipped (all ``inf``) when no footprint point can come within the current clearance:
        braking from at most the fastest sample takes at most T = max(v / max_accel,
        w / max_delta_yaw_rate) either way, travelling at most v T / 2 plus a step and turning
        w T / 2 plus a step, which moves no point farther than that distance plus the
        circumradius times the angle.
        """
        lim, dt = self.robot.limits, self.config.window.dt
        v = float(np.abs(samples[:, 0]).max(initial=0.0))
        w = float(np.abs(samples[:, 1]).max(initial=0.0))
        brake = max(v / lim.max_accel, w / lim.max_delta_yaw_rate)
        travel = v * dt + 0.5 * v * brake
        turn = w * dt + 0.5 * w * brake
        here = float(trajectory_clearance(obs, state[None, None, :3], self.robot,
                                          self.config.window.obstacle_range)[0])
        if here - travel - self.robot.footprint_radius * turn > self.config.window.safety_margin:
            return np.full(len(samples), np.inf)
        rect = self.robot.shape == "rectangle"
        m = STOP_TURN_SUBSTEPS if rect else 0
        # either stop will do: along the arc, or braking speed and yaw rate each at its limit
        # (which straightens the path), whichever keeps more clearance
        tail_clear = np.maximum(*(trajectory_clearance(
            obs, braking_tail(traj[:, :1], samples, dt, lim.max_accel, lim.max_delta_yaw_rate,
                              m, keep_curvature=keep), self.robot,
            self.config.window.obstacle_range) for keep in (True, False)))
        if rect:  # no corner moves farther than this from the nearest sampled heading
            sweep = np.abs(samples[:, 1]) * dt / (4 * m)
            tail_clear = tail_clear - 2.0 * self.robot.footprint_radius * np.sin(sweep)
        else:
            tail_clear = tail_clear - chord_shortfall(samples[:, 0], dt, self.robot)
        if steps is not None:
            tail_clear = np.where(steps < traj.shape[1], np.inf, tail_clear)
        # the first step: its chord from here (both ends) for a disc, densely for a rectangle
        first_clear = np.minimum(here, trajectory_clearance(
            obs, traj[:, :1], self.robot, self.config.window.obstacle_range))
        if rect:
            first_clear = np.minimum(first_clear,
                                     self._first_step_clearance(obs, state, samples))
        else:
            first_clear = first_clear - chord_shortfall(samples[:, 0], dt, self.robot)
        return np.minimum(tail_clear, first_clear)

    def _predicted(self, moving: MovingObstacles, state: np.ndarray, traj: np.ndarray,
                   steps: np.ndarray | None) -> np.ndarray:
        """(K,) clearance of the rollouts against the moving discs (see ``command``)."""
        if not isinstance(moving, MovingObstacles):
            raise ConfigError(f"moving must be MovingObstacles or None, got "
                              f"{type(moving).__name__}")
        pred = self.config.motion_prediction
        return predicted_clearance(moving, state, traj, self.robot, self.config.window.dt,
                                   pred.prediction_horizon, pred.prediction_inflation_rate,
                                   steps, predict=pred.prediction)

    def _score(self, ctx: CriticContext, traj: np.ndarray) -> dict[str, np.ndarray]:
        """Every critic's (K,) score: prepare all, hard critics first; when nothing passes
        them, reset, prepare and score the relaxable ones again; then the others."""
        for c in self.critics:
            c.prepare(ctx)
        hard = [c for c in self.critics if c.hard]
        scores = {c.name: c.score(traj) for c in hard}
        feasible = np.ones(len(ctx.samples), dtype=bool)
        for s in scores.values():
            feasible &= np.isfinite(s)
        relaxable = [c for c in hard if c.relaxable]
        if not feasible.any() and relaxable:
            for c in relaxable:
                c.reset()
                c.prepare(ctx)
                scores[c.name] = c.score(traj)
        for c in self.critics:
            if not c.hard:
                scores[c.name] = c.score(traj)
        return scores

    def _safest_stop(self, samples: np.ndarray, clear: np.ndarray,
                     margin: float | None = None) -> int:
        """The strongest deceleration of both v and omega (the sample from which the robot
        stops soonest: a fast turn in place sweeps a rectangle's corners into obstacles too),
        with the most clearance among ties.

        With ``margin`` (``clear`` then being the clearance of stopping,
        :meth:`_stop_clearance`): among the samples whose stop keeps more than ``margin``, if
        any (when none does, braking hardest at least hits slowest).
        """
        lim = self.robot.limits
        stop_time = np.maximum(np.abs(samples[:, 0]) / lim.max_accel,
                               np.abs(samples[:, 1]) / lim.max_delta_yaw_rate)
        pool = np.arange(len(samples))
        if margin is not None and (clear > margin).any():
            pool = np.flatnonzero(clear > margin)
        slowest = pool[stop_time[pool] <= stop_time[pool].min() + 1e-9]
        return int(slowest[np.argmax(clear[slowest])])


def _check_state(pose: Pose, twist: Twist) -> None:
    """One-line ConfigError unless pose and twist are finite and in range (scalar checks only:
    this runs every control step; ``not (a <= b)`` also catches NaN)."""
    if not isinstance(pose, Pose):
        raise ConfigError(f"pose must be a Pose, got {type(pose).__name__}")
    if not isinstance(twist, Twist):
        raise ConfigError(f"twist must be a Twist, got {type(twist).__name__}")
    for name, value, bound, unit in (("pose.x", pose.x, MAX_COORD, "m"),
                                     ("pose.y", pose.y, MAX_COORD, "m"),
                                     ("twist.v", twist.v, MAX_SPEED, "m/s"),
                                     ("twist.omega", twist.omega, MAX_YAW_RATE, "rad/s")):
        if not -bound <= value <= bound:
            raise ConfigError(f"{name} must be a finite number within +-{bound:g} {unit}, "
                              f"got {value!r}")
    if not math.isfinite(pose.yaw):
        raise ConfigError(f"pose.yaw must be a finite angle (rad), got {pose.yaw!r}")


def _check_goal_path(goal: object, path: object) -> tuple[np.ndarray, np.ndarray | None]:
    """The goal as a (2,) array and the path as (N, 2), or a one-line ConfigError unless every
    coordinate is finite and within +-MAX_COORD m."""
    try:
        g = np.asarray(goal, dtype=float).reshape(-1)[:2]  # (x, y, yaw) goals: yaw unused
    except (TypeError, ValueError):
        g = np.zeros(0)
    if g.shape != (2,) or not (abs(g[0]) <= MAX_COORD and abs(g[1]) <= MAX_COORD):
        raise ConfigError(f"goal must be a finite (x, y) within +-{MAX_COORD:g} m, "
                          f"got {reprlib.repr(goal)}")
    if path is None:
        return g, None
    try:
        p = np.asarray(path, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        raise ConfigError(f"path must be (N, 2) points (m), got {reprlib.repr(path)}") from None
    if p.size and not (np.abs(p).max() <= MAX_COORD):
        raise ConfigError(f"path must contain finite (x, y) points within +-{MAX_COORD:g} m, "
                          f"got {reprlib.repr(p[~(np.abs(p) <= MAX_COORD).all(axis=1)][0])}")
    return g, p


def dwa_config(scenario: Scenario) -> DWAConfig:
    """The DWA configuration a scenario describes.

    Limits and footprint come from ``robot``, the window settings and the classic gains from
    ``local_planner``, ``goal_radius`` from the navigation tolerances; ``local_planner.params``
    passes further flat DWAConfig names (:data:`~groundnav.control.config.FLAT_NAMES`, e.g.
    ``safety_margin``, ``heading_gain``, ``path_distance_bias``).

    Raises
    ------
    ConfigError
        When ``params`` has a key that is not a flat DWAConfig name, or a value is invalid.

    Examples
    --------
    >>> import groundnav as gn
    >>> cfg = dwa_config(gn.get_scenario("dwa-field"))
    >>> cfg.objective, cfg.window.predict_time, cfg.robot_model.radius
    ('pythonrobotics', 3.0, 1.0)
    """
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
        stop_check=lp.stop_check,
        # a trajectory through the (sub-)goal counts as aiming at it (see critics._heading_cost)
        goal_radius=min(scenario.navigation.subgoal_tolerance, scenario.navigation.goal_tolerance),
    )
    unknown = sorted(set(lp.params) - set(FLAT_NAMES))
    if unknown:
        raise ConfigError(
            f"local_planner.params has unknown key(s) {unknown}; valid keys are the DWAConfig "
            f"fields: {sorted(FLAT_NAMES)}"
        )
    kwargs.update(lp.params)
    return DWAConfig(**kwargs)


def from_scenario(scenario: Scenario) -> DWAPlanner:
    """The DWA local planner a scenario describes (the ``"dwa"`` controller factory).

    Examples
    --------
    >>> import groundnav as gn
    >>> from_scenario(gn.get_scenario("dwa-field")).config.objective
    'pythonrobotics'
    """
    return DWAPlanner(dwa_config(scenario))
