"""Trajectory critics and selectors: each critic scores all K rolled-out samples at once.

Lifecycle (the design of ROS 2 Navigation's DWB ``dwb_core::TrajectoryCritic``,
nav2_dwb_controller/dwb_core/include/dwb_core/trajectory_critic.hpp; re-implemented, not
copied): once per control step the planner calls every critic's ``prepare(context)`` (shared
work, e.g. Fox's free distance), then ``score(trajectories)`` ((K,) costs, lower is better,
``inf`` inadmissible), and after choosing ``debrief(chosen)`` with the chosen command (stateful
critics such as the oscillation memory update here); ``reset()`` forgets memory. DWB scores one
trajectory per call; here every call is vectorised over the K samples.

*Hard* critics only reject (0 or inf); a hard critic that is ``relaxable`` is reset and scored
again when nothing is admissible (ROS clears its oscillation flags that way). A *selector*
may change the choice after the argmin (PythonRobotics' stuck fix).

Sources (paraphrased, no code copied):

- PythonRobotics ``dynamic_window_approach.py`` (A. Sakai): goal-heading, speed and obstacle
  costs of the final pose / whole trajectory, and the turn-in-place fix when stuck.
- D. Fox, W. Burgard, S. Thrun, "The Dynamic Window Approach to Collision Avoidance", IEEE
  Robotics & Automation Magazine 4(1), 1997: admissible velocities v <= sqrt(2 dist vb) and
  omega <= sqrt(2 dist omegab); objective heading + dist + velocity, each normalised to [0, 1].
- ROS ``dwa_local_planner`` / ``base_local_planner`` (wiki.ros.org/dwa_local_planner): cost =
  path_distance_bias * endpoint distance to the path + goal_distance_bias * endpoint distance to
  the local goal + occdist_scale * maximum obstacle cost (0-254) along the trajectory, plus the
  forward-point alignment critics (``forward_point_distance``) and oscillation suppression.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from groundnav.control.obstacles import PointObstacles
from groundnav.control.polyline import point_to_polyline_distance
from groundnav.errors import GroundnavError
from groundnav.geometry import Twist, wrap_angle
from groundnav.robot import RobotModel

LETHAL_COST = 252.0


@dataclass
class CriticContext:
    """What one control step knows; handed to every critic's ``prepare``.

    Parameters
    ----------
    pose : ndarray, shape (3,)
        Robot pose (x m, y m, yaw rad).
    goal : ndarray, shape (2,)
        Current (sub-)goal (m).
    samples : ndarray, shape (K, 2)
        The sampled commands (v m/s, omega rad/s), one per trajectory.
    min_clearance : ndarray, shape (K,)
        Minimum footprint clearance along each trajectory (m; <= 0 collides).
    twist : Twist
        The current velocity.
    robot : RobotModel
        Footprint and kinematic limits.
    obstacles : object, optional
        What the robot knows (:class:`~groundnav.control.obstacles.PointObstacles` or
        :class:`~groundnav.control.obstacles.GridObstacles`): anything with
        ``clearance(poses, robot, max_range)``.
    obstacle_range : float
        Obstacles beyond this distance from a pose are ignored (m).
    path : ndarray, shape (N, 2), optional
        The rest of the global path (m).
    target_speed : float, optional
        Preferred speed when the planner should stop at the goal (m/s).
    """

    pose: np.ndarray
    goal: np.ndarray
    samples: np.ndarray
    min_clearance: np.ndarray
    twist: Twist = field(default_factory=Twist)
    robot: RobotModel = field(default_factory=RobotModel)
    obstacles: Any = None
    obstacle_range: float = math.inf
    path: np.ndarray | None = None
    target_speed: float | None = None


@runtime_checkable
class Critic(Protocol):
    """A named, weighted, vectorised trajectory score with DWB's lifecycle.

    ``weight`` multiplies the score in the planner's sum; ``hard`` critics only reject (0 or
    inf); ``relaxable`` hard critics are reset and scored again when nothing is admissible.
    """

    name: str
    weight: float
    hard: bool
    relaxable: bool

    def prepare(self, context: CriticContext) -> None:
        """Read this control step's context before scoring (state, goal, samples, ...)."""
        ...

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        """(K,) costs of (K, T, 3) trajectories: lower is better, ``inf`` inadmissible."""
        ...

    def debrief(self, chosen: Twist) -> None:
        """Learn from the command the planner chose (memory for the next step)."""
        ...

    def reset(self) -> None:
        """Forget the memory (a new run, or a relaxation when nothing is feasible)."""
        ...


@runtime_checkable
class Selector(Protocol):
    """A rule applied after the argmin: return ``(index, reason)`` to change the choice, or
    None to keep it. ``cost`` is the (K,) total (inf inadmissible)."""

    name: str

    def select(
        self, context: CriticContext, cost: np.ndarray, chosen: int
    ) -> tuple[int, str] | None:
        """The sample to take instead of ``chosen`` and why, or None to keep it."""
        ...


class BaseCritic:
    """Default lifecycle: ``prepare`` keeps the context, ``debrief`` and ``reset`` do nothing.

    Subclasses implement ``score(trajectories)`` and read the step's data from
    :attr:`context`; they hold state, so they must not be frozen dataclasses. ``hard`` and
    ``relaxable`` are class attributes (False here).
    """

    hard: ClassVar[bool] = False
    relaxable: ClassVar[bool] = False
    _context: CriticContext | None = None

    def prepare(self, context: CriticContext) -> None:
        """Keep ``context`` for the following ``score`` calls."""
        self._context = context

    @property
    def context(self) -> CriticContext:
        """The context of the last ``prepare``.

        Raises
        ------
        GroundnavError
            When ``prepare`` has not been called yet.
        """
        if self._context is None:
            name = getattr(self, "name", type(self).__name__)
            raise GroundnavError(f"critic {name!r}: score() called before prepare()")
        return self._context

    def debrief(self, chosen: Twist) -> None:
        """Nothing to remember."""

    def reset(self) -> None:
        """Nothing to forget."""


def _goal_angle(poses: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """|angle| between each pose's heading and the direction from its position to the goal."""
    bearing = np.arctan2(goal[1] - poses[:, 1], goal[0] - poses[:, 0])
    return np.abs(wrap_angle(bearing - poses[:, 2]))


def _heading_cost(trajectories: np.ndarray, goal: np.ndarray, reach_radius: float,
                  beyond: np.ndarray | None = None) -> np.ndarray:
    """Goal angle at the final pose; 0 for trajectories that pass within ``reach_radius`` of the
    goal (they get there within the horizon, so where they point afterwards does not matter),
    or, with ``beyond`` (a point of the path past an intermediate sub-goal), their final pose's
    angle to that point.

    Without the reach radius, a goal closer than the horizon's reach makes every trajectory
    that drives through it score badly (its end pose has the goal behind it) and DWA orbits the
    goal. For an intermediate sub-goal a score of 0 is wrong the other way: when the sub-goal
    is near, every rollout passes through it, the heading term says nothing, and the other
    terms (free space) turn the robot away from the path at full speed; where it heads after
    passing is exactly what matters there.
    """
    ang = _goal_angle(trajectories[:, -1, :], goal)
    if reach_radius <= 0:
        return ang
    d2 = (trajectories[:, :, 0] - goal[0]) ** 2 + (trajectories[:, :, 1] - goal[1]) ** 2
    through = 0.0 if beyond is None else _goal_angle(trajectories[:, -1, :], beyond)
    return np.where(d2.min(axis=1) <= reach_radius**2, through, ang)


@dataclass
class ToGoalHeadingCritic(BaseCritic):
    """PythonRobotics ``calc_to_goal_cost``: |angle| (rad) between the final heading and the
    direction to the goal.

    Parameters
    ----------
    weight : float
        Gain (cost per rad).
    reach_radius : float
        Trajectories passing within this of the goal score 0 (m); 0 keeps the original.
    name : str
        Key of the score in the evaluation.

    Examples
    --------
    >>> import numpy as np
    >>> traj = np.array([[[0.5, 0.0, 0.0], [1.0, 0.0, 0.0]]])  # ends at (1, 0) facing +x
    >>> critic = ToGoalHeadingCritic()
    >>> critic.prepare(CriticContext(np.zeros(3), np.array([1.0, 2.0]), np.zeros((1, 2)),
    ...                              np.ones(1)))
    >>> float(critic.score(traj)[0]) == np.pi / 2  # the goal is straight to its left
    True
    """

    weight: float = 0.15
    reach_radius: float = 0.0
    name: str = "to_goal"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        return _heading_cost(trajectories, self.context.goal, self.reach_radius)


@dataclass
class SpeedCritic(BaseCritic):
    """PythonRobotics speed cost: ``max_speed - v`` of the sample (m/s).

    When the planner gives a preferred speed ``context.target_speed`` the cost is instead
    ``|target - v|``: the "arrive" speed for the goal where the run ends (the fastest speed
    from which the robot can still stop there), the "pass" speed for an intermediate sub-goal
    (the fastest from which it can still turn through it). This keeps a sluggish robot from
    orbiting a (sub-)goal it reaches too fast: rewarded for max_speed whatever its heading,
    it circles any sub-goal inside its turning circle.

    Parameters
    ----------
    weight : float
        Gain (cost per m/s).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 1.0
    name: str = "speed"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.context
        if ctx.target_speed is None:
            return ctx.robot.limits.max_speed - ctx.samples[:, 0]
        return np.abs(ctx.target_speed - ctx.samples[:, 0])


@dataclass
class ObstacleCritic(BaseCritic):
    """``1 / (min clearance + offset)`` (1/m) along the trajectory, the clearance capped at the
    context's ``obstacle_range``; inf when the clearance is at most ``safety_margin``.

    With ``offset`` = robot radius this is PythonRobotics' 1 / (minimum centre distance) for a
    circular robot among points (the preset uses the footprint radius); ``offset=0`` gives the
    plain 1 / clearance, which repels much harder close to obstacles.

    Parameters
    ----------
    weight : float
        Gain (cost per 1/m).
    safety_margin : float
        Clearance at or below which a trajectory is rejected (m).
    offset : float
        Added to the clearance before inverting (m).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 1.0
    safety_margin: float = 0.0
    offset: float = 0.0
    name: str = "obstacle"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        clear = self.context.min_clearance
        # beyond obstacle_range the clearance is not measured (inf): count it as the range, so
        # that the cost does not drop from 1 / range to 0 where a rollout leaves the range
        c = np.minimum(clear, self.context.obstacle_range) + self.offset
        with np.errstate(divide="ignore"):
            out = 1.0 / np.where(c > 0, c, 1.0)
        return np.where(clear > self.safety_margin, out, np.inf)


def free_arc_distance(
    pose: np.ndarray,
    samples: np.ndarray,
    obstacles: Any,
    robot: RobotModel,
    cap: float,
    margin: float = 0.0,
    max_range: float = math.inf,
) -> np.ndarray:
    """Fox et al.'s dist(v, omega): how far the footprint can move along each sample's arc.

    The arc has curvature omega / v (driven backwards for v < 0); it is sampled every
    footprint_radius / 4 m (the spacing the simulator checks at), and the distance is that of
    the last sample before the clearance drops to ``margin`` (conservative). A pure rotation
    (v = 0) does not translate: its distance is ``cap`` (the rollout check still rejects a
    turning rectangle that would hit something).

    Parameters
    ----------
    pose : ndarray, shape (3,)
        Start pose (x m, y m, yaw rad).
    samples : ndarray, shape (K, 2)
        Commands (v m/s, omega rad/s).
    obstacles : object
        Anything with ``clearance(poses, robot, max_range)``.
    robot : RobotModel
        The footprint.
    cap : float
        Largest distance reported (m).
    margin : float
        Clearance counted as touching (m).
    max_range : float
        Obstacle search range per pose (m).

    Returns
    -------
    ndarray, shape (K,)
        Free distance (m), in [0, cap].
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
    first = None
    if isinstance(obstacles, PointObstacles):  # compiled: bucketed, stops at the first hit
        first = obstacles.first_hits(x0 + sign * dx, y0 + sign * dy, robot, margin, max_range)
    if first is None:
        poses = np.stack([x0 + sign * dx, y0 + sign * dy, th], axis=-1)  # (K, M, 3)
        clear = obstacles.clearance(poses.reshape(-1, 3), robot, max_range)
        hit = clear.reshape(len(samples), m) <= margin
        first = np.where(hit.any(axis=1), hit.argmax(axis=1), m)  # first colliding sample
    dist = np.minimum(first * ds, cap)
    return np.where(np.abs(samples[:, 0]) > 1e-12, dist, cap)


@dataclass
class FoxAdmissibilityCritic(BaseCritic):
    """Fox et al. admissible velocities: |v| <= sqrt(2 d vb) and |omega| <= sqrt(2 d wb).

    ``prepare`` computes ``d``, the paper's dist(v, omega): the free distance along each
    sample's curvature (:func:`free_arc_distance`, capped at ``cap``). Rollouts whose
    clearance drops to ``safety_margin`` within the horizon are rejected too, so the chosen
    trajectory is always collision-free over predict_time.

    Parameters
    ----------
    brake_decel : float
        vb (m/s^2).
    brake_yaw_decel : float
        omega_b (rad/s^2).
    safety_margin : float
        Clearance counted as touching (m).
    cap : float
        Largest free distance considered (m).
    weight : float
        Multiplies 0 or inf (no effect on admissible samples).
    name : str
        Key of the score in the evaluation.

    Attributes
    ----------
    free_distance : ndarray, shape (K,)
        dist(v, omega) of the last ``prepare`` (m).

    Examples
    --------
    A 0.5 m disc facing a point 2.5 m ahead touches it after 2 m; the last free arc sample
    (every 0.125 m) is at 1.875 m, so with vb = 0.2 m/s^2 it may drive at most
    sqrt(2 * 1.875 * 0.2) = 0.87 m/s.

    >>> import numpy as np
    >>> from groundnav.control.obstacles import PointObstacles
    >>> from groundnav.robot import RobotModel
    >>> samples = np.array([[0.8, 0.0], [1.0, 0.0]])
    >>> ctx = CriticContext(np.zeros(3), np.array([5.0, 0.0]), samples, np.ones(2),
    ...                     robot=RobotModel(radius=0.5),
    ...                     obstacles=PointObstacles(np.array([[2.5, 0.0]])))
    >>> critic = FoxAdmissibilityCritic(brake_decel=0.2, brake_yaw_decel=1.0)
    >>> critic.prepare(ctx)
    >>> critic.free_distance.tolist(), critic.score(np.zeros((2, 1, 3))).tolist()
    ([1.875, 1.875], [0.0, inf])
    """

    brake_decel: float
    brake_yaw_decel: float
    safety_margin: float = 0.0
    cap: float = 3.0
    weight: float = 1.0
    name: str = "fox_admissible"
    hard: ClassVar[bool] = True
    free_distance: np.ndarray | None = field(default=None, init=False, repr=False,
                                             compare=False)

    def prepare(self, context: CriticContext) -> None:
        super().prepare(context)
        self.free_distance = free_arc_distance(
            context.pose, context.samples, context.obstacles, context.robot, self.cap,
            self.safety_margin, context.obstacle_range,
        )

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.context
        d = self.free_distance
        v_ok = np.abs(ctx.samples[:, 0]) <= np.sqrt(2.0 * d * self.brake_decel) + 1e-12
        w_ok = np.abs(ctx.samples[:, 1]) <= np.sqrt(2.0 * d * self.brake_yaw_decel) + 1e-12
        ok = v_ok & w_ok & (ctx.min_clearance > self.safety_margin)
        return np.where(ok, 0.0, np.inf)


@dataclass
class FoxHeadingCritic(BaseCritic):
    """Fox heading term as a cost: |goal angle| / pi at the predicted final pose, in [0, 1].

    Parameters
    ----------
    weight : float
        Gain alpha (dimensionless).
    reach_radius : float
        Trajectories passing within this of the goal (m) score 0 when it is the final goal, as
        in :class:`ToGoalHeadingCritic`; when it is an intermediate sub-goal (``context.path``
        goes on past it) they score their final pose's angle to the path point ``carrot`` m
        past the sub-goal (:func:`path_point_beyond`): a robot that passes a sub-goal should
        head on along the path. (PythonRobotics' ``to_goal`` keeps the plain rule: the golden
        traces of subgoal-12x12 pin it.)
    carrot : float
        How far past an intermediate sub-goal (m, along the path) that point lies; the preset
        uses the fastest rollout's reach, max_speed * predict_time (as the ROS local goal).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 0.15
    reach_radius: float = 0.0
    carrot: float = 3.0
    name: str = "fox_heading"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.context
        beyond = path_point_beyond(ctx.path, ctx.goal, self.carrot)
        return _heading_cost(trajectories, ctx.goal, self.reach_radius, beyond) / math.pi


def path_point_beyond(path: np.ndarray | None, subgoal: np.ndarray,
                      distance: float) -> np.ndarray | None:
    """The point of the path ``distance`` m (along it) past the vertex nearest the intermediate
    ``subgoal``, or the path's end when it is shorter; None without a path, when the sub-goal
    is the path's end (the final goal) or ``distance`` is 0.

    Examples
    --------
    >>> path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 2.0], [1.0, 3.0]])
    >>> path_point_beyond(path, np.array([1.0, 0.0]), 2.0).tolist()  # the path turns north
    [1.0, 2.0]
    >>> path_point_beyond(path, np.array([1.0, 3.0]), 2.0) is None  # the final goal
    True
    """
    if (path is None or len(path) < 2 or distance <= 0
            or math.hypot(path[-1, 0] - subgoal[0], path[-1, 1] - subgoal[1]) <= 1e-9):
        return None
    return _point_along(path, subgoal, distance - 1e-9)


def _point_along(path: np.ndarray, near: np.ndarray, distance: float) -> np.ndarray | None:
    """The path point ``distance`` m (along the path) beyond the vertex nearest ``near``, or the
    path's end when it is shorter; None when that vertex is the path's last."""
    i0 = int(np.argmin(np.hypot(*(path - near).T)))
    along = np.cumsum(np.hypot(*np.diff(path[i0:], axis=0).T))
    if along.size == 0:
        return None
    return path[min(i0 + int(np.searchsorted(along, distance)) + 1, len(path) - 1)]


@dataclass
class FoxDistanceCritic(BaseCritic):
    """Fox dist term as a cost: ``1 - min(c, cap) / cap`` in [0, 1], ``c`` the minimum
    footprint clearance (m) along the rollout arc; the cap (m) plays the paper's 'large
    constant' when nothing is near. (The paper's dist is the free distance along the
    curvature; as an objective term that lets the robot graze obstacles it moves parallel to,
    so the clearance is used here and the free distance only for admissibility.)

    Parameters
    ----------
    weight : float
        Gain beta (dimensionless).
    cap : float
        Clearance at which the term reaches 0 (m).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 0.2
    cap: float = 3.0
    name: str = "fox_distance"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        d = np.maximum(self.context.min_clearance, 0.0)
        return 1.0 - np.minimum(d, self.cap) / self.cap


@dataclass
class FoxVelocityCritic(BaseCritic):
    """Fox velocity term as a cost: ``(max_speed - v) / (max_speed - min_speed)`` in [0, 1],
    with the limits of ``context.robot``; ``|target - v| / (max_speed - min_speed)`` when the
    planner gives a preferred speed ``context.target_speed`` (see :class:`SpeedCritic`).

    Parameters
    ----------
    weight : float
        Gain gamma (dimensionless).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 1.0
    name: str = "fox_velocity"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.context
        lim = ctx.robot.limits
        span = max(lim.max_speed - lim.min_speed, 1e-12)
        if ctx.target_speed is None:
            return (lim.max_speed - ctx.samples[:, 0]) / span
        return np.abs(ctx.target_speed - ctx.samples[:, 0]) / span


def _reference_path(context: CriticContext) -> np.ndarray:
    if context.path is not None and len(context.path) > 0:
        return context.path
    return np.vstack([context.pose[:2], context.goal])


def local_goal(context: CriticContext, lookahead: float | None) -> np.ndarray:
    """ROS's local goal: the point of the path ``lookahead`` m (along the path) beyond the path
    vertex nearest the robot, or the path's end when it is shorter; ``context.goal`` without
    a path or with ``lookahead=None``.

    ROS scores the goal distance against the end of the global plan cropped to the local
    costmap, a few metres ahead. Measured to a sub-goal closer than the horizon's reach, the
    endpoint that lands on the sub-goal wins: the robot creeps at (sub-goal distance) /
    (horizon) m/s, however free the space is.
    """
    path = context.path
    if lookahead is None or path is None or len(path) < 2:
        return context.goal
    point = _point_along(path, context.pose[:2], lookahead)
    return path[-1] if point is None else point


def _forward_points(trajectories: np.ndarray, distance: float) -> np.ndarray:
    end = trajectories[:, -1, :]
    return end[:, :2] + distance * np.column_stack([np.cos(end[:, 2]), np.sin(end[:, 2])])


@dataclass
class PathDistanceCritic(BaseCritic):
    """ROS path cost: distance (m) from the trajectory endpoint to the path (the straight line
    robot -> goal when no path is given).

    Parameters
    ----------
    weight : float
        ``path_distance_bias`` (cost per m).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 32.0
    name: str = "path_distance"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        return point_to_polyline_distance(trajectories[:, -1, :2], _reference_path(self.context))


@dataclass
class GoalDistanceCritic(BaseCritic):
    """ROS goal cost: Euclidean distance (m) from the trajectory endpoint to the goal, or to
    the local goal ``lookahead`` m along the path (:func:`local_goal`).

    Parameters
    ----------
    weight : float
        ``goal_distance_bias`` (cost per m).
    lookahead : float or None
        Distance along the path of the local goal (m); None: the (sub-)goal itself.
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 24.0
    lookahead: float | None = None
    name: str = "goal_distance"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        goal = local_goal(self.context, self.lookahead)
        return np.hypot(*(trajectories[:, -1, :2] - goal).T)


@dataclass
class AlignmentCritic(BaseCritic):
    """ROS alignment cost: path distance (m) of the point ``forward_point_distance`` ahead of
    the endpoint; switched off (0) when the robot is within that distance of the goal, as in
    ROS.

    Parameters
    ----------
    weight : float
        ``path_distance_bias`` (cost per m).
    forward_point_distance : float
        How far ahead of the endpoint the point lies (m).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 32.0
    forward_point_distance: float = 0.325
    name: str = "alignment"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.context
        if np.hypot(*(ctx.pose[:2] - ctx.goal)) <= self.forward_point_distance:
            return np.zeros(len(trajectories))
        fp = _forward_points(trajectories, self.forward_point_distance)
        return point_to_polyline_distance(fp, _reference_path(ctx))


@dataclass
class GoalFrontCritic(BaseCritic):
    """ROS goal-front cost: distance (m) from the point ``forward_point_distance`` ahead of
    the endpoint to the "nose goal": the local goal (``lookahead`` m along the path, as
    :class:`GoalDistanceCritic`) moved ``forward_point_distance`` further on, away from the
    robot.

    ROS's DWAPlanner::updatePlanAndLocalCosts shifts the last pose of the goal-front critic's
    plan that far along the direction robot -> plan end, so the nose is drawn to where it is
    when the centre stands on the goal. Measured to the goal itself, the nose would pull the
    centre to stop ``forward_point_distance`` short of it, and the robot would creep the last
    of its way at (distance left less that) / predict_time m/s.

    Parameters
    ----------
    weight : float
        ``goal_distance_bias`` (cost per m).
    forward_point_distance : float
        How far ahead of the endpoint the point lies (m).
    lookahead : float or None
        Distance along the path of the local goal (m); None: the (sub-)goal itself.
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 24.0
    forward_point_distance: float = 0.325
    lookahead: float | None = None
    name: str = "goal_front"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        fp = _forward_points(trajectories, self.forward_point_distance)
        return np.hypot(*(fp - self.nose_goal()).T)

    def nose_goal(self) -> np.ndarray:
        """The local goal moved ``forward_point_distance`` m on along robot -> local goal
        (not moved when the robot stands on it)."""
        goal = np.asarray(local_goal(self.context, self.lookahead), dtype=float)
        away = goal - self.context.pose[:2]
        d = float(np.hypot(*away))
        return goal if d == 0.0 else goal + self.forward_point_distance * away / d


@dataclass
class OccDistCritic(BaseCritic):
    """ROS obstacle cost: maximum costmap cost along the trajectory, ``252 exp(-k c)`` for the
    minimum footprint clearance c within ``inflation_clearance`` (costmap_2d's inflation),
    0 beyond; inf at or below ``safety_margin``.

    Parameters
    ----------
    weight : float
        ``occdist_scale`` (per cost unit, 0-252).
    cost_scaling_factor : float
        k (1/m).
    inflation_clearance : float
        Clearance beyond which the cost is 0 (m).
    safety_margin : float
        Clearance at or below which a trajectory is rejected (m).
    name : str
        Key of the score in the evaluation.
    """

    weight: float = 0.01
    cost_scaling_factor: float = 10.0
    inflation_clearance: float = 0.55
    safety_margin: float = 0.0
    name: str = "occdist"

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        c = self.context.min_clearance
        cost = np.where(
            c <= self.inflation_clearance,
            LETHAL_COST * np.exp(-self.cost_scaling_factor * np.maximum(c, 0.0)),
            0.0,
        )
        return np.where(c > self.safety_margin, cost, np.inf)


@dataclass
class MinVelocityCritic(BaseCritic):
    """ROS ``min_vel_x``: rejects samples slower than ``min_vel`` (default 0: backward ones)
    while one at or above it keeps clear of obstacles (clearance above ``safety_margin``).

    dwa_local_planner samples no speed below ``min_vel_x`` (default 0), so its robot reverses
    only in a recovery behaviour. A robot that may reverse (``min_speed`` < 0) otherwise backs
    along its path whenever the path and goal terms score that as well as turning round: the
    window holds both, and the ROS critics do not tell forwards from backwards. Two cases
    keep a motion possible where ROS's planner would fail: when no sample at or above
    ``min_vel`` keeps clear (facing a wall, say), every sample is allowed; when the window
    holds none at all (the robot is still reversing, after a recovery), only the clear
    samples of the highest speed are, so it stops reversing as fast as it may.

    Parameters
    ----------
    min_vel : float
        ``min_vel_x`` (m/s).
    safety_margin : float
        Clearance at or below which a sample does not keep clear (m).
    weight : float
        Multiplies 0 or inf (no effect on allowed samples).
    name : str
        Key of the score in the evaluation.

    Examples
    --------
    >>> import numpy as np
    >>> samples = np.array([[-0.1, 0.0], [0.0, 0.5], [0.1, 0.0]])
    >>> critic = MinVelocityCritic()
    >>> critic.prepare(CriticContext(np.zeros(3), np.array([5.0, 0.0]), samples, np.ones(3)))
    >>> critic.score(np.zeros((3, 1, 3))).tolist()
    [inf, 0.0, 0.0]
    >>> blocked = np.array([1.0, 0.0, 0.0])  # only backing keeps clear
    >>> critic.prepare(CriticContext(np.zeros(3), np.array([5.0, 0.0]), samples, blocked))
    >>> critic.score(np.zeros((3, 1, 3))).tolist()
    [0.0, 0.0, 0.0]
    """

    min_vel: float = 0.0
    safety_margin: float = 0.0
    weight: float = 1.0
    name: str = "min_vel_x"
    hard: ClassVar[bool] = True

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        ctx = self.context
        v = ctx.samples[:, 0]
        clear = np.asarray(ctx.min_clearance) > self.safety_margin
        fast = v >= self.min_vel - 1e-12
        if fast.any():
            allowed = fast if (fast & clear).any() else np.ones(len(v), dtype=bool)
        elif clear.any():
            allowed = v >= v[clear].max() - 1e-12
        else:
            allowed = np.ones(len(v), dtype=bool)
        return np.where(allowed, 0.0, np.inf)


@dataclass
class OscillationState:
    """ROS-style oscillation flags: once the robot reverses a direction it may not switch back
    until it has moved ``reset_dist`` m or turned ``reset_angle`` rad from where it reversed."""

    forward_pos_only: bool = False
    forward_neg_only: bool = False
    rot_pos_only: bool = False
    rot_neg_only: bool = False
    last_v_sign: int = 0
    last_w_sign: int = 0
    anchor: tuple[float, float, float] | None = None

    def update(self, pose: np.ndarray, v: float, omega: float, reset_dist: float,
               reset_angle: float, eps: float = 1e-6) -> None:
        """Record the chosen command at ``pose``; clear the flags after enough motion."""
        if self.anchor is not None:
            ax, ay, ayaw = self.anchor
            moved = math.hypot(pose[0] - ax, pose[1] - ay)
            turned = abs(float(wrap_angle(pose[2] - ayaw)))
            if moved >= reset_dist or turned >= reset_angle:
                self.forward_pos_only = self.forward_neg_only = False
                self.rot_pos_only = self.rot_neg_only = False
                self.anchor = None
        vs = 1 if v > eps else (-1 if v < -eps else 0)
        ws = 1 if omega > eps else (-1 if omega < -eps else 0)
        if vs and self.last_v_sign and vs != self.last_v_sign:
            self.forward_pos_only, self.forward_neg_only = vs > 0, vs < 0
            self.anchor = (float(pose[0]), float(pose[1]), float(pose[2]))
        if ws and self.last_w_sign and ws != self.last_w_sign:
            self.rot_pos_only, self.rot_neg_only = ws > 0, ws < 0
            self.anchor = (float(pose[0]), float(pose[1]), float(pose[2]))
        self.last_v_sign = vs or self.last_v_sign
        self.last_w_sign = ws or self.last_w_sign


@dataclass
class OscillationCritic(BaseCritic):
    """ROS oscillation suppression: rejects samples that would flip a flagged direction.

    ``debrief`` records each chosen command (at the pose of its ``prepare``); after a sign
    flip of v or omega the old sign is rejected until the robot has moved ``reset_dist`` (m)
    or turned ``reset_angle`` (rad). Relaxable: when nothing else is admissible the planner
    resets it, as ROS does.

    Parameters
    ----------
    reset_dist : float
        Travel from the flip that clears the flags (m).
    reset_angle : float
        Rotation from the flip that clears the flags (rad).
    weight : float
        Multiplies 0 or inf (no effect on admissible samples).
    name : str
        Key of the score in the evaluation.

    Attributes
    ----------
    state : OscillationState
        The memory (flags, last signs, where the last flip happened).

    Examples
    --------
    >>> import numpy as np
    >>> from groundnav.geometry import Twist
    >>> samples = np.array([[0.1, 0.5], [0.1, -0.5]])
    >>> ctx = CriticContext(np.zeros(3), np.array([5.0, 0.0]), samples, np.ones(2))
    >>> osc = OscillationCritic()
    >>> for w in (0.5, -0.5):  # turn left, then right: the rotation sign flipped
    ...     osc.prepare(ctx)
    ...     osc.debrief(Twist(0.1, w))
    >>> osc.prepare(ctx)
    >>> osc.score(np.zeros((2, 1, 3))).tolist()  # turning left again is rejected
    [inf, 0.0]
    """

    reset_dist: float = 0.05
    reset_angle: float = 0.2
    weight: float = 1.0
    name: str = "oscillation"
    hard: ClassVar[bool] = True
    relaxable: ClassVar[bool] = True
    state: OscillationState = field(default_factory=OscillationState, compare=False)

    def score(self, trajectories: np.ndarray) -> np.ndarray:
        st = self.state
        v, w = self.context.samples[:, 0], self.context.samples[:, 1]
        bad = np.zeros(len(v), dtype=bool)
        if st.forward_pos_only:
            bad |= v < 0
        if st.forward_neg_only:
            bad |= v > 0
        if st.rot_pos_only:
            bad |= w < 0
        if st.rot_neg_only:
            bad |= w > 0
        return np.where(bad, np.inf, 0.0)

    def debrief(self, chosen: Twist) -> None:
        """Record ``chosen`` at the prepared pose; clear the flags after enough motion."""
        self.state.update(self.context.pose, chosen.v, chosen.omega, self.reset_dist,
                          self.reset_angle)

    def reset(self) -> None:
        """Forget every flag and the last signs."""
        self.state = OscillationState()


@dataclass
class StuckTurnSelector:
    """PythonRobotics' stuck fix: when the best speed and the current speed are both below
    ``stuck_speed`` (m/s), turn in place clockwise.

    PythonRobotics sets the yaw rate to ``-max_delta_yaw_rate`` outright; here the sample with
    the best trajectory's speed whose yaw rate is closest to it (the most negative yaw rate in
    the dynamic window) is taken, and only if it is admissible, so acceleration limits hold.

    Parameters
    ----------
    stuck_speed : float
        Speed below which the robot counts as stuck (m/s).
    name : str
        Name of the selector.

    Examples
    --------
    >>> import numpy as np
    >>> samples = np.array([[0.0, -0.1], [0.0, 0.0], [0.0, 0.1]])
    >>> ctx = CriticContext(np.zeros(3), np.array([5.0, 0.0]), samples, np.ones(3))
    >>> StuckTurnSelector().select(ctx, np.array([1.0, 0.5, 1.0]), 1)
    (0, 'stuck (v ~ 0): turning in place clockwise')
    """

    stuck_speed: float = 0.001
    name: str = "stuck_turn"

    def select(
        self, context: CriticContext, cost: np.ndarray, chosen: int
    ) -> tuple[int, str] | None:
        """The turn-in-place sample when stuck and admissible, else None."""
        samples, eps = context.samples, self.stuck_speed
        v_best = samples[chosen, 0]
        if abs(v_best) >= eps or abs(context.twist.v) >= eps:
            return None
        same_v = np.flatnonzero(np.abs(samples[:, 0] - v_best) <= 1e-12)
        target = -context.robot.limits.max_delta_yaw_rate
        turn = same_v[np.argmin(np.abs(samples[same_v, 1] - target))]
        if np.isfinite(cost[turn]):
            return int(turn), "stuck (v ~ 0): turning in place clockwise"
        return None
